"""Maps as numpy files: ``.npy`` (values only) and ``.npz`` (values and geometry).

* ``.npy``: a 1-, 2- or 3-D float array indexed ``[x]``, ``[y, x]`` or
  ``[z, y, x]`` (row 0 at the origin) of per-cell occupancy probabilities
  (or, with ``values="metre"``, vacancies per metre); NaN marks unknown
  cells. It carries no geometry: the resolution is 1 m and the origin 0.
* ``.npz``: the same array under the key ``occupancy`` (or ``vacancy``,
  per metre), plus optional ``resolution`` (a scalar, metres) and
  ``origin`` (``(x, y[, z])``, or ROS ``[x, y, yaw]`` for 2-D maps).
  :func:`save_npz` writes all three, so a grid comes back with its geometry.

Unknown cells get the prior ``unknown`` when the file is loaded, as in every
other format: files hold what is known, the prior is the reader's choice.
"""

from __future__ import annotations

import lzma
import tokenize
import zipfile
import zlib
from pathlib import Path

import numpy as np

from .._files import check_file, check_folder
from .._validation import check_cells
from ..grid import OccupancyGrid

__all__ = ["load_npy", "load_npz", "save_npy", "save_npz"]

_KEYS = ("occupancy", "vacancy")

#: What numpy raises for a damaged .npy header or body (the header is a Python
#: literal, parsed with tokenize and ast).
_NPY_ERRORS = (ValueError, EOFError, OSError, KeyError, TypeError, SyntaxError, tokenize.TokenError)

#: ...and zipfile and its decompressors for a damaged or exotic archive.
_ZIP_ERRORS = (
    *_NPY_ERRORS,
    RuntimeError,  # an encrypted member
    NotImplementedError,  # an unknown compression method
    zipfile.BadZipFile,
    zlib.error,
    lzma.LZMAError,
)


def _as_map_array(values, path: Path, what: str) -> np.ndarray:
    if values.dtype.kind not in "biuf":
        raise ValueError(f"{path}: {what} must be a numeric array, got dtype {values.dtype}")
    return np.asarray(values, dtype=np.float64)


def _header_shape(handle) -> tuple[int, ...]:
    """The shape a ``.npy`` stream's header declares, read without its data."""
    version = np.lib.format.read_magic(handle)
    if version == (1, 0):
        shape, _, _ = np.lib.format.read_array_header_1_0(handle)
    elif version == (2, 0):
        shape, _, _ = np.lib.format.read_array_header_2_0(handle)
    else:
        raise ValueError(f".npy format version {version[0]}.{version[1]} is not supported")
    return shape


def _check_declared_size(handle, path: Path, what: str) -> None:
    """Refuse an array whose header declares more cells than rangemi loads
    (before numpy allocates them)."""
    try:
        shape = _header_shape(handle)
    except _NPY_ERRORS as exc:
        raise ValueError(f"{path}: not a plain numeric .npy array ({exc})") from exc
    try:
        check_cells(shape, what)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def _grid(values: np.ndarray, kind: str, resolution, origin, unknown, path) -> OccupancyGrid:
    try:
        if kind == "occupancy":
            return OccupancyGrid.from_occupancy(values, resolution, unknown=unknown, origin=origin)
        mask = np.isnan(values)
        grid = OccupancyGrid.from_vacancy(np.where(mask, 1.0, values), resolution, origin=origin)
        return grid.with_unknown(mask, unknown)
    except ValueError as exc:  # name the file: which map has the bad resolution, origin, ...
        raise ValueError(f"{path}: {exc}") from None


def load_npy(path, unknown, values="cell") -> OccupancyGrid:
    """A grid (1 m cells, origin 0) from a ``.npy`` array; see the module doc."""
    path = check_file(path)
    kind = "vacancy" if values == "metre" else "occupancy"
    try:
        with path.open("rb") as handle:
            _check_declared_size(handle, path, f"the {kind} array")
            handle.seek(0)
            array = np.load(handle, allow_pickle=False)
    except _NPY_ERRORS as exc:
        if str(exc).startswith(str(path)):
            raise
        raise ValueError(f"{path}: not a plain numeric .npy array ({exc})") from exc
    return _grid(_as_map_array(array, path, kind), kind, 1.0, None, unknown, path)


def load_npz(path, unknown, values="cell") -> OccupancyGrid:
    """A grid from a ``.npz`` archive with ``occupancy`` or ``vacancy``, ``resolution``, ``origin``.

    ``values`` is ignored: the key names the meaning of the array.
    """
    path = check_file(path)
    with path.open("rb") as handle:  # ours to close, whatever np.load makes of it
        try:
            archive = np.load(handle, allow_pickle=False)
        except _ZIP_ERRORS as exc:
            raise ValueError(f"{path}: not a readable .npz archive ({exc})") from exc
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise ValueError(f"{path}: a single .npy array, not a .npz archive; name it .npy")
        with archive:
            kind, array, resolution, origin = _archive_fields(archive, path)
    return _grid(array, kind, resolution, origin, unknown, path)


def _archive_fields(archive, path: Path):
    """``(kind, array, resolution, origin)`` of an opened map archive."""
    present = [key for key in _KEYS if key in archive.files]
    if len(present) != 1:
        raise ValueError(
            f"{path}: a map archive holds exactly one of the arrays 'occupancy' (per cell) "
            f"or 'vacancy' (per metre), found {sorted(archive.files)}"
        )
    kind = present[0]
    array = _as_map_array(_member(archive, kind, path), path, kind)
    resolution = 1.0
    if "resolution" in archive.files:
        res = _member(archive, "resolution", path)
        if res.size != 1 or res.dtype.kind not in "iuf":
            raise ValueError(f"{path}: resolution must be one number (metres per cell)")
        resolution = float(res.reshape(()))
    origin = _member(archive, "origin", path) if "origin" in archive.files else None
    return kind, array, resolution, origin


def _member(archive, key: str, path: Path) -> np.ndarray:
    """``archive[key]``, its declared size checked first; a damaged member is a ValueError."""
    name = f"{key}.npy" if f"{key}.npy" in archive.zip.namelist() else key
    try:
        with archive.zip.open(name) as handle:
            _check_declared_size(handle, path, f"the array {key!r}")
        return archive[key]
    except _ZIP_ERRORS as exc:
        if str(exc).startswith(str(path)):
            raise
        raise ValueError(f"{path}: cannot read the array {key!r} ({exc})") from exc


def _occupancy_with_nan(grid: OccupancyGrid) -> np.ndarray:
    p = grid.occupancy
    p[~grid.known] = np.nan
    return p


def save_npy(grid: OccupancyGrid, path) -> list[Path]:
    """Write per-cell occupancy (NaN = unknown) as ``.npy``; the geometry is not kept."""
    path = check_folder(path)
    with path.open("wb") as handle:  # exactly this name (np.save appends .npy to "x.NPY")
        np.save(handle, _occupancy_with_nan(grid), allow_pickle=False)
    return [path]


def save_npz(grid: OccupancyGrid, path) -> list[Path]:
    """Write per-cell occupancy (NaN = unknown), resolution and origin as ``.npz``."""
    path = check_folder(path)
    origin = grid.origin
    if grid.ndim == 2:
        origin = np.array([origin[0], origin[1], grid.yaw])
    elif grid.yaw != 0.0:
        origin = np.append(origin, grid.yaw)
    with path.open("wb") as handle:
        np.savez(
            handle,
            occupancy=_occupancy_with_nan(grid),
            resolution=np.float64(grid.resolution),
            origin=origin,
        )
    return [path]
