"""Exact grid ray traversal (Amanatides & Woo), shared by every kernel.

All quantities here are in **cell units** (one cell = 1) and array order is
``[y, x]`` / ``[z, y, x]`` flattened C-style: the flat index of cell
``(y, x)`` is ``y * nx + x``; of ``(z, y, x)`` it is ``(z * ny + y) * nx + x``.
Positions are continuous cell coordinates ``(x, y[, z])``: cell ``i`` spans
``[i, i + 1)`` along its axis, so the centre of cell ``(y, x)`` is
``(x + 0.5, y + 0.5)``.

A ray starts at ``p`` with unit direction ``d`` and is followed until it leaves
the grid or has travelled ``max_length``. For each cell it crosses we return
the flat index and the length of the ray inside it (the *width* of
Algorithm 1). Cells are reported in order from the start outward, and the
widths add up to the travelled length.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit

__all__ = ["clip_to_box", "trace2d", "trace3d"]

_INF = np.inf


@jit
def clip_to_box(p, d, upper):
    """Parameter interval ``[t0, t1]`` where ``p + t d`` is inside ``[0, upper]``.

    ``p``, ``d`` and ``upper`` are 1-D arrays of the same length (x, y[, z]).
    Returns ``(t0, t1)`` with ``t0 > t1`` when the ray misses the box; ``t0``
    is never negative (the ray starts at ``p``).
    """
    t0 = 0.0
    t1 = _INF
    for a in range(p.shape[0]):
        if d[a] != 0.0:
            ta = (0.0 - p[a]) / d[a]
            tb = (upper[a] - p[a]) / d[a]
            if ta > tb:
                ta, tb = tb, ta
            t0 = max(t0, ta)
            t1 = min(t1, tb)
        elif p[a] < 0.0 or p[a] > upper[a]:
            return 1.0, 0.0
    return t0, t1


@borrowing_jit
def trace2d(ny, nx, x0, y0, dx, dy, max_length, idx_out, w_out):
    """Cells crossed by the 2-D ray ``(x0, y0) + t (dx, dy)``, ``0 <= t <= max_length``.

    Parameters
    ----------
    ny, nx : int
        Grid shape (rows, columns).
    x0, y0 : float
        Start in continuous cell coordinates.
    dx, dy : float
        Unit direction.
    max_length : float
        Stop after this length (cell units); ``inf`` to run to the edge.
    idx_out : int64 array
        Receives flat indices ``y * nx + x``; needs room for ``nx + ny + 2``.
    w_out : float64 array
        Receives the length inside each cell (cell units).

    Returns
    -------
    int
        Number of cells written.
    """
    # entry into the grid (the start may lie outside)
    t = 0.0
    t_end = max_length
    if dx != 0.0:
        ta = (0.0 - x0) / dx
        tb = (nx - x0) / dx
        if ta > tb:
            ta, tb = tb, ta
        t = max(t, ta)
        t_end = min(t_end, tb)
    elif x0 < 0.0 or x0 >= nx:
        return 0
    if dy != 0.0:
        ta = (0.0 - y0) / dy
        tb = (ny - y0) / dy
        if ta > tb:
            ta, tb = tb, ta
        t = max(t, ta)
        t_end = min(t_end, tb)
    elif y0 < 0.0 or y0 >= ny:
        return 0
    if t >= t_end:
        return 0
    # the cell at the entry point (nudge inward along the ray)
    tm = t + 1e-9 * (t_end - t) if t_end - t < 1.0 else t + 1e-9
    ix = int(math.floor(x0 + tm * dx))
    iy = int(math.floor(y0 + tm * dy))
    ix = min(max(ix, 0), nx - 1)
    iy = min(max(iy, 0), ny - 1)
    if dx > 0.0:
        sx = 1
        tdx = 1.0 / dx
        tmx = (ix + 1 - x0) / dx
    elif dx < 0.0:
        sx = -1
        tdx = -1.0 / dx
        tmx = (ix - x0) / dx
    else:
        sx = 0
        tdx = _INF
        tmx = _INF
    if dy > 0.0:
        sy = 1
        tdy = 1.0 / dy
        tmy = (iy + 1 - y0) / dy
    elif dy < 0.0:
        sy = -1
        tdy = -1.0 / dy
        tmy = (iy - y0) / dy
    else:
        sy = 0
        tdy = _INF
        tmy = _INF
    n = 0
    while True:
        t_next = min(tmx, tmy, t_end)
        idx_out[n] = iy * nx + ix
        w_out[n] = t_next - t
        n += 1
        if t_next >= t_end:
            break
        t = t_next
        if tmx <= tmy:
            ix += sx
            tmx += tdx
        else:
            iy += sy
            tmy += tdy
        if ix < 0 or ix >= nx or iy < 0 or iy >= ny:
            break
    return n


@jit
def trace3d(nz, ny, nx, x0, y0, z0, dx, dy, dz, max_length, idx_out, w_out):
    """Cells crossed by a 3-D ray; see :func:`trace2d` (flat index ``(z*ny+y)*nx+x``).

    ``idx_out`` and ``w_out`` need room for ``nx + ny + nz + 3`` entries.
    """
    p = np.array((x0, y0, z0))
    d = np.array((dx, dy, dz))
    upper = np.array((float(nx), float(ny), float(nz)))
    t, t_end = clip_to_box(p, d, upper)
    t_end = min(t_end, max_length)
    if t >= t_end:
        return 0
    tm = t + 1e-9 * min(1.0, t_end - t)
    i = np.empty(3, dtype=np.int64)
    step = np.zeros(3, dtype=np.int64)
    tdelta = np.full(3, _INF)
    tmax = np.full(3, _INF)
    for a in range(3):
        i[a] = min(max(int(math.floor(p[a] + tm * d[a])), 0), int(upper[a]) - 1)
        if d[a] > 0.0:
            step[a] = 1
            tdelta[a] = 1.0 / d[a]
            tmax[a] = (i[a] + 1 - p[a]) / d[a]
        elif d[a] < 0.0:
            step[a] = -1
            tdelta[a] = -1.0 / d[a]
            tmax[a] = (i[a] - p[a]) / d[a]
    n = 0
    while True:
        a = 0
        if tmax[1] < tmax[a]:
            a = 1
        if tmax[2] < tmax[a]:
            a = 2
        t_next = min(tmax[a], t_end)
        idx_out[n] = (i[2] * ny + i[1]) * nx + i[0]
        w_out[n] = t_next - t
        n += 1
        if t_next >= t_end:
            break
        t = t_next
        i[a] += step[a]
        tmax[a] += tdelta[a]
        if i[a] < 0 or i[a] >= upper[a]:
            break
    return n
