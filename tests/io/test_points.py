"""Point clouds to maps: a box room of known geometry, ranges, PLY and PCD files."""

from __future__ import annotations

import numpy as np
import pytest

from rangemi import load_map
from rangemi.io import points_to_grid
from rangemi.io.points import read_pcd, read_ply

H = 0.1
#: The room: walls are the voxel layers x = 0 and 11, y = 0 and 9, z = 0 and 7 (0.1 m voxels).
SHAPE = (8, 10, 12)  # z, y, x
SENSOR = (0.45, 0.55, 0.35)
#: A pillar inside: voxels x = 7, y = 4..5, z = 1..6.
PILLAR = (slice(1, 7), slice(4, 6), slice(7, 8))


def _inner_faces(first, last, spacing=0.01):
    """Points on the faces of the box [first, last] (metres) that face its inside."""
    axes = [np.arange(first[a], last[a] + 1e-9, spacing) for a in range(3)]
    points = []
    for a in range(3):
        u, v = (b for b in range(3) if b != a)
        uu, vv = np.meshgrid(axes[u], axes[v], indexing="ij")
        for side in (first[a], last[a]):
            face = np.empty((uu.size, 3))
            face[:, a], face[:, u], face[:, v] = side, uu.ravel(), vv.ravel()
            points.append(face)
    return np.vstack(points)


def _blocked(start, ends, lo, hi):
    """Whether the segments ``start -> ends`` pass through the box [lo, hi] (slabs)."""
    ray = ends - start
    with np.errstate(divide="ignore", invalid="ignore"):
        ta, tb = (np.asarray(lo) - start) / ray, (np.asarray(hi) - start) / ray
    enter = np.nanmax(np.minimum(ta, tb), axis=1)
    leave = np.nanmin(np.maximum(ta, tb), axis=1)
    return (enter < leave) & (enter < 1.0) & (leave > 0.0)


def _room_points():
    """Returns from the walls (on their inner faces, inside the wall voxels) and from the
    pillar's face towards the sensor; the walls behind the pillar return nothing."""
    walls = _inner_faces((0.095, 0.095, 0.095), (1.105, 0.905, 0.705))
    pillar = _inner_faces((0.705, 0.405, 0.105), (0.795, 0.595, 0.695))
    hidden = _blocked(np.array(SENSOR), walls, (0.7, 0.4, 0.1), (0.8, 0.6, 0.7))
    return np.vstack([walls[~hidden], pillar[pillar[:, 0] < 0.71]])


@pytest.fixture(scope="module")
def room():
    return points_to_grid(_room_points(), SENSOR, H, unknown=2.0)


def test_box_room_walls_occupied_inside_free(room):
    assert room.shape == SHAPE and room.resolution == H
    np.testing.assert_allclose(room.origin, [0.0, 0.0, 0.0], atol=1e-12)
    occupied = np.isinf(room.rate)
    wall = np.ones(SHAPE, dtype=bool)
    wall[1:-1, 1:-1, 1:-1] = False
    # every wall voxel that a ray reached is occupied, and only walls and the pillar are
    inside = ~wall
    inside[PILLAR] = False
    assert not np.any(occupied & inside)
    assert occupied[wall].mean() > 0.6
    # the inside is free where the sensor sees it, unknown only in the pillar's shadow
    seen = inside & room.known
    assert np.all(room.rate[seen] == 0.0)
    assert np.all(room.known[1:-1, 1:-1, 1:7])  # everything in front of the pillar is seen
    shadow = inside & ~room.known
    assert shadow.any()
    assert np.all(np.argwhere(shadow)[:, 2] > 7)  # behind the pillar (x > 0.8 m)
    assert np.all(room.rate[~room.known] == 0.5)


def test_the_pillar_face_is_hit(room):
    face = (slice(1, 7), slice(4, 6), 7)
    assert np.all(np.isinf(room.rate[face]))


