"""Brute-force MI of a distorted beam with a maximum range (issue 15), by quadrature.

Independent of the kernels (no recursion, no window, no node grid, no cached
kernel, no closed-form noise constants), written from the model alone; moved
from the prototype study (``scratch/maxrange/reference.py``, Algorithm 2
part). Lengths in metres, rates per metre (``inf`` = occupied), MI in nats
per unit dθ (times metres^(n-1)).

The reading
-----------
A beam from the line's start meets cells ``(rate_i, width_i)``; beyond the last
cell lies an occupied wall (the map edge). The true range ``R`` has the
piecewise exponential density of Theorem 3.2 with a point mass at the first
occupied cell or the map edge. A sensor with maximum range ``c`` reports

* ``end="symbol"`` (what rangemi computes) — the **no-return symbol** when
  ``R >= c``, otherwise the noisy range ``Z = R + N``. The symbol has
  probability ``P = P(R >= c)`` (a wall exactly at ``c`` is beyond range) and
  weight ``c^(n-1)`` (it says "free up to c"); ``P(symbol | R) = 1`` there, so
  it adds ``-P ln P c^(n-1)`` to ``h(Y)`` and nothing to ``h(Y|M)``;
* ``end="wall"`` — ``min(R, c) + N``: the cut acts as an occupied wall (a
  no-return reads as a noisy ``c``), for comparison.

``h(Z) − h(Z|M)`` of the continuous part uses the volume element ``|z|^(n-1)``
(``tests/reference/distorted.py``): ``f^c = (f_R 1_{R<c}) ⋆ f_N`` evaluated by
Gauss–Legendre convolution at every outer quadrature point, ``−∫ f^c ln f^c
|z|^(n-1)`` by Gauss–Legendre between all points where ``f^c`` can be
non-smooth, ``h(Z|M) = E[h(N + R); R < c]`` from the moments of ``R`` below
the cut and the noise's ``−∫ f_N ln f_N u^k du`` (2-D: plus the ``|ρ + u|``
part for ``ρ < Δ``).
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
from scipy.special import roots_legendre

__all__ = ["beam_mi_range", "line_mi_range", "truncate"]


@functools.cache
def _gl(n):
    """Gauss–Legendre nodes and weights on [-1, 1] (cached)."""
    return roots_legendre(n)


def _plogp(f):
    return np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)


def truncate(rates, widths, max_range):
    """Cells of a beam up to ``max_range`` and whether the beam can reach it.

    ``(rates, widths, cut)``: the cell holding ``max_range`` is shortened to end
    there (dropped if nothing is left: a range ending on a cell boundary);
    ``cut`` is False when an occupied cell or the map edge lies before
    ``max_range`` (the beam never reaches it: the range is irrelevant).
    """
    out_r, out_w = [], []
    s = 0.0
    for r, w in zip(rates, widths, strict=True):
        if s >= max_range:
            return out_r, out_w, True
        if r == math.inf:
            return list(rates), list(widths), False
        if s + w > max_range:
            out_r.append(r)
            out_w.append(max_range - s)
            return out_r, out_w, True
        out_r.append(r)
        out_w.append(w)
        s += w
    return list(rates), list(widths), s >= max_range


def _range_law(rates, widths, c):
    """``(pieces, point, point_mass, beyond)`` of ``R`` below the cut ``c``.

    ``pieces`` are ``(start, width, rate, log P(R >= start))`` with ``0 < rate
    < inf`` ending at or before ``c``; ``point`` is where a point mass sits below
    ``c`` (the first occupied cell or the map edge; ``None`` if none), with
    ``point_mass``; ``beyond = P(R >= c)``.
    """
    pieces = []
    s = 0.0
    log_t = 0.0
    for lam, w in zip(rates, widths, strict=True):
        if s >= c:
            return pieces, None, 0.0, math.exp(log_t)
        if lam == math.inf:
            return pieces, s, math.exp(log_t), 0.0
        w_in = min(w, c - s)
        if w_in > 0 and lam > 0:
            pieces.append((s, w_in, lam, log_t))
        log_t -= lam * w_in
        s += w_in
        if w_in < w:
            return pieces, None, 0.0, math.exp(log_t)
    if s < c:  # the map edge lies within range
        return pieces, s, math.exp(log_t), 0.0
    return pieces, None, 0.0, math.exp(log_t)


def _density_z(r, pieces, point, point_mass, pdf, delta, nodes):
    """``f^c`` at the points ``r`` by direct convolution (split at ``ρ = r``)."""
    x, wq = _gl(nodes)
    f = np.zeros_like(r)
    for s, w, lam, log_t in pieces:
        for lo_lim, hi_lim in ((r - delta, r), (r, r + delta)):
            a = np.maximum(s, lo_lim)
            b = np.minimum(s + w, hi_lim)
            ok = b > a
            if not ok.any():
                continue
            a, b, rr = a[ok], b[ok], r[ok]
            half = 0.5 * (b - a)
            rho = 0.5 * (a + b)[:, None] + half[:, None] * x[None, :]
            val = np.exp(log_t - lam * (rho - s)) * lam * pdf(rr[:, None] - rho)
            f[ok] += half * (val @ wq)
    if point is not None and point_mass > 0:
        near = np.abs(r - point) <= delta
        f[near] += point_mass * pdf(r[near] - point)
    return f


def _split(w, lam):
    """Cuts of ``[0, w]`` for an exponential of rate ``lam`` (steep ones near 0)."""
    if lam * w < 20:
        return [0.0, w]
    return [0.0, *[q / lam for q in (1, 5, 20) if q / lam < w], w]


def _range_expectation(pieces, point, point_mass, fun, nodes=64, upto=math.inf):
    """``E[fun(R); R < c, R < upto]`` over the pieces and the point below the cut."""
    x, wq = _gl(nodes)
    total = 0.0
    for s, w, lam, log_t in pieces:
        if s >= upto:
            continue
        top = min(w, upto - s)
        for a, b in itertools.pairwise(_split(top, lam)):
            half = 0.5 * (b - a)
            rho = s + 0.5 * (a + b) + half * x
            f = np.exp(log_t - lam * (rho - s)) * lam
            total += half * np.dot(f * fun(rho), wq)
    if point is not None and point < upto:
        total += point_mass * float(fun(np.array([point]))[0])
    return total


def _noise_info(pdf, delta, top, nodes=200):
    """``J_k = −∫ f_N ln f_N u^k du`` (k = 0..top)."""
    x, wq = _gl(nodes)
    J = np.zeros(top + 1)
    for a, b in ((-delta, 0.0), (0.0, delta)):
        half = 0.5 * (b - a)
        u = 0.5 * (a + b) + half * x
        phi = _plogp(pdf(u))
        for k in range(top + 1):
            J[k] -= half * np.dot(phi * u**k, wq)
    return J


def _abs_correction(pdf, delta, nodes=64):
    """``ρ -> 2∫_{−Δ}^{−ρ} f_N ln f_N (ρ + u) du``: what ``|ρ + u|`` adds to
    ``h(N + ρ)`` over ``ρ + u`` in 2-D (0 for ``ρ >= Δ``)."""
    x, wq = _gl(nodes)

    def corr(rho):
        rho = np.minimum(np.atleast_1d(rho), delta)
        half = 0.5 * (delta - rho)
        u = 0.5 * (-delta - rho)[:, None] + half[:, None] * x[None, :]
        return 2.0 * half * ((_plogp(pdf(u)) * (rho[:, None] + u)) @ wq)

    return corr


def _integrate(fun, pts, delta, nodes):
    """``Σ ∫ fun`` by Gauss–Legendre between sorted breakpoints (long gaps subdivided)."""
    x, wq = _gl(nodes)
    total = 0.0
    for a, b in itertools.pairwise(pts):
        if b - a <= 1e-15:
            continue
        k = max(1, math.ceil((b - a) / (0.5 * delta)))
        for lo, hi in itertools.pairwise(np.linspace(a, b, k + 1)):
            half = 0.5 * (hi - lo)
            total += half * np.dot(fun(0.5 * (lo + hi) + half * x), wq)
    return total


def beam_mi_range(
    rates,
    widths,
    pdf,
    half_width,
    dimension,
    max_range=math.inf,
    end="symbol",
    nodes=32,
    conv_nodes=32,
    parts=False,
):
    """Range-limited MI (nats per dθ) of a beam from the first cell.

    ``rates`` per metre (``inf`` = occupied), ``widths`` and ``half_width`` (Δ)
    in metres, ``pdf`` a vectorised noise density vanishing outside
    ``[−Δ, Δ]``, ``max_range`` in metres (``inf``: none); ``end`` ``"symbol"``
    or ``"wall"`` (module notes). ``parts=True`` returns ``(h_continuous,
    h_given, symbol_term)``.
    """
    if end not in ("symbol", "wall"):
        raise ValueError(f"end must be 'symbol' or 'wall', got {end!r}")
    delta = float(half_width)
    n1 = dimension - 1
    c = float(max_range)
    rates = list(rates)
    widths = list(widths)
    if end == "wall" and c < math.inf:
        r2, w2, was_cut = truncate(rates, widths, c)
        if was_cut:  # the cut becomes an occupied cell: a no-return reads c + N
            rates, widths, c = [*r2, math.inf], [*w2, 1.0], math.inf
    pieces, point, pmass, beyond = _range_law(rates, widths, c)
    edges = [p[0] for p in pieces] + [p[0] + p[1] for p in pieces]
    if point is not None:
        edges.append(point)
    pts = {0.0}
    for e in edges:
        pts.update((e - delta, e, e + delta))
    top = max(edges, default=0.0) + delta
    pts = np.array(sorted(p for p in pts if -delta <= p <= top))

    def ent(r):
        f = _density_z(r, pieces, point, pmass, pdf, delta, conv_nodes)
        return -_plogp(f) * np.abs(r) ** n1

    h_cont = _integrate(ent, pts, delta, nodes) if pts.size > 1 else 0.0
    J = _noise_info(pdf, delta, n1)
    # h(N + ρ) = Σ_k C(n1, k) ρ^(n1−k) J_k, averaged over R < c ...
    h_given = 0.0
    for k in range(n1 + 1):
        h_given += (
            math.comb(n1, k)
            * J[k]
            * _range_expectation(pieces, point, pmass, lambda rho, e=n1 - k: rho**e)
        )
    if n1 == 1:  # ... and |ρ + u| − (ρ + u) for ρ < Δ
        h_given += _range_expectation(pieces, point, pmass, _abs_correction(pdf, delta), upto=delta)
    sym = -beyond * math.log(beyond) * c**n1 if 0.0 < beyond < 1.0 else 0.0
    if parts:
        return h_cont, h_given, sym
    return h_cont - h_given + sym


def line_mi_range(rates, widths, pdf, half_width, dimension, max_range=math.inf, **kw):
    """:func:`beam_mi_range` for a beam starting at every cell (element i: from cell i on)."""
    rates = list(rates)
    widths = list(widths)
    return np.array(
        [
            beam_mi_range(rates[i:], widths[i:], pdf, half_width, dimension, max_range, **kw)
            for i in range(len(rates))
        ]
    )
