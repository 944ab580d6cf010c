"""Numba kernels of the per-beam 1-D sum (Algorithm 1 with n = 1, thesis Remark 3.1).

Built on the 1-D step of Algorithm 1 (:func:`rangemi.kernels.recursion.step1`,
cell units: rates λh clipped to Λh, widths in cells, ``ln(λ/Λ)``), so the
only difference from Algorithm 1 in 2-D is the missing volume element.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import jit, pjit
from ..geometry.raycast import trace2d
from ..kernels.recursion import step1, wall1
from ..kernels.sweep import line_layout_2d
from ._fsmi_kernels import MIN_WIDTH

__all__ = ["line_recursion_1d", "sweep2d_no_volume"]


@jit
def line_recursion_1d(idx, w, n, terms):
    """1-D MI (nats) of the beam through ``idx[:n]``, walked back from the wall.

    ``terms[c] = [λh, ln(λ/Λ)]`` (cell units, λ clipped to Λ); ``w`` in cells.
    """
    a0 = wall1(1.0)
    for t in range(n - 1, -1, -1):
        if w[t] > MIN_WIDTH:
            c = idx[t]
            a0 = step1(a0, terms[c, 0], w[t], terms[c, 1])
    return a0


@pjit
def sweep2d_no_volume(lam, logr, ny, nx, dirs, weights, out, idx_scratch, w_scratch):
    """Add ``Σ_d weights[d] I_d(x)`` (1-D MI of every beam) to ``out`` (2-D).

    The same parallel-line sweep as Algorithm 1 (:func:`rangemi.kernels.sweep.sweep2d`:
    one line per cell and direction, the beam of a cell starting where the
    line enters it), with the n = 1 step. ``idx_scratch``/``w_scratch`` are
    ``(chunks, nx + ny + 4)`` work arrays.
    """
    chunks = idx_scratch.shape[0]
    for d in range(dirs.shape[0]):
        ux = dirs[d, 0]
        uy = dirs[d, 1]
        wt = weights[d]
        count, s_first, spacing, cx, cy, far = line_layout_2d(ny, nx, ux, uy)
        for c in prange(chunks):
            idx = idx_scratch[c]
            wid = w_scratch[c]
            for k in range(c, count, chunks):
                s = s_first + k * spacing
                x0 = cx - s * uy + far * ux
                y0 = cy + s * ux + far * uy
                m = trace2d(ny, nx, x0, y0, -ux, -uy, np.inf, idx, wid)
                a0 = wall1(1.0)
                for i in range(m):
                    j = idx[i]
                    a0 = step1(a0, lam[j], wid[i], logr[j])
                    out[j] += a0 * wt
