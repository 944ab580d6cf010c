"""load_map / save_map: dispatch, bare images, numpy files, round trips, the shared maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from PIL import Image

from rangemi import OccupancyGrid, load_map, save_map
from tests.tolerances import EIGHT_BIT_ATOL, FLOAT_RTOL

# ---------------------------------------------------------------- bare images


@pytest.mark.parametrize("suffix", [".png", ".pgm"])
def test_bare_image_defaults(tmp_path, suffix):
    pixels = np.array([[0, 205, 254], [254, 254, 100]], dtype=np.uint8)
    Image.fromarray(pixels).save(tmp_path / f"map{suffix}")
    grid = load_map(tmp_path / f"map{suffix}", unknown=2.0)
    assert grid.resolution == 1.0 and grid.yaw == 0.0
    np.testing.assert_array_equal(grid.origin, [0.0, 0.0])
    # trinary with thresholds 0.65 / 0.196, top image row last
    assert grid.known.tolist() == [[True, True, False], [True, False, True]]
    assert grid.occupancy[1, 0] == 1.0 and grid.occupancy[0, 0] == 0.0


def test_bare_image_missing(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"absent\.png"):
        load_map(tmp_path / "absent.png")


def test_unsupported_file(tmp_path):
    (tmp_path / "map.txt").write_text("hello")
    with pytest.raises(ValueError, match="not an image"):
        load_map(tmp_path / "map.txt")


def test_folder_is_not_a_map(tmp_path):
    (tmp_path / "dir.yaml").mkdir()
    with pytest.raises(ValueError, match="not a file"):
        load_map(tmp_path / "dir.yaml")


# ---------------------------------------------------------------- numpy files


@pytest.mark.parametrize("shape", [(4,), (3, 5), (2, 3, 4)])
def test_npy_is_per_cell_occupancy_with_nan_unknown(tmp_path, shape):
    rng = np.random.default_rng(1)
    p = rng.random(shape)
    p.flat[0] = np.nan
    np.save(tmp_path / "map.npy", p)
    grid = load_map(tmp_path / "map.npy", unknown=2.0)
    assert grid.shape == shape and grid.resolution == 1.0
    assert not grid.known.flat[0] and grid.known.sum() == p.size - 1
    np.testing.assert_allclose(grid.occupancy[grid.known], p[~np.isnan(p)], rtol=1e-12)
    assert grid.rate.flat[0] == 0.5


def test_npy_metre_values(tmp_path):
    np.save(tmp_path / "map.npy", np.array([[0.25, np.nan]]))
    grid = load_map(tmp_path / "map.npy", values="metre", unknown=4.0)
    assert grid.vacancy[0, 0] == pytest.approx(0.25, rel=FLOAT_RTOL)
    assert grid.rate[0, 1] == 0.25 and not grid.known[0, 1]


@pytest.mark.parametrize(
    ("array", "match"),
    [
        (np.array([0.5, 1.5]), r"\[0, 1\]"),
        (np.array([0.5, np.inf]), "infinite"),
        (np.zeros((2, 2, 2, 2)), "1-, 2- or 3-D"),
        (np.array(["a", "b"]), "numeric"),
    ],
)
def test_npy_bad_values(tmp_path, array, match):
    np.save(tmp_path / "map.npy", array)
    with pytest.raises(ValueError, match=match):
        load_map(tmp_path / "map.npy")


def test_npy_not_an_array(tmp_path):
    (tmp_path / "map.npy").write_text("nope")
    with pytest.raises(ValueError, match=r"\.npy"):
        load_map(tmp_path / "map.npy")


def test_npz_with_geometry(tmp_path):
    np.savez(
        tmp_path / "map.npz",
        occupancy=np.array([[0.0, np.nan]]),
        resolution=0.05,
        origin=[1.0, 2.0, 0.5],
    )
    grid = load_map(tmp_path / "map.npz")
    assert grid.resolution == 0.05 and grid.yaw == 0.5
    np.testing.assert_array_equal(grid.origin, [1.0, 2.0])
    assert grid.known.tolist() == [[True, False]]


@pytest.mark.parametrize(
    ("arrays", "match"),
    [
        ({"other": np.zeros(2)}, "exactly one of"),
        ({"occupancy": np.zeros(2), "vacancy": np.zeros(2)}, "exactly one of"),
        ({"occupancy": np.zeros(2), "resolution": np.zeros(2)}, "resolution must be one"),
        ({"occupancy": np.zeros(2), "resolution": -1.0}, "resolution"),
        ({"occupancy": np.zeros((2, 2)), "origin": np.zeros(5)}, "origin"),
    ],
)
def test_npz_bad(tmp_path, arrays, match):
    np.savez(tmp_path / "map.npz", **arrays)
    with pytest.raises(ValueError, match=match):
        load_map(tmp_path / "map.npz")


def test_missing_numpy_files(tmp_path):
    for name in ("a.npy", "b.npz"):
        with pytest.raises(FileNotFoundError, match=name):
            load_map(tmp_path / name)


# ---------------------------------------------------------------- saving


def _trinary_grid():
    p = np.array([[0.0, 1.0, np.nan, 0.0], [1.0, 0.0, 0.0, np.nan], [0.0, 0.0, 1.0, 0.0]])
    return OccupancyGrid.from_occupancy(p, 0.05, unknown=2.0, origin=[-1.0, 3.0, 0.25])


def test_save_trinary_like_map_saver(tmp_path):
    grid = _trinary_grid()
    written = save_map(grid, tmp_path / "out.yaml")
    assert written == [tmp_path / "out.yaml", tmp_path / "out.pgm"]
    doc = yaml.safe_load((tmp_path / "out.yaml").read_text())
    assert doc["image"] == "out.pgm" and doc["mode"] == "trinary" and doc["negate"] == 0
    assert doc["origin"] == [-1.0, 3.0, 0.25] and doc["resolution"] == 0.05
    assert (doc["occupied_thresh"], doc["free_thresh"]) == (0.65, 0.196)
    with Image.open(tmp_path / "out.pgm") as image:
        assert image.mode == "L"
        pixels = np.asarray(image)
    assert sorted(np.unique(pixels).tolist()) == [0, 205, 254]
    assert pixels[0, 2] == 0  # top image row = last grid row, which holds p = 1 at x = 2
    assert load_map(tmp_path / "out.yaml", unknown=2.0) == grid


def test_save_graded_levels(tmp_path):
    p = np.array([[0.0, 0.3, 0.5], [0.77, 1.0, 0.01]])
    grid = OccupancyGrid.from_occupancy(p, 0.1)
    written = save_map(grid, tmp_path / "out.yaml")
    assert written[1].suffix == ".pgm"
    assert yaml.safe_load(written[0].read_text())["mode"] == "scale"
    back = load_map(tmp_path / "out.yaml")
    assert back.known.all()
    np.testing.assert_allclose(back.occupancy, p, atol=EIGHT_BIT_ATOL, rtol=0)


def test_save_graded_levels_with_unknown_uses_alpha(tmp_path):
    p = np.array([[0.0, 0.3, np.nan], [0.77, 1.0, 0.01]])
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=5.0)
    written = save_map(grid, tmp_path / "out.yaml")
    assert written[1].name == "out.png"
    with Image.open(written[1]) as image:
        assert image.mode == "LA"
    back = load_map(tmp_path / "out.yaml", unknown=5.0)
    np.testing.assert_array_equal(back.known, grid.known)
    np.testing.assert_allclose(back.occupancy[back.known], p[grid.known], atol=EIGHT_BIT_ATOL)
    assert back.rate[0, 2] == grid.rate[0, 2] == 0.2


def test_save_npy_and_npz_round_trip(tmp_path):
    grid = _trinary_grid()
    save_map(grid, tmp_path / "out.npy")
    plain = load_map(tmp_path / "out.npy", unknown=2.0)
    np.testing.assert_array_equal(plain.rate, grid.rate)  # geometry is not kept in .npy
    assert plain.resolution == 1.0 and grid.resolution == 0.05
    save_map(grid, tmp_path / "out.npz")
    assert load_map(tmp_path / "out.npz", unknown=2.0) == grid


@pytest.mark.parametrize("shape", [(6,), (2, 3, 4)])
def test_npz_round_trip_other_dimensions(tmp_path, shape):
    rng = np.random.default_rng(7)
    p = rng.random(shape)
    p.flat[1] = np.nan
    origin = np.arange(len(shape), dtype=float) - 0.5
    grid = OccupancyGrid.from_occupancy(p, 0.2, origin=origin)
    save_map(grid, tmp_path / "out.npz")
    back = load_map(tmp_path / "out.npz")
    np.testing.assert_array_equal(back.known, grid.known)
    np.testing.assert_allclose(back.rate, grid.rate, rtol=1e-12)
    np.testing.assert_array_equal(back.origin, grid.origin)
    assert back.resolution == 0.2


def test_save_overwrites_on_explicit_request(tmp_path):
    grid = _trinary_grid()
    save_map(grid, tmp_path / "out.npy")
    save_map(grid.with_rate(np.zeros(grid.shape)), tmp_path / "out.npy")
    assert np.all(np.load(tmp_path / "out.npy")[grid.known] == 0.0)


def test_save_bad_requests(tmp_path):
    grid = _trinary_grid()
    with pytest.raises(ValueError, match=r"cannot save a map as 'out\.png'"):
        save_map(grid, tmp_path / "out.png")
    cube = OccupancyGrid.from_vacancy(np.ones((2, 2, 2)), 1.0)
    with pytest.raises(ValueError, match=r"2-D map.*npy"):
        save_map(cube, tmp_path / "cube.yaml")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_map(grid, tmp_path / "missing" / "out.yaml")
    with pytest.raises(ValueError, match="OccupancyGrid"):
        save_map(np.zeros((2, 2)), tmp_path / "out.npy")


def test_maps_load_and_save_by_one_spelling(tmp_path):
    grid = _trinary_grid()
    assert save_map(grid, tmp_path / "m.yaml")[0] == tmp_path / "m.yaml"
    assert load_map(tmp_path / "m.yaml", unknown=2.0) == grid
    assert not hasattr(OccupancyGrid, "load") and not hasattr(OccupancyGrid, "save")


# ---------------------------------------------------------------- the shared maps


INCOMPLETE = {  # name: (rows, columns, resolution)
    "building_31_incomplete": (648, 693, 0.05),
    "classroom_incomplete": (281, 281, 0.03),
    "classroom_incomplete_small": (90, 90, 1.0),
    "cubicles": (300, 300, 0.01),
    "bucket": (90, 70, 0.5),
}
WORLDS = {
    "mrpb_maze": (380, 380, 0.1),
    "mrpb_office02": (380, 380, 0.1),
    "mrpb_room02": (380, 380, 0.1),
    "mrpb_shopping_mall": (380, 380, 0.1),
    "nav2_depot": (307, 604, 0.05),
    "nav2_warehouse": (1674, 1006, 0.03),
    "turtlebot3_world": (384, 384, 0.05),
}


def _pixels(path):
    with Image.open(path) as image:
        array = np.asarray(image).astype(np.float64)
        full = 65535.0 if image.mode.startswith("I") else 255.0
    if array.ndim == 3:
        array = array[..., :3].mean(axis=2)
    return array[::-1] / full  # grid order


@pytest.mark.parametrize("name", sorted(INCOMPLETE))
def test_incomplete_maps_in_metre_mode(shared_maps, name):
    rows, cols, resolution = INCOMPLETE[name]
    grid = load_map(shared_maps / f"{name}.yaml", values="metre")
    assert grid.shape == (rows, cols) and grid.resolution == resolution
    assert grid.known.all()
    np.testing.assert_allclose(
        grid.vacancy, _pixels(shared_maps / f"{name}.png"), rtol=1e-12, atol=1e-300
    )


@pytest.mark.parametrize("name", sorted(INCOMPLETE))
def test_incomplete_maps_in_cell_mode(shared_maps, name):
    grid = load_map(shared_maps / f"{name}.yaml")
    # mode scale with thresholds 1 / 0: the occupancy is 1 - grey
    np.testing.assert_allclose(
        grid.occupancy, 1.0 - _pixels(shared_maps / f"{name}.png"), rtol=1e-12, atol=1e-15
    )


def test_building_31_grey_127_marked_unknown(shared_maps):
    grid = load_map(shared_maps / "building_31_incomplete.yaml", values="metre")
    unknown = np.isclose(grid.vacancy, 127 / 255)
    assert 0.3 < unknown.mean() < 0.7
    marked = grid.with_unknown(unknown, 2.0)
    assert marked.known.sum() == grid.size - unknown.sum()


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_worlds(shared_maps, name):
    rows, cols, resolution = WORLDS[name]
    path = shared_maps / "worlds" / f"{name}.yaml"
    grid = load_map(path)
    assert grid.shape == (rows, cols) and grid.resolution == resolution
    doc = yaml.safe_load(path.read_text())
    np.testing.assert_allclose(grid.origin, doc["origin"][:2])
    assert set(np.unique(grid.occupancy[grid.known]).tolist()) <= {0.0, 1.0}


def test_office02_vacancy_free_occupied_and_prior(shared_maps):
    path = shared_maps / "worlds" / "mrpb_office02.yaml"
    with Image.open(path.with_suffix(".pgm")) as image:
        pixels = np.asarray(image)[::-1]
    grid = load_map(path, unknown=2.5)
    free, occupied, unknown = pixels == 254, pixels == 0, pixels == 205
    assert free.any() and occupied.any() and unknown.any()
    assert (free | occupied | unknown).all()
    assert np.all(grid.vacancy[free] == 1.0)
    assert np.all(grid.vacancy[occupied] == 0.0)
    np.testing.assert_allclose(grid.vacancy[unknown], math.exp(-1 / 2.5), rtol=FLOAT_RTOL)
    np.testing.assert_array_equal(grid.known, ~unknown)


def test_nav2_depot_free_thresh_reads_205_as_free(shared_maps):
    # its YAML sets free_thresh 0.25: level 205 (p = 0.196) is free, as map_server reads it
    grid = load_map(shared_maps / "worlds" / "nav2_depot.yaml")
    assert grid.known.all()


def test_shared_world_round_trips_through_save(shared_maps, tmp_path):
    grid = load_map(shared_maps / "worlds" / "turtlebot3_world.yaml")
    save_map(grid, tmp_path / "copy.yaml")
    assert load_map(tmp_path / "copy.yaml") == grid


# ---------------------------------------------------------------- issue 16


@pytest.mark.parametrize(
    ("arrays", "match"),
    [
        ({"occupancy": np.zeros(2), "resolution": -1.0}, r"map\.npz: resolution must be"),
        ({"occupancy": np.zeros(2), "resolution": 1e300}, r"map\.npz: resolution must be from"),
        ({"occupancy": np.zeros((2, 2)), "origin": np.zeros(5)}, r"map\.npz: origin must have"),
        ({"occupancy": np.zeros((2, 2)), "origin": [0.0, np.nan]}, r"map\.npz: origin holds"),
        ({"occupancy": np.full(2, 2.0)}, r"map\.npz: occupancy must lie in \[0, 1\]"),
    ],
)
def test_npz_errors_name_the_file(tmp_path, arrays, match):
    """Issue 16 §11: resolution and origin errors of an .npz did not say which file."""
    np.savez(tmp_path / "map.npz", **arrays)
    with pytest.raises(ValueError, match=match):
        load_map(tmp_path / "map.npz")


def _huge_npy(handle):
    header = np.lib.format.header_data_from_array_1_0(np.zeros((2, 2)))
    header["shape"] = (100000, 100000)
    np.lib.format.write_array_header_1_0(handle, header)
    handle.write(bytes(64))


def test_npy_and_npz_headers_claiming_huge_maps_are_refused(tmp_path):
    """Issue 16 §6: numpy tried to allocate the 75 GiB the header claims (MemoryError)."""
    with (tmp_path / "huge.npy").open("wb") as f:
        _huge_npy(f)
    with pytest.raises(ValueError, match=r"huge\.npy: .*10000000000 cells, more than"):
        load_map(tmp_path / "huge.npy")
    import zipfile

    with (
        zipfile.ZipFile(tmp_path / "huge.npz", "w") as archive,
        archive.open("occupancy.npy", "w") as f,
    ):
        _huge_npy(f)
    with pytest.raises(ValueError, match=r"huge\.npz: .*'occupancy' has 100000 x 100000"):
        load_map(tmp_path / "huge.npz")


def test_truncated_npy_is_a_value_error(tmp_path):
    np.save(tmp_path / "m.npy", np.zeros((4, 5)))
    (tmp_path / "cut.npy").write_bytes((tmp_path / "m.npy").read_bytes()[:-16])
    with pytest.raises(ValueError, match=r"cut\.npy: not a plain numeric \.npy array"):
        load_map(tmp_path / "cut.npy")


@pytest.mark.parametrize("name", ["out.NPY", "out.Npz"])
def test_save_map_writes_exactly_the_name_given(tmp_path, name):
    """Issue 16 §3: np.save appended .npy to 'out.NPY'."""
    grid = _trinary_grid()
    assert save_map(grid, tmp_path / name) == [tmp_path / name]
    assert [p.name for p in tmp_path.iterdir()] == [name]
    back = load_map(tmp_path / name, unknown=2.0)
    np.testing.assert_array_equal(back.known, grid.known)
    np.testing.assert_array_equal(back.occupancy[back.known], grid.occupancy[grid.known])