def test_bbox_and_unknown_outside(room):
    box = ((-0.2, -0.2, -0.2), (1.4, 1.2, 1.0))
    grid = points_to_grid(_room_points(), SENSOR, H, bbox=box, unknown=2.0)
    assert grid.shape == (12, 14, 16)
    np.testing.assert_allclose(grid.origin, [-0.2, -0.2, -0.2], atol=1e-12)
    np.testing.assert_array_equal(grid.rate[2:-2, 2:-2, 2:-2], room.rate)
    assert not grid.known[:2].any() and not grid.known[:, :, -2:].any()


def test_max_range_cuts_rays_without_a_hit():
    points = np.array([[2.05, 0.05, 0.05], [0.55, 0.05, 0.05]])
    grid = points_to_grid(points, (0.05, 0.05, 0.05), H, max_range=1.0)
    row = grid.rate[0, 0]
    assert grid.shape == (1, 1, 11)  # the box of the origin and the cut ends
    assert np.isinf(row[5])  # the near point is a hit
    assert np.all(row[[0, 1, 2, 3, 4, 6, 7, 8, 9]] == 0.0)  # free up to 1 m
    assert np.all(grid.known[0, 0, :10]) and np.isinf(row).sum() == 1


def test_nan_points_are_dropped_and_origins_may_be_per_point():
    points = np.array([[0.35, 0.05, 0.05], [np.nan, 0.0, 0.0], [0.05, 0.35, 0.05]])
    origins = np.array([[0.05, 0.05, 0.05], [0.0, 0.0, 0.0], [0.05, 0.05, 0.05]])
    grid = points_to_grid(points, origins, H)
    assert grid.shape == (1, 4, 4)
    assert np.isinf(grid.rate[0, 0, 3]) and np.isinf(grid.rate[0, 3, 0])
    assert np.all(grid.rate[0, 0, :3] == 0.0) and np.all(grid.rate[0, :3, 0] == 0.0)
    assert grid.known.sum() == 7


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"points": np.zeros((3, 2))}, r"\(N, 3\) array"),
        ({"sensor_origin": None}, "needs the sensor_origin"),
        ({"sensor_origin": np.zeros((2, 3))}, "one per point"),
        ({"resolution": 0.0}, "resolution must be"),
        ({"max_range": -1.0}, "max_range must be"),
        ({"points": np.full((2, 3), np.nan)}, "no valid point"),
        ({"resolution": 1e-5}, "voxels"),
    ],
)
def test_bad_arguments(kwargs, message):
    args = {"points": np.ones((3, 3)), "sensor_origin": (0, 0, 0), "resolution": 0.1, **kwargs}
    with pytest.raises(ValueError, match=message):
        points_to_grid(args.pop("points"), args.pop("sensor_origin"), **args)


# ---------------------------------------------------------------- files
def _cloud():
    rng = np.random.default_rng(5)
    return rng.uniform(0.0, 1.0, size=(40, 3)).astype(np.float32).astype(np.float64)


@pytest.mark.parametrize("text", [True, False])
def test_ply_files(tmp_path, text):
    plyfile = pytest.importorskip("plyfile")
    points = _cloud()
    vertex = np.array(
        [(*p, 200) for p in points],
        dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("red", "u1")],
    )
    path = tmp_path / "scan.ply"
    plyfile.PlyData([plyfile.PlyElement.describe(vertex, "vertex")], text=text).write(str(path))
    np.testing.assert_array_equal(read_ply(path), points)
    grid = load_map(path, resolution=0.2, sensor_origin=(0.5, 0.5, 0.5))
    assert grid == points_to_grid(points, (0.5, 0.5, 0.5), 0.2)
    with pytest.raises(ValueError, match="sensor_origin="):
        load_map(path, resolution=0.2)
    with pytest.raises(ValueError, match="resolution="):
        load_map(path, sensor_origin=(0, 0, 0))


