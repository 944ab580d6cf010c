"""Algorithm 1 at every cell: sweeps of parallel lines per beam direction (SPEC §3).

2-D: for direction ``u`` the lines are parallel to ``u`` and spaced
``|u_x| + |u_y|`` cells apart across it — the width of a unit square seen
across ``u`` — so every cell is crossed by exactly one line and the lines of
one direction write disjoint cells: they run in parallel without atomics.
Each line is traced backwards (from where a beam along ``u`` would leave the
map), carrying the recursion state of :mod:`.recursion`; the state after a
cell is the MI of a beam that enters the cell, added to it.

3-D: lines on a square lattice of spacing :data:`LATTICE_3D` < 1/√2 across
``u`` (so every voxel's inscribed ball, hence the voxel, is crossed); each
voxel receives the width-weighted mean of the values of its crossings, one
value per direction. Directions are shared out between threads, each with
its own accumulators, summed at the end.

Inputs are cell-unit arrays (see :mod:`.recursion`); outputs are added into
``out`` (flat, C order) already multiplied by ``weights[d] * scale``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._numba import jit, pjit
from ..geometry.raycast import trace3d
from .recursion import step1, step2, step2_pair, step3, wall1, wall2, wall3

__all__ = [
    "LATTICE_3D",
    "LINE_OFFSET",
    "line_layout_2d",
    "sweep1d",
    "sweep2d",
    "sweep2d_weighted",
    "sweep3d",
    "y_major",
]

#: 45° lines are shifted by this fraction of their spacing so that none runs
#: exactly through the grid's vertices (other slopes never meet them).
LINE_OFFSET = 1e-6
#: Lattice spacing (cells) of the 3-D lines across a direction.
LATTICE_3D = 0.7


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


@jit
def sweep1d(lam, logr, nx, lam_max, scale, out):
    """Both beams (+x and -x) of a 1-D map; ``out[i]`` += MI of the two beams."""
    a0 = wall1(lam_max)
    for i in range(nx - 1, -1, -1):  # beams towards +x: walk from the right end
        a0 = step1(a0, lam[i], 1.0, logr[i])
        out[i] += a0 * scale
    a0 = wall1(lam_max)
    for i in range(nx):  # beams towards -x
        a0 = step1(a0, lam[i], 1.0, logr[i])
        out[i] += a0 * scale


@jit(inline="always")
def _enter_x_major(ny, nx, x0, y0, dx, dy):
    """Set up an exact grid walk from ``(x0, y0)`` along ``(dx, dy)``, ``|dx| >= |dy|``.

    Returns ``(t, t_end, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows)``: the
    entry and exit parameters, the flat index of the entry cell, the index
    steps along x and y, the parameter spacing of vertical / horizontal grid
    lines and the next crossing of each, and how many columns / rows remain.
    ``t > t_end`` when the line misses the grid.
    """
    t = 0.0
    t_end = np.inf
    ta = (0.0 - x0) / dx
    tb = (nx - x0) / dx
    if ta > tb:
        ta, tb = tb, ta
    t = max(t, ta)
    t_end = min(t_end, tb)
    if dy != 0.0:
        ta = (0.0 - y0) / dy
        tb = (ny - y0) / dy
        if ta > tb:
            ta, tb = tb, ta
        t = max(t, ta)
        t_end = min(t_end, tb)
    elif y0 < 0.0 or y0 >= ny:
        t = 1.0
        t_end = 0.0
    tm = t + 1e-9 * min(1.0, max(t_end - t, 0.0))
    ix = min(max(int(math.floor(x0 + tm * dx)), 0), nx - 1)
    iy = min(max(int(math.floor(y0 + tm * dy)), 0), ny - 1)
    if dx > 0.0:
        sx = 1
        tdx = 1.0 / dx
        tmx = (ix + 1 - x0) / dx
        cols = nx - 1 - ix
    else:
        sx = -1
        tdx = -1.0 / dx
        tmx = (ix - x0) / dx
        cols = ix
    if dy > 0.0:
        sy = nx
        tdy = 1.0 / dy
        tmy = (iy + 1 - y0) / dy
        rows = ny - 1 - iy
    elif dy < 0.0:
        sy = -nx
        tdy = -1.0 / dy
        tmy = (iy - y0) / dy
        rows = iy
    else:
        sy = 0
        tdy = np.inf
        tmy = np.inf
        rows = 0
    return t, t_end, iy * nx + ix, sx, sy, tdx, tdy, tmx, tmy, cols, rows


@jit(inline="always")
def _advance(ystep, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows):
    """One step of the walk set up by :func:`_enter_x_major`: into the next row
    (``ystep``) or column. Returns ``(done, j, tmx, tmy, cols, rows)``; ``done``
    when that step would leave the grid."""
    if ystep:
        if rows == 0:
            return True, j, tmx, tmy, cols, rows
        return False, j + sy, tmx, tmy + tdy, cols, rows - 1
    if cols == 0:
        return True, j, tmx, tmy, cols, rows
    return False, j + sx, tmx + tdx, tmy, cols - 1, rows


@jit
def _sweep_line(lam, logr, ny, nx, ux, uy, x0, y0, lam_max, wt, out, volume):
    """Walk one x-major line backwards from ``(x0, y0)``, adding its MI to its cells.

    The exact grid walk is fused with the recursion (no per-cell scratch).
    ``volume=False`` drops the volume element (each beam summed as a 1-D
    measurement, Remark 3.1) for comparisons with earlier work.
    """
    t, t_end, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows = _enter_x_major(ny, nx, x0, y0, -ux, -uy)
    if t >= t_end:
        return
    a0, a1, b1 = wall2(lam_max)
    if not volume:
        a0 = wall1(lam_max)
    while True:
        ystep = tmy < tmx
        tn = min(tmy if ystep else tmx, t_end)
        w = tn - t
        t = tn
        c = np.uint64(j)  # unsigned: no negative-index wrap-around code
        if volume:
            a0, a1, b1 = step2(a0, a1, b1, lam[c], w, logr[c])
            out[c] += a1 * wt
        else:
            a0 = step1(a0, lam[c], w, logr[c])
            out[c] += a0 * wt
        done, j, tmx, tmy, cols, rows = _advance(ystep, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows)
        if done:
            return


@jit(inline="always")
def _direction_frame(ny, nx, ux, uy):
    """The frame a direction is swept in: ``(transposed, ux, uy, rows, cols, offset)``.

    Directions closer to the y axis are swept on the transposed arrays so
    that every line walks memory mostly contiguously; under the
    transposition the perpendicular coordinate changes sign, and so does the
    45° tie-breaking offset: the geometric lines stay the same.
    """
    off = LINE_OFFSET if abs(ux) == abs(uy) else 0.0
    if y_major(ux, uy):
        return True, uy, ux, nx, ny, -off
    return False, ux, uy, ny, nx, off


@pjit
def sweep2d(
    lam, logr, lam_t, logr_t, ny, nx, dirs, weights, lam_max, scale, out, out_t, chunks, volume
):
    """Add ``Σ_d weights[d] scale I_d(x)`` to ``out`` for every cell (2-D).

    ``lam_t``, ``logr_t``, ``out_t`` are the transposed (flat ``[x, y]``)
    arrays used for y-major directions; the caller adds ``out_t`` back.
    Lines of a direction are shared among ``chunks`` parallel workers.
    """
    for d in range(dirs.shape[0]):
        wt = weights[d] * scale
        transposed, ux, uy, my, mx, off = _direction_frame(ny, nx, dirs[d, 0], dirs[d, 1])
        count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, ux, uy, off)
        for c in prange(chunks):
            # a contiguous block of lines per worker: neighbouring lines write
            # neighbouring cells, so interleaving them would share cache lines
            for k in range(c * count // chunks, (c + 1) * count // chunks):
                s = s_first + k * spacing
                x0 = cx - s * uy + far * ux
                y0 = cy + s * ux + far * uy
                if transposed:
                    _sweep_line(lam_t, logr_t, my, mx, ux, uy, x0, y0, lam_max, wt, out_t, volume)
                else:
                    _sweep_line(lam, logr, my, mx, ux, uy, x0, y0, lam_max, wt, out, volume)


@jit
def _sweep_line_weighted(
    lam, logr, q_lo, q_hi, ny, nx, ux, uy, x0, y0, lam_max, wt, out_lo, out_hi
):
    """:func:`_sweep_line` carrying two states, weighted by ``q_lo`` and ``q_hi``."""
    t, t_end, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows = _enter_x_major(ny, nx, x0, y0, -ux, -uy)
    if t >= t_end:
        return
    lo0, lo1, b1 = wall2(lam_max)
    hi0, hi1 = lo0, lo1
    while True:
        ystep = tmy < tmx
        tn = min(tmy if ystep else tmx, t_end)
        w = tn - t
        t = tn
        c = np.uint64(j)
        lo0, lo1, hi0, hi1, b1 = step2_pair(
            lo0, lo1, hi0, hi1, b1, lam[c], w, logr[c], q_lo[c], q_hi[c]
        )
        out_lo[c] += lo1 * wt
        out_hi[c] += hi1 * wt
        done, j, tmx, tmy, cols, rows = _advance(ystep, j, sx, sy, tdx, tdy, tmx, tmy, cols, rows)
        if done:
            return


@pjit
def sweep2d_weighted(
    lam,
    logr,
    q_lo,
    q_hi,
    lam_t,
    logr_t,
    q_lo_t,
    q_hi_t,
    ny,
    nx,
    dirs,
    weights,
    lam_max,
    scale,
    out_lo,
    out_hi,
    out_lo_t,
    out_hi_t,
    chunks,
):
    """:func:`sweep2d` for conditional bounds: two surfaces in one pass, the cells'
    information terms weighted by ``q_lo`` (lower bound) and ``q_hi`` (upper)."""
    for d in range(dirs.shape[0]):
        wt = weights[d] * scale
        transposed, ux, uy, my, mx, off = _direction_frame(ny, nx, dirs[d, 0], dirs[d, 1])
        count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, ux, uy, off)
        for c in prange(chunks):
            # a contiguous block of lines per worker: neighbouring lines write
            # neighbouring cells, so interleaving them would share cache lines
            for k in range(c * count // chunks, (c + 1) * count // chunks):
                s = s_first + k * spacing
                x0 = cx - s * uy + far * ux
                y0 = cy + s * ux + far * uy
                if transposed:
                    _sweep_line_weighted(
                        lam_t,
                        logr_t,
                        q_lo_t,
                        q_hi_t,
                        my,
                        mx,
                        ux,
                        uy,
                        x0,
                        y0,
                        lam_max,
                        wt,
                        out_lo_t,
                        out_hi_t,
                    )
                else:
                    _sweep_line_weighted(
                        lam, logr, q_lo, q_hi, my, mx, ux, uy, x0, y0, lam_max, wt, out_lo, out_hi
                    )


@jit
def _perpendicular_basis(u):
    """Two unit vectors orthogonal to ``u`` and to each other."""
    ax = np.abs(u)
    if ax[0] <= ax[1] and ax[0] <= ax[2]:
        t = np.array((1.0, 0.0, 0.0))
    elif ax[1] <= ax[2]:
        t = np.array((0.0, 1.0, 0.0))
    else:
        t = np.array((0.0, 0.0, 1.0))
    e1 = np.cross(u, t)
    e1 /= math.sqrt((e1 * e1).sum())
    e2 = np.cross(u, e1)
    return e1, e2


@pjit
def sweep3d(lam, logr, nz, ny, nx, dirs, weights, lam_max, scale, chunks, out, volume):
    """Add ``Σ_d weights[d] scale I_d(x)`` to ``out`` for every voxel (3-D).

    Directions are shared among ``chunks`` workers with private accumulators.
    """
    size = nz * ny * nx
    acc = np.zeros((chunks, size))
    for c in prange(chunks):
        num = np.zeros(size)
        den = np.zeros(size)
        room = nx + ny + nz + 4
        idx = np.empty(room, dtype=np.int64)
        wid = np.empty(room)
        centre = np.array((0.5 * nx, 0.5 * ny, 0.5 * nz))
        far = float(nx + ny + nz + 3)
        half = 0.5 * math.sqrt(float(nx * nx + ny * ny + nz * nz))
        steps = int(half / LATTICE_3D) + 1
        for d in range(c, dirs.shape[0], chunks):
            u = dirs[d].copy()
            e1, e2 = _perpendicular_basis(u)
            wt = weights[d] * scale
            for ia in range(-steps, steps + 1):
                for ib in range(-steps, steps + 1):
                    a = (ia + LINE_OFFSET) * LATTICE_3D
                    b = (ib + 2.0 * LINE_OFFSET) * LATTICE_3D
                    p = centre + a * e1 + b * e2 + far * u
                    m = trace3d(nz, ny, nx, p[0], p[1], p[2], -u[0], -u[1], -u[2], np.inf, idx, wid)
                    if volume:
                        a0, a1, a2, b1, b2 = wall3(lam_max)
                        for i in range(m):
                            j = idx[i]
                            w = wid[i]
                            a0, a1, a2, b1, b2 = step3(a0, a1, a2, b1, b2, lam[j], w, logr[j])
                            num[j] += w * a2
                            den[j] += w
                    else:
                        a0 = wall1(lam_max)
                        for i in range(m):
                            j = idx[i]
                            w = wid[i]
                            a0 = step1(a0, lam[j], w, logr[j])
                            num[j] += w * a0
                            den[j] += w
            for j in range(size):
                if den[j] > 0.0:
                    acc[c, j] += wt * num[j] / den[j]
                num[j] = 0.0
                den[j] = 0.0
    for c in range(chunks):
        for j in range(size):
            out[j] += acc[c, j]
