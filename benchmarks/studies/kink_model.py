"""Study (session 5): why the 4σ Gaussian defeats the node grid, and what per-cut
corrections can and cannot do.

Run:  python benchmarks/studies/kink_model.py   (~1 min)

A slow Python model of what the Algorithm 2 kernel computes for one beam: the
plain node sum (the kernel's grid, nodes at ``z = W + dr/2 - m dr``, the wall's
own part exact) of ``h(Z)`` and ``E[Z^k]`` with *exact* ``f_Z`` at the nodes
(:func:`tests.reference.distorted.density_z`), against the brute force. Then
the Euler–Maclaurin correction of every cut ``c = b ± Δ`` (``b`` a cell
boundary): with the truncated Gaussian's tail taken as ``ĝ(Δ) e^{∓α v}``
(``α = Δ/σ²``), the part of ``f_Z`` that switches on at ``c`` is a sum of
exponentials ``D(s) = Σ a e^{-μ s}`` (``s = z − c >= 0``), whose node sum minus
integral is known in closed form (:func:`err_j`). Printed, per cell of a few
random lines at σ = 4 cells (σ/4 steps, 2-D), error / largest MI of the line:

* ``ns``: the plain node sum (the kernel without its grid moves, ~10x worse);
* ``M``: the moments ``E[Z^k]`` after the corrections (linear in ``f``: exact
  up to the tail's curvature, ~1e-8);
* ``lin``: ``h(Z)`` with the corrections linearised in ``φ' = 1 + ln f``
  (but not at the support's first cut, where ``ln f`` is ``-∞`` below);
* ``lead``: ``lin`` plus the first 12 steps of the support integrated exactly
  (smooth cut-off), where the cuts are not small perturbations of ``f``.

Finding: the moments are fixed (100-500x), the entropy is not: wherever
``f_Z`` is small against the jumps (the leading and trailing tails of the
support, behind nearly opaque cells) a cut changes ``ln f`` by O(1) and no
expansion in it converges; even 12 exact steps at the start leave 3-5e-4.
Hence the default truncation of 6σ (jumps of e^-18), docs/noise.md.
"""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(_ROOT / "src"))
sys.path.insert(0, str(_ROOT))
sys.path.insert(0, str(_ROOT / "benchmarks"))

import numpy as np  # noqa: E402
from scipy.integrate import simpson  # noqa: E402
from scipy.special import bernoulli, roots_legendre  # noqa: E402
from tests.reference.distorted import (  # noqa: E402
    _pieces,
    _range_moments,
    brute_force_mi,
    density_z,
)

from accuracy_noise import random_line  # noqa: E402
from rangemi.mi.noise import GaussianNoise  # noqa: E402

_BN = bernoulli(40)


def phi(f):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)


def _bpoly(n, t):
    return sum(math.comb(n, k) * _BN[k] * t ** (n - k) for k in range(n + 1))


def err_j(mu, theta, h, j):
    """``h Σ_{m>=0} ((θ+m)h)^j e^{-μ(θ+m)h} − j!/μ^{j+1}`` for ``j <= 3``
    (analytic in ``μ``, also for ``μ < 0``): a Bernoulli series below
    ``|μh| = 2``, the closed form of ``(−∂_x)^j [e^{-xθ}/(1 − e^{-x}) − 1/x]``
    above."""
    x = mu * h
    if abs(x) < 2.0:
        s = sum(
            (-1) ** j
            * _bpoly(n, 1.0 - theta)
            * math.factorial(n - 1)
            / (math.factorial(n - 1 - j) * math.factorial(n))
            * x ** (n - 1 - j)
            for n in range(j + 1, 40)
        )
        return s * h ** (j + 1)
    e = math.exp(-x * theta)
    u = 1.0 / -math.expm1(-x)  # u' = -u(u - 1)
    t = theta
    big_h = t * u * (t + u - 1) + u * (u - 1) * (t + 2 * u - 1)  # g'' = e H(u)
    dh = t * (t + 2 * u - 1) + (2 * u - 1) * (t + 2 * u - 1) + 2 * u * (u - 1)
    closed = (
        e * u - 1 / x,
        e * u * (t + u - 1) - 1 / x**2,
        e * big_h - 2 / x**3,
        e * (t * big_h + u * (u - 1) * dh) - 6 / x**4,
    )
    return closed[j] * h ** (j + 1)