def _pcd(points, data="ascii", viewpoint="0.5 0.25 0.75 1 0 0 0", extra=True):
    fields = "x y z rgb" if extra else "x y z"
    header = [
        "# .PCD v0.7 - Point Cloud Data file format",
        "VERSION 0.7",
        f"FIELDS {fields}",
        "SIZE 4 4 4 4" if extra else "SIZE 4 4 4",
        "TYPE F F F U" if extra else "TYPE F F F",
        "COUNT 1 1 1 1" if extra else "COUNT 1 1 1",
        f"WIDTH {len(points)}",
        "HEIGHT 1",
        *([f"VIEWPOINT {viewpoint}"] if viewpoint else []),
        f"POINTS {len(points)}",
        f"DATA {data}",
    ]
    head = ("\n".join(header) + "\n").encode()
    if data == "ascii":
        rows = [
            " ".join(repr(float(v)) for v in p) + (" 4278190080" if extra else "") for p in points
        ]
        return head + ("\n".join(rows) + "\n").encode()
    dtype = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")] + ([("rgb", "<u4")] if extra else [])
    table = np.zeros(len(points), dtype=dtype)
    for i, a in enumerate("xyz"):
        table[a] = points[:, i]
    return head + table.tobytes()


@pytest.mark.parametrize("data", ["ascii", "binary"])
def test_pcd_files_and_their_viewpoint(tmp_path, data):
    points = _cloud()
    path = tmp_path / "scan.pcd"
    path.write_bytes(_pcd(points, data))
    xyz, origin = read_pcd(path)
    np.testing.assert_array_equal(xyz, points)
    np.testing.assert_array_equal(origin, [0.5, 0.25, 0.75])
    assert load_map(path, resolution=0.2) == points_to_grid(points, (0.5, 0.25, 0.75), 0.2)
    other = load_map(path, resolution=0.2, sensor_origin=(0, 0, 0))
    assert other == points_to_grid(points, (0, 0, 0), 0.2)


def test_pcd_without_viewpoint_needs_the_origin(tmp_path):
    path = tmp_path / "scan.pcd"
    path.write_bytes(_pcd(_cloud(), viewpoint=None, extra=False))
    with pytest.raises(ValueError, match="sensor_origin="):
        load_map(path, resolution=0.2)
    assert load_map(path, resolution=0.2, sensor_origin=(0, 0, 0)).ndim == 3


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"hello\nworld\n", "not a PCD file"),
        (_pcd(_cloud(), "binary_compressed"), "compressed PCD"),
        (_pcd(_cloud(), "binary")[:-10], "truncated PCD"),
        (b"\n".join(_pcd(_cloud(), "ascii").split(b"\n")[:-5]) + b"\n", "rows"),
        (_pcd(_cloud(), "ascii")[:-30], "unreadable ASCII PCD data"),
        (_pcd(_cloud()).replace(b"FIELDS x y z", b"FIELDS a b c"), "no x, y, z"),
        (_pcd(_cloud()).replace(b"\nDATA ascii", b""), "not a PCD file"),
        (_pcd(_cloud()).replace(b"DATA ascii", b"DATA fancy"), "unknown PCD DATA kind"),
    ],
    ids=[
        "text",
        "compressed",
        "short-binary",
        "missing-rows",
        "cut-row",
        "no-xyz",
        "no-data",
        "data-kind",
    ],
)
def test_bad_pcd_files(tmp_path, content, message):
    path = tmp_path / "bad.pcd"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        load_map(path, resolution=0.1)


def test_bad_ply_file(tmp_path):
    pytest.importorskip("plyfile")
    (tmp_path / "bad.ply").write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(ValueError, match="not a readable PLY file"):
        load_map(tmp_path / "bad.ply", resolution=0.1, sensor_origin=(0, 0, 0))


def test_pcd_with_padding_and_vector_fields(tmp_path):
    points = _cloud()
    header = (
        "VERSION 0.7\nFIELDS normal x _ y z\nSIZE 4 4 1 8 4\nTYPE F F U F F\nCOUNT 3 1 4 1 1\n"
        f"WIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\n"
        "DATA binary\n"
    )
    dtype = [("n", "<f4", (3,)), ("x", "<f4"), ("pad", "u1", (4,)), ("y", "<f8"), ("z", "<f4")]
    table = np.zeros(len(points), dtype=dtype)
    table["x"], table["y"], table["z"] = points.T
    (tmp_path / "scan.pcd").write_bytes(header.encode() + table.tobytes())
    xyz, origin = read_pcd(tmp_path / "scan.pcd")
    np.testing.assert_array_equal(xyz, points)
    np.testing.assert_array_equal(origin, [0, 0, 0])
