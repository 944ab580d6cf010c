"""ROS map_server YAML + image: the reading rules, conventions and every bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from rangemi import OccupancyGrid, load_map
from rangemi.io.ros import REQUIRED_FIELDS
from tests.tolerances import FLOAT_RTOL

BASE = {
    "resolution": 0.5,
    "origin": [0.0, 0.0, 0.0],
    "negate": 0,
    "occupied_thresh": 0.65,
    "free_thresh": 0.196,
}


def write_yaml(folder, image_name, **fields):
    """A map_server YAML naming ``image_name``; ``fields`` override BASE (None drops one)."""
    doc = {"image": image_name, **BASE, **fields}
    lines = [f"{key}: {value}" for key, value in doc.items() if value is not None]
    path = folder / "map.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_image(folder, pixels, name="map.png", mode=None):
    array = np.asarray(pixels)
    image = Image.fromarray(array) if mode is None else Image.fromarray(array).convert(mode)
    image.save(folder / name)
    return folder / name


def ros_trinary(v, occupied_thresh=0.65, free_thresh=0.196, negate=False):
    """map_server's trinary rule for one 8-bit grey level, written out independently."""
    occ = v / 255.0 if negate else (255.0 - v) / 255.0
    if occ > occupied_thresh:
        return 1.0
    if occ < free_thresh:
        return 0.0
    return math.nan


# ---------------------------------------------------------------- conventions


def test_rows_are_flipped_top_of_image_is_last_row(tmp_path):
    pixels = np.array([[0, 254, 254], [254, 254, 254]], dtype=np.uint8)  # black top-left
    write_image(tmp_path, pixels)
    grid = load_map(write_yaml(tmp_path, "map.png"))
    assert grid.shape == (2, 3)
    assert grid.occupancy[1, 0] == 1.0  # the top row of the image is the last row
    assert grid.occupancy[0, 0] == 0.0
    assert grid.occupancy.sum() == 1.0


def test_origin_resolution_and_yaw(tmp_path):
    write_image(tmp_path, np.full((2, 4), 254, dtype=np.uint8))
    grid = load_map(write_yaml(tmp_path, "map.png", resolution=0.25, origin=[1.5, -2, 0.3]))
    assert grid.resolution == 0.25 and grid.yaw == 0.3
    np.testing.assert_array_equal(grid.origin, [1.5, -2.0])
    # the origin is the outer corner of the bottom-left pixel
    assert grid.world_to_cell([1.5 + 0.01, -2.0 + 0.01]).tolist() == [0, 0]


@pytest.mark.parametrize("negate", [0, 1])
@pytest.mark.parametrize(("occ", "free"), [(0.65, 0.196), (0.9, 0.1), (0.5, 0.5)])
def test_trinary_every_grey_level(tmp_path, negate, occ, free):
    levels = np.arange(256, dtype=np.uint8).reshape(16, 16)
    write_image(tmp_path, levels, "map.pgm")
    grid = load_map(
        write_yaml(tmp_path, "map.pgm", negate=negate, occupied_thresh=occ, free_thresh=free),
        unknown=2.0,
    )
    expected = np.array([[ros_trinary(v, occ, free, bool(negate)) for v in row] for row in levels])
    expected = expected[::-1]
    np.testing.assert_array_equal(grid.known, ~np.isnan(expected))
    np.testing.assert_array_equal(grid.occupancy[grid.known], expected[grid.known])
    assert np.all(grid.rate[~grid.known] == 0.5)


def test_unknown_205_with_default_thresholds(tmp_path):
    write_image(tmp_path, np.array([[0, 205, 254]], dtype=np.uint8), "map.pgm")
    grid = load_map(write_yaml(tmp_path, "map.pgm"), unknown="half")
    assert grid.known.tolist() == [[True, False, True]]
    assert grid.occupancy[0, 1] == pytest.approx(0.5, rel=FLOAT_RTOL)


def test_mode_defaults_to_trinary(tmp_path):
    write_image(tmp_path, np.array([[100]], dtype=np.uint8))
    assert not load_map(write_yaml(tmp_path, "map.png")).known[0, 0]
    assert load_map(write_yaml(tmp_path, "map.png", mode="scale")).known[0, 0]


