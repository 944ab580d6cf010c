"""Point clouds to 3-D maps: a small ray-casting mapper, and PLY / PCD readers.

:func:`points_to_grid` is what OctoMap's ``insertPointCloud`` does, on a plain
voxel grid: every point is the end of a ray from the sensor origin; voxels a
ray crosses are free, the voxel it ends in is occupied (occupied wins over
free), the rest unknown. Voxels lie on the lattice of multiples of the
resolution in the cloud's frame (as OctoMap's do), so maps of the same scene
at the same resolution share their voxels.

Files (:func:`read_points`):

* **PLY** (ASCII or binary) through ``plyfile`` (``pip install "rangemi[ply]"``):
  the ``x``, ``y``, ``z`` of the ``vertex`` element. PLY has no sensor
  origin: give ``sensor_origin``.
* **PCD** (PCL's format, ``DATA ascii`` or ``binary``; read here, no PCL
  needed): the ``x``, ``y``, ``z`` fields; the sensor origin is the
  ``VIEWPOINT``'s translation (as PCL's ``sensor_origin_``) unless
  ``sensor_origin`` is given. ``binary_compressed`` files are refused with
  the fix.

Points with NaN coordinates (the invalid pixels of organised clouds) are
dropped.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from .._files import check_file
from .._validation import as_float_array, check_max_range, check_positive
from ..defaults import DEFAULT_MEAN_FREE_PATH
from ..grid import OccupancyGrid
from .lattice import box_range, check_bbox, check_voxel_count, floor_index

__all__ = ["POINT_SUFFIXES", "load_points", "points_to_grid", "read_pcd", "read_ply", "read_points"]

POINT_SUFFIXES = (".ply", ".pcd")

_PCD_TYPES = {"F": "f", "I": "i", "U": "u"}
_PCD_KEYS = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS"}


# ---------------------------------------------------------------------- the mapper
def _check_points(points, sensor_origin):
    pts = as_float_array(points, "points", allow_nan=True) if points is not None else None
    if pts is None or pts.ndim != 2 or pts.shape[1] != 3:
        shape = None if pts is None else pts.shape
        raise ValueError(
            f"points must be an (N, 3) array of x, y, z in metres (e.g. np.asarray(pcd.points) "
            f"of an Open3D cloud), got shape {shape}"
        )
    if sensor_origin is None:
        raise ValueError(
            "points_to_grid needs the sensor_origin (x, y, z) in metres the rays start from"
        )
    origins = as_float_array(sensor_origin, "sensor_origin")
    if origins.shape not in ((3,), pts.shape):
        raise ValueError(
            f"sensor_origin is one point (x, y, z) or one per point ({pts.shape[0]}, 3), got "
            f"shape {origins.shape}"
        )
    origins = np.broadcast_to(origins, pts.shape)
    valid = np.all(np.isfinite(pts), axis=1)
    return np.ascontiguousarray(pts[valid]), np.ascontiguousarray(origins[valid])


def _cut(points, origins, max_range):
    """Ends of the rays and whether each is a return: points beyond ``max_range`` become
    range-long rays without a return (as OctoMap's ``maxrange``)."""
    hit = np.ones(points.shape[0], dtype=bool)
    if max_range is None:
        return points, hit
    ray = points - origins
    length = np.linalg.norm(ray, axis=1)
    far = length > max_range
    ends = points.copy()
    ends[far] = origins[far] + ray[far] * (max_range / length[far])[:, None]
    hit[far] = False
    return ends, hit


def _default_range(ends, origins, step):
    everything = np.vstack([ends, origins])
    first = np.array([floor_index(v / step) for v in everything.min(axis=0)], dtype=np.int64)
    last = np.array([floor_index(v / step) for v in everything.max(axis=0)], dtype=np.int64)
    return first, last + 1


def points_to_grid(
    points,
    sensor_origin,
    resolution,
    *,
    bbox=None,
    max_range=None,
    unknown=DEFAULT_MEAN_FREE_PATH,
) -> OccupancyGrid:
    """A 3-D map of a point cloud by ray casting from the sensor (see the module doc).

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Ends of the rays, ``(x, y, z)`` in metres (e.g. ``np.asarray(pcd.points)``
        of an Open3D cloud, or ``cloud.to_array()[:, :3]`` of PCL's); rows
        with NaN are dropped.
    sensor_origin : array_like, shape (3,) or (N, 3)
        Where the rays start, metres: one sensor position, or one per point
        (a cloud merged from several poses).
    resolution : float
        Voxel side in metres.
    bbox : ((x0, y0, z0), (x1, y1, z1)), optional
        The volume to map, metres: the voxels overlapping it. Default: the
        box of the points (within range) and the sensor origin(s).
    max_range : float, optional
        Points farther from the sensor than this (metres) end no ray: the ray
        is free up to ``max_range`` and marks no hit (OctoMap's ``maxrange``).
    unknown : float or "half", optional
        Prior of the voxels no ray reached (a mean free path in metres).

    Returns
    -------
    OccupancyGrid
        Indexed ``[z, y, x]``; free voxels ``p = 0``, hit voxels ``p = 1``, the
        rest unknown; the origin the corner of voxel ``[0, 0, 0]``.

    Examples
    --------
    >>> import numpy as np
    >>> from rangemi.io import points_to_grid
    >>> wall = np.array([[1.95, y, z] for y in np.arange(0.05, 1, 0.1) for z in (0.05, 0.15)])
    >>> grid = points_to_grid(wall, (0.05, 0.45, 0.05), resolution=0.1)
    >>> grid.shape, grid.origin.round(6).tolist()
    ((2, 10, 20), [0.0, 0.0, 0.0])
    >>> bool(np.isinf(grid.rate[0, 4, 19])), bool(grid.rate[0, 4, 10] == 0.0)
    (True, True)
    """
    from .kernels.voxels import FREE, OCCUPIED, mark_rays  # numba: only when mapping

    step = check_positive(resolution, "resolution")
    max_range = check_max_range(max_range)
    pts, origins = _check_points(points, sensor_origin)
    ends, hit = _cut(pts, origins, max_range)
    if bbox is not None:
        lo, hi = check_bbox(bbox)
        first, stop = box_range(lo, hi, step)
    elif pts.shape[0] == 0:
        raise ValueError("the cloud has no valid point; give bbox= to map its volume as unknown")
    else:
        first, stop = _default_range(ends, origins, step)
    shape = check_voxel_count(
        (stop - first)[::-1], "use a coarser resolution=, a bbox= or a max_range="
    )
    corner = first * step
    state = np.zeros(math.prod(shape), dtype=np.int8)
    mark_rays(*shape, (origins - corner) / step, (ends - corner) / step, hit, state)
    occupancy = np.full(shape, np.nan)
    state = state.reshape(shape)
    occupancy[state == FREE] = 0.0
    occupancy[state == OCCUPIED] = 1.0
    return OccupancyGrid.from_occupancy(occupancy, step, unknown=unknown, origin=corner)


# ---------------------------------------------------------------------- files
def _plyfile():
    try:
        import plyfile
    except ImportError as exc:
        raise ImportError('PLY point clouds need plyfile: pip install "rangemi[ply]"') from exc
    return plyfile


def read_ply(path) -> np.ndarray:
    """The ``(N, 3)`` vertices ``x, y, z`` of a PLY file (ASCII or binary), metres."""
    path = check_file(path, "point cloud")
    plyfile = _plyfile()
    try:
        data = plyfile.PlyData.read(str(path))
        vertex = data["vertex"]
        return np.column_stack([np.asarray(vertex[a], dtype=np.float64) for a in "xyz"])
    except KeyError as exc:
        raise ValueError(
            f"{path}: a PLY point cloud needs a 'vertex' element with x, y and z ({exc})"
        ) from None
    except (plyfile.PlyParseError, ValueError, EOFError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not a readable PLY file ({exc})") from None


def _pcd_header(data: bytes, path: Path) -> tuple[dict, bytes]:
    fields = {}
    rest = data
    while True:
        line, newline, rest = rest.partition(b"\n")
        if not newline and not line:
            raise ValueError(f"{path}: the PCD header has no DATA line (not a PCD file?)")
        text = line.decode("ascii", errors="replace").strip()
        if not text or text.startswith("#"):
            continue
        key, _, value = text.partition(" ")
        fields[key.upper()] = value.split()
        if key.upper() == "DATA":
            return fields, rest
        if not fields.keys() <= _PCD_KEYS:
            raise ValueError(f"{path} is not a PCD file (header line {text[:40]!r})")


def _pcd_layout(fields: dict, path: Path):
    """``(field names, counts, numpy dtype of one point, number of points)`` of a header."""
    try:
        names = fields["FIELDS"]
        sizes = [int(s) for s in fields["SIZE"]]
        types = [_PCD_TYPES[t.upper()] for t in fields["TYPE"]]
        counts = [int(c) for c in fields.get("COUNT", ["1"] * len(names))]
        points = (
            int(fields["POINTS"][0])
            if "POINTS" in fields
            else (int(fields["WIDTH"][0]) * int(fields["HEIGHT"][0]))
        )
    except (KeyError, ValueError, IndexError):
        raise ValueError(
            f"{path}: a PCD header needs FIELDS, SIZE, TYPE (F/I/U) and POINTS (or WIDTH and "
            "HEIGHT) lines that agree"
        ) from None
    if not len(names) == len(sizes) == len(types) == len(counts):
        raise ValueError(f"{path}: the PCD header's FIELDS, SIZE, TYPE and COUNT disagree")
    if not {"x", "y", "z"} <= set(names):
        raise ValueError(f"{path}: the PCD cloud has no x, y, z fields (it has {names})")
    unique = [n if n in "xyz" else f"f{i}_{n}" for i, n in enumerate(names)]
    dtype = np.dtype(
        [
            (name, f"<{kind}{size}", (count,)) if count > 1 else (name, f"<{kind}{size}")
            for name, kind, size, count in zip(unique, types, sizes, counts, strict=True)
        ]
    )
    return unique, counts, dtype, points


def _pcd_body(kind: str, body: bytes, names, counts, dtype, points: int, path: Path):
    if kind == "binary":
        if len(body) < points * dtype.itemsize:
            raise ValueError(
                f"{path}: truncated PCD file ({len(body)} bytes for {points} points of "
                f"{dtype.itemsize} bytes)"
            )
        table = np.frombuffer(body, dtype=dtype, count=points)
        return np.column_stack([table[a].astype(np.float64) for a in "xyz"])
    if points == 0:
        return np.empty((0, 3))
    try:
        table = np.loadtxt(io.StringIO(body.decode("ascii")), dtype=np.float64, ndmin=2)
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable ASCII PCD data ({exc})") from None
    if table.shape != (points, sum(counts)):
        raise ValueError(
            f"{path}: {table.shape[0]} rows of {table.shape[1]} numbers, the header says "
            f"{points} points of {sum(counts)}"
        )
    column = np.cumsum([0, *counts])
    return np.column_stack([table[:, column[names.index(a)]] for a in "xyz"])


def read_pcd(path) -> tuple[np.ndarray, np.ndarray | None]:
    """The points ``(N, 3)`` of a PCD file and its sensor origin (``VIEWPOINT``, or None).

    Raises
    ------
    ValueError
        Not a PCD file, a header without x/y/z, data that does not match the
        header, or ``DATA binary_compressed`` (re-save it uncompressed, e.g.
        ``pcl_convert_pcd_ascii_binary in.pcd out.pcd 1`` or Open3D's
        ``write_point_cloud(..., compressed=False)``).
    """
    path = check_file(path, "point cloud")
    fields, body = _pcd_header(path.read_bytes(), path)
    kind = fields["DATA"][0].lower() if fields["DATA"] else ""
    if kind == "binary_compressed":
        raise ValueError(
            f"{path} is a compressed PCD file (DATA binary_compressed); re-save it as ascii or "
            "binary, e.g. pcl_convert_pcd_ascii_binary IN OUT 1, or Open3D's "
            "write_point_cloud(..., compressed=False)"
        )
    if kind not in ("ascii", "binary"):
        raise ValueError(f"{path}: unknown PCD DATA kind {kind!r} (ascii or binary)")
    names, counts, dtype, points = _pcd_layout(fields, path)
    xyz = _pcd_body(kind, body, names, counts, dtype, points, path)
    viewpoint = fields.get("VIEWPOINT")
    if viewpoint is None:
        return xyz, None
    try:
        origin = np.array([float(v) for v in viewpoint[:3]])
    except ValueError:
        raise ValueError(f"{path}: the PCD VIEWPOINT is not numbers: {viewpoint}") from None
    if origin.shape != (3,):
        raise ValueError(f"{path}: the PCD VIEWPOINT needs tx ty tz qw qx qy qz")
    return xyz, origin


def read_points(path) -> tuple[np.ndarray, np.ndarray | None]:
    """``(points (N, 3), sensor origin or None)`` of a ``.ply`` or ``.pcd`` file."""
    suffix = Path(path).suffix.lower()
    if suffix == ".pcd":
        return read_pcd(path)
    if suffix == ".ply":
        return read_ply(path), None
    raise ValueError(f"point clouds are .ply or .pcd files, not {Path(path).name!r}")


def load_points(
    path, unknown, *, resolution=None, sensor_origin=None, bbox=None, max_range=None
) -> OccupancyGrid:
    """A 3-D map from a ``.ply`` / ``.pcd`` scan with :func:`points_to_grid`.

    ``resolution`` (metres) is required; ``sensor_origin`` too for PLY files
    (a PCD file's ``VIEWPOINT`` is used unless it is given).
    """
    points, viewpoint = read_points(path)
    if resolution is None:
        raise ValueError(
            f"a point cloud has no voxels of its own: give resolution= (metres), e.g. "
            f"load_map({Path(path).name!r}, resolution=0.05) (--resolution on the command line)"
        )
    origin = viewpoint if sensor_origin is None else sensor_origin
    if origin is None:
        raise ValueError(
            f"{Path(path).name} does not say where the sensor was: give sensor_origin=(x, y, z) "
            "in metres (--sensor-origin X,Y,Z on the command line)"
        )
    return points_to_grid(
        points, origin, resolution, bbox=bbox, max_range=max_range, unknown=unknown
    )
