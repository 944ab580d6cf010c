"""Numba kernels of FSMI (Zhang et al., Theorem 1); plain arrays and scalars only.

Per-cell terms are packed in one ``(cells, 4)`` array so that a beam visit
reads one cache line: ``[o, 1 - o, f(δ_emp, r), f(δ_occ, r)]`` with ``o`` the
cell's occupancy probability and ``f`` the KL divergence of :func:`kl_update`.
"""

from __future__ import annotations

import math

from ..._numba import borrowing_jit, jit

__all__ = [
    "fsmi_beam_kernel",
    "fsmi_line_gauss",
    "fsmi_line_noiseless",
    "fsmi_terms",
    "gauss_cell_mass",
    "kl_update",
]

#: Crossing lengths at or below this (cell units) are corner touches, not crossings.
MIN_WIDTH = 1e-9
#: The whole-map kernels stop a beam once the probability of reaching further
#: (and, for CSQMI, the ratio product of its weights) is below this: what is
#: left changes the result by less than this relative amount, and the products
#: of such numbers would otherwise fall into the denormal range, where
#: floating-point arithmetic runs ~100x slower.
REACH_CUTOFF = 1e-150


@jit
def kl_update(o, delta):
    """``f(δ, r)``: KL divergence from a cell's prior (occupancy ``o``) to its
    posterior after an inverse-sensor-model update with odds ratio ``δ``.

    Written in ``o`` rather than the odds ``r = o / (1 - o)`` so that ``o = 0``
    and ``o = 1`` are exact (both give 0) and no clipping is needed:
    ``f = δ o ln δ / d − ln d`` with ``d = 1 − o + δ o`` (the posterior's
    normaliser), ``d`` summed from ``1 − o`` so that ``o`` near 1 keeps its
    digits, and ``ln d = log1p(o (δ − 1))`` when ``d`` is near 1.
    """
    s = o * (delta - 1.0)
    d = (1.0 - o) + o * delta
    log_d = math.log1p(s) if abs(s) < 0.5 else math.log(d)
    return math.log(delta) * o * delta / d - log_d


@jit
def fsmi_terms(occupancy, delta_occ, delta_emp, out):
    """Fill ``out[c] = [o, 1 - o, f(δ_emp, r), f(δ_occ, r)]`` for every cell."""
    for c in range(occupancy.shape[0]):
        o = occupancy[c]
        out[c, 0] = o
        out[c, 1] = 1.0 - o
        out[c, 2] = kl_update(o, delta_emp)
        out[c, 3] = kl_update(o, delta_occ)


@borrowing_jit
def fsmi_line_noiseless(idx, w, n, terms):
    """Noiseless FSMI ``Σ_j P(e_j) C_j`` of the cells ``idx[:n]`` (O(n)).

    Cells with crossing length ``w <= MIN_WIDTH`` are skipped. The loop stops
    once the beam is (all but) certainly blocked (``REACH_CUTOFF``).
    """
    survive = 1.0
    f_empty = 0.0
    total = 0.0
    for t in range(n):
        if w[t] <= MIN_WIDTH:
            continue
        c = idx[t]
        total += survive * terms[c, 0] * (f_empty + terms[c, 3])
        f_empty += terms[c, 2]
        survive *= terms[c, 1]
        if survive < REACH_CUTOFF:
            break
    return total


@borrowing_jit
def fsmi_line_gauss(idx, w, n, terms, g, trunc, pbuf, cbuf):
    """FSMI with Gaussian range noise on equally spaced cells (O(n·trunc)).

    ``g[d]`` is the mass of the reading's Gaussian, centred on a cell, that
    falls ``d`` cells away (symmetric in ``d``); pairs with ``|k - j| > trunc``
    are dropped. ``pbuf`` and ``cbuf`` are scratch of length >= ``n``. Once the
    probability of reaching further is below ``REACH_CUTOFF`` it is taken as 0
    and the beam stops ``trunc`` cells later (the last cells a reading can
    fall in).
    One pass: a pair (j, k) is added when the later of the two is reached.
    """
    survive = 1.0
    f_empty = 0.0
    total = 0.0
    m = 0
    left = -1  # cells still to visit once nothing more can be hit
    for t in range(n):
        if w[t] <= MIN_WIDTH:
            continue
        c = idx[t]
        p = survive * terms[c, 0]
        cost = f_empty + terms[c, 3]
        pbuf[m] = p
        cbuf[m] = cost
        acc = p * cost * g[0]
        lo = m - trunc
        if lo < 0:
            lo = 0
        for i in range(lo, m):
            acc += (p * cbuf[i] + pbuf[i] * cost) * g[m - i]
        total += acc
        f_empty += terms[c, 2]
        survive *= terms[c, 1]
        m += 1
        if left < 0:
            if survive < REACH_CUTOFF:
                # no hit beyond here; readings of earlier hits still land up to
                # trunc cells further, so go on that far with P = 0
                survive = 0.0
                left = trunc
                if left == 0:
                    break
        else:
            left -= 1
            if left == 0:
                break
    return total


@jit
def gauss_cell_mass(lo, hi, mu, sigma):
    """Mass of ``N(mu, sigma²)`` over ``[lo, hi]``."""
    s = sigma * math.sqrt(2.0)
    a = (lo - mu) / s
    b = (hi - mu) / s
    if a > 0.0:  # both in the upper tail: difference of erfc keeps precision
        return 0.5 * (math.erfc(a) - math.erfc(b))
    if b < 0.0:
        return 0.5 * (math.erfc(-b) - math.erfc(-a))
    return 0.5 * (math.erf(b) - math.erf(a))


@jit
def fsmi_beam_kernel(terms, edges, sigma, trunc):
    """FSMI of one beam with cell edges ``edges`` (metres, length n + 1).

    ``sigma == 0`` is the noiseless O(n) form; otherwise ``G_kj`` is the mass
    of ``N(μ_j, σ²)`` (μ_j the centre of cell j) over cell k, exact in
    ``erf``, for ``|k - j| <= trunc``.
    """
    n = terms.shape[0]
    survive = 1.0
    f_empty = 0.0
    total = 0.0
    if sigma == 0.0:
        for j in range(n):
            total += survive * terms[j, 0] * (f_empty + terms[j, 3])
            f_empty += terms[j, 2]
            survive *= terms[j, 1]
        return total
    cost = terms[:, 3].copy()
    for k in range(n):
        cost[k] += f_empty
        f_empty += terms[k, 2]
    for j in range(n):
        p = survive * terms[j, 0]
        survive *= terms[j, 1]
        if p == 0.0:
            continue
        mu = 0.5 * (edges[j] + edges[j + 1])
        acc = 0.0
        for k in range(max(0, j - trunc), min(n, j + trunc + 1)):
            acc += cost[k] * gauss_cell_mass(edges[k], edges[k + 1], mu, sigma)
        total += p * acc
    return total
