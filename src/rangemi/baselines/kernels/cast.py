"""Per-cell beam casting for the baselines (numba; plain arrays and scalars).

FSMI and CSQMI evaluate every cell independently: from
the centre of each cell, every beam is traced to the map edge with the same
exact traversal as Algorithm 1 (:mod:`rangemi.kernels.raycast`), and a
per-beam value is computed from the cells it crosses. That is the O(l) per
beam per cell that Algorithm 1 avoids.

Parallel over square tiles of cells (``prange``); each tile allocates its
scratch once and writes only its own cells of ``out``. Within a tile the
beam direction is the outer loop, so that the beams of neighbouring cells,
which cross nearly the same cells, follow each other and reuse the cache.
The per-beam method is chosen by ``method`` (one of the constants below), so
all baselines share one driver, one traversal and the same threads.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from ..._numba import borrowing_jit, jit, pjit
from .csqmi import csqmi_line
from .fsmi import fsmi_line_gauss, fsmi_line_noiseless
from .trace import trace_from_cell_2d, trace_from_cell_3d

__all__ = [
    "CSQMI",
    "FSMI_GAUSS",
    "FSMI_NOISELESS",
    "cast_cells_2d",
    "cast_cells_3d",
    "line_value",
]

FSMI_NOISELESS = 0
FSMI_GAUSS = 1
CSQMI = 2


@jit(inline="always")
def line_value(method, idx, w, n, terms, table, trunc, buf):
    """The per-beam value of ``method`` for the cells ``idx[:n]``."""
    if method == FSMI_NOISELESS:
        return fsmi_line_noiseless(idx, w, n, terms)
    if method == FSMI_GAUSS:
        return fsmi_line_gauss(idx, w, n, terms, table[0], trunc, buf[0], buf[1])
    return csqmi_line(idx, w, n, terms, table[0], table[1], trunc, buf[0], buf[1])


@pjit
def cast_cells_2d(ny, nx, dirs, weights, method, terms, tables, truncs, order, starts, reach, out):
    """``out[c] = Σ_b weights[b] · value(beam b from the centre of cell c)``.

    ``dirs`` (B, 2) unit vectors ``(x, y)``; ``tables[b]`` (2, cap) and
    ``truncs[b]`` the per-direction kernel tables and truncation of the
    method (see :func:`line_value`); ``out`` flat ``ny * nx``, cell ``(y, x)``
    at ``y * nx + x``. Tile ``t`` holds the cells ``order[starts[t]:starts[t+1]]``.
    Beams end at the map edge or ``reach`` cells from the centre (``inf``: unlimited).
    """
    cap = nx + ny + 2
    for tile in prange(starts.shape[0] - 1):
        idx = np.empty(cap, dtype=np.int64)
        w = np.empty(cap)
        buf = np.empty((2, cap))
        _tile_2d(
            ny,
            nx,
            dirs,
            weights,
            method,
            terms,
            tables,
            truncs,
            order,
            starts,
            tile,
            reach,
            out,
            idx,
            w,
            buf,
        )


@borrowing_jit
def _tile_2d(
    ny,
    nx,
    dirs,
    weights,
    method,
    terms,
    tables,
    truncs,
    order,
    starts,
    tile,
    reach,
    out,
    idx,
    w,
    buf,
):
    """The cells of one tile of :func:`cast_cells_2d` (scratch ``idx``, ``w``, ``buf``
    borrowed from the worker: no reference counting per cell and beam)."""
    cells = order[starts[tile] : starts[tile + 1]]
    for c in cells:
        out[c] = 0.0
    for b in range(dirs.shape[0]):  # beams outside: neighbours' beams share cache lines
        for c in cells:
            n = trace_from_cell_2d(ny, nx, c, dirs[b, 0], dirs[b, 1], reach, idx, w)
            out[c] += weights[b] * line_value(method, idx, w, n, terms, tables[b], truncs[b], buf)


@pjit
def cast_cells_3d(
    nz, ny, nx, dirs, weights, method, terms, tables, truncs, order, starts, reach, out
):
    """3-D twin of :func:`cast_cells_2d`; ``dirs`` (B, 3), ``out`` flat ``nz*ny*nx``."""
    cap = nx + ny + nz + 3
    for tile in prange(starts.shape[0] - 1):
        idx = np.empty(cap, dtype=np.int64)
        w = np.empty(cap)
        buf = np.empty((2, cap))
        cells = order[starts[tile] : starts[tile + 1]]
        for c in cells:
            out[c] = 0.0
        for b in range(dirs.shape[0]):
            d = dirs[b]
            for c in cells:
                n = trace_from_cell_3d(nz, ny, nx, c, d[0], d[1], d[2], reach, idx, w)
                out[c] += weights[b] * line_value(
                    method, idx, w, n, terms, tables[b], truncs[b], buf
                )
