"""Map files in and out: ROS map_server YAML + image, bare images, ``.npy``, ``.npz``.

:func:`load_map` picks the reader by the file's suffix:

=================  ==========================================================
``.yaml``/``.yml``  map_server YAML and the image it names (:mod:`.ros`)
``.npy``            per-cell occupancy array, NaN = unknown, 1 m cells
``.npz``            ``occupancy`` (or ``vacancy``) + ``resolution`` + ``origin``
anything else       an image (PNG, PGM, ...), read as map_server would read it
                    with resolution 1 m, origin 0, trinary, thresholds
                    0.65 / 0.196
=================  ==========================================================
"""

from __future__ import annotations

from pathlib import Path

from ..grid import DEFAULT_MEAN_FREE_PATH, OccupancyGrid
from .arrays import load_npy, load_npz, save_npy, save_npz
from .ros import check_values, load_image, load_yaml, save_yaml

__all__ = ["load_map", "save_map"]

_YAML = (".yaml", ".yml")
_SAVERS = {".yaml": save_yaml, ".yml": save_yaml, ".npy": save_npy, ".npz": save_npz}


def load_map(path, unknown=DEFAULT_MEAN_FREE_PATH, values="cell") -> OccupancyGrid:
    """Read a map file into an :class:`~rangemi.OccupancyGrid`.

    Parameters
    ----------
    path : str or Path
        A ROS map_server ``.yaml`` (with its image), an image file, a
        ``.npy`` array or a ``.npz`` archive; see :mod:`rangemi.io`.
    unknown : float or "half", optional
        Prior for unknown cells: a mean free path in metres (default
        :data:`rangemi.DEFAULT_MEAN_FREE_PATH`), or ``"half"`` for p = 1/2
        per cell.
    values : {"cell", "metre"}, optional
        ``"cell"``: levels are per-cell occupancy probabilities (their ROS
        meaning). ``"metre"``: the grey level (0 black .. 1 white) is the
        vacancy per metre (the thesis author's maps); then every opaque
        pixel is known.

    Returns
    -------
    OccupancyGrid
        Indexed ``[y, x]`` with row 0 at the origin (the image's bottom row).

    Raises
    ------
    FileNotFoundError
        The map, or the image a YAML names, does not exist.
    ValueError
        A malformed file: a YAML missing a field or with an unknown mode, an
        image Pillow cannot read, values outside [0, 1], ...
    """
    check_values(values)
    path = Path(path)
    suffix = path.suffix.lower()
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
        and origin.

    Returns
    -------
    list of Path
        The files written. Existing files are replaced: saving is an
        explicit request (the command line asks for ``--force``).

    Raises
    ------
    ValueError
        An unsupported suffix, or a YAML for a grid that is not 2-D.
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
            ".npy (occupancy array) or .npz (occupancy with resolution and origin)"
        )
    return saver(grid, path)
