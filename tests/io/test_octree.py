"""OctoMap files: trees written here with octomap-python, read back voxel by voxel."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from rangemi import OccupancyGrid, load_map, save_map
from rangemi.io import save_surface
from rangemi.io.octree import read_tree

octomap = pytest.importorskip(
    "octomap", reason='needs octomap-python (pip install "rangemi[octomap]")'
)

RES = 0.1
#: Voxel centres (x, y, z) in metres, some of them on the negative side of the tree's origin.
OCCUPIED = [(0.05, 0.05, 0.05), (-0.25, 0.15, 0.05), (0.35, -0.15, 0.25)]
FREE = [(0.15, 0.05, 0.05), (-0.05, -0.05, 0.15), (0.25, 0.15, 0.25), (-0.15, -0.15, 0.05)]


def _tree(occupied=OCCUPIED, free=FREE, times=1, res=RES):
    tree = octomap.OcTree(res)
    for points, hit in ((occupied, True), (free, False)):
        for point in points:
            for _ in range(times):
                tree.updateNode(np.array(point, dtype=float), hit)
    return tree


def _write(tree, path):
    path.write_bytes(tree.writeBinary() if path.suffix == ".bt" else tree.write())
    return path


def _value(grid, point):
    (cell,) = grid.world_to_cell([point])
    return grid.occupancy[tuple(cell)], grid.known[tuple(cell)]


def test_bt_voxels_read_back_one_by_one(tmp_path):
    grid = load_map(_write(_tree(), tmp_path / "map.bt"), unknown=2.0)
    # the leaves' bounding box on the lattice of multiples of 0.1 m
    assert grid.ndim == 3 and grid.resolution == RES and grid.yaw == 0.0
    np.testing.assert_allclose(grid.origin, [-0.3, -0.2, 0.0], atol=1e-12)
    assert grid.shape == (3, 4, 7)  # z 0..0.3, y -0.2..0.2, x -0.3..0.4
    for point in OCCUPIED:
        assert _value(grid, point) == (1.0, True)
    for point in FREE:
        assert _value(grid, point) == (0.0, True)
    assert grid.known.sum() == len(OCCUPIED) + len(FREE)
    assert np.all(grid.rate[~grid.known] == 0.5)  # the prior: 1 / (2 m)


def test_ot_keeps_the_log_odds(tmp_path):
    path = _write(_tree(), tmp_path / "map.ot")  # one update each: not clamped
    tree = octomap.OcTree(RES)
    hit, miss = tree.getProbHit(), tree.getProbMiss()
    grid = load_map(path)
    for point in OCCUPIED:
        p, known = _value(grid, point)
        assert known and p == pytest.approx(hit, rel=1e-6)
    for point in FREE:
        assert _value(grid, point)[0] == pytest.approx(miss, rel=1e-6)


def test_clamped_nodes_are_certain_unless_asked(tmp_path):
    path = _write(_tree(times=20), tmp_path / "map.ot")
    limits = octomap.OcTree(RES)
    certain = load_map(path)
    literal = load_map(path, clamped="logodds")
    for point in OCCUPIED:
        assert _value(certain, point)[0] == 1.0
        assert _value(literal, point)[0] == pytest.approx(limits.getClampingThresMax(), rel=1e-6)
    for point in FREE:
        assert _value(certain, point)[0] == 0.0
        assert _value(literal, point)[0] == pytest.approx(limits.getClampingThresMin(), rel=1e-6)


def test_a_pruned_tree_fills_its_large_leaves(tmp_path):
    # a 4 x 4 x 4 block of voxels, all clamped occupied: OctoMap prunes it to one leaf
    block = [
        (0.4 + RES * (i + 0.5), -0.4 + RES * (j + 0.5), RES * (k + 0.5))
        for i in range(4)
        for j in range(4)
        for k in range(4)
    ]
    tree = _tree(occupied=block, free=[(0.05, 0.05, 0.05)], times=10)
    assert tree.getNumLeafNodes() < 8  # pruned: 1 leaf of the block + the free voxel
    grid = load_map(_write(tree, tmp_path / "pruned.bt"))
    for point in block:
        assert _value(grid, point) == (1.0, True)
    assert _value(grid, (0.05, 0.05, 0.05)) == (0.0, True)
    assert grid.known.sum() == 65


def test_a_coarse_depth_takes_the_largest_child(tmp_path):
    tree = _tree()
    path = _write(tree, tmp_path / "map.bt")
    coarse = load_map(path, depth=15, unknown=2.0)
    assert coarse.resolution == pytest.approx(0.2)
    np.testing.assert_allclose(coarse.origin / 0.2, np.round(coarse.origin / 0.2), atol=1e-9)
    fine = load_map(path, unknown=2.0)
    offset = np.round((coarse.origin - fine.origin) / RES).astype(int)[::-1]  # z, y, x
    # every coarse voxel: occupied if a child is, free if all its known children are
    for cell in np.ndindex(coarse.shape):
        children = [2 * np.array(cell) + offset + np.array(s) for s in np.ndindex(2, 2, 2)]
        values = [
            fine.occupancy[tuple(c)]
            for c in children
            if np.all((c >= 0) & (c < fine.shape)) and fine.known[tuple(c)]
        ]
        assert coarse.known[cell] == bool(values), cell
        if values:
            assert coarse.occupancy[cell] == max(values), cell
    assert math.isclose(load_map(path, depth=14).resolution, 0.4)


def test_bbox_crops_and_pads_with_unknown(tmp_path):
    path = _write(_tree(), tmp_path / "map.bt")
    grid = load_map(path, bbox=((0.0, 0.0, 0.0), (0.3, 0.2, 0.1)), unknown=2.0)
    np.testing.assert_allclose(grid.origin, [0.0, 0.0, 0.0], atol=1e-12)
    assert grid.shape == (1, 2, 3)
    assert _value(grid, (0.05, 0.05, 0.05)) == (1.0, True)
    assert _value(grid, (0.15, 0.05, 0.05)) == (0.0, True)
    assert grid.known.sum() == 2
    wide = load_map(path, bbox=((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)))
    assert wide.shape == (20, 20, 20) and wide.known.sum() == 7


def test_empty_tree(tmp_path):
    path = _write(octomap.OcTree(RES), tmp_path / "empty.ot")
    with pytest.raises(ValueError, match="empty octree; pass bbox="):
        load_map(path)
    grid = load_map(path, bbox=((0, 0, 0), (0.2, 0.2, 0.2)))
    assert grid.shape == (2, 2, 2) and not grid.known.any()


def _binary_grid():
    rng = np.random.default_rng(3)
    p = rng.choice([0.0, 1.0, np.nan], size=(3, 4, 5))
    return OccupancyGrid.from_occupancy(p, 0.25, unknown=2.0, origin=(-0.5, 0.25, -0.25))


@pytest.mark.parametrize("suffix", [".bt", ".ot", ".npz"])
def test_round_trip(tmp_path, suffix):
    grid = _binary_grid()
    path = tmp_path / f"map{suffix}"
    save_map(grid, path)
    box = (grid.origin, grid.origin + grid.extent)
    again = load_map(path, unknown=2.0, **({} if suffix == ".npz" else {"bbox": box}))
    np.testing.assert_allclose(again.origin, grid.origin, atol=1e-12)
    np.testing.assert_array_equal(again.known, grid.known)
    np.testing.assert_array_equal(again.rate, grid.rate)


def test_ot_round_trip_keeps_partial_occupancy(tmp_path):
    p = np.array([[[0.2, 0.7], [np.nan, 0.45]]])
    grid = OccupancyGrid.from_occupancy(p, 0.5)
    save_map(grid, tmp_path / "map.ot")
    again = load_map(tmp_path / "map.ot", bbox=((0, 0, 0), (1, 1, 0.5)))
    np.testing.assert_array_equal(again.known, grid.known)
    np.testing.assert_allclose(again.occupancy[again.known], p[grid.known], rtol=1e-6)


def test_octrees_need_3d_grids_on_the_lattice(tmp_path):
    with pytest.raises(ValueError, match="3-D maps"):
        save_map(OccupancyGrid.from_occupancy(np.zeros((2, 2)), 0.1), tmp_path / "m.bt")
    shifted = OccupancyGrid.from_occupancy(np.zeros((2, 2, 2)), 0.1, origin=(0.03, 0, 0))
    with pytest.raises(ValueError, match="not on OctoMap's voxel lattice"):
        save_map(shifted, tmp_path / "m.ot")


def test_mi_as_node_values(tmp_path):
    grid = _binary_grid()
    mi = np.arange(grid.size, dtype=float).reshape(grid.shape) / 7.0
    save_surface(mi, grid, tmp_path / "mi.ot")
    tree, resolution = read_tree(tmp_path / "mi.ot")
    assert resolution == grid.resolution and tree.getNumLeafNodes() == grid.size
    for leaf in tree.begin_leafs():
        (cell,) = grid.world_to_cell([leaf.getCoordinate()])
        assert leaf.getValue() == pytest.approx(mi[tuple(cell)], rel=1e-6)
    with pytest.raises(ValueError, match="bit per node"):
        save_surface(mi, grid, tmp_path / "mi.bt")
    with pytest.raises(ValueError, match="one value per voxel"):
        save_surface(mi[None], grid, tmp_path / "views.ot", yaws=[0.0])


def test_surface_npz_keeps_geometry_and_yaws(tmp_path):
    grid = _binary_grid()
    views = np.ones((4, *grid.shape))
    save_surface(views, grid, tmp_path / "views.npz", yaws=[0, 1, 2, 3])
    with np.load(tmp_path / "views.npz") as archive:
        np.testing.assert_array_equal(archive["mi"], views)
        np.testing.assert_allclose(archive["origin"], grid.origin)
        assert archive["resolution"] == grid.resolution
        np.testing.assert_array_equal(archive["yaws"], [0, 1, 2, 3])
    with pytest.raises(ValueError, match=r"expected grid\.shape"):
        save_surface(views, grid, tmp_path / "views.npz")


# ---------------------------------------------------------------- bad files
def _bad_files(tmp_path):
    data = _tree().writeBinary()
    full = _tree().write()
    files = {
        "not an octree": ("hello.bt", b"hello world\n"),
        "a .bt named .ot": ("swapped.ot", data),
        "truncated .bt": ("short.bt", data[:-6]),
        "truncated .ot": ("short.ot", full[:-3]),
        "no data line": ("header.bt", data[: data.index(b"data")]),
        "another tree type": ("stamped.ot", full.replace(b"id OcTree", b"id OcTreeStamped")),
        "garbage after the header": (
            "garbage.bt",
            data[: data.index(b"data\n") + 5] + bytes(range(256)) * 3,
        ),
    }
    for name, content in files.values():
        (tmp_path / name).write_bytes(content)
    return {what: tmp_path / name for what, (name, _) in files.items()}


@pytest.mark.parametrize(
    ("what", "message"),
    [
        ("not an octree", "is not an OctoMap file"),
        ("a .bt named .ot", "rename it to swapped.bt"),
        ("truncated .bt", "corrupt or truncated .bt file"),
        ("truncated .ot", "corrupt or truncated .ot file"),
        ("no data line", "no 'data' line"),
        ("another tree type", "type 'OcTreeStamped'"),
        ("garbage after the header", "corrupt or truncated .bt file"),
    ],
)
def test_bad_files_are_named(tmp_path, what, message):
    with pytest.raises(ValueError, match=message):
        load_map(_bad_files(tmp_path)[what])


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"absent\.bt"):
        load_map(tmp_path / "absent.bt")


def test_options_for_other_formats_are_refused(tmp_path):
    path = _write(_tree(), tmp_path / "map.bt")
    with pytest.raises(ValueError, match=r"resolution= applies to \.ply, \.pcd"):
        load_map(path, resolution=0.1)
    np.save(tmp_path / "map.npy", np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"depth= applies to \.bt, \.ot"):
        load_map(tmp_path / "map.npy", depth=15)
    with pytest.raises(ValueError, match="depth must be"):
        load_map(path, depth=17)
    with pytest.raises(ValueError, match="clamped must be"):
        load_map(path, clamped="maybe")
    with pytest.raises(ValueError, match="min < max"):
        load_map(path, bbox=((0, 0, 0), (1, 0, 1)))


def test_without_the_binding_the_error_names_the_extra(tmp_path, monkeypatch):
    path = _write(_tree(), tmp_path / "map.bt")
    monkeypatch.setitem(sys.modules, "octomap", None)
    with pytest.raises(ImportError, match=r'pip install "rangemi\[octomap\]"'):
        load_map(path)
