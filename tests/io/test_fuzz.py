"""Fuzzing the map loaders: whatever a file holds, load_map returns a grid or raises a
ValueError / FileNotFoundError naming the problem (issue 16) — never another
exception, a warning, or a hang."""

from __future__ import annotations

import io
import math
import zipfile

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from rangemi import OccupancyGrid, load_map
from rangemi.io.ros import REQUIRED_FIELDS

FUZZ = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

#: Scalars as they come out of hand-written YAML: numbers in every spelling, words, junk.
SCALARS = st.one_of(
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(
        ["1e-3", "1.0e6", "-2e1", ".5", "0x10", "1_000", ".inf", "-.nan", "abc", "", "~", "m.pgm"]
    ),
    st.text(max_size=12),
    st.booleans(),
    st.none(),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=4),
    st.dictionaries(st.text(max_size=4), SCALARS, max_size=2),
)
KEYS = st.sampled_from([*REQUIRED_FIELDS, "mode", "extra"])


def _write_image(folder):
    pixels = np.array([[0, 254, 205], [254, 254, 100]], np.uint8)
    Image.fromarray(pixels).save(folder / "m.pgm")


def _loads_or_refuses(path):
    """load_map's result, or None after a ValueError / FileNotFoundError."""
    try:
        grid = load_map(path)
    except (ValueError, FileNotFoundError) as exc:
        assert str(exc), "an error needs a message"
        assert "\n" not in str(exc).strip() or "YAML" in str(exc)
        return None
    assert isinstance(grid, OccupancyGrid)
    assert np.isfinite(grid.resolution) and np.isfinite(grid.origin).all()
    return grid


@FUZZ
@given(fields=st.dictionaries(KEYS, VALUES, max_size=8), image=st.booleans())
def test_random_yaml_fields(tmp_path, fields, image):
    doc = {
        "image": "m.pgm",
        "resolution": 0.5,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    doc.update(fields)
    if image:
        _write_image(tmp_path)
    path = tmp_path / "map.yaml"
    path.write_text(yaml.safe_dump(doc, allow_unicode=True))
    _loads_or_refuses(path)


@FUZZ
@given(lines=st.lists(st.tuples(KEYS, st.text(max_size=20)), max_size=8))
def test_random_yaml_text(tmp_path, lines):
    """Values written by hand (plain scalars, flow lists, broken syntax)."""
    _write_image(tmp_path)
    path = tmp_path / "map.yaml"
    path.write_text("".join(f"{key}: {text}\n" for key, text in lines), encoding="utf-8")
    _loads_or_refuses(path)


def _valid_bytes(suffix):
    buffer = io.BytesIO()
    if suffix == ".npy":
        np.save(buffer, np.array([[0.0, 0.5], [np.nan, 1.0]]))
    elif suffix == ".npz":
        np.savez(buffer, occupancy=np.array([[0.0, 0.5]]), resolution=0.1, origin=[0.0, 0.0, 0.0])
    else:
        Image.fromarray(np.array([[0, 254], [205, 100]], np.uint8)).save(
            buffer, format="PNG" if suffix == ".png" else "PPM"
        )
    return buffer.getvalue()


@FUZZ
@given(
    suffix=st.sampled_from([".png", ".pgm", ".npy", ".npz", ".yaml"]),
    data=st.data(),
)
def test_damaged_files(tmp_path, suffix, data):
    """Real files with bytes overwritten, cut short or replaced by random bytes."""
    raw = bytearray(_valid_bytes(suffix) if suffix != ".yaml" else b"image: m.pgm\n")
    how = data.draw(st.sampled_from(["flip", "truncate", "random"]))
    if how == "flip" and raw:
        for _ in range(data.draw(st.integers(1, 8))):
            i = data.draw(st.integers(0, len(raw) - 1))
            raw[i] = data.draw(st.integers(0, 255))
    elif how == "truncate":
        raw = raw[: data.draw(st.integers(0, len(raw)))]
    else:
        raw = bytearray(data.draw(st.binary(max_size=200)))
    path = tmp_path / f"map{suffix}"
    path.write_bytes(bytes(raw))
    _loads_or_refuses(path)


@FUZZ
@given(
    shape=st.lists(st.integers(0, 10**6), min_size=0, max_size=4),
    values=st.sampled_from(["nan", "big", "neg", "ok", "int", "bool", "str"]),
    key=st.sampled_from(["occupancy", "vacancy", "resolution", "origin", "other"]),
)
def test_random_npz_arrays(tmp_path, shape, values, key):
    """Archives whose arrays have odd shapes (declared sizes up to 10^24 cells) and values."""
    small = tuple(min(n, 3) for n in shape)
    array = {
        "nan": np.full(small, np.nan),
        "big": np.full(small, 1e300),
        "neg": np.full(small, -0.5),
        "ok": np.full(small, 0.25),
        "int": np.ones(small, dtype=np.int64),
        "bool": np.ones(small, dtype=bool),
        "str": np.full(small, "a"),
    }[values]
    path = tmp_path / "map.npz"
    with zipfile.ZipFile(path, "w") as archive:
        arrays = {"occupancy": np.zeros((2, 2)), key: array}
        for name, value in arrays.items():
            with archive.open(f"{name}.npy", "w") as handle:
                header = np.lib.format.header_data_from_array_1_0(value)
                header["shape"] = tuple(shape) if name == key else value.shape
                np.lib.format.write_array_header_1_0(handle, header)
                handle.write(value.tobytes())
    _loads_or_refuses(path)


@pytest.mark.parametrize(
    ("text", "resolution"),
    [("resolution: 1e-3", 1e-3), ("resolution: 5", 5.0), ("resolution: .5e1", 5.0)],
)
def test_fuzz_helper_accepts_good_maps(tmp_path, text, resolution):
    """The fuzz tests' oracle is not vacuous: good maps load."""
    _write_image(tmp_path)
    path = tmp_path / "map.yaml"
    path.write_text(
        f"image: m.pgm\n{text}\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )
    grid = _loads_or_refuses(path)
    assert grid is not None and math.isclose(grid.resolution, resolution)
