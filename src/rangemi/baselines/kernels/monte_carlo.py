"""Numba kernels of the Monte Carlo expected information gain (plain arrays only).

For one sampled binary map, the scan from a cell reveals the cells its beams
cross up to and including the first occupied one; the entropy it removes is
the sum of the prior binary entropies of the *distinct* revealed cells. The
beams of a target cell are traced once and walked for every sample of the
batch; each chunk of targets keeps a stamp array (one entry per map cell) to
count a cell once per scan without clearing anything.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from ..._numba import jit, pjit
from .fsmi import MIN_WIDTH
from .trace import trace_from_cell_2d, trace_from_cell_3d

__all__ = ["crossed_cells", "reveal", "revealed_entropy_2d", "revealed_entropy_3d", "sample_scans"]


@jit
def crossed_cells(idx, w, n):
    """Drop corner touches (``w <= MIN_WIDTH``) from ``idx[:n]`` in place; new length."""
    m = 0
    for t in range(n):
        if w[t] > MIN_WIDTH:
            idx[m] = idx[t]
            m += 1
    return m


@jit
def reveal(idx, n, occupied, entropy, stamp, mark):
    """Entropy of the not yet stamped cells of ``idx[:n]`` up to the first occupied one.

    Revealed cells get ``stamp[k] = mark``.
    """
    total = 0.0
    for t in range(n):
        k = idx[t]
        if stamp[k] != mark:
            stamp[k] = mark
            total += entropy[k]
        if occupied[k]:
            break
    return total


@jit
def sample_scans(i, idx, lens, occupied, entropy, stamp, mark, out, out_sq):
    """Walk the traced beams ``idx[b, :lens[b]]`` of target ``i`` in every sample."""
    for s in range(occupied.shape[0]):
        mark += 1
        total = 0.0
        for b in range(lens.shape[0]):
            total += reveal(idx[b], lens[b], occupied[s], entropy, stamp, mark)
        out[i] += total
        out_sq[i] += total * total
    return mark


@pjit
def revealed_entropy_2d(ny, nx, dirs, reach, occupied, entropy, targets, chunks, out, out_sq):
    """Add each target's revealed entropy (and its square) over a batch of sampled maps.

    ``occupied`` (uint8, samples x ``ny * nx``) and ``entropy`` (flat) describe
    the samples and the prior; ``targets`` are flat cell indices;
    ``out[i] += Σ_s H_s``, ``out_sq[i] += Σ_s H_s²``. Beams end at the map edge
    or ``reach`` cells from the target's centre (``inf``: unlimited).
    """
    count = targets.shape[0]
    beams = dirs.shape[0]
    cap = nx + ny + 2
    for ch in prange(chunks):
        idx = np.empty((beams, cap), dtype=np.int64)
        w = np.empty(cap)
        lens = np.empty(beams, dtype=np.int64)
        stamp = np.zeros(ny * nx, dtype=np.int64)
        mark = 0
        for i in range(ch * count // chunks, (ch + 1) * count // chunks):
            for b in range(beams):
                n = trace_from_cell_2d(ny, nx, targets[i], dirs[b, 0], dirs[b, 1], reach, idx[b], w)
                lens[b] = crossed_cells(idx[b], w, n)
            mark = sample_scans(i, idx, lens, occupied, entropy, stamp, mark, out, out_sq)


@pjit
def revealed_entropy_3d(nz, ny, nx, dirs, reach, occupied, entropy, targets, chunks, out, out_sq):
    """3-D twin of :func:`revealed_entropy_2d` (flat index ``(z*ny + y)*nx + x``)."""
    count = targets.shape[0]
    beams = dirs.shape[0]
    cap = nx + ny + nz + 3
    for ch in prange(chunks):
        idx = np.empty((beams, cap), dtype=np.int64)
        w = np.empty(cap)
        lens = np.empty(beams, dtype=np.int64)
        stamp = np.zeros(nz * ny * nx, dtype=np.int64)
        mark = 0
        for i in range(ch * count // chunks, (ch + 1) * count // chunks):
            for b in range(beams):
                d = dirs[b]
                n = trace_from_cell_3d(nz, ny, nx, targets[i], d[0], d[1], d[2], reach, idx[b], w)
                lens[b] = crossed_cells(idx[b], w, n)
            mark = sample_scans(i, idx, lens, occupied, entropy, stamp, mark, out, out_sq)
