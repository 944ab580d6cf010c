"""numba kernels of the planners: the best view of every cell in one pass, and
the range-limited MI of the beams of one pose."""

from __future__ import annotations

import math

import numpy as np

from ..._numba import jit
from ...kernels.raycast import trace2d
from ...kernels.recursion import step2, wall2

__all__ = ["best_over_orientations", "pose_beams"]


@jit
def best_over_orientations(info, best, k_best):
    """Per cell, the largest of ``info[:, y, x]`` and its first index.

    Parameters
    ----------
    info : (K, H, W) float array
    best : (H, W) float array, output
    k_best : (H, W) int64 array, output
    """
    n_k, ny, nx = info.shape
    for y in range(ny):
        for x in range(nx):
            best[y, x] = info[0, y, x]
            k_best[y, x] = 0
    for k in range(1, n_k):
        for y in range(ny):
            for x in range(nx):
                v = info[k, y, x]
                if v > best[y, x]:
                    best[y, x] = v
                    k_best[y, x] = k


@jit
def pose_beams(rate, h, ny, nx, x0, y0, dirs, r_max, lam_max, out):
    """Algorithm 1 (2-D volume element) of each beam from one pose, range ``r_max``.

    ``rate`` is the map's λ per metre, flat (C order), ``h`` the cell side in
    metres; the pose ``(x0, y0)`` is in continuous cell coordinates and
    ``r_max`` (``inf``: to the map's edge) and ``lam_max`` (Λ·h) in cell
    units (:mod:`rangemi.kernels.recursion`). Each beam is traced from the
    pose to ``r_max`` (:func:`trace2d`) and the recursion run back from a
    wall there: the no-return reading of a beam that reaches the range, as
    in ``rangemi.mutual_information(..., max_range=...)``. ``out[b]`` is the
    MI ``a_1`` of beam ``b`` in cell units (times ``dθ h`` for nats·m).
    """
    cap = nx + ny + 4
    idx = np.empty(cap, dtype=np.int64)
    w = np.empty(cap)
    log_max = math.log(lam_max)
    for b in range(dirs.shape[0]):
        n = trace2d(ny, nx, x0, y0, dirs[b, 0], dirs[b, 1], r_max, idx, w)
        a0, a1, b1 = wall2(lam_max)
        for i in range(n - 1, -1, -1):
            lam = min(rate[idx[i]] * h, lam_max)
            logr = 0.0 if (lam == 0.0 or lam == lam_max) else math.log(lam) - log_max
            a0, a1, b1 = step2(a0, a1, b1, lam, w[i], logr)
        out[b] = a1
