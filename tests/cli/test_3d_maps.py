"""The command line on 3-D maps: OctoMap files, point clouds, depth-camera frustums, pictures."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from rangemi import load_map, mutual_information, view_yaws
from rangemi.io.octree import read_tree
from tests.cli.test_commands import assert_one_line_error, run

octomap = pytest.importorskip(
    "octomap", reason='needs octomap-python (pip install "rangemi[octomap]")'
)

#: The arguments of a depth camera (87 x 58 degrees, 6 m) with few beams (tiny maps).
CAMERA = ("--beams", "60", "--fov", "87x58", "--max-range", "6")
FRUSTUM = (math.radians(87), math.radians(58))


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    """A 1.2 x 1.2 x 0.8 m room of 0.1 m voxels (12 x 12 x 8) as a .bt: walls, floor and
    ceiling occupied, the inside free but for an unknown corner."""
    tree = octomap.OcTree(0.1)
    for x, y, z in np.ndindex(12, 12, 8):
        wall = x in (0, 11) or y in (0, 11) or z in (0, 7)
        if not wall and x >= 8 and y >= 8:
            continue  # unknown
        for _ in range(4):
            tree.updateNode(0.1 * np.array([x + 0.5, y + 0.5, z + 0.5]), wall)
    path = tmp_path_factory.mktemp("maps") / "room.bt"
    path.write_bytes(tree.writeBinary())
    return path


def test_info_on_an_octomap_file(capsys, room):
    status, out, _ = run(capsys, "info", room)
    assert status == 0
    assert "8 x 12 x 12 cells (layers x rows x columns)" in out
    assert "resolution  0.1 m" in out and "origin      (0, 0, 0) m" in out
    assert "unknown       4.69%  (54 cells)" in out
    status, out, _ = run(capsys, "info", room, "--depth", "15")
    assert status == 0 and "4 x 6 x 6 cells" in out and "resolution  0.2 m" in out


def test_mi_of_a_depth_camera_on_a_bt_file(capsys, room, tmp_path):
    status, _, _ = run(capsys, "mi", room, *CAMERA, "-o", tmp_path / "mi.npz")
    assert status == 0
    grid = load_map(room)
    want = mutual_information(grid, 60, fov=FRUSTUM, max_range=6.0)
    with np.load(tmp_path / "mi.npz") as archive:
        np.testing.assert_array_equal(archive["mi"], want)
        np.testing.assert_array_equal(archive["origin"], grid.origin)
        assert archive["resolution"] == 0.1 and "yaws" not in archive.files
    # as OctoMap node values
    status, _, _ = run(capsys, "mi", room, *CAMERA, "-o", tmp_path / "mi.ot")
    assert status == 0
    tree, _ = read_tree(tmp_path / "mi.ot")
    for leaf in tree.begin_leafs():
        (cell,) = grid.world_to_cell([leaf.getCoordinate()])
        assert leaf.getValue() == pytest.approx(want[tuple(cell)], rel=1e-6, abs=1e-30)


def test_views_keep_their_yaws(capsys, room, tmp_path):
    status, _, _ = run(
        capsys, "mi", room, *CAMERA, "--orientations", "4", "-o", tmp_path / "views.npz"
    )
    assert status == 0
    want = mutual_information(load_map(room), 60, fov=FRUSTUM, orientations=4, max_range=6.0)
    with np.load(tmp_path / "views.npz") as archive:
        np.testing.assert_array_equal(archive["mi"], want)
        np.testing.assert_array_equal(archive["yaws"], view_yaws(3, 60, 4))


@pytest.mark.parametrize("slices", [None, "0.25,0.45"])
def test_pictures_of_a_3d_map(capsys, room, tmp_path, slices):
    args = ("--slices", slices) if slices else ()
    status, out, _ = run(capsys, "mi", room, *CAMERA, *args, "-o", tmp_path / "mi.png")
    assert status == 0 and "wrote" in out
    assert (tmp_path / "mi.png").stat().st_size > 1000


@pytest.mark.parametrize(
    ("args", "code", "contains"),
    [
        (("--fov", "90"), 2, "give HxV in degrees (e.g. 87x58)"),
        (("--fov", "87x200"), 2, "vertical: (0, 180]"),
        (("--slices", "0.25,high"), 2, "separated by commas"),
        (("--slices", "5"), 1, "height 5 m is outside the map, whose voxels span z = 0 .. 0.8 m"),
        (("--depth", "0"), 2, "--depth"),
    ],
)
def test_bad_3d_options_are_one_line_before_computing(capsys, room, tmp_path, args, code, contains):
    status, _, err = run(capsys, "mi", room, "--beams", "8", *args, "-o", tmp_path / "x.png")
    assert_one_line_error(status, err, code, contains)
    assert "mutual information on" not in err


def test_2d_maps_refuse_3d_outputs(capsys, tmp_path):
    np.save(tmp_path / "flat.npy", np.zeros((3, 4)))
    flat = tmp_path / "flat.npy"
    cases = [
        (("--fov", "87x58", "-o", tmp_path / "a.npy"), 2, "one angle in degrees"),
        (("-o", tmp_path / "a.ot"), 1, "holds the MI of 3-D maps"),
        (("--slices", "0.5", "-o", tmp_path / "a.png"), 1, "--slices chooses the heights"),
    ]
    for args, code, contains in cases:
        status, _, err = run(capsys, "mi", flat, "--beams", "8", *args)
        assert_one_line_error(status, err, code, contains)


def _bad_octrees(folder, room):
    data = room.read_bytes()
    files = {
        "hello.bt": b"hello\n",
        "swapped.ot": data,
        "short.bt": data[:-20],
        "room.octree": data,
    }
    for name, content in files.items():
        (folder / name).write_bytes(content)
    return folder


@pytest.mark.parametrize(
    ("name", "contains"),
    [
        ("hello.bt", "hello.bt is not an OctoMap file"),
        ("swapped.ot", "rename it to swapped.bt"),
        ("short.bt", "corrupt or truncated .bt file (ERROR: Tree size mismatch"),
        ("room.octree", "not an image"),
        ("absent.bt", "map file not found"),
    ],
)
def test_bad_octree_files_are_one_line_errors(capsys, room, tmp_path, name, contains):
    folder = _bad_octrees(tmp_path, room)
    status, _, err = run(capsys, "info", folder / name)
    assert_one_line_error(status, err, 1, contains)


def test_without_octomap_python_the_error_names_the_extra(capsys, room, monkeypatch):
    monkeypatch.setitem(sys.modules, "octomap", None)
    status, _, err = run(capsys, "info", room)
    assert_one_line_error(status, err, 1, 'pip install "rangemi[octomap]"')


def test_point_clouds_on_the_command_line(capsys, tmp_path):
    points = np.array([[0.95, y, z] for y in np.arange(0.05, 1, 0.1) for z in (0.05, 0.15)])
    rows = "\n".join(" ".join(repr(float(v)) for v in p) for p in points)
    header = (
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        f"WIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0.05 0.45 0.05 1 0 0 0\n"
        f"POINTS {len(points)}\nDATA ascii\n"
    )
    (tmp_path / "wall.pcd").write_text(header + rows + "\n")
    status, out, _ = run(capsys, "info", tmp_path / "wall.pcd", "--resolution", "0.1")
    assert status == 0 and "2 x 10 x 10 cells" in out
    status, _, err = run(capsys, "info", tmp_path / "wall.pcd")
    assert_one_line_error(status, err, 1, "--resolution")
    status, _, err = run(
        capsys, "info", tmp_path / "wall.pcd", "--resolution", "0.1", "--sensor-origin", "1,2"
    )
    assert_one_line_error(status, err, 2, "expected 3 numbers")
    status, _, err = run(capsys, "info", tmp_path / "wall.pcd", "--depth", "12")
    assert_one_line_error(status, err, 1, "depth= applies to .bt, .ot files")