def test_scale_mode_levels_between_thresholds(tmp_path):
    levels = np.arange(256, dtype=np.uint8).reshape(1, 256)
    write_image(tmp_path, levels)
    grid = load_map(
        write_yaml(tmp_path, "map.png", mode="scale", occupied_thresh=0.9, free_thresh=0.1)
    )
    occ = (255.0 - levels[0]) / 255.0
    expected = np.where(occ > 0.9, 1.0, np.where(occ < 0.1, 0.0, (occ - 0.1) / 0.8))
    assert grid.known.all()
    np.testing.assert_allclose(grid.occupancy[0], expected, rtol=FLOAT_RTOL, atol=1e-15)


def test_scale_mode_thesis_thresholds_read_occupancy_directly(tmp_path):
    write_image(tmp_path, np.array([[0, 51, 255]], dtype=np.uint8))
    grid = load_map(write_yaml(tmp_path, "map.png", mode="scale", occupied_thresh=1, free_thresh=0))
    np.testing.assert_allclose(grid.occupancy[0], [1.0, 0.8, 0.0], rtol=FLOAT_RTOL)


def test_scale_mode_transparent_pixels_are_unknown(tmp_path):
    rgba = np.array([[[0, 0, 0, 255], [128, 128, 128, 0], [255, 255, 255, 255]]], dtype=np.uint8)
    write_image(tmp_path, rgba)
    grid = load_map(write_yaml(tmp_path, "map.png", mode="scale"))
    assert grid.known.tolist() == [[True, False, True]]
    assert grid.occupancy[0, 0] == 1.0 and grid.occupancy[0, 2] == 0.0


def test_rgb_uses_the_mean_of_the_channels(tmp_path):
    rgb = np.array([[[255, 0, 0], [30, 60, 90]]], dtype=np.uint8)  # means 85 and 60
    write_image(tmp_path, rgb)
    grid = load_map(write_yaml(tmp_path, "map.png", mode="scale", occupied_thresh=1, free_thresh=0))
    np.testing.assert_allclose(grid.occupancy[0], [170 / 255, 195 / 255], rtol=FLOAT_RTOL)


def test_trinary_averages_alpha_in_like_map_server(tmp_path):
    # map_server's trinary mode takes the mean over R, G, B *and* A: an opaque
    # dark grey (60) reads as (3*60 + 255)/4 = 108.75 -> p = 0.574 -> unknown,
    # where the grey image of the same colour is occupied.
    write_image(tmp_path, np.array([[[60, 60, 60, 255]]], dtype=np.uint8))
    assert not load_map(write_yaml(tmp_path, "map.png")).known[0, 0]
    write_image(tmp_path, np.array([[60]], dtype=np.uint8), "grey.png")
    assert load_map(write_yaml(tmp_path, "grey.png")).occupancy[0, 0] == 1.0


def test_raw_mode_is_percent(tmp_path):
    write_image(tmp_path, np.array([[0, 37, 100, 101, 255]], dtype=np.uint8), "map.pgm")
    grid = load_map(write_yaml(tmp_path, "map.pgm", mode="raw"))
    assert grid.known.tolist() == [[True, True, True, False, False]]
    np.testing.assert_allclose(grid.occupancy[0, :3], [0.0, 0.37, 1.0], rtol=FLOAT_RTOL)


def test_sixteen_bit_images_keep_their_precision(tmp_path):
    levels = np.array([[0, 1000, 32768, 65535]], dtype=np.uint16)
    Image.fromarray(levels).save(tmp_path / "map.png")
    with Image.open(tmp_path / "map.png") as image:
        assert image.mode.startswith("I")
    grid = load_map(write_yaml(tmp_path, "map.png", mode="scale", occupied_thresh=1, free_thresh=0))
    np.testing.assert_allclose(grid.occupancy[0], 1.0 - levels[0] / 65535.0, rtol=FLOAT_RTOL)
    metre = load_map(write_yaml(tmp_path, "map.png"), values="metre")
    np.testing.assert_allclose(metre.vacancy[0], levels[0] / 65535.0, rtol=FLOAT_RTOL)


