"""The rays of a point cloud marked in a voxel grid (cell units, no validation).

Voxels are ``[z, y, x]`` flattened C-style, positions continuous cell
coordinates ``(x, y, z)``: voxel ``(iz, iy, ix)`` spans ``[ix, ix + 1) x
[iy, iy + 1) x [iz, iz + 1)``. Each ray is walked exactly with
:func:`rangemi.kernels.raycast.trace3d`.
"""

from __future__ import annotations

import math

import numpy as np

from ..._numba import jit
from ...kernels.raycast import trace3d

__all__ = ["FREE", "OCCUPIED", "UNKNOWN", "mark_rays"]

#: Voxel states written by :func:`mark_rays`.
UNKNOWN, FREE, OCCUPIED = 0, 1, 2

#: Lengths at most this (cells) are touches of a voxel's edge or corner, not crossings.
TOUCH = 1e-9


@jit
def mark_rays(nz, ny, nx, starts, ends, hit, state):
    """Mark the voxels of rays ``starts[i] -> ends[i]`` in ``state`` (flat, int8).

    A voxel a ray runs through (for more than :data:`TOUCH`) becomes
    :data:`FREE` unless marked already; then the voxel holding ``ends[i]``
    becomes :data:`OCCUPIED` where ``hit[i]`` (occupied wins over free, as in
    OctoMap). Ends outside the grid mark nothing.

    Parameters
    ----------
    nz, ny, nx : int
        Grid shape.
    starts, ends : (n, 3) float arrays
        Ray starts (the sensor) and ends, continuous cell coordinates (x, y, z).
    hit : (n,) bool array
        Whether the ray ends in a return (False: cut at the sensor's range).
    state : (nz * ny * nx,) int8 array, in and out
    """
    cap = nx + ny + nz + 3
    idx = np.empty(cap, dtype=np.int64)
    w = np.empty(cap, dtype=np.float64)
    for r in range(starts.shape[0]):
        dx = ends[r, 0] - starts[r, 0]
        dy = ends[r, 1] - starts[r, 1]
        dz = ends[r, 2] - starts[r, 2]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if length == 0.0:
            continue
        n = trace3d(
            nz,
            ny,
            nx,
            starts[r, 0],
            starts[r, 1],
            starts[r, 2],
            dx / length,
            dy / length,
            dz / length,
            length,
            idx,
            w,
        )
        for i in range(n):
            if w[i] > TOUCH and state[idx[i]] == UNKNOWN:
                state[idx[i]] = FREE
    for r in range(starts.shape[0]):
        if not hit[r]:
            continue
        ix = int(math.floor(ends[r, 0]))
        iy = int(math.floor(ends[r, 1]))
        iz = int(math.floor(ends[r, 2]))
        if 0 <= ix < nx and 0 <= iy < ny and 0 <= iz < nz:
            state[(iz * ny + iy) * nx + ix] = OCCUPIED
