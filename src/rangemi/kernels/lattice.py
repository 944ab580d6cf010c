"""The former 3-D sweep (Algorithm 1): lines on a lattice across each direction.

The engine sweeps 3-D maps on integer line families (:mod:`.sweep3`); this
kernel is kept as the baseline of ``benchmarks/bench_3d.py``.

Lines lie on a square lattice of spacing :data:`LATTICE_3D` < 1/√2 across the
direction ``u`` (so every voxel's inscribed ball, hence the voxel, is
crossed); each is traced backwards with :func:`.raycast.trace3d` and carries
the recursion state of :mod:`.recursion`. Each voxel receives the width-weighted mean
of the values of its crossings, one value per direction. Directions are
shared out between threads, each with its own accumulators, summed at the
end. Inputs are cell-unit arrays; ``out`` receives ``Σ_d weights[d] scale
I_d(x)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._numba import jit, pjit
from .lines import LINE_OFFSET
from .raycast import trace3d
from .reach import STORE_ROWS, reach_segment_1d, reach_segment_3d
from .recursion import step1, step3, wall1, wall3

__all__ = [
    "LATTICE_3D",
    "add_chunks",
    "fold_direction",
    "lattice_3d",
    "lattice_scratch",
    "lattice_start",
    "perpendicular_basis",
    "sweep3d",
]

#: Lattice spacing (cells) of the 3-D lines across a direction.
LATTICE_3D = 0.7


@jit
def perpendicular_basis(u):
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


@jit(inline="always")
def lattice_3d(nz, ny, nx):
    """``(centre, far, steps)`` of the 3-D line lattice: lines start ``far`` beyond
    the centre along the direction, ``|ia|, |ib| <= steps`` lattice steps across."""
    centre = np.array((0.5 * nx, 0.5 * ny, 0.5 * nz))
    far = float(nx + ny + nz + 3)
    half = 0.5 * math.sqrt(float(nx * nx + ny * ny + nz * nz))
    return centre, far, int(half / LATTICE_3D) + 1


@jit(inline="always")
def lattice_start(centre, far, u, e1, e2, ia, ib):
    """Where lattice line ``(ia, ib)`` of direction ``u`` starts (traced along ``-u``):
    ``(x, y, z)`` as scalars (array arithmetic would allocate per line)."""
    a = (ia + LINE_OFFSET) * LATTICE_3D
    b = (ib + 2.0 * LINE_OFFSET) * LATTICE_3D
    return (
        centre[0] + a * e1[0] + b * e2[0] + far * u[0],
        centre[1] + a * e1[1] + b * e2[1] + far * u[1],
        centre[2] + a * e1[2] + b * e2[2] + far * u[2],
    )


@jit(inline="always")
def lattice_scratch(nz, ny, nx):
    """A worker's ``(num, den, idx, wid)``: width-weighted sums and widths per voxel
    (zeroed) and the traversal buffers of one line."""
    size = nz * ny * nx
    room = nx + ny + nz + 4
    return np.zeros(size), np.zeros(size), np.empty(room, dtype=np.int64), np.empty(room)


@jit(inline="always")
def add_chunks(acc, out):
    """``out += Σ_c acc[c]``: the workers' private accumulators, summed in order."""
    for c in range(acc.shape[0]):
        for j in range(out.size):
            out[j] += acc[c, j]


@jit(inline="always")
def fold_direction(acc, num, den, wt):
    """``acc += wt * num / den`` where voxels were crossed, then clear ``num``/``den``:
    each voxel gets the width-weighted mean of its crossings for one direction."""
    for j in range(num.size):
        if den[j] > 0.0:
            acc[j] += wt * num[j] / den[j]
        num[j] = 0.0
        den[j] = 0.0


@jit(inline="always")
def _crossings(lam, logr, idx, wid, m, lam_max, volume, num, den):
    """Algorithm 1 along one traced line, backwards from its far end: each voxel
    ``j`` gets ``num[j] += w MI`` and ``den[j] += w``."""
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


@pjit
def sweep3d(lam, logr, nz, ny, nx, dirs, weights, lam_max, scale, chunks, out, volume, reach):
    """Add ``Σ_d weights[d] scale I_d(x)`` (Algorithm 1) to ``out`` for every voxel.

    ``lam``, ``logr`` are clipped at ``lam_max`` (cell units); ``volume=False``
    drops the volume element; ``reach`` is the sensor's range in cells
    (``inf``: unlimited; :mod:`.reach`). Directions are shared among
    ``chunks`` workers with private accumulators.
    """
    acc = np.zeros((chunks, nz * ny * nx))
    for c in prange(chunks):
        num, den, idx, wid = lattice_scratch(nz, ny, nx)
        store = np.empty((idx.shape[0] if reach < np.inf else 1, STORE_ROWS))
        centre, far, steps = lattice_3d(nz, ny, nx)
        for d in range(c, dirs.shape[0], chunks):
            u = dirs[d].copy()
            e1, e2 = perpendicular_basis(u)
            for ia in range(-steps, steps + 1):
                for ib in range(-steps, steps + 1):
                    px, py, pz = lattice_start(centre, far, u, e1, e2, ia, ib)
                    m = trace3d(nz, ny, nx, px, py, pz, -u[0], -u[1], -u[2], np.inf, idx, wid)
                    if reach < np.inf and volume:
                        reach_segment_3d(
                            lam, logr, idx, wid, m, lam_max, reach, store, num, den, True
                        )
                    elif reach < np.inf:
                        reach_segment_1d(
                            lam,
                            logr,
                            idx,
                            wid,
                            0,
                            m,
                            0,
                            1.0,
                            num,
                            den,
                            lam_max,
                            reach,
                            store,
                            False,
                            True,
                        )
                    else:
                        _crossings(lam, logr, idx, wid, m, lam_max, volume, num, den)
            fold_direction(acc[c], num, den, weights[d] * scale)
    add_chunks(acc, out)