def test_one_bit_and_palette_images(tmp_path):
    write_image(tmp_path, np.array([[0, 255]], dtype=np.uint8), "bits.png", mode="1")
    grid = load_map(write_yaml(tmp_path, "bits.png"))
    assert grid.occupancy[0].tolist() == [1.0, 0.0]
    write_image(tmp_path, np.array([[0, 205, 254]], dtype=np.uint8), "pal.png", mode="P")
    grid = load_map(write_yaml(tmp_path, "pal.png"))
    assert grid.known.tolist() == [[True, False, True]]


def test_absolute_image_path(tmp_path):
    folder = tmp_path / "images"
    folder.mkdir()
    image = write_image(folder, np.array([[254]], dtype=np.uint8))
    grid = load_map(write_yaml(tmp_path, str(image.resolve())))
    assert grid.occupancy[0, 0] == 0.0


def test_image_relative_to_the_yaml_not_the_working_directory(tmp_path, monkeypatch):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_image(sub, np.array([[0]], dtype=np.uint8))
    path = write_yaml(sub, "map.png")
    monkeypatch.chdir(tmp_path)
    assert load_map("maps/map.yaml").occupancy[0, 0] == 1.0
    assert path.exists()


# ---------------------------------------------------------------- values="metre"


def test_metre_values_are_vacancy_per_metre(tmp_path):
    levels = np.array([[0, 127, 255]], dtype=np.uint8)
    write_image(tmp_path, levels)
    yaml_path = write_yaml(
        tmp_path, "map.png", resolution=0.05, mode="scale", occupied_thresh=1, free_thresh=0
    )
    grid = load_map(yaml_path, values="metre")
    assert grid.known.all()  # grey levels are not unknown in metre mode
    np.testing.assert_allclose(grid.vacancy[0], levels[0] / 255.0, rtol=FLOAT_RTOL)
    # a cell of side h is free with probability grey ** h
    np.testing.assert_allclose(1 - grid.occupancy[0], (levels[0] / 255.0) ** 0.05, rtol=1e-12)


def test_metre_values_negate_and_alpha(tmp_path):
    rgba = np.array([[[51, 51, 51, 255], [200, 200, 200, 0]]], dtype=np.uint8)
    write_image(tmp_path, rgba)
    grid = load_map(write_yaml(tmp_path, "map.png", negate=1), values="metre", unknown=1.0)
    assert grid.known.tolist() == [[True, False]]
    assert grid.vacancy[0, 0] == pytest.approx(1 - 51 / 255, rel=FLOAT_RTOL)
    assert grid.rate[0, 1] == 1.0


def test_metre_values_then_mark_a_grey_level_unknown(tmp_path):
    write_image(tmp_path, np.array([[0, 127, 255]], dtype=np.uint8))
    grid = load_map(write_yaml(tmp_path, "map.png"), values="metre")
    marked = grid.with_unknown(np.isclose(grid.vacancy, 127 / 255), 2.0)
    assert marked.known.tolist() == [[True, False, True]]
    assert marked.rate[0, 1] == 0.5


# ---------------------------------------------------------------- from_ros against load


def ros_message_data(pixels: np.ndarray) -> np.ndarray:
    """The int8 data map_server publishes for an 8-bit grey trinary image, row 0 at the origin."""
    out = np.empty(pixels.shape, dtype=np.int8)
    for (r, c), v in np.ndenumerate(pixels):
        p = ros_trinary(float(v))
        out[pixels.shape[0] - 1 - r, c] = -1 if math.isnan(p) else int(100 * p)
    return out.ravel()


def test_from_ros_matches_load_of_the_same_map(tmp_path):
    rng = np.random.default_rng(3)
    pixels = rng.choice(np.array([0, 205, 254], dtype=np.uint8), size=(7, 11))
    write_image(tmp_path, pixels, "map.pgm")
    loaded = load_map(write_yaml(tmp_path, "map.pgm", origin=[-1.0, 2.5, 0.0]), unknown=1.5)
    message = OccupancyGrid.from_ros(
        ros_message_data(pixels),
        width=11,
        height=7,
        resolution=0.5,
        origin=[-1.0, 2.5, 0.0],
        unknown=1.5,
    )
    assert message == loaded