def nodes(wall, delta, dr):
    m = math.ceil((wall + 2 * delta) / dr) + 2
    z = wall + 0.5 * dr - dr * np.arange(-m, m)
    return z[(z > -delta - dr) & (z < wall + delta + dr)]


def node_model(rates, widths, noise, dim, dr, correct=None):
    """MI (per dθ) by the node sum; ``correct(z, f, k) -> (dA_k, dM_k)``."""
    delta = noise.half_width
    pieces, wall, mass = _pieces(rates, widths)
    z = nodes(wall, delta, dr)
    f = density_z(z, pieces, wall, mass, noise.pdf, delta, nodes=48)
    fw = mass * noise.pdf(z - wall)
    zz = np.linspace(-delta, delta, 4001)
    A, M = np.zeros(3), np.zeros(3)
    for k in range(3):
        A[k] = -dr * np.sum(phi(f) * z**k)
        M[k] = dr * np.sum(f * z**k)
        # the wall's own part is exact in the kernel
        A[k] += -simpson(phi(mass * noise.pdf(zz)) * (zz + wall) ** k, x=zz)
        A[k] += dr * np.sum(phi(fw) * z**k)
        M[k] += simpson(mass * noise.pdf(zz) * (zz + wall) ** k, x=zz) - dr * np.sum(fw * z**k)
        if correct is not None:
            dA, dM = correct(z, f, k)
            A[k] += dA
            M[k] += dM
    ei = noise.entropy
    if dim == 1:
        return A[0] - ei * M[0], M
    if dim == 2:
        return A[1] - ei * M[1], M
    return A[2] - ei * (M[2] - noise.variance * M[0]) - noise.second_moment_information * M[0], M


def cuts(rates, widths, noise):
    """Every cut of ``f_Z``: ``(c, [(a, μ), ...], first)``, ``D(s) = Σ a e^{-μ s}``."""
    delta = noise.half_width
    al = delta / noise.sigma**2
    gd = float(noise.pdf(delta))
    pieces, wall, mass = _pieces(rates, widths)
    bounds = [(p[0], p[2], math.exp(p[3])) for p in pieces] + [(wall, 0.0, mass)]
    out, prev, started = [], 0.0, False
    for b, lam_a, surv in bounds:
        lam_p, prev = prev, lam_a
        first = not started and lam_a > 0
        started = started or lam_a > 0
        if lam_a == lam_p:
            continue
        lo, hi = [], []
        for sg, lam in ((1.0, lam_a), (-1.0, lam_p)):
            if lam > 0.0:
                co = gd * surv * sg * lam / (al + lam)  # c = b − Δ: the upper cut
                lo += [(co, -al), (-co, lam)]
                co = -gd * surv * sg * lam / (al - lam)  # c = b + Δ: the lower cut
                hi += [(co, lam), (-co, al)]
        out += [(b - delta, lo, first), (b + delta, hi, False)]
    return out


def cut_correction(cut, z, noise, rates, widths, dr, k):
    """``(dA_k, dM_k)`` of one cut, linearised in ``φ' = 1 + ln f``."""
    c, terms, _ = cut
    pieces, wall, mass = _pieces(rates, widths)
    m = math.floor((z[0] - c) / dr)
    theta = (z[0] - m * dr - c) / dr
    theta = theta + 1.0 if theta <= 0 else theta
    eps = 1e-4 * dr
    g = density_z(
        np.array([c - 1e-9, c - eps, c - 2 * eps]), pieces, wall, mass, noise.pdf,
        noise.half_width, nodes=48,
    )  # fmt: skip
    pk = [math.comb(k, j) * c ** (k - j) for j in range(k + 1)]
    dA = dM = 0.0
    for a, mu in terms:
        errs = [err_j(mu, theta, dr, j) for j in range(k + 2)]
        dM -= a * sum(pk[j] * errs[j] for j in range(k + 1))
        if np.all(g > 0):
            lg = math.log(g[0])
            dlg = (3 * lg - 4 * math.log(g[1]) + math.log(g[2])) / (2 * eps)
            psi = [-(1 + lg) * pk[j] for j in range(k + 1)] + [0.0]
            for j in range(k + 1):
                psi[j + 1] -= dlg * pk[j]
            dA -= a * sum(psi[j] * errs[j] for j in range(k + 2))
    return dA, dM


