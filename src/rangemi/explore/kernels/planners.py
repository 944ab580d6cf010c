"""numba kernel of the planners: the best view of every cell in one pass."""

from __future__ import annotations

from ..._numba import jit

__all__ = ["best_over_orientations"]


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