def test_from_ros_matches_a_shared_world(shared_maps):
    path = shared_maps / "worlds" / "mrpb_room02.yaml"
    with Image.open(path.with_suffix(".pgm")) as image:
        pixels = np.asarray(image)
    loaded = load_map(path)
    height, width = pixels.shape
    message = OccupancyGrid.from_ros(
        ros_message_data(pixels), width, height, 0.1, origin=[-19.0, -19.0, 0.0]
    )
    assert message == loaded


# ---------------------------------------------------------------- bad input


def test_missing_yaml(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nothere\.yaml"):
        load_map(tmp_path / "nothere.yaml")


def test_missing_image_names_the_path_and_the_rule(tmp_path):
    path = write_yaml(tmp_path, "gone.pgm")
    with pytest.raises(FileNotFoundError, match=r"gone\.pgm.*relative to the YAML"):
        load_map(path)


@pytest.mark.parametrize("field", REQUIRED_FIELDS)
def test_missing_required_field(tmp_path, field):
    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    if field == "image":
        path = tmp_path / "map.yaml"
        path.write_text("".join(f"{k}: {v}\n" for k, v in BASE.items()))
    else:
        path = write_yaml(tmp_path, "map.png", **{field: None})
    with pytest.raises(ValueError, match=f"missing required field '{field}'"):
        load_map(path)


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"mode": "ternary"}, "unknown mode 'ternary'"),
        ({"mode": "Trinary"}, "unknown mode"),
        ({"resolution": 0}, "resolution must be > 0"),
        ({"resolution": -0.1}, "resolution must be > 0"),
        ({"resolution": "fine"}, "resolution must be a number"),
        ({"resolution": "true"}, "resolution must be a number"),
        ({"resolution": ".nan"}, "resolution must be finite"),
        ({"origin": "[0, 0]"}, r"origin must be a list \[x, y, yaw\]"),
        ({"origin": "[0, a, 0]"}, "origin must hold three numbers"),
        ({"origin": "[0, .inf, 0]"}, "origin must be finite"),
        ({"negate": 2}, "negate must be 0 or 1"),
        ({"negate": "yes please"}, "negate must be 0 or 1"),
        ({"occupied_thresh": 1.5}, r"occupied_thresh must lie in \[0, 1\]"),
        ({"free_thresh": -0.1}, r"free_thresh must lie in \[0, 1\]"),
        ({"free_thresh": 0.8}, "exceeds occupied_thresh"),
        ({"mode": "scale", "free_thresh": 0.65}, "scale needs free_thresh < occupied_thresh"),
    ],
)
def test_bad_fields(tmp_path, fields, match):
    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    with pytest.raises(ValueError, match=match):
        load_map(write_yaml(tmp_path, "map.png", **fields))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("- just\n- a list\n", "must be a mapping"),
        ("image: [unclosed\n", "not valid YAML"),
        ("", "must be a mapping"),
        (
            "image: 3\nresolution: 1\norigin: [0,0,0]\nnegate: 0\noccupied_thresh: 0.65\n"
            "free_thresh: 0.2\n",
            "image must be a file name",
        ),
    ],
)
def test_malformed_yaml(tmp_path, text, match):
    path = tmp_path / "map.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        load_map(path)


def test_image_that_is_not_an_image(tmp_path):
    (tmp_path / "map.png").write_text("not a png")
    with pytest.raises(ValueError, match="not an image"):
        load_map(write_yaml(tmp_path, "map.png"))


def test_floating_point_image_is_refused(tmp_path):
    Image.fromarray(np.zeros((2, 2), dtype=np.float32)).save(tmp_path / "map.tif")
    with pytest.raises(ValueError, match="mode 'F'"):
        load_map(write_yaml(tmp_path, "map.tif"))


def test_bad_values_argument(tmp_path):
    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    with pytest.raises(ValueError, match=r"values must be 'cell'.*'metre'"):
        load_map(write_yaml(tmp_path, "map.png"), values="meter")


def test_bad_unknown_argument(tmp_path):
    write_image(tmp_path, np.array([[205]], dtype=np.uint8))
    with pytest.raises(ValueError, match="mean free path"):
        load_map(write_yaml(tmp_path, "map.png"), unknown=-3.0)


