"""The parallel lines of one 2-D beam direction, and the one table they share.

For direction ``u`` the lines are parallel to ``u`` and spaced
``|u_x| + |u_y|`` cells apart across it — the width of a unit square seen
across ``u`` — so every cell is crossed by exactly one line.

That spacing has a second property the sweeps exploit: with
``n = (-u_y, u_x)``, the integer vector ``v = (-sgn u_y, sgn u_x)`` has
``v · n = |u_x| + |u_y|``, so line ``k + 1`` is line ``k`` translated by
``v``. Translating by an integer vector maps cells onto cells and cell
boundaries onto cell boundaries, hence **every line of a direction crosses
the same sequence of widths through the same relative cells**: one exact
grid walk of a long base line (:func:`line_table`) serves them all, and a
line is a contiguous window of that table (:func:`line_window`) — its
first and last cells are cut at the grid's edges, which are cell
boundaries. The sweeps' inner loops then read ``(cell offset, width)``
pairs instead of walking the grid: no comparisons, no data-dependent
branches, nothing recomputed per line.

All functions work in the *frame* of the direction: x-major directions as
they are, y-major ones on the transposed grid (:func:`direction_frame`).
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import jit

__all__ = [
    "LINE_OFFSET",
    "direction_frame",
    "line_layout_2d",
    "line_table",
    "line_window",
    "y_major",
]

#: 45° lines are shifted by this fraction of their spacing so that none runs
#: exactly through the grid's vertices (other slopes never meet them).
LINE_OFFSET = 1e-6


@jit
def line_layout_2d(ny, nx, ux, uy, offset):
    """Parallel lines of an x-major direction ``(ux, uy)`` covering an ``ny x nx`` grid.

    Returns ``(count, s_first, spacing, cx, cy, far)``: line ``k`` is the set
    of points ``c + (s_first + k spacing) n + t u`` with ``c = (cx, cy)`` the
    grid centre, ``n = (-uy, ux)``; ``far`` is a distance along ``u`` beyond
    the grid from which the line can be traced backwards.

    The lines sit at ``(m + φ)`` spacings from the centre with ``φ = 1/2`` for
    an even number of rows and 0 for an odd one: then an axis-parallel line
    runs through cell centres, no line of an irrational slope meets a grid
    vertex, and the layout is its own mirror image and maps onto the layout
    of the rotated grid (so surfaces rotate and mirror with the map). Only
    45° lines can meet vertices; the tiny ``offset`` (in spacings) breaks
    those ties.
    """
    spacing = abs(ux) + abs(uy)
    half = 0.5 * (nx * abs(uy) + ny * abs(ux))  # perpendicular half-extent of the grid
    phi = 0.5 if ny % 2 == 0 else 0.0
    m = int(math.ceil(half / spacing)) + 1
    count = 2 * m + 1
    s_first = (-m + phi + offset) * spacing
    return count, s_first, spacing, 0.5 * nx, 0.5 * ny, float(nx + ny + 2)


@jit
def y_major(ux, uy):
    """Whether direction ``(ux, uy)`` is swept in the transposed frame.

    Closer to the y axis than to the x axis; at exactly 45° the diagonals
    with ``ux * uy < 0`` count as y-major, so that a 90° rotation always
    swaps the classes (the surfaces then rotate exactly with the map).
    """
    ax = abs(ux)
    ay = abs(uy)
    return ax < ay or (ax == ay and ux * uy < 0.0)


@jit(inline="always")
def direction_frame(ny, nx, ux, uy):
    """The frame a direction is swept in: ``(layout, ux, uy, rows, cols, offset)``.

    ``layout`` numbers the four arrangements of a grid's cells in memory
    (see :func:`rangemi.information._layouts`): 0 as given, 1 rows reversed,
    2 transposed, 3 transposed with rows reversed. Directions closer to the
    y axis are swept on a transposed layout and directions whose frame
    components have opposite signs on a row-reversed one, so that every line
    walks memory monotonically (row jumps in the same direction as the steps
    along a row: far fewer cache and TLB misses on large maps). Transposing
    and reversing each mirror the frame: the perpendicular coordinate and
    with it the 45° tie-breaking offset change sign, and the geometric lines
    stay the same.
    """
    off = LINE_OFFSET if abs(ux) == abs(uy) else 0.0
    layout = 0
    if y_major(ux, uy):
        ux, uy = uy, ux
        ny, nx = nx, ny
        off = -off
        layout = 2
    if ux * uy < 0.0:
        uy = -uy
        off = -off
        layout += 1
    return layout, ux, uy, ny, nx, off


@jit(inline="always")
def _sign(a):
    return 1 if a > 0.0 else (-1 if a < 0.0 else 0)


@jit
def line_table(ny, nx, ux, uy, offset):
    """The shared walk of the lines of an x-major direction on an ``ny x nx`` frame.

    The base line (line 0 of :func:`line_layout_2d`) is walked backwards
    (along ``-u``, the order of the recursion) through the box that contains
    the grid translated by ``-k v`` for every line ``k``, so that each line's
    cells inside the grid form a window of the walk. Crossing parameters are
    computed afresh at every step (no accumulated rounding).

    Returns
    -------
    rel : int64 array
        ``cy * nx + cx`` of each cell of the walk (grid coordinates of the
        base line; may be negative or out of range: only windows are used).
    width : float64 array
        Length of the line inside each cell (cell units).
    cols, rows : int64 arrays
        ``cols[c]`` is the first walk index in the ``c``-th column visited
        (``cols[-1]`` = length), ``rows`` likewise for rows.
    geometry : int64 array
        ``(count, vx, vy, first column, column step, first row, row step)``:
        the number of lines, the translation from one line to the next, and
        the first cell and the step directions of the walk.
    """
    count, s_first, _, cx, cy, _ = line_layout_2d(ny, nx, ux, uy, offset)
    vx = -_sign(uy)
    vy = _sign(ux)
    # cells of line k are those of the base line plus k (vx, vy): the box
    # holding the grid shifted by -k (vx, vy) for 0 <= k < count
    kx = -(count - 1) * vx
    ky = -(count - 1) * vy
    bx0 = min(0, kx)
    bx1 = nx + max(0, kx)
    by0 = min(0, ky)
    by1 = ny + max(0, ky)
    bw = bx1 - bx0
    bh = by1 - by0
    reach = float(bw + bh + 2)
    x0 = cx - s_first * uy + reach * ux - bx0  # box coordinates
    y0 = cy + s_first * ux + reach * uy - by0
    dx = -ux
    dy = -uy
    # entry into and exit from the box along (dx, dy)
    ta = (0.0 - x0) / dx
    tb = (bw - x0) / dx
    t = min(ta, tb)
    t_end = max(ta, tb)
    if dy != 0.0:
        ta = (0.0 - y0) / dy
        tb = (bh - y0) / dy
        t = max(t, min(ta, tb))
        t_end = min(t_end, max(ta, tb))
    tm = t + 1e-9 * min(1.0, max(t_end - t, 0.0))
    ix = min(max(int(math.floor(x0 + tm * dx)), 0), bw - 1)
    iy = min(max(int(math.floor(y0 + tm * dy)), 0), bh - 1)
    sx = 1 if dx > 0.0 else -1
    sy = _sign(dy)
    room = bw + bh + 2
    rel = np.empty(room, dtype=np.int64)
    width = np.empty(room)
    cols = np.empty(bw + 1, dtype=np.int64)
    rows = np.empty(bh + 1, dtype=np.int64)
    geometry = np.array((count, vx, vy, ix + bx0, sx, iy + by0, sy), dtype=np.int64)
    n = 0
    nc = 0
    nr = 0
    cols[0] = 0
    rows[0] = 0
    while n < room:
        tmx = ((ix + 1 if sx > 0 else ix) - x0) / dx
        tmy = ((iy + 1 if sy > 0 else iy) - y0) / dy if sy != 0 else np.inf
        tn = min(tmx, tmy, t_end)
        rel[n] = (iy + by0) * nx + (ix + bx0)
        width[n] = max(tn - t, 0.0)
        n += 1
        if tn >= t_end:
            break
        if tmy < tmx:
            iy += sy
            nr += 1
            rows[nr] = n
        else:
            ix += sx
            nc += 1
            cols[nc] = n
        t = tn
    cols[nc + 1 :] = n
    rows[nr + 1 :] = n
    return rel[:n], width[:n], cols[: nc + 2], rows[: nr + 2], geometry


@jit(inline="always")
def _ordinals(first, step, shift, low, high, size):
    """Ordinals ``[lo, hi]`` (clamped to ``[0, size - 2]``) of the columns (or rows)
    of a walk, ``first + ordinal * step`` shifted by ``shift``, that lie in
    ``[low, high]``; empty when ``lo > hi``."""
    if step > 0:
        lo = low - shift - first
        hi = high - shift - first
    else:
        lo = first + shift - high
        hi = first + shift - low
    return max(lo, 0), min(hi, size - 2)


@jit(inline="always")
def line_window(k, ny, nx, cols, rows, geometry):
    """Walk indices ``[i0, i1)`` and the cell offset of line ``k`` inside the grid.

    The cells of line ``k`` are ``rel[i] + offset`` for ``i0 <= i < i1``
    (``i1 <= i0`` when the line misses the grid).
    """
    ox = k * geometry[1]
    oy = k * geometry[2]
    lo, hi = _ordinals(geometry[3], geometry[4], ox, 0, nx - 1, cols.size)
    if lo > hi:
        return 0, 0, 0
    i0 = cols[lo]
    i1 = cols[hi + 1]
    if geometry[6] == 0:
        if not (0 <= geometry[5] + oy < ny):
            return 0, 0, 0
    else:
        lo, hi = _ordinals(geometry[5], geometry[6], oy, 0, ny - 1, rows.size)
        if lo > hi:
            return 0, 0, 0
        i0 = max(i0, rows[lo])
        i1 = min(i1, rows[hi + 1])
    return i0, i1, oy * nx + ox


@jit(inline="always")
def band_count(ny, band, geometry):
    """How many bands of ``band`` rows the lines cross (1 for horizontal lines)."""
    if geometry[6] == 0:
        return 1
    return (ny + band - 1) // band


@jit(inline="always")
def band_window(k, b, ny, band, rows, geometry, i0, i1):
    """The part ``[j0, j1)`` of line ``k``'s window ``[i0, i1)`` in band ``b``.

    Bands are ``band`` rows of the frame, numbered in the order the walk
    visits them, so that running band after band carries each line's
    recursion state forwards. Sweeping all lines band by band keeps the
    cells they share (neighbouring lines touch neighbouring cache lines) in
    the first-level cache on large maps.
    """
    sy = geometry[6]
    if sy == 0:
        return i0, i1
    low = b * band if sy > 0 else ny - (b + 1) * band
    lo, hi = _ordinals(geometry[5], sy, k * geometry[2], low, low + band - 1, rows.size)
    if lo > hi:
        return i0, i0
    return max(i0, rows[lo]), min(i1, rows[hi + 1])
