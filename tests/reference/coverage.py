"""What a scan measures of every cell, by sampling the cell's area (no grid walk).

The conditional bounds' coverage (:func:`rangemi.kernels.coverage.coverage2d`)
sums, over the beams crossing a cell, the swept area ``(r + w/2) dθ w`` weighted
by the probability ``T`` that the beam reaches the cell. As the beams get
dense that sum becomes the integral over the cell's area of ``T`` along the
ray to each point: this module computes that integral directly, with points
on a regular sub-grid of every cell and, for each point, the cells its ray
crosses before entering the point's cell from slab intersections
(:func:`tests.reference.raycasting.slab`), all in cell units.
"""

from __future__ import annotations

import math

import numpy as np

from tests.reference.raycasting import slab


def _reach(lam, shape, x0, y0, px, py, cell, eps):
    """``(T, seen)`` of the ray from the scan to a point in ``cell``: the probability
    that it reaches the cell's entry, and whether no certain wall stops it first."""
    ny, nx = shape
    dist = math.hypot(px - x0, py - y0)
    if dist == 0.0:
        return 1.0, True
    ux, uy = (px - x0) / dist, (py - y0) / dist
    iy, ix = cell
    t_cell, _ = slab(x0, y0, ux, uy, ix, ix + 1, iy, iy + 1)
    t_cell = max(t_cell, 0.0)
    depth = 0.0
    seen = True
    for jy in range(ny):
        for jx in range(nx):
            if (jy, jx) == cell:
                continue
            a, b = slab(x0, y0, ux, uy, jx, jx + 1, jy, jy + 1)
            a = max(a, 0.0)
            if b - a > eps and b <= t_cell + eps:  # crossed before the point's cell
                rate = lam[jy * nx + jx]
                if math.isinf(rate):
                    return 0.0, False
                depth += rate * (b - a)
    return math.exp(-depth), seen


def sampled_coverage(lam, shape, x0, y0, samples=8, eps=1e-9):
    """``(measured, visible)`` per cell (flat ``[y, x]``) of a full-circle scan from
    ``(x0, y0)``: the share of the cell's area weighted by the reach ``T`` of the ray
    to each point, and the share whose rays no certain wall stops before the cell.

    ``lam`` are rates in cell units (flat ``[y, x]``, ``inf`` = certain wall);
    ``samples`` points per side of each cell.
    """
    ny, nx = shape
    offsets = (np.arange(samples) + 0.5) / samples
    measured = np.zeros(ny * nx)
    visible = np.zeros(ny * nx)
    for iy in range(ny):
        for ix in range(nx):
            for oy in offsets:
                for ox in offsets:
                    t, seen = _reach(lam, shape, x0, y0, ix + ox, iy + oy, (iy, ix), eps)
                    measured[iy * nx + ix] += t
                    visible[iy * nx + ix] += seen
    return measured / samples**2, visible / samples**2
