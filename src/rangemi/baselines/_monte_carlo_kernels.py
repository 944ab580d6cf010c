"""Numba kernels of the Monte Carlo expected information gain (plain arrays only).

For one sampled binary map, the scan from a cell reveals the cells its beams
cross up to and including the first occupied one; the entropy it removes is
the sum of the prior binary entropies of the *distinct* revealed cells. Each
chunk of target cells keeps a stamp array (one entry per map cell) to count
a cell once per scan without clearing anything.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import jit, pjit
from ._fsmi_kernels import MIN_WIDTH
from ._trace_kernels import trace_from_cell_2d, trace_from_cell_3d

__all__ = ["reveal", "revealed_entropy_2d", "revealed_entropy_3d"]


@jit
def reveal(idx, w, n, occupied, entropy, stamp, mark):
    """Entropy of the not yet stamped cells of a beam, up to its first occupied cell.

    Cells with crossing length ``w <= MIN_WIDTH`` are corner touches: neither
    revealed nor blocking. Revealed cells get ``stamp[k] = mark``.
    """
    total = 0.0
    for t in range(n):
        if w[t] <= MIN_WIDTH:
            continue
        k = idx[t]
        if stamp[k] != mark:
            stamp[k] = mark
            total += entropy[k]
        if occupied[k]:
            break
    return total


@pjit
def revealed_entropy_2d(ny, nx, dirs, occupied, entropy, targets, chunks, out, out_sq):
    """Add each target's revealed entropy (and its square) for one sampled map.

    ``occupied`` (uint8) and ``entropy`` are flat ``ny * nx``; ``targets``
    flat cell indices; ``out[i] += H``, ``out_sq[i] += H²``.
    """
    count = targets.shape[0]
    cap = nx + ny + 2
    for ch in prange(chunks):
        idx = np.empty(cap, dtype=np.int64)
        w = np.empty(cap)
        stamp = np.zeros(ny * nx, dtype=np.int64)
        for i in range(ch * count // chunks, (ch + 1) * count // chunks):
            c = targets[i]
            mark = i + 1
            total = 0.0
            for b in range(dirs.shape[0]):
                n = trace_from_cell_2d(ny, nx, c, dirs[b, 0], dirs[b, 1], idx, w)
                total += reveal(idx, w, n, occupied, entropy, stamp, mark)
            out[i] += total
            out_sq[i] += total * total


@pjit
def revealed_entropy_3d(nz, ny, nx, dirs, occupied, entropy, targets, chunks, out, out_sq):
    """3-D twin of :func:`revealed_entropy_2d` (flat index ``(z*ny + y)*nx + x``)."""
    count = targets.shape[0]
    cap = nx + ny + nz + 3
    for ch in prange(chunks):
        idx = np.empty(cap, dtype=np.int64)
        w = np.empty(cap)
        stamp = np.zeros(nz * ny * nx, dtype=np.int64)
        for i in range(ch * count // chunks, (ch + 1) * count // chunks):
            c = targets[i]
            mark = i + 1
            total = 0.0
            for b in range(dirs.shape[0]):
                n = trace_from_cell_3d(nz, ny, nx, c, dirs[b, 0], dirs[b, 1], dirs[b, 2], idx, w)
                total += reveal(idx, w, n, occupied, entropy, stamp, mark)
            out[i] += total
            out_sq[i] += total * total
