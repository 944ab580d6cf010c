"""How much of every cell a scan measures: the ``1 − q_j`` of the conditional bounds.

A scan at ``p`` casts its beams; beam ``θ`` reaches the entry of its ``i``-th
cell with probability ``T_i = Π_{l<i} e^{-λ_l w_l}``. Every beam stands for a
wedge of angle ``dθ``; the part of a cell it sweeps has area ``r dθ w``, ``r``
the distance of the crossing's midpoint (2-D maps: the conditional bounds are
2-D only). The measured share of the cell is the
reach-weighted swept area over the cell's area, summed over beams, at most 1.
All in cell units.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import jit, pjit
from .raycast import trace2d

__all__ = ["cover_scan", "coverage2d", "coverage_scans", "unmeasured_weights"]


@jit
def coverage2d(lam, ny, nx, x0, y0, dirs, dtheta, max_length, measured, visible, idx, wid):
    """Add the share of every cell a 2-D scan from ``(x0, y0)`` measures / can see.

    ``lam`` are rates in cell units (flat ``[y, x]``), ``dirs`` the scan's beam
    directions, ``dtheta`` the angle of each. ``measured`` receives the
    reach-weighted swept area, ``visible`` the swept area of beams that reach
    the cell with non-zero probability (not stopped by a certain wall).
    Beams end ``max_length`` cells from the scan (``inf``: at the map edge).
    Neither is clipped here.
    """
    for b in range(dirs.shape[0]):
        m = trace2d(ny, nx, x0, y0, dirs[b, 0], dirs[b, 1], max_length, idx, wid)
        survival = 1.0
        r = 0.0
        for i in range(m):
            j = idx[i]
            w = wid[i]
            area = (r + 0.5 * w) * dtheta * w
            measured[j] += survival * area
            visible[j] += area
            r += w
            if w > 0.0:  # (an occupied cell touched at a point: inf * 0)
                survival *= np.exp(-lam[j] * w)
            if survival == 0.0:
                break


@jit
def cover_scan(lam, ny, nx, points, dirs, counts, j, dtheta, reach, measured, visible, idx, wid):
    """:func:`coverage2d` of scan ``j``: at ``points[j]`` (cell units) with beams
    ``dirs[j, :counts[j]]`` of angle ``dtheta`` each."""
    coverage2d(
        lam,
        ny,
        nx,
        points[j, 0],
        points[j, 1],
        dirs[j, : counts[j]],
        dtheta,
        reach,
        measured,
        visible,
        idx,
        wid,
    )


@jit
def coverage_scans(lam, ny, nx, points, dirs, counts, dtheta, reach, measured, visible):
    """Each scan's own coverage: :func:`cover_scan` of scan ``j`` into
    ``measured[j]``/``visible[j]`` (``(k, ny * nx)``, zeroed by the caller)."""
    idx = np.empty(nx + ny + 4, np.int64)
    wid = np.empty(nx + ny + 4)
    for j in range(points.shape[0]):
        cover_scan(
            lam, ny, nx, points, dirs, counts, j, dtheta, reach, measured[j], visible[j], idx, wid
        )


@pjit
def unmeasured_weights(lam, ny, nx, points, dirs, counts, dtheta, reach, chunks, q):
    """The two weights of the conditional bounds from ``k`` scans.

    Scan ``j`` stands at ``points[j]`` (cell units) with beams
    ``dirs[j, :counts[j]]`` of angle ``dtheta`` each (:func:`coverage2d`).
    ``q`` (``(2, ny * nx)``) receives ``q[0] = 1`` where no scan can see the
    cell and 0 elsewhere (the union bound on binary visibility: lower bound)
    and ``q[1] = min_j (1 − min(measured_j, 1))`` (upper bound). Scans are
    shared among ``chunks`` workers, each folding its scans into partial
    weights (``min`` is associative), combined at the end.
    """
    n = ny * nx
    k = points.shape[0]
    part = np.empty((chunks, 2, n))
    for c in prange(chunks):
        measured = np.zeros(n)
        visible = np.zeros(n)
        idx = np.empty(nx + ny + 4, np.int64)
        wid = np.empty(nx + ny + 4)
        lo = part[c, 0]
        hi = part[c, 1]
        lo[:] = 1.0
        hi[:] = 1.0
        for j in range(c, k, chunks):
            cover_scan(
                lam, ny, nx, points, dirs, counts, j, dtheta, reach, measured, visible, idx, wid
            )
            for i in range(n):  # branch-free: vectorises
                lo[i] = min(lo[i], 1.0 if visible[i] == 0.0 else 0.0)
                hi[i] = min(hi[i], 1.0 - min(measured[i], 1.0))
                measured[i] = 0.0
                visible[i] = 0.0
    for i in prange(n):
        lo = 1.0
        hi = 1.0
        for c in range(chunks):
            lo = min(lo, part[c, 0, i])
            hi = min(hi, part[c, 1, i])
        q[0, i] = lo
        q[1, i] = hi
