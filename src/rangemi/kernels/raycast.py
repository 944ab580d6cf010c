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

__all__ = ["trace2d", "trace3d"]

_INF = np.inf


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


@jit(inline="always")
def _slab(p, d, upper, t0, t1):
    """Clip ``[t0, t1]`` to where ``p + t d`` lies in ``[0, upper]`` along one axis
    ``(t0, t1, hit)``."""
    if d != 0.0:
        ta = (0.0 - p) / d
        tb = (upper - p) / d
        if ta > tb:
            ta, tb = tb, ta
        return max(t0, ta), min(t1, tb), True
    return t0, t1, not (p < 0.0 or p > upper)


@jit(inline="always")
def _axis_start(p, d, tm, n):
    """Cell, step, crossing increment and first crossing of one axis of a 3-D walk."""
    i = min(max(int(math.floor(p + tm * d)), 0), n - 1)
    if d > 0.0:
        return i, 1, 1.0 / d, (i + 1 - p) / d
    if d < 0.0:
        return i, -1, -1.0 / d, (i - p) / d
    return i, 0, _INF, _INF


@borrowing_jit
def trace3d(nz, ny, nx, x0, y0, z0, dx, dy, dz, max_length, idx_out, w_out):
    """Cells crossed by a 3-D ray; see :func:`trace2d` (flat index ``(z*ny+y)*nx+x``).

    ``idx_out`` and ``w_out`` need room for ``nx + ny + nz + 3`` entries.
    Scalars only: no allocation per ray.
    """
    t, t_end, hx = _slab(x0, dx, float(nx), 0.0, _INF)
    t, t_end, hy = _slab(y0, dy, float(ny), t, t_end)
    t, t_end, hz = _slab(z0, dz, float(nz), t, t_end)
    if not (hx and hy and hz):
        return 0
    t_end = min(t_end, max_length)
    if t >= t_end:
        return 0
    tm = t + 1e-9 * min(1.0, t_end - t)
    ix, sx, tdx, tmx = _axis_start(x0, dx, tm, nx)
    iy, sy, tdy, tmy = _axis_start(y0, dy, tm, ny)
    iz, sz, tdz, tmz = _axis_start(z0, dz, tm, nz)
    n = 0
    while True:
        # the axis crossed first (x, then y, on ties)
        a = 0
        tmin = tmx
        if tmy < tmin:
            a = 1
            tmin = tmy
        if tmz < tmin:
            a = 2
            tmin = tmz
        t_next = min(tmin, t_end)
        idx_out[n] = (iz * ny + iy) * nx + ix
        w_out[n] = t_next - t
        n += 1
        if t_next >= t_end:
            break
        t = t_next
        if a == 0:
            ix += sx
            tmx += tdx
            if ix < 0 or ix >= nx:
                break
        elif a == 1:
            iy += sy
            tmy += tdy
            if iy < 0 or iy >= ny:
                break
        else:
            iz += sz
            tmz += tdz
            if iz < 0 or iz >= nz:
                break
    return n
