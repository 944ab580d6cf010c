"""Map files in and out: ROS map_server YAML + image, bare images, ``.npy``, ``.npz``,
OctoMap octrees (``.bt``, ``.ot``) and point clouds (``.ply``, ``.pcd``).

:func:`load_map` picks the reader by the file's suffix:

=================  ==========================================================
``.yaml``/``.yml``  map_server YAML and the image it names (:mod:`.ros`)
``.npy``            per-cell occupancy array, NaN = unknown, 1 m cells
``.npz``            ``occupancy`` (or ``vacancy``) + ``resolution`` + ``origin``
``.bt``/``.ot``     an OctoMap octree (:mod:`.octree`, ``octomap-python``):
                    a 3-D grid at the leaf resolution or ``depth=``, in
                    ``bbox=``
``.ply``/``.pcd``   a scan, mapped by ray casting from the sensor origin
                    (:mod:`.points`): ``resolution=`` required
anything else       an image (PNG, PGM, ...), read as map_server would read it
                    with resolution 1 m, origin 0, trinary, thresholds
                    0.65 / 0.196
=================  ==========================================================

:func:`points_to_grid` maps a point cloud held in memory (e.g. Open3D's
``np.asarray(pcd.points)``); :func:`save_surface` writes an MI surface with its
geometry (``.npy``, ``.npz``, or ``.ot`` with the MI as node values).
"""

from __future__ import annotations

from pathlib import Path

from ..grid import DEFAULT_MEAN_FREE_PATH, OccupancyGrid
from .arrays import load_npy, load_npz, save_npy, save_npz
from .octree import OCTREE_SUFFIXES, load_octree, save_octree
from .points import POINT_SUFFIXES, load_points, points_to_grid
from .ros import check_values, load_image, load_yaml, save_yaml
from .surfaces import save_surface

__all__ = ["load_map", "points_to_grid", "save_map", "save_surface"]

_YAML = (".yaml", ".yml")
_SAVERS = {
    ".yaml": save_yaml,
    ".yml": save_yaml,
    ".npy": save_npy,
    ".npz": save_npz,
    ".bt": save_octree,
    ".ot": save_octree,
}
#: The options of load_map that only some formats take.
_FORMAT_OPTIONS = {
    "depth": OCTREE_SUFFIXES,
    "clamped": OCTREE_SUFFIXES,
    "bbox": OCTREE_SUFFIXES + POINT_SUFFIXES,
    "resolution": POINT_SUFFIXES,
    "sensor_origin": POINT_SUFFIXES,
    "max_range": POINT_SUFFIXES,
}


def _check_options(path: Path, values: str, options: dict) -> dict:
    """The options given (not None), refusing those the file's format does not take."""
    given = {name: value for name, value in options.items() if value is not None}
    suffix = path.suffix.lower()
    for name in given:
        if suffix not in _FORMAT_OPTIONS[name]:
            formats = ", ".join(_FORMAT_OPTIONS[name])
            raise ValueError(f"{name}= applies to {formats} files, not to {path.name!r}")
    if values != "cell" and suffix in OCTREE_SUFFIXES + POINT_SUFFIXES:
        raise ValueError(f"values={values!r} is for image maps; {path.name!r} has no grey levels")
    return given


