"""How much of every cell a scan measures: the ``1 − q_j`` of the conditional bounds.

A scan at ``p`` casts its beams; beam ``θ`` reaches the entry of its ``i``-th
cell with probability ``T_i = Π_{l<i} e^{-λ_l w_l}``. Every beam stands for a
wedge of angle ``dθ`` (2-D) or solid angle ``dΩ`` (3-D); the part of a cell
it sweeps has area ``r dθ w`` (2-D) or volume ``r² dΩ w`` (3-D), ``r`` the
distance of the crossing's midpoint. The measured share of the cell is the
reach-weighted swept area over the cell's area, summed over beams, at most 1.
All in cell units.
"""

from __future__ import annotations

import numpy as np

from .._numba import jit
from ..geometry.raycast import trace2d, trace3d

__all__ = ["combine_scans", "coverage2d", "coverage3d"]


@jit
def coverage2d(lam, ny, nx, x0, y0, dirs, dtheta, measured, visible, idx, wid):
    """Add the share of every cell a 2-D scan from ``(x0, y0)`` measures / can see.

    ``lam`` are rates in cell units (flat ``[y, x]``), ``dirs`` the scan's beam
    directions, ``dtheta`` the angle of each. ``measured`` receives the
    reach-weighted swept area, ``visible`` the swept area of beams that reach
    the cell with non-zero probability (not stopped by a certain wall).
    Neither is clipped here.
    """
    for b in range(dirs.shape[0]):
        m = trace2d(ny, nx, x0, y0, dirs[b, 0], dirs[b, 1], np.inf, idx, wid)
        reach = 1.0
        r = 0.0
        for i in range(m):
            j = idx[i]
            w = wid[i]
            area = (r + 0.5 * w) * dtheta * w
            measured[j] += reach * area
            visible[j] += area
            r += w
            if w > 0.0:  # (an occupied cell touched at a point: inf * 0)
                reach *= np.exp(-lam[j] * w)
            if reach == 0.0:
                break


@jit
def coverage3d(lam, nz, ny, nx, x0, y0, z0, dirs, domega, out, idx, wid):
    """Add the share of every voxel measured by a 3-D scan from ``(x0, y0, z0)``."""
    for b in range(dirs.shape[0]):
        m = trace3d(nz, ny, nx, x0, y0, z0, dirs[b, 0], dirs[b, 1], dirs[b, 2], np.inf, idx, wid)
        reach = 1.0
        r = 0.0
        for i in range(m):
            j = idx[i]
            w = wid[i]
            rm = r + 0.5 * w
            out[j] += reach * rm * rm * domega * w
            r += w
            if w > 0.0:  # (an occupied cell touched at a point: inf * 0)
                reach *= np.exp(-lam[j] * w)
            if reach == 0.0:
                break


@jit
def combine_scans(measured, visible, q):
    """The two weights of the conditional bounds from ``k`` scans' coverage.

    ``measured``/``visible`` are ``(k, n)`` as written by :func:`coverage2d`;
    ``q`` (``(2, n)``) receives ``q[0] = 1`` where no scan can see the cell and
    0 elsewhere (the union bound on binary visibility, lower bound) and
    ``q[1] = min_j (1 − min(measured_j, 1))`` (upper bound). One pass, no
    temporaries.
    """
    k, n = measured.shape
    for c in range(n):
        lo = 1.0
        hi = 1.0
        for j in range(k):
            if visible[j, c] != 0.0:
                lo = 0.0
            m = measured[j, c]
            v = 1.0 - (m if m < 1.0 else 1.0)
            if v < hi:
                hi = v
        q[0, c] = lo
        q[1, c] = hi