def _step(t):
    t = np.clip(t, 0.0, 1.0)
    with np.errstate(divide="ignore", over="ignore"):
        a = np.where(t > 0, np.exp(-1.0 / np.where(t > 0, t, 1.0)), 0.0)
        b = np.where(t < 1, np.exp(-1.0 / np.where(t < 1, 1.0 - t, 1.0)), 0.0)
    return a / (a + b)


def make_correction(noise, rates, widths, dr, lead_steps=0):
    """All cuts but the support's first, linearised; with ``lead_steps`` the
    first ``lead_steps`` steps of the support exactly (the cuts there faded)."""
    pieces, wall, mass = _pieces(rates, widths)
    delta = noise.half_width
    all_cuts = cuts(rates, widths, noise)
    lo = min((c for c, _, first in all_cuts if first), default=wall - delta)
    a1, a2 = lo + dr, lo + lead_steps * dr

    def chi(z):
        if lead_steps == 0:
            return np.zeros_like(np.asarray(z, float))
        return 1.0 - _step((np.asarray(z, float) - a1) / (a2 - a1))

    if lead_steps:
        x, wq = roots_legendre(32)
        pts = sorted({lo, a1, a2, *[c for c, _, _ in all_cuts if lo < c < a2]})
        zq, wz = [], []
        for a, b in itertools.pairwise(pts):
            for q in range(4):
                aa, bb = a + (b - a) * q / 4, a + (b - a) * (q + 1) / 4
                zq.append(0.5 * (aa + bb) + 0.5 * (bb - aa) * x)
                wz.append(0.5 * (bb - aa) * wq)
        zq, wz = np.concatenate(zq), np.concatenate(wz)
        fq = density_z(zq, pieces, wall, mass, noise.pdf, delta, nodes=48)

    def correct(z, f, k):
        dA = dM = 0.0
        for cut in all_cuts:
            fade = 1.0 - float(chi(cut[0]))
            if fade == 0.0:
                continue  # (the support's first cut corrects M only: ln f = -inf below)
            a, m = cut_correction(cut, z, noise, rates, widths, dr, k)
            dA += fade * a
            dM += fade * m
        if lead_steps:
            cz, cq = chi(z), chi(zq)
            dA += -np.sum(wz * phi(fq) * zq**k * cq) + dr * np.sum(phi(f) * z**k * cz)
            dM += np.sum(wz * fq * zq**k * cq) - dr * np.sum(f * z**k * cz)
        return dA, dM

    return correct


def main():
    sigma, dim = 4.0, 2
    noise = GaussianNoise(sigma, truncate=4.0)
    dr = sigma / 4
    print(f"4σ Gaussian, σ = {sigma:g} cells, step σ/4, {dim}-D; error / largest MI of the line")
    print(f"{'line':>4s} {'cell':>4s} {'ns':>9s} {'M':>9s} {'lin':>9s} {'lead':>9s}")
    for seed in range(2):
        rates, widths = random_line(1000 + seed, "steep")
        refs = [
            brute_force_mi(rates[i:], widths[i:], noise.pdf, noise.half_width, dim)
            for i in range(7)
        ]
        top = max(abs(r) for r in refs)
        for i in range(7):
            r, w = rates[i:], widths[i:]
            pieces, wall, mass = _pieces(r, w)
            m = _range_moments(pieces, wall, mass, 2)
            exact_m = np.array([m[0], m[1], m[2] + noise.variance * m[0]])
            ns, _ = node_model(r, w, noise, dim, dr)
            lin, mom = node_model(r, w, noise, dim, dr, make_correction(noise, r, w, dr))
            lead, _ = node_model(r, w, noise, dim, dr, make_correction(noise, r, w, dr, 12))
            m_err = np.max(np.abs(mom - exact_m) / np.maximum(1.0, np.abs(exact_m)))
            print(
                f"{seed:4d} {i:4d} {(ns - refs[i]) / top:9.1e} {m_err:9.1e} "
                f"{(lin - refs[i]) / top:9.1e} {(lead - refs[i]) / top:9.1e}",
                flush=True,
            )


if __name__ == "__main__":
    main()
