"""The four memory layouts of a 2-D grid that the sweeps walk (parallel copies).

Layout 0 is the grid as given (flat ``[y, x]``), 1 has its rows reversed,
2 is transposed (flat ``[x, y]``), 3 transposed with rows reversed; see
:func:`.lines.direction_frame` for why. Cell ``(y, x)`` sits at
:func:`layout_index` of its layout: ``y * nx + x`` (0),
``(ny - 1 - y) * nx + x`` (1), ``x * ny + y`` (2), ``(nx - 1 - x) * ny + y`` (3).
"""

from __future__ import annotations

import math

from numba import prange

from .._numba import jit, pjit
from .lines3d import LAYOUTS_3D, PAD, layout_shape_3d

__all__ = [
    "TILE",
    "add_layout",
    "add_layout_3d",
    "add_rows",
    "cell_layouts",
    "fill_layouts",
    "fill_layouts_3d",
    "layout_index",
    "merge_layouts",
    "merge_layouts_3d",
    "world_index_3d",
]


#: Side of the square tiles in which the transposed layouts are written.
TILE = 32


@jit(inline="always")
def layout_index(layout, y, x, ny, nx):
    """Flat index of cell ``(y, x)`` in ``layout`` (0-3) of an ``ny`` x ``nx`` grid."""
    if layout == 0:
        return y * nx + x
    if layout == 1:
        return (ny - 1 - y) * nx + x
    if layout == 2:
        return x * ny + y
    return (nx - 1 - x) * ny + y