# ---------------------------------------------------------------- issue 16


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        ({"resolution": "1e-3"}, {"resolution": 1e-3}),
        ({"resolution": "1.0e6"}, {"resolution": 1e6}),
        ({"resolution": "5E-2"}, {"resolution": 0.05}),
        ({"origin": "[-2e1, 1.5e+1, 0e0]"}, {"origin": (-20.0, 15.0, 0.0)}),
        (
            {"occupied_thresh": "65e-2", "free_thresh": "1.96e-1"},
            {"occupied_thresh": 0.65, "free_thresh": 0.196},
        ),
    ],
)
def test_numbers_in_exponent_form_as_map_server_reads_them(tmp_path, fields, expected):
    """Issue 16 §5: yaml-cpp reads 1e-3 as a number; PyYAML's YAML 1.1 as a string."""
    from rangemi.io.ros import read_map_yaml

    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    meta = read_map_yaml(write_yaml(tmp_path, "map.png", **fields))
    for key, value in expected.items():
        assert getattr(meta, key) == pytest.approx(value, rel=1e-15)
    grid = load_map(write_yaml(tmp_path, "map.png", **fields))
    assert grid.resolution == pytest.approx(meta.resolution, rel=1e-15)


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"resolution": "abc"}, "resolution must be a number, got 'abc'"),
        ({"resolution": '"1e-3"'}, "resolution must be a number, got '1e-3'"),  # quoted: text
        ({"resolution": "1e"}, "resolution must be a number"),
        ({"origin": "[0, 1e, 0]"}, "origin must hold three numbers"),
        ({"free_thresh": "e-1"}, "free_thresh must be a number"),
    ],
)
def test_words_are_still_not_numbers(tmp_path, fields, match):
    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    with pytest.raises(ValueError, match=match):
        load_map(write_yaml(tmp_path, "map.png", **fields))


def test_exponent_numbers_leave_pyyaml_alone():
    import yaml

    assert yaml.safe_load("a: 1e-3") == {"a": "1e-3"}  # the global loader is unchanged


@pytest.mark.parametrize("resolution", ["1.0e+300", "1e-12", "2e9"])
def test_resolution_outside_the_range_that_stays_finite(tmp_path, resolution):
    """Issue 16 §7: a resolution of 1e300 gave an all-NaN MI; the range is in the message."""
    write_image(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    path = write_yaml(tmp_path, "map.png", resolution=resolution)
    with pytest.raises(ValueError, match=r"map\.yaml: resolution must be from 1e-09 to 1e\+09"):
        load_map(path)


@pytest.mark.parametrize("image", [".", "sub"])
def test_image_naming_a_folder_is_said_so(tmp_path, image):
    """Issue 16 §11: ``image: .`` was reported as a missing image with an empty name."""
    (tmp_path / "sub").mkdir()
    path = write_yaml(tmp_path, image)
    with pytest.raises(ValueError, match=r"map\.yaml: image names a folder \(.+\), not an image"):
        load_map(path)
    from rangemi.explore.world import load_world

    with pytest.raises(ValueError, match="image names a folder"):
        load_world(path)


def test_image_larger_than_the_map_limit_is_refused_from_its_header(tmp_path):
    """Issue 16 §6: Pillow's DecompressionBombError reached the CLI as an internal error."""
    from PIL import Image as PILImage

    from rangemi.defaults import MAX_MAP_CELLS

    pillow_limit = PILImage.MAX_IMAGE_PIXELS
    (tmp_path / "map.pgm").write_bytes(b"P5\n9000 9000\n255\n" + bytes(16))
    with pytest.raises(
        ValueError, match=f"81000000 pixels, more than rangemi's limit of {MAX_MAP_CELLS}"
    ):
        load_map(write_yaml(tmp_path, "map.pgm"))
    (tmp_path / "map.pgm").write_bytes(b"P5\n100000 100000\n255\n" + bytes(16))
    with pytest.raises(ValueError, match="10000000000 pixels, more than"):
        load_map(write_yaml(tmp_path, "map.pgm"))
    assert pillow_limit == PILImage.MAX_IMAGE_PIXELS  # Pillow's own setting is restored
