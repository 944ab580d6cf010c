"""Monte Carlo expected entropy reduction of a scan (SPEC §7), the arbiter of shape.

Binary maps are sampled from the per-cell occupancy probabilities; from the
centre of every cell, rays are cast until they hit an occupied cell of the
sample (included) or leave the map; the scan's gain is the summed binary
entropy of the distinct cells it reveals. Averaged over samples. Written
independently of the package's kernels (own ray walk) so it can judge them.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def _walk(nx, ny, nz, x, y, z, dx, dy, dz, occupied, cell_h, stamp, mark, known, reveal, reach):
    """Entropy of the not-yet-counted cells revealed by one ray (3-D walk; nz = 1 in 2-D).

    With ``reveal`` the ray only marks the cells it reveals in ``known``. The ray
    stops ``reach`` cells from its start (the cell it stops in is revealed).
    """
    ix, iy, iz = int(math.floor(x)), int(math.floor(y)), int(math.floor(z))
    sx, sy, sz = (1 if dx > 0 else -1), (1 if dy > 0 else -1), (1 if dz > 0 else -1)
    inf = np.inf
    tdx = abs(1.0 / dx) if dx != 0 else inf
    tdy = abs(1.0 / dy) if dy != 0 else inf
    tdz = abs(1.0 / dz) if dz != 0 else inf
    tx = ((ix + (dx > 0)) - x) / dx if dx != 0 else inf
    ty = ((iy + (dy > 0)) - y) / dy if dy != 0 else inf
    tz = ((iz + (dz > 0)) - z) / dz if dz != 0 else inf
    gain = 0.0
    while True:
        flat = (iz * ny + iy) * nx + ix
        if reveal:
            known[flat] = True
        elif stamp[flat] != mark:
            stamp[flat] = mark
            if not known[flat]:
                gain += cell_h[flat]
        if occupied[flat] or min(tx, ty, tz) >= reach:
            return gain
        if tx <= ty and tx <= tz:
            ix += sx
            tx += tdx
            if ix < 0 or ix >= nx:
                return gain
        elif ty <= tz:
            iy += sy
            ty += tdy
            if iy < 0 or iy >= ny:
                return gain
        else:
            iz += sz
            tz += tdz
            if iz < 0 or iz >= nz:
                return gain


@numba.njit(cache=True)
def _scan_gains(nx, ny, nz, dirs, occupied, cell_h, stamp, counter, gains, known, reach):
    for flat in range(occupied.size):
        ix = flat % nx
        iy = (flat // nx) % ny
        iz = flat // (nx * ny)
        counter += 1
        g = 0.0
        for r in range(dirs.shape[0]):
            g += _walk(
                nx,
                ny,
                nz,
                ix + 0.5,
                iy + 0.5,
                iz + 0.5,
                dirs[r, 0],
                dirs[r, 1],
                dirs[r, 2],
                occupied,
                cell_h,
                stamp,
                counter,
                known,
                False,
                reach,
            )
        gains[flat] += g
    return counter


@numba.njit(cache=True)
def _reveal(nx, ny, nz, points, dirs, occupied, cell_h, stamp, known, reach):
    """Mark in ``known`` every cell the scans at ``points`` reveal in this sample."""
    for s in range(points.shape[0]):
        for r in range(dirs.shape[0]):
            _walk(
                nx,
                ny,
                nz,
                points[s, 0],
                points[s, 1],
                points[s, 2],
                dirs[r, 0],
                dirs[r, 1],
                dirs[r, 2],
                occupied,
                cell_h,
                stamp,
                0,
                known,
                True,
                reach,
            )


def expected_entropy_reduction(
    occupancy, directions, samples, seed, given=(), given_directions=None, reach=math.inf
):
    """Monte Carlo gain (nats) of a scan along ``directions`` from every cell centre.

    ``occupancy`` is the per-cell probability array ([y, x] or [z, y, x]);
    ``directions`` unit vectors in (x, y[, z]) order. With ``given`` (scan
    positions in continuous cell coordinates, (x, y[, z])), what those scans
    reveal in each sample counts as known: the conditional gain. ``reach`` is
    the sensor's range in cells (every scan's).
    """
    occ = np.asarray(occupancy, dtype=np.float64)
    nx, ny, nz = (*occ.shape[::-1], 1, 1)[:3]
    flat_occ = occ.ravel()  # C order: x fastest
    with np.errstate(divide="ignore", invalid="ignore"):
        hb = -(flat_occ * np.log(flat_occ) + (1 - flat_occ) * np.log1p(-flat_occ))
    hb = np.nan_to_num(hb)
    rng = np.random.default_rng(seed)
    gains = np.zeros(occ.size)
    stamp = np.zeros(occ.size, np.int64)
    counter = 0
    dirs = np.zeros((len(directions), 3))
    dirs[:, : occ.ndim] = directions
    pts = np.zeros((len(given), 3))
    if len(given):
        pts[:, : occ.ndim] = given
    gdirs = np.zeros((len(dirs) if given_directions is None else len(given_directions), 3))
    gdirs[:, : occ.ndim] = directions if given_directions is None else given_directions
    for _ in range(samples):
        sample = rng.random(occ.size) < flat_occ
        known = np.zeros(occ.size, np.bool_)
        if len(given):
            _reveal(nx, ny, nz, pts, gdirs, sample, hb, stamp, known, float(reach))
        counter = _scan_gains(
            nx, ny, nz, dirs, sample, hb, stamp, counter, gains, known, float(reach)
        )
    return (gains / samples).reshape(occ.shape)
