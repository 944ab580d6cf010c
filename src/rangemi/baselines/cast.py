"""Glue between the whole-map baseline APIs and the casting kernels."""

from __future__ import annotations

import numba
import numpy as np

from .._validation import check_max_range
from ..geometry import beam_directions
from .kernels.cast import cast_cells_2d, cast_cells_3d

__all__ = [
    "beam_capacity",
    "beam_spacing",
    "cast_map",
    "parallel_chunks",
    "reach_cells",
    "scan_directions",
    "tiles",
]


def scan_directions(ndim: int, beams: int) -> tuple[np.ndarray, np.ndarray]:
    """Directions ``(B, max(ndim, 2))`` in ``(x, y[, z])`` order and their dθ.

    A 1-D map is cast as a one-row 2-D map with the two directions ±x.
    """
    dirs, dtheta = beam_directions(ndim, beams)
    if ndim == 1:
        dirs = np.concatenate([dirs, np.zeros_like(dirs)], axis=1)
    return np.ascontiguousarray(dirs, dtype=np.float64), np.ascontiguousarray(dtheta)


def beam_spacing(dirs: np.ndarray, resolution: float) -> np.ndarray:
    """Mean length (metres) of a cell crossing along each direction.

    A unit cell's area (volume) divided by its width (projected area) across
    the direction: ``h / Σ|d_a|``. The 1-D beam models of FSMI and CSQMI
    place the crossed cells at this spacing along the beam.
    """
    return resolution / np.abs(dirs).sum(axis=1)


def beam_capacity(shape: tuple[int, ...]) -> int:
    """Room for the cells of the longest beam (what the traversals write) plus one."""
    return int(sum(shape)) + 4


def parallel_chunks(count: int) -> int:
    """Chunks of cells for the parallel kernels: 8 per numba thread, at most ``count``."""
    return max(1, min(count, 8 * numba.get_num_threads()))


#: Side of the square (cubic) tiles of cells that the casting kernels share out.
TILE_2D = 16
TILE_3D = 8


def tiles(shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Flat cell indices ordered tile by tile, and where each tile starts.

    2-D (and 1-D, as one row) maps are cut into ``TILE_2D``-square tiles, 3-D
    maps into ``TILE_3D``-cubes; returns ``(order, starts)`` with tile ``t``
    holding ``order[starts[t]:starts[t + 1]]``.
    """
    side = TILE_3D if len(shape) == 3 else TILE_2D
    index = np.arange(int(np.prod(shape)), dtype=np.int64).reshape(shape)
    blocks = []
    for corner in np.ndindex(*[(n + side - 1) // side for n in shape]):
        part = index[tuple(slice(k * side, (k + 1) * side) for k in corner)]
        blocks.append(part.ravel())
    starts = np.zeros(len(blocks) + 1, dtype=np.int64)
    starts[1:] = np.cumsum([b.size for b in blocks])
    return np.concatenate(blocks), starts


def reach_cells(grid, max_range) -> float:
    """A (checked) maximum range in metres as a reach in cells (``inf``: unlimited)."""
    max_range = check_max_range(max_range)
    return np.inf if max_range is None else max_range / grid.resolution


def cast_map(grid, dirs, weights, method, terms, tables, truncs, reach=np.inf) -> np.ndarray:
    """Run the casting kernel over every cell of ``grid``, beams ending ``reach``
    cells from the cell centres (or at the map edge); result shaped like the grid."""
    shape = grid.shape
    out = np.empty(grid.size)
    truncs = np.ascontiguousarray(truncs, dtype=np.int64)
    grid_shape = (1, shape[0]) if grid.ndim == 1 else shape
    order, starts = tiles(grid_shape)
    args = (dirs, weights, method, terms, tables, truncs, order, starts, float(reach), out)
    if grid.ndim == 3:
        cast_cells_3d(*shape, *args)
    else:
        cast_cells_2d(*grid_shape, *args)
    return out.reshape(shape)
