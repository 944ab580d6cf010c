"""Slow pure-Python twins of the parallel sweeps (same geometry, no numba)."""

from __future__ import annotations

import math

import numpy as np

from rangemi.geometry import beam_directions
from rangemi.information import beam_mutual_information


def trace_python(ny, nx, x0, y0, dx, dy):
    """Cells ``(flat index, length)`` crossed by a ray, by direct intersection.

    Independent of the numba Amanatides–Woo code: the ray parameters of every
    crossing of a vertical or horizontal grid line are listed, sorted, and
    each segment between consecutive crossings is assigned to the cell
    containing its midpoint.
    """
    ts = [0.0]
    for p, d, n in ((x0, dx, nx), (y0, dy, ny)):
        if d != 0.0:
            for k in range(n + 1):
                t = (k - p) / d
                if t >= 0:
                    ts.append(t)
    ts = sorted(set(ts))
    cells = []
    for t0, t1 in zip(ts[:-1], ts[1:], strict=True):
        tm = 0.5 * (t0 + t1)
        x, y = x0 + tm * dx, y0 + tm * dy
        if 0 <= x < nx and 0 <= y < ny and t1 > t0:
            cells.append((int(math.floor(y)) * nx + int(math.floor(x)), t1 - t0))
    return cells


def layout(ny, nx, ux, uy, offset):
    """The centred parallel-line layout of the 2-D sweep (SPEC §3)."""
    spacing = abs(ux) + abs(uy)
    half = 0.5 * (nx * abs(uy) + ny * abs(ux))
    count = int(2.0 * half / spacing) + 2
    s_first = -0.5 * (count - 1) * spacing + offset * spacing
    return [s_first + k * spacing for k in range(count)]


def mutual_information_2d(grid, beams, noise_rate, volume_element=True, offset=1e-6):
    """Algorithm 1 over a 2-D grid, line by line in Python."""
    ny, nx = grid.shape
    h = grid.resolution
    vac = np.exp(-grid.rate).ravel()
    out = np.zeros(ny * nx)
    dirs, weights = beam_directions(2, beams)
    for (ux, uy), wt in zip(dirs, weights, strict=True):
        if abs(ux) < abs(uy):
            # the sweep lays these lines out in the transposed frame, where the
            # perpendicular coordinate changes sign (s' = -s) and so does the offset
            lines = [-s for s in layout(nx, ny, uy, ux, -offset)]
        else:
            lines = layout(ny, nx, ux, uy, offset)
        far = nx + ny + 2
        for s in lines:
            x0 = 0.5 * nx - s * uy + far * ux
            y0 = 0.5 * ny + s * ux + far * uy
            cells = trace_python(ny, nx, x0, y0, -ux, -uy)
            if not cells:
                continue
            cells = cells[::-1]  # beam order: from the sensor side outward
            idx = [c for c, _ in cells]
            widths = np.array([w for _, w in cells]) * h
            mi = beam_mutual_information(
                vac[idx], widths, dimension=2 if volume_element else 1, dtheta=wt,
                noise_rate=noise_rate,
            )
            out[idx] += mi
    return out.reshape(ny, nx)
