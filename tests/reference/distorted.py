"""Brute-force MI of a distorted beam: direct convolution, then quadrature.

Independent of the Algorithm 2 kernel (no recursion, no window, no cached
kernel, no closed-form noise constants): for a beam starting at the first
cell,

* ``f_R`` is written down from Theorem 3.2 / Lemma 3.1 — piecewise
  exponential on the cells, a point mass at the wall (beyond the last cell
  or at the first occupied cell);
* ``f_Z(r) = ∫ f_R(ρ) f_N(r − ρ) dρ`` is integrated directly for every
  ``r``: Gauss–Legendre on each cell ∩ ``[r − Δ, r + Δ]`` (split at ``ρ = r``
  where the noise may have a kink), plus the wall's mass times ``f_N``;
* ``h(Z) = −∫ f_Z ln f_Z |r|^(n−1) dr`` by Gauss–Legendre between all the
  points where ``f_Z`` can be non-smooth (cell edges ± Δ, the wall ± Δ,
  the cell edges, and ``r = 0``), ``h(Z|M) = ∫ f_R(ρ) h(N + ρ) dρ`` with
  ``h(N + ρ) = −∫ f_N(u) ln f_N(u) |ρ + u|^(n−1) du``: in powers of ρ, the
  noise integrals again by Gauss–Legendre, plus (2-D) the part of
  ``|ρ + u| − (ρ + u)`` below ``u = −ρ`` for ranges ``ρ < Δ``, integrated
  over ρ.

The volume element is ``|r|^(n−1)``: a reading ``r < 0`` (noise larger than
the range) is a point at distance ``|r|`` behind the sensor, and with a
weight ``>= 0`` the weighted MI is ``∫ w(z) f_Z(z) KL(f_{R|z} ‖ f_R) dz >= 0``.
With ``r^(n−1)`` (signed, only different in 2-D) it can be negative.

Plain numpy: ``rates`` per metre (``inf`` = occupied), ``widths`` metres,
``pdf`` a vectorised density bounded by ``half_width``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.special import roots_legendre


def _gl(n):
    x, w = roots_legendre(n)
    return x, w


def _pieces(rates, widths):
    """Cells up to the first occupied one: (start, width, rate, log mass before)."""
    out = []
    s = 0.0
    log_t = 0.0
    for lam, w in zip(rates, widths, strict=True):
        if lam == math.inf:
            break
        if w > 0:
            out.append((s, w, lam, log_t))
            log_t -= lam * w
            s += w
    return out, s, math.exp(log_t)


def density_z(r, pieces, wall, wall_mass, pdf, delta, nodes=32):
    """``f_Z`` at the points ``r`` (1-D array) by direct convolution."""
    x, wq = _gl(nodes)
    f = np.zeros_like(r)
    for s, w, lam, log_t in pieces:
        if lam == 0.0:
            continue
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
    near = np.abs(r - wall) <= delta
    f[near] += wall_mass * pdf(r[near] - wall)
    return f


def _range_moments(pieces, wall, wall_mass, top, nodes=64):
    """``E[R^k]`` for k = 0..top by Gauss–Legendre on each cell."""
    x, wq = _gl(nodes)
    m = np.zeros(top + 1)
    for s, w, lam, log_t in pieces:
        if lam == 0.0:
            continue
        # a steep exponential: split near the start
        cuts = [0.0, w] if lam * w < 20 else [0.0, *[c / lam for c in (1, 5, 20) if c / lam < w], w]
        for a, b in itertools.pairwise(cuts):
            half = 0.5 * (b - a)
            rho = s + 0.5 * (a + b) + half * x
            f = np.exp(log_t - lam * (rho - s)) * lam
            for k in range(top + 1):
                m[k] += half * np.dot(f * rho**k, wq)
    for k in range(top + 1):
        m[k] += wall_mass * wall**k
    return m


def _noise_info_moments(pdf, delta, top, nodes=200):
    """``J_k = −∫ f_N ln f_N u^k du`` for k = 0..top (split at 0)."""
    x, wq = _gl(nodes)
    J = np.zeros(top + 1)
    for a, b in ((-delta, 0.0), (0.0, delta)):
        half = 0.5 * (b - a)
        u = 0.5 * (a + b) + half * x
        f = pdf(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)
        for k in range(top + 1):
            J[k] -= half * np.dot(phi * u**k, wq)
    return J


def _near_given(pieces, wall, wall_mass, pdf, delta, nodes=64):
    """``E[c(R); R < Δ]`` with ``c(ρ) = 2∫_{−Δ}^{−ρ} f_N(u) ln f_N(u) (ρ + u) du``:
    what ``|ρ + u|`` adds to ``h(N + ρ)`` over ``ρ + u`` (2-D), by Gauss–Legendre."""
    x, wq = _gl(nodes)

    def corr(rho):
        rho = np.atleast_1d(rho)
        a = -delta
        b = -rho
        half = 0.5 * (b - a)
        u = 0.5 * (a + b)[:, None] + half[:, None] * x[None, :]
        f = pdf(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)
        return 2.0 * half * ((phi * (rho[:, None] + u)) @ wq)

    total = 0.0
    for s, w, lam, log_t in pieces:
        if lam == 0.0 or s >= delta:
            continue
        top = min(w, delta - s)
        cuts = [0.0, top]
        if lam * top >= 20:
            cuts = [0.0, *[c / lam for c in (1, 5, 20) if c / lam < top], top]
        for a, b in itertools.pairwise(cuts):
            half = 0.5 * (b - a)
            rho = s + 0.5 * (a + b) + half * x
            f = np.exp(log_t - lam * (rho - s)) * lam
            total += half * np.dot(f * corr(rho), wq)
    if wall < delta:
        total += wall_mass * corr(wall)[0]
    return total


def brute_force_mi(rates, widths, pdf, half_width, dimension, nodes=32, conv_nodes=32, parts=False):
    """``h(Z) − h(Z|M)`` (per unit dθ) of a beam starting at the first cell.

    ``parts=True`` returns ``(h(Z), h(Z|M))`` instead.
    """
    delta = float(half_width)
    pieces, wall, wall_mass = _pieces(rates, widths)
    n1 = dimension - 1
    # breakpoints of f_Z (and r = 0, where |r| has its kink)
    edges = [p[0] for p in pieces] + [wall]
    pts = {0.0}
    for e in edges:
        pts.update((e - delta, e, e + delta))
    pts = np.array(sorted(p for p in pts if -delta <= p <= wall + delta))
    x, wq = _gl(nodes)
    h_z = 0.0
    for a, b in itertools.pairwise(pts):
        if b - a <= 1e-15:
            continue
        # subdivide long intervals so Gauss-Legendre sees smooth, short pieces
        k = max(1, math.ceil((b - a) / (0.5 * delta)))
        grid = np.linspace(a, b, k + 1)
        for lo, hi in itertools.pairwise(grid):
            half = 0.5 * (hi - lo)
            r = 0.5 * (lo + hi) + half * x
            f = density_z(r, pieces, wall, wall_mass, pdf, delta, conv_nodes)
            with np.errstate(divide="ignore", invalid="ignore"):
                phi = np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)
            h_z -= half * np.dot(phi * np.abs(r) ** n1, wq)
    m = _range_moments(pieces, wall, wall_mass, n1)
    J = _noise_info_moments(pdf, delta, n1)
    # h(N + ρ) = Σ_k C(n1, k) ρ^(n1-k) J_k (with (ρ + u)^(n1) for |ρ + u|^(n1)) ...
    h_given = sum(math.comb(n1, k) * m[n1 - k] * J[k] for k in range(n1 + 1))
    if n1 == 1:  # ... and |ρ + u| − (ρ + u) for ρ < Δ
        h_given += _near_given(pieces, wall, wall_mass, pdf, delta)
    if parts:
        return h_z, h_given
    return h_z - h_given


def brute_force_line(rates, widths, pdf, half_width, dimension, *, entropy=False, **kw):
    """MI of a beam starting at every cell of the line (element i: from cell i on).

    ``entropy=True`` also returns ``|h(Z)| + |h(Z|M)|`` per cell: the size of
    the two terms whose difference is the MI (where the MI is ~0, only an
    accuracy relative to them is meaningful).
    """
    rates = list(rates)
    widths = list(widths)
    out = np.empty(len(rates))
    size = np.empty(len(rates))
    for i in range(len(rates)):
        h_z, h_given = brute_force_mi(
            rates[i:], widths[i:], pdf, half_width, dimension, parts=True, **kw
        )
        out[i] = h_z - h_given
        size[i] = abs(h_z) + abs(h_given)
    if entropy:
        return out, size
    return out
