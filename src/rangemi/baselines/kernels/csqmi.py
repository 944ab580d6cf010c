"""Numba kernels of CSQMI (Charrow et al., ICRA 2015); plain arrays and scalars only.

Events of a beam over cells 1..n: ``e_j`` (first hit in cell j) and ``e_0``
(no hit; its reading lies at the end of the beam). With ``q_i = o_i² + (1-o_i)²``
and ``Q = Π q_i``, the closed form of SPEC §7 is

    I = ln(N(0) Σ_j w_j) + ln(Q Σ_jl P_j P_l N_jl) - 2 ln(Σ_jl P_j w_l N_jl),
    w_j = P(e_j)² Π_{l>j} q_l.

Every ``w_j`` carries the factor ``Q``: with ``w'_j = w_j / Q = P(e_j)² / Π_{l<=j} q_l``
the three ``Q`` cancel and

    I = ln(N(0) Σ_j w'_j) + ln(Σ_jl P_j P_l N_jl) - 2 ln(Σ_jl P_j w'_l N_jl),

where ``w'_j = b_j Π_{l<j} a_l`` with ``a = (1-o)²/q`` and ``b = o²/q`` (both
in [0, 1]; ``w'_0 = Π a_l``). Nothing underflows on long beams, one forward
pass suffices and no occupancy needs clipping (``q >= 1/2``).

Per-cell terms are packed as ``[o, 1 - o, a, b]``.
"""

from __future__ import annotations

import math

from ..._numba import borrowing_jit, jit
from .fsmi import MIN_WIDTH, REACH_CUTOFF

__all__ = ["csqmi_beam_kernel", "csqmi_line", "csqmi_terms"]


@jit
def csqmi_terms(occupancy, out):
    """Fill ``out[c] = [o, 1 - o, (1-o)²/q, o²/q]``, ``q = o² + (1-o)²``."""
    for c in range(occupancy.shape[0]):
        o = occupancy[c]
        f = 1.0 - o
        q = o * o + f * f
        out[c, 0] = o
        out[c, 1] = f
        out[c, 2] = f * f / q
        out[c, 3] = o * o / q


@borrowing_jit
def csqmi_line(idx, w, n, terms, kern, kern_end, trunc, pbuf, wbuf):
    """CSQMI of the cells ``idx[:n]``, equally spaced along the beam.

    ``kern[d]`` is ``N(d s)`` (the Gaussian of variance 2σ² at ``d`` cell
    spacings) and ``kern_end[d] = N((d - 1/2) s)`` pairs a cell ``d`` cells
    before the end of the beam with the no-hit event there. Pairs more than
    ``trunc`` events apart are dropped (``trunc >= n`` is exact, O(n²)).
    ``pbuf``, ``wbuf``: scratch of length >= ``n``. Cells with ``w <= MIN_WIDTH``
    are corner touches and skipped.
    """
    survive = 1.0
    prod_a = 1.0
    sum_w = 0.0
    spp = 0.0
    spw = 0.0
    k0 = kern[0]
    m = 0
    for t in range(n):
        if w[t] <= MIN_WIDTH:
            continue
        c = idx[t]
        p = survive * terms[c, 0]
        wj = prod_a * terms[c, 3]
        pbuf[m] = p
        wbuf[m] = wj
        sum_w += wj
        app = p * p * k0
        apw = p * wj * k0
        lo = m - trunc
        if lo < 0:
            lo = 0
        for i in range(lo, m):
            k = kern[m - i]
            app += 2.0 * p * pbuf[i] * k
            apw += (p * wbuf[i] + pbuf[i] * wj) * k
        spp += app
        spw += apw
        survive *= terms[c, 1]
        prod_a *= terms[c, 2]
        m += 1
        # what falls below REACH_CUTOFF weighs nothing: make it 0 rather than let
        # products run through the (slow) denormal range; stop when both are 0
        if survive < REACH_CUTOFF:
            survive = 0.0
        if prod_a < REACH_CUTOFF:
            prod_a = 0.0
            if survive == 0.0:
                break
    # the no-hit event, at the end of the beam (index m)
    p0 = survive
    w0 = prod_a
    sum_w += w0
    spp += p0 * p0 * k0
    spw += p0 * w0 * k0
    lo = m - trunc
    if lo < 0:
        lo = 0
    for i in range(lo, m):
        k = kern_end[m - i]
        spp += 2.0 * p0 * pbuf[i] * k
        spw += (p0 * wbuf[i] + pbuf[i] * w0) * k
    return math.log(k0 * sum_w) + math.log(spp) - 2.0 * math.log(spw)


@jit
def csqmi_beam_kernel(terms, centres, end, sigma, trunc):
    """CSQMI of one beam: cell centres ``centres`` (metres), beam end ``end``.

    General positions: the Gaussian ``N(μ_l - μ_j)`` (variance 2σ²) is
    evaluated for every pair with ``|l - j| <= trunc``; the no-hit event is
    event ``n`` at position ``end``. O(n²) exact, O(n·trunc) truncated.
    """
    n = terms.shape[0]
    mu = centres.copy()
    p = terms[:, 0].copy()
    wp = terms[:, 3].copy()
    survive = 1.0
    prod_a = 1.0
    for j in range(n):
        p[j] *= survive
        wp[j] *= prod_a
        survive *= terms[j, 1]
        prod_a *= terms[j, 2]
    norm = 1.0 / math.sqrt(4.0 * math.pi * sigma * sigma)
    inv = 1.0 / (4.0 * sigma * sigma)
    sum_w = prod_a
    spp = 0.0
    spw = 0.0
    for j in range(n + 1):
        pj = survive if j == n else p[j]
        wj = prod_a if j == n else wp[j]
        muj = end if j == n else mu[j]
        if j < n:
            sum_w += wj
        spp += pj * pj * norm
        spw += pj * wj * norm
        for i in range(max(0, j - trunc), j):
            d = muj - mu[i]
            k = norm * math.exp(-d * d * inv)
            spp += 2.0 * pj * p[i] * k
            spw += (pj * wp[i] + p[i] * wj) * k
    return math.log(norm * sum_w) + math.log(spp) - 2.0 * math.log(spw)