@jit(inline="always")
def _tile_count(ny, nx):
    return ((ny + TILE - 1) // TILE) * ((nx + TILE - 1) // TILE)


@jit(inline="always")
def _tile(t, ny, nx):
    """Bounds ``(y0, y1, x0, x1)`` of tile ``t`` (row-major order of tiles)."""
    across = (nx + TILE - 1) // TILE
    y0 = (t // across) * TILE
    x0 = (t % across) * TILE
    return y0, min(y0 + TILE, ny), x0, min(x0 + TILE, nx)


@jit(inline="always")
def _spread_tile(dst, y0, y1, x0, x1, ny, nx):
    """Copy a tile of layout 0 of ``dst`` into layouts 1-3 (row-wise, then column-wise)."""
    for y in range(y0, y1):
        for x in range(x0, x1):
            dst[1, layout_index(1, y, x, ny, nx)] = dst[0, y * nx + x]
    for x in range(x0, x1):
        for y in range(y0, y1):
            v = dst[0, y * nx + x]
            dst[2, layout_index(2, y, x, ny, nx)] = v
            dst[3, layout_index(3, y, x, ny, nx)] = v


@pjit
def fill_layouts(src, ny, nx, dst):
    """Write the flat ``[y, x]`` array ``src`` into the ``(4, ny * nx)`` array ``dst``."""
    for t in prange(_tile_count(ny, nx)):
        y0, y1, x0, x1 = _tile(t, ny, nx)
        for y in range(y0, y1):
            for x in range(x0, x1):
                dst[0, y * nx + x] = src[y * nx + x]
        _spread_tile(dst, y0, y1, x0, x1, ny, nx)


@pjit
def cell_layouts(rate, scale, ny, nx, lam_max, lam, logr):
    """The recursion's per-cell inputs, computed and written in the four layouts.

    ``lam = min(rate * scale, Λ)`` (cell units) and ``logr = ln(λ/Λ)``, set to
    0 where λ = 0 (its factor ``g_0`` vanishes) and where λ = Λ (exactly 0).
    """
    log_max = math.log(lam_max)
    for t in prange(_tile_count(ny, nx)):
        y0, y1, x0, x1 = _tile(t, ny, nx)
        last_r = 0.0
        last_g = 0.0
        for y in range(y0, y1):
            for x in range(x0, x1):
                r = min(rate[y * nx + x] * scale, lam_max)
                if r != last_r:  # maps hold runs of equal values: one log per run
                    last_r = r
                    last_g = 0.0 if (r == 0.0 or r == lam_max) else math.log(r) - log_max
                lam[0, y * nx + x] = r
                logr[0, y * nx + x] = last_g
        _spread_tile(lam, y0, y1, x0, x1, ny, nx)
        _spread_tile(logr, y0, y1, x0, x1, ny, nx)


@pjit
def merge_layouts(src, ny, nx, total):
    """``total[y * nx + x]`` = the sum of cell ``(y, x)`` over the four layouts of ``src``."""
    for t in prange(_tile_count(ny, nx)):
        y0, y1, x0, x1 = _tile(t, ny, nx)
        for y in range(y0, y1):
            for x in range(x0, x1):
                total[y * nx + x] = (
                    src[0, y * nx + x]
                    + src[1, layout_index(1, y, x, ny, nx)]
                    + src[2, layout_index(2, y, x, ny, nx)]
                    + src[3, layout_index(3, y, x, ny, nx)]
                )


@pjit
def add_layout(src, layout, ny, nx, total):
    """``total[y * nx + x] += src[layout, index of (y, x) in that layout]``, then
    ``src[layout]`` is zeroed (flat ``[y, x]`` ``total``; tiles for the transposes)."""
    block = src[layout]
    for t in prange(_tile_count(ny, nx)):
        y0, y1, x0, x1 = _tile(t, ny, nx)
        if layout < 2:  # rows stay rows: row-wise
            for y in range(y0, y1):
                r = layout_index(layout, y, 0, ny, nx)
                for x in range(x0, x1):
                    total[y * nx + x] += block[r + x]
                    block[r + x] = 0.0
        else:  # transposed: column-wise
            for x in range(x0, x1):
                r = layout_index(layout, 0, x, ny, nx)
                for y in range(y0, y1):
                    total[y * nx + x] += block[r + y]
                    block[r + y] = 0.0


@pjit
def add_rows(results, rows, signs, first, prefix):
    """``results[rows[e]] += signs[e] * prefix`` for every ``e``, or ``=`` where
    ``first[e]`` (the row's first write; blocks of cells in parallel)."""
    n = prefix.size
    block = 4096
    for b in prange((n + block - 1) // block):
        lo = b * block
        hi = min(lo + block, n)
        for e in range(rows.size):
            row = results[rows[e]]
            s = signs[e]
            if first[e]:
                for c in range(lo, hi):
                    row[c] = s * prefix[c]
            else:
                for c in range(lo, hi):
                    row[c] += s * prefix[c]


# what :func:`_frame_row` does with a row of a 3-D layout
_FILL, _ADD, _SUM = 0, 1, 2


@jit(inline="always")
def world_index_3d(layout, pp, qq, r, nz, ny, nx):
    """Flat ``[z, y, x]`` index of the voxel at frame position ``(pp, qq, r)`` of a
    3-D layout (:func:`.lines3d.layout_index_3d`, mirrored coordinates primed)."""
    m = layout // 4
    n_p, n_q, _ = layout_shape_3d(layout, nz, ny, nx)
    p = n_p - 1 - pp if layout & 1 else pp
    q = n_q - 1 - qq if layout & 2 else qq
    if m == 2:
        return (r * ny + q) * nx + p
    if m == 0:
        return (q * ny + p) * nx + r
    return (q * ny + r) * nx + p


@jit
def _frame_row(flat, block, layout, qq, nz, ny, nx, mode):
    """Slab ``qq`` (all ``r``, ``p``) of ``layout`` stored in ``block``: ``_FILL`` it
    from the ``[z, y, x]`` array ``flat``, ``_ADD`` it to ``flat`` and zero it, or
    ``_SUM`` it into ``flat``."""
    n_p, _, n_r = layout_shape_3d(layout, nz, ny, nx)
    row = n_p + 2 * PAD
    for r in range(n_r):
        base = (qq * n_r + r) * row + PAD
        for pp in range(n_p):
            j = world_index_3d(layout, pp, qq, r, nz, ny, nx)
            if mode == _FILL:
                block[base + pp] = flat[j]
            elif mode == _ADD:
                flat[j] += block[base + pp]
                block[base + pp] = 0.0
            else:
                flat[j] += block[base + pp]


@pjit
def _frame_rows(flat, layouts, first, last, nz, ny, nx, mode):
    """:func:`_frame_row` for every slab of the stored layouts ``first <= s < last``
    of ``layouts`` (``(12 or 3, layout_size_3d)``, :func:`.lines3d.storage_3d`)."""
    rows = max(nz, ny)  # slabs of a layout: n_q <= max(nz, ny)
    step = LAYOUTS_3D // layouts.shape[0]  # stored row s holds layout s * step
    for t in prange((last - first) * rows):
        layout = (first + t // rows) * step
        qq = t % rows
        if qq < layout_shape_3d(layout, nz, ny, nx)[1]:
            _frame_row(flat, layouts[layout // step], layout, qq, nz, ny, nx, mode)


def fill_layouts_3d(src, nz, ny, nx, dst, ghost=0.0):
    """Write the flat ``[z, y, x]`` array ``src`` into the ``(12 or 3,
    layout_size_3d)`` array ``dst`` (the layouts of the 3-D line frames,
    :mod:`.lines3d`), the ghost voxels set to ``ghost``."""
    dst.fill(ghost)
    _frame_rows(src, dst, 0, dst.shape[0], nz, ny, nx, _FILL)


def add_layout_3d(src, layout, nz, ny, nx, total):
    """``total[(z * ny + y) * nx + x] += `` the voxel in stored layout ``layout`` of
    ``src`` (a row of it), then that row is zeroed (its ghost voxels too)."""
    _frame_rows(total, src, layout, layout + 1, nz, ny, nx, _ADD)
    src[layout].fill(0.0)


def merge_layouts_3d(src, nz, ny, nx, total):
    """``total[(z * ny + y) * nx + x]`` = the sum of voxel ``(z, y, x)`` over the
    stored layouts of ``src``."""
    total.fill(0.0)
    for layout in range(src.shape[0]):  # one at a time: layouts share the voxels of total
        _frame_rows(total, src, layout, layout + 1, nz, ny, nx, _SUM)