def load_map(
    path,
    unknown=DEFAULT_MEAN_FREE_PATH,
    values="cell",
    *,
    depth=None,
    bbox=None,
    clamped=None,
    resolution=None,
    sensor_origin=None,
    max_range=None,
) -> OccupancyGrid:
    """Read a map file into an :class:`~rangemi.OccupancyGrid`.

    Parameters
    ----------
    path : str or Path
        A ROS map_server ``.yaml`` (with its image), an image file, a
        ``.npy`` array, a ``.npz`` archive, an OctoMap ``.bt``/``.ot`` file or
        a ``.ply``/``.pcd`` point cloud; see :mod:`rangemi.io`.
    unknown : float or "half", optional
        Prior for unknown cells: a mean free path in metres (default
        :data:`rangemi.DEFAULT_MEAN_FREE_PATH`), or ``"half"`` for p = 1/2
        per cell.
    values : {"cell", "metre"}, optional
        ``"cell"``: levels are per-cell occupancy probabilities (their ROS
        meaning). ``"metre"``: the grey level (0 black .. 1 white) is the
        vacancy per metre (the thesis author's maps); then every opaque
        pixel is known.
    depth : int, optional
        OctoMap only: the tree level to read, 1 to 16 (default 16, the
        leaves); each level less doubles the voxel side.
    bbox : ((x0, y0, z0), (x1, y1, z1)), optional
        OctoMap and point clouds: read the voxels overlapping this box
        (metres) instead of the whole map.
    clamped : {"certain", "logodds"}, optional
        OctoMap only: nodes at OctoMap's clamping limits are certainly
        free/occupied (``"certain"``, default; what a ``.bt`` means) or keep
        the limits' probabilities 0.1192 / 0.971 (``"logodds"``).
    resolution : float, optional
        Point clouds (required): the voxel side in metres.
    sensor_origin : (x, y, z), optional
        Point clouds: where the rays start, metres (required for PLY; a
        PCD file's ``VIEWPOINT`` otherwise).
    max_range : float, optional
        Point clouds: points farther than this from the sensor (metres) end
        no ray; the ray is free up to the range.

    Returns
    -------
    OccupancyGrid
        Indexed ``[y, x]`` (``[z, y, x]`` for octrees and point clouds) with
        row 0 at the origin (an image's bottom row).

    Raises
    ------
    FileNotFoundError
        The map, or the image a YAML names, does not exist.
    ValueError
        A malformed file: a YAML missing a field or with an unknown mode, an
        image Pillow cannot read, values outside [0, 1], a file that is not
        an octree or is truncated, an option the format does not take, ...
    ImportError
        An OctoMap file without ``octomap-python`` (``pip install
        "rangemi[octomap]"``), a PLY file without ``plyfile``
        (``pip install "rangemi[ply]"``).

    Examples
    --------
    >>> import rangemi
    >>> box = ((0, 0, 0), (4, 4, 2))
    >>> grid = rangemi.load_map("map.bt", depth=15, bbox=box)  # doctest: +SKIP
    >>> grid = rangemi.load_map("a.ply", resolution=0.05, sensor_origin=(0, 0, 1))  # doctest: +SKIP
    """
    check_values(values)
    path = Path(path)
    suffix = path.suffix.lower()
    options = _check_options(
        path,
        values,
        {
            "depth": depth,
            "bbox": bbox,
            "clamped": clamped,
            "resolution": resolution,
            "sensor_origin": sensor_origin,
            "max_range": max_range,
        },
    )
    if suffix in OCTREE_SUFFIXES:
        return load_octree(path, unknown, **options)
    if suffix in POINT_SUFFIXES:
        return load_points(path, unknown, **options)
    if suffix in _YAML:
        return load_yaml(path, unknown, values)
    if suffix == ".npy":
        return load_npy(path, unknown, values)
    if suffix == ".npz":
        return load_npz(path, unknown, values)
    if not path.exists():
        raise FileNotFoundError(f"map file not found: {path}")
    return load_image(path, unknown, values)


def save_map(grid: OccupancyGrid, path) -> list[Path]:
    """Write ``grid`` to ``path``; the suffix picks the format.

    Parameters
    ----------
    grid : OccupancyGrid
        The map to write.
    path : str or Path
        ``.yaml``/``.yml``: a map_server YAML plus an image beside it (2-D
        only; a trinary PGM like map_saver's when every known cell is
        certainly free or occupied, else ``mode: scale``, see
        :func:`rangemi.io.ros.save_yaml`). ``.npy``: per-cell occupancy with
        NaN for unknown cells (no geometry). ``.npz``: occupancy, resolution
        and origin. ``.bt``/``.ot``: an OctoMap octree of a 3-D grid's known
        voxels (:func:`rangemi.io.octree.save_octree`; needs
        ``octomap-python``).

    Returns
    -------
    list of Path
        The files written. Existing files are replaced: saving is an
        explicit request (the command line asks for ``--force``).

    Raises
    ------
    ValueError
        An unsupported suffix, a YAML for a grid that is not 2-D, an octree
        for one that is not 3-D.
    FileNotFoundError
        The folder of ``path`` does not exist.
    """
    if not isinstance(grid, OccupancyGrid):
        raise ValueError(f"save_map needs an OccupancyGrid, got {type(grid).__name__}")
    path = Path(path)
    saver = _SAVERS.get(path.suffix.lower())
    if saver is None:
        raise ValueError(
            f"cannot save a map as {path.name!r}: use .yaml (ROS map_server YAML + image), "
            ".npy (occupancy array), .npz (occupancy with resolution and origin) or "
            ".bt/.ot (OctoMap, 3-D maps)"
        )
    return saver(grid, path)
