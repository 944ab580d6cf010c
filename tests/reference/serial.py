"""Slow pure-Python twins of the parallel sweeps (same geometry, no numba)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from rangemi.geometry import beam_directions
from rangemi.mi.information import beam_mutual_information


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
    for t0, t1 in itertools.pairwise(ts):
        tm = 0.5 * (t0 + t1)
        x, y = x0 + tm * dx, y0 + tm * dy
        if 0 <= x < nx and 0 <= y < ny and t1 > t0:
            cells.append((int(math.floor(y)) * nx + int(math.floor(x)), t1 - t0))
    return cells


def layout(ny, nx, ux, uy, offset):
    """The centred parallel-line layout of the 2-D sweep (SPEC §3)."""
    spacing = abs(ux) + abs(uy)
    half = 0.5 * (nx * abs(uy) + ny * abs(ux))
    phi = 0.5 if ny % 2 == 0 else 0.0  # lines through row centres when axis-parallel
    m = math.ceil(half / spacing) + 1
    return [(k + phi + offset) * spacing for k in range(-m, m + 1)]


def _beam_lines_2d(grid, beams, tie_offset=1e-6, only=None):
    """The sweep's lines of every direction: ``(cells, widths in metres, dθ)`` per
    line, cells in beam order (from the sensor side outward)."""
    ny, nx = grid.shape
    h = grid.resolution
    dirs, weights = beam_directions(2, beams)
    if only is not None:
        dirs, weights = dirs[list(only)], weights[list(only)]
    for (ux, uy), wt in zip(dirs, weights, strict=True):
        offset = tie_offset if abs(ux) == abs(uy) else 0.0
        if abs(ux) < abs(uy) or (abs(ux) == abs(uy) and ux * uy < 0):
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
            if cells:
                cells = cells[::-1]
                yield [c for c, _ in cells], np.array([w for _, w in cells]) * h, wt


def mutual_information_2d(
    grid, beams, noise_rate, volume_element=True, tie_offset=1e-6, only=None, max_range=None
):
    """Algorithm 1 over a 2-D grid, line by line in Python (``only``: beam indices;
    ``max_range`` in metres, each line's beams limited by the per-beam API)."""
    vac = np.exp(-grid.rate).ravel()
    out = np.zeros(grid.size)
    for idx, widths, wt in _beam_lines_2d(grid, beams, tie_offset, only):
        out[idx] += beam_mutual_information(
            vac[idx],
            widths,
            dimension=2 if volume_element else 1,
            dtheta=wt,
            noise_rate=noise_rate,
            max_range=max_range,
        )
    return out.reshape(grid.shape)


def weighted_beam_mi(rates, widths, weight, noise_rate, max_range=None):
    """2-D beam MI with each cell's information-bearing terms times ``weight``.

    Plain Python from the conditional module's derivation (``rangemi.mi.conditional``):
    walking from the wall (``λ = Λ``, ``a = (0, 1/Λ)``) towards the sensor, a
    cell of rate ``λ`` and width ``w`` (``x = λw``, ``p = e^{-x}``) transports
    ``a_0 -> p a_0``, ``a_1 -> p (a_1 + w a_0)`` and adds ``weight`` times its
    own terms: ``(p - 1) ln(λ/Λ)`` to ``a_0`` and
    ``p x E[R] + w g (1 - ln(λ/Λ))`` to ``a_1``, with ``g = (1 - p - x p)/x``
    and ``E[R] = b_1`` the mean range behind it. Element ``i`` is the MI
    (per unit dθ) of a beam entering cell ``i``; an occupied cell is a wall
    of rate Λ (``q/Λ``, next to nothing). With ``max_range`` (metres) each
    start's beam is cut there and ends in the wall: the recursion is re-run
    on the cut line for every start (slow and plain).
    """
    if max_range is not None:
        out = np.zeros(len(rates))
        for i in range(len(rates)):
            r, w, q = _cut_line(rates[i:], widths[i:], weight[i:], max_range)
            out[i] = weighted_beam_mi(r, w, q, noise_rate)[0] if len(r) else 1.0 / noise_rate
        return out
    a0, a1, b1 = 0.0, 1.0 / noise_rate, 1.0 / noise_rate
    out = np.zeros(len(rates))
    for i in range(len(rates) - 1, -1, -1):
        lam, w, q = float(rates[i]), float(widths[i]), float(weight[i])
        if lam == math.inf:  # a wall (rate Λ): only its own, weighted, 1/Λ
            a0, a1, b1 = 0.0, q / noise_rate, 1.0 / noise_rate
        elif lam * w > 0.0:
            x = lam * w
            p = math.exp(-x)
            g = (1.0 - p - x * p) / x
            logr = math.log(lam / noise_rate)
            a0, a1, b1 = (
                p * a0 + q * (p - 1.0) * logr,
                p * (a1 + w * a0) + q * (p * x * b1 + w * g * (1.0 - logr)),
                p * (b1 + w) + w * g,
            )
        else:
            a0, a1, b1 = a0, a1 + w * a0, b1 + w
        out[i] = a1
    return out


def _cut_line(rates, widths, weight, max_range):
    """The cells of a beam up to ``max_range`` metres (the last one cut short)."""
    out = ([], [], [])
    s = 0.0
    for r, w, q in zip(rates, widths, weight, strict=True):
        part = min(w, max_range - s)
        if part < 0 or (part == 0 and w > 0):
            break
        for lst, v in zip(out, (r, part, q), strict=True):
            lst.append(v)
        s += w
    return out


def weighted_mutual_information_2d(grid, beams, noise_rate, weight, max_range=None):
    """The conditional sweep's surface for per-cell weights ``weight`` ([y, x]), in Python."""
    rate = grid.rate.ravel()
    weight = np.asarray(weight, dtype=float).ravel()
    out = np.zeros(grid.size)
    for idx, widths, wt in _beam_lines_2d(grid, beams):
        out[idx] += wt * weighted_beam_mi(rate[idx], widths, weight[idx], noise_rate, max_range)
    return out.reshape(grid.shape)


def mutual_information_3d_lattice(
    grid, beams, noise_rate, volume_element=True, only=None, max_range=None
):
    """The former 3-D sweep (:func:`rangemi.kernels.lattice.sweep3d`) in Python: lattice
    lines across each direction, every voxel the width-weighted mean of its crossings;
    ``only``: the indices of the directions to sum (default all); ``max_range`` in metres."""
    from rangemi.kernels.lattice import LATTICE_3D
    from rangemi.kernels.lines import LINE_OFFSET
    from rangemi.kernels.raycast import trace3d

    nz, ny, nx = grid.shape
    h = grid.resolution
    vac = np.exp(-grid.rate).ravel()
    out = np.zeros(grid.size)
    dirs, weights = beam_directions(3, beams)
    if only is not None:
        dirs, weights = dirs[list(only)], weights[list(only)]
    centre = np.array([nx, ny, nz]) / 2.0
    far = nx + ny + nz + 3
    steps = int(0.5 * math.sqrt(nx * nx + ny * ny + nz * nz) / LATTICE_3D) + 1
    idx = np.empty(nx + ny + nz + 4, np.int64)
    wid = np.empty(nx + ny + nz + 4)
    for u, wt in zip(dirs, weights, strict=True):
        t = np.eye(3)[np.argmin(np.abs(u))]
        e1 = np.cross(u, t)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        num = np.zeros(grid.size)
        den = np.zeros(grid.size)
        for ia in range(-steps, steps + 1):
            for ib in range(-steps, steps + 1):
                p = (
                    centre
                    + (ia + LINE_OFFSET) * LATTICE_3D * e1
                    + (ib + 2 * LINE_OFFSET) * LATTICE_3D * e2
                    + far * u
                )
                m = trace3d(nz, ny, nx, p[0], p[1], p[2], -u[0], -u[1], -u[2], np.inf, idx, wid)
                if m == 0:
                    continue
                cells = idx[:m][::-1]
                widths = wid[:m][::-1].copy()
                mi = _line_mi_3d(vac[cells], widths * h, volume_element, noise_rate, max_range)
                mi = mi / (h * h) if volume_element else mi  # cell units, as the kernel
                np.add.at(num, cells, widths * mi)
                np.add.at(den, cells, widths)
        seen = den > 0
        out[seen] += wt * (h * h if volume_element else 1.0) * num[seen] / den[seen]
    return out.reshape(grid.shape)


def trace_python_3d(shape, start, direction):
    """Voxels ``(flat index, length)`` crossed by a ray from ``start`` (x, y, z) along
    ``direction``, by direct intersection: the crossings of every grid plane are
    sorted and each piece between two goes to the voxel containing its midpoint."""
    nz, ny, nx = shape
    ts = {0.0}
    for p, d, n in zip(start, direction, (nx, ny, nz), strict=True):
        if d != 0.0:
            ts.update(t for t in ((k - p) / d for k in range(n + 1)) if t >= 0)
    ts = sorted(ts)
    cells = []
    for t0, t1 in itertools.pairwise(ts):
        x, y, z = (p + 0.5 * (t0 + t1) * d for p, d in zip(start, direction, strict=True))
        if 0 <= x < nx and 0 <= y < ny and 0 <= z < nz and t1 > t0:
            cells.append(((int(z) * ny + int(y)) * nx + int(x), t1 - t0))
    return cells


def family_lines_3d(shape, u):
    """The lines of direction ``u`` (x, y, z) of the 3-D sweep, as traced voxels.

    The major axis is that of ``u``'s largest component (ties: z, x, y); the
    lines are parallel to ``u`` through the points of the mid-plane of that
    axis whose other two coordinates are half-integers. Yields ``(cells,
    widths)`` in beam order (from the sensor outward, along ``u``) for every
    line that crosses the grid, and the weight ``|u_major|`` of a crossing
    (the inverse of the lines' total length in any voxel).
    """
    nz, ny, nx = shape
    sizes = (nx, ny, nz)
    a = np.abs(u)
    major = 2 if a[2] >= a[0] and a[2] >= a[1] else (0 if a[0] >= a[1] else 1)
    others = [k for k in range(3) if k != major]
    reach = [0.5 * sizes[major] * a[k] / a[major] + 1 for k in others]
    far = nx + ny + nz + 3
    lines = []
    ranges = [
        range(math.floor(-r), math.ceil(sizes[k] + r) + 1)
        for k, r in zip(others, reach, strict=True)
    ]
    for i, j in itertools.product(*ranges):
        point = np.empty(3)
        point[major] = 0.5 * sizes[major]
        point[others[0]] = i + 0.5
        point[others[1]] = j + 0.5
        cells = trace_python_3d(shape, point + far * np.asarray(u), -np.asarray(u))
        if cells:
            cells = cells[::-1]
            lines.append(([c for c, _ in cells], np.array([w for _, w in cells])))
    return lines, float(a[major])


def mutual_information_3d(
    grid, beams, noise_rate, volume_element=True, max_range=None, only=None, noise=None
):
    """The 3-D sweep in Python (:mod:`rangemi.kernels.lines3d`): for each direction
    the lines of its family, each voxel ``|u_major| Σ w MI`` over its crossings
    (the width-weighted mean; ``max_range`` in metres; ``only``: direction
    indices; ``noise``: Algorithm 2 per line)."""
    h = grid.resolution
    vac = np.exp(-grid.rate).ravel()
    out = np.zeros(grid.size)
    dirs, weights = beam_directions(3, beams)
    if only is not None:
        dirs, weights = dirs[list(only)], weights[list(only)]
    for u, wt in zip(dirs, weights, strict=True):
        lines, weight = family_lines_3d(grid.shape, u)
        for cells, widths in lines:
            mi = _line_mi_3d(vac[cells], widths * h, volume_element, noise_rate, max_range, noise)
            np.add.at(out, cells, wt * weight * widths * mi)
    return out.reshape(grid.shape)


def _line_mi_3d(vacancy, widths, volume_element, noise_rate, max_range, noise=None):
    """The per-beam API along one traced 3-D line (cells in beam order, metres)."""
    return beam_mutual_information(
        vacancy,
        widths,
        dimension=3 if volume_element else 1,
        noise_rate=noise_rate,
        max_range=max_range,
        noise=noise,
    )
