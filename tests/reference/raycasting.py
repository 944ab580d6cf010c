"""Slow pure-Python twins of the exploration sensor and mapper (slab tests).

Independent of the grid walk: for every cell the parameter interval where a
ray ``p + t d`` lies inside the closed square is computed directly.
"""

from __future__ import annotations

import itertools
import math

import numpy as np


def slab(px, py, dx, dy, x0, x1, y0, y1):
    """Interval ``(t_in, t_out)`` of the ray inside ``[x0, x1] x [y0, y1]`` (t_in > t_out: miss)."""
    t_in, t_out = -math.inf, math.inf
    for p, d, lo, hi in ((px, dx, x0, x1), (py, dy, y0, y1)):
        if d == 0.0:
            if p < lo or p > hi:
                return 1.0, 0.0
            continue
        a, b = (lo - p) / d, (hi - p) / d
        if a > b:
            a, b = b, a
        t_in, t_out = max(t_in, a), min(t_out, b)
    return t_in, t_out


def reference_range(occupied, px, py, dx, dy, max_length, eps):
    """First occupied cell (or the map edge) along the ray, in cell units.

    Returns ``(range, hit)``; crossings of at most ``eps`` are corner touches.
    """
    ny, nx = occupied.shape
    best = math.inf
    for iy in range(ny):
        for ix in range(nx):
            if not occupied[iy, ix]:
                continue
            t_in, t_out = slab(px, py, dx, dy, ix, ix + 1, iy, iy + 1)
            if t_out > 0 and t_out - max(t_in, 0.0) > eps:
                best = min(best, max(t_in, 0.0))
    _, t_exit = slab(px, py, dx, dy, 0, nx, 0, ny)
    best = min(best, t_exit)
    if best >= max_length:
        return max_length, False
    return best, True


def reference_marks(shape, px, py, dirs, ranges, hits, eps):
    """Per cell: beams crossing it freely, beams ending in it (cell units)."""
    ny, nx = shape
    free = np.zeros(shape, dtype=int)
    hit = np.zeros(shape, dtype=int)
    for (dx, dy), r, h in zip(dirs, ranges, hits, strict=True):
        for iy in range(ny):
            for ix in range(nx):
                t_in, t_out = slab(px, py, dx, dy, ix, ix + 1, iy, iy + 1)
                t_in = max(t_in, 0.0)
                if t_out - t_in <= eps:
                    continue
                if h and t_in <= r + eps < t_out:
                    hit[iy, ix] += 1
                elif min(t_out, r) - t_in > eps:
                    free[iy, ix] += 1
    return free, hit


def reference_walk_3d(shape, p, d, max_length=math.inf):
    """Cells ``(flat index (z*ny + y)*nx + x, length)`` a 3-D ray crosses, in order.

    Independent of any grid walk (the 3-D analogue of
    :func:`tests.reference.serial.trace_python`): the ray parameters of every
    crossing of a grid plane ``x = k``, ``y = k`` or ``z = k`` are listed and
    sorted, clipped to ``[0, max_length]``, and each segment between
    consecutive crossings goes to the voxel holding its midpoint (a ray along
    a face belongs to the voxel above it, as ``floor`` says). ``p`` and ``d``
    are in ``(x, y, z)`` order, cell units; ``shape`` is ``(nz, ny, nx)``.
    """
    nz, ny, nx = shape
    sizes = (nx, ny, nz)
    ts = {0.0}
    for a in range(3):
        if d[a] != 0.0:
            ts.update(t for k in range(sizes[a] + 1) if (t := (k - p[a]) / d[a]) > 0.0)
    if math.isfinite(max_length):
        ts = {t for t in ts if t < max_length} | {max_length}
    cells = []
    for t0, t1 in itertools.pairwise(sorted(ts)):
        mid = [p[a] + 0.5 * (t0 + t1) * d[a] for a in range(3)]
        if not all(math.isfinite(v) for v in mid):  # far beyond the grid
            break
        ix, iy, iz = (math.floor(v) for v in mid)
        if 0 <= ix < nx and 0 <= iy < ny and 0 <= iz < nz:
            cell = (iz * ny + iy) * nx + ix
            if cells and cells[-1][0] == cell:  # a plane crossed outside this voxel's faces
                cells[-1] = (cell, cells[-1][1] + t1 - t0)
            else:
                cells.append((cell, t1 - t0))
    return cells
