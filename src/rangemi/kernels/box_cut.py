"""Uniform (box) noise with a maximum range: the window at the cut (:mod:`.distorted_range`).

Only arrays and scalars, lengths in the tables' unit, like :mod:`.box`.

What is computed
----------------
For a beam cut at ``c`` inside cell ``j`` (``e = s_{j+1} − c`` of that cell
beyond the cut), split the range density seen through the box of half-width
``Δ`` (``f_N = 1/2Δ``) into the part in range ``g``, the rest of the cut cell
``b`` and what lies beyond it ``h``: ``f = g + b + h`` is the unlimited
``f_Z``, ``g`` the truncated one (nothing beyond the cut). Then, ``φ(f) = f ln f``,

    −∫ z^k φ(g) = −∫ z^k φ(f) − [−∫ z^k φ(h)] + ∫ z^k [φ(f) − φ(g) − φ(h)],

where ``−∫ z^k φ(h)`` is the unlimited state after cell ``j`` carried back
(Lemma 3.6's linear part) and the last integrand vanishes outside
``[c − Δ, c + e + Δ]``: the one window that is integrated anew, instead of
re-running the cells within ``2Δ`` of the cut. Likewise
``∫ z^k g = ∫ z^k f − ∫ z^k h − ∫ z^k b``.

With ``M(r) = 1 − e^{−Ω(r)}``, ``Ω(r)`` the optical depth from the cut to
``c + r`` (negative before it, ``inf`` past a wall), the mass in ``[c + a, c + b]``
is ``P_c (M(b) − M(a))`` (``P_c`` the probability to reach the cut), so on
``t = z − c``, ``lo = t − Δ``, ``hi = t + Δ``:

    ĝ = −M(lo) (lo < 0),  ĥ = M(hi) − M(e) (hi > e),  b̂ = M(min(hi, e)) − M(max(lo, 0)),

``f = α (ĝ + b̂ + ĥ)`` etc. with ``α = P_c/2Δ``, and ``φ(αx) = α φ(x) + α ln α x``
turns the window into ``α ∫ t^q [φ(f̂) − φ(ĝ) − φ(ĥ)] + α ln α ∫ t^q b̂``.

How
---
The functions are smooth between the points where ``lo`` or ``hi`` crosses a
cell boundary (or ``0``, ``e``); each piece between them is integrated as
:func:`.box.box_piece` integrates its window: parts seeded from the fastest
rate, adaptive Gauss–Kronrod 15/7, node clustering at an end where a density
vanishes (``s ln s``). The window's integrand is entropy-like, ``s ln s`` at
both ends of the cut's window, where the 7-point Gauss rule of the error
estimate is far worse than the 15-point Kronrod result kept (``1e-5`` against
``1e-10`` of the part's integral on building_31 lines, against adaptive
quadrature to ``1e-14``): a part is done when the estimate is within
:data:`_RTOL_CUT` of its absolute integral (with :data:`.box._RTOL` it bisected
each end four times over, for digits the Kronrod sum already had).
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit
from .box import (
    ENTROPY_FLOOR,
    keep_splitting,
    kronrod_point,
    pop_part,
    seed_parts,
    split_part,
)
from .fastlog import xlogx
from .params import STEP, STEPS

__all__ = ["BOX_CUT_ROWS", "box_cut"]

#: Error asked of the 7-point Gauss rule on each part, relative to the part's
#: absolute integral (see the module notes: the Kronrod sum kept is ~1e5 times
#: better here).
_RTOL_CUT = 1e-4
#: A part is also done when the 7-point estimate is within this many units of
#: rounding of the terms ``ψ`` and ``b̂`` are differences of (masses scaled by up to
#: ``e^600`` before the cut, ``φ`` of them): below that no bisection converges, and
#: without it lines with opaque cells (rate 1e3 per cell) near the cut bisected
#: without end.
_ROUNDING = 50.0 * 2.220446049250313e-16
#: A cut inside a cell this deep optically (a wall in all but name) is left to the
#: zone re-run: the window's masses, scaled to the survival at the cut, then differ
#: from 1 only far below rounding beyond it (measured 7e-6 of the MI off the re-run
#: and the brute force for a 1e3-per-cell rate 0.006 cells past the cut).
_OPAQUE_CUT = 30.0
#: Most parts one window integrates; past it the window is given up (``ok`` False) and
#: the caller re-runs the zone with :func:`.box.box_piece`.
_MAX_PARTS = 1 << 16
#: Rows of the scratch :func:`box_cut` uses.
BOX_CUT_ROWS = 5
# scratch rows: the segments (left end relative to the cut, rate, optical depth
# from the cut at the left end), the breakpoints, the bisection stack
_O, _LAM, _OM, _BP, _TODO = range(BOX_CUT_ROWS)
#: Past this optical depth within 2Δ before the cut, ``M`` would overflow: the
#: caller re-runs the zone instead.
_DEEP = 600.0


@jit(inline="always")
def _mass(r, q, sc):
    """``M(r)`` for ``r`` in segment ``q`` of the scratch ``sc``."""
    qu = np.uint64(q)
    lam = sc[_LAM, qu]
    if lam == math.inf:
        return 1.0
    return -math.expm1(-(sc[_OM, qu] + lam * (r - sc[_O, qu])))


@jit(inline="always")
def _segment(r, nseg, sc):
    """The segment holding ``r`` (the last one whose left end is at or below it)."""
    q = 0
    while q + 1 < nseg and sc[_O, np.uint64(q + 1)] <= r:
        q += 1
    return q


@jit(inline="always")
def _parts(t, delta, e, qa, qb, me, sc):
    """``(ĝ, b̂, ĥ, size)`` at ``t`` (``lo`` in segment ``qa``, ``hi`` in ``qb``;
    ``me = M(e−)``); ``size = |M(lo)| + |M(hi)|``, the scale of the masses they are
    differences of (for the rounding of the parts, :func:`_gk15`)."""
    lo = t - delta
    hi = t + delta
    mlo = _mass(lo, qa, sc)
    mhi = _mass(hi, qb, sc)
    g = -mlo if lo < 0.0 else 0.0
    h = mhi - me if hi > e else 0.0
    b = 0.0
    if e > 0.0 and hi > 0.0 and lo < e:
        b = (mhi if hi < e else me) - (mlo if lo > 0.0 else 0.0)
    size = abs(mlo) + abs(mhi)
    return (g if g > 0.0 else 0.0), (b if b > 0.0 else 0.0), (h if h > 0.0 else 0.0), size


@jit(inline="always")
def _gk15(za, zb, mapped, k, delta, e, qa, qb, me, sc):
    """Kronrod sums of ``ψ t^m`` and ``b̂ t^m`` (m = 0..2) over ``[za, zb]``
    (``ψ = φ(f̂) − φ(ĝ) − φ(ĥ)``), ``|Kronrod − Gauss|`` of the ``t^k`` ones and
    the Kronrod sum of their absolute values, and that of the terms they are
    computed from (``|φ(f̂)| + |φ(ĝ)| + |φ(ĥ)|`` and the masses' scale: their
    rounding bounds how well a part can converge); ``mapped`` clusters the nodes
    at both ends (:func:`.box.kronrod_point`)."""
    span = zb - za
    s0 = s1 = s2 = b0 = b1 = b2 = 0.0
    gs = gb = ab = rs = 0.0
    for i in range(15):
        t, jac, wk, wd = kronrod_point(i, za, span, mapped)
        g, b, h, size = _parts(t, delta, e, qa, qb, me, sc)
        pf, pg, ph = xlogx(g + b + h), xlogx(g), xlogx(h)
        psi = (pf - pg - ph) * jac
        b *= jac
        tk = 1.0 if k == 0 else (t if k == 1 else t * t)
        s0 += wk * psi
        s1 += wk * psi * t
        s2 += wk * psi * t * t
        b0 += wk * b
        b1 += wk * b * t
        b2 += wk * b * t * t
        gs += wd * psi * tk
        gb += wd * b * tk
        ab += wk * (abs(psi) + abs(b)) * abs(tk)
        rs += wk * (abs(pf) + abs(pg) + abs(ph) + size) * jac * abs(tk)
    err = 0.5 * (abs(gs) + abs(gb))
    return 0.5 * s0, 0.5 * s1, 0.5 * s2, 0.5 * b0, 0.5 * b1, 0.5 * b2, err, 0.5 * ab, 0.5 * rs


@borrowing_jit
def _segments(rate, width, n, S, X, c, j, wp, delta, sc):
    """The cells within ``2Δ`` of the cut as segments relative to it (scratch rows
    ``_O``, ``_LAM``, ``_OM``: left end, rate, ``Ω`` there), from ``−2Δ`` to
    ``e + 2Δ`` or a wall. Returns ``(count, e)``; count 0 when the optical depth
    before the cut is too deep for ``M``."""
    cap = sc.shape[1]
    xc = X[j] + (rate[j] * wp if rate[j] > 0.0 else 0.0)
    e = S[j + 1] - c
    if e < 0.0:
        e = 0.0
    first = j
    while first > 0 and S[first] - c > -2.0 * delta:
        first -= 1
    if X[first] - xc < -_DEEP:
        return 0, e
    nseg = 0
    for k in range(first, j + 1):  # before the cut (cell j: its part in range)
        qu = np.uint64(nseg)
        sc[_O, qu] = S[k] - c
        sc[_LAM, qu] = rate[k]
        sc[_OM, qu] = X[k] - xc
        nseg += 1
    qu = np.uint64(nseg)  # the rest of cell j
    sc[_O, qu] = 0.0
    sc[_LAM, qu] = rate[j]
    sc[_OM, qu] = 0.0
    nseg += 1
    k = j + 1
    while nseg < cap:  # beyond, to e + 2Δ or a wall (the map edge is one)
        qu = np.uint64(nseg)
        lam = rate[k] if k < n else math.inf
        o = S[k] - c
        sc[_O, qu] = o if o > 0.0 else 0.0
        sc[_LAM, qu] = lam
        sc[_OM, qu] = X[k] - xc if lam < math.inf else 0.0
        nseg += 1
        if lam == math.inf or o >= e + 2.0 * delta:
            break
        k += 1
    return nseg, e


@borrowing_jit
def _breakpoints(nseg, delta, e, sc):
    """Where ``lo`` or ``hi`` crosses a segment end, ``0`` or ``e``, in
    ``[−Δ, e + Δ]``, sorted (row ``_BP``). Returns their count."""
    cap = sc.shape[1]
    a = -delta
    b = e + delta
    nb = 0
    sc[_BP, 0] = a
    nb = 1
    # candidates o ± Δ for every segment end o, merged in order
    qa = 0  # next o - Δ
    qb = 0  # next o + Δ
    while nb < cap - 1:
        ta = sc[_O, np.uint64(qa)] + delta if qa < nseg else math.inf
        tb = sc[_O, np.uint64(qb)] - delta if qb < nseg else math.inf
        if ta == math.inf and tb == math.inf:
            break
        if ta <= tb:
            t = ta
            qa += 1
        else:
            t = tb
            qb += 1
        if t > sc[_BP, np.uint64(nb - 1)] and t < b:
            sc[_BP, np.uint64(nb)] = t
            nb += 1
    sc[_BP, np.uint64(nb)] = b
    return nb + 1


@borrowing_jit
def box_cut(rate, width, n, S, X, params, sc, c, j, wp, dimension):
    """The window at the cut ``c`` (inside cell ``j``, ``wp`` of it in range) of a
    line's beam: ``(T0, T1, T2, B0, B1, B2, ok)`` with ``T_q = ∫ t^q ψ``,
    ``B_q = ∫ t^q b̂`` (``t`` from the cut; see the module notes).

    ``S``/``X`` are the line's cell boundaries and optical depths (reset after
    occupied cells), ``sc`` scratch of :data:`BOX_CUT_ROWS` rows; ``ok`` is
    False (and the rest 0) where the cells before the cut are too deep to
    scale, or the window does not converge within :data:`_MAX_PARTS` parts (an
    opaque cell right at the cut): the caller then re-runs the zone.
    """
    delta = params[STEPS] * params[STEP]
    if rate[j] * width[j] > _OPAQUE_CUT:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    nseg, e = _segments(rate, width, n, S, X, c, j, wp, delta, sc)
    if nseg == 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    nb = _breakpoints(nseg, delta, e, sc)
    k = dimension - 1
    floor = ENTROPY_FLOOR * max(1.0, (2.0 * delta) ** k)
    me = 0.0  # M(e) from below (a wall at e holds mass beyond the cut cell)
    if e > 0.0:
        qe = 0
        while qe + 1 < nseg and sc[_O, np.uint64(qe + 1)] < e:
            qe += 1
        me = _mass(e, qe, sc)
    T0 = T1 = T2 = B0 = B1 = B2 = 0.0
    budget = _MAX_PARTS
    for p in range(nb - 1):
        za = sc[_BP, np.uint64(p)]
        zb = sc[_BP, np.uint64(p + 1)]
        if zb <= za:
            continue
        zm = 0.5 * (za + zb)
        qa = _segment(zm - delta, nseg, sc)
        qb = _segment(zm + delta, nseg, sc)
        # a density vanishing at an end (while not inside): cluster the nodes there
        ga, ba, ha, _ = _parts(za, delta, e, qa, qb, me, sc)
        gb, bb, hb, _ = _parts(zb, delta, e, qa, qb, me, sc)
        gm, bm, hm, _ = _parts(zm, delta, e, qa, qb, me, sc)
        if bm == 0.0 and (ga == 0.0 or hb == 0.0):
            continue  # ĝ (falling) or ĥ (rising) is 0 all along, b̂ too: ψ = 0
        left = (ga == 0.0 < gm) or (ba == 0.0 < bm) or (ha == 0.0 < hm)
        right = (gb == 0.0 < gm) or (bb == 0.0 < bm) or (hb == 0.0 < hm)
        # seed parts growing from the left end, where every exponential starts
        span = zb - za
        r = 0.0
        for q in (qa, qb):
            lam = sc[_LAM, np.uint64(q)]
            if lam < math.inf and lam > r:
                r = lam
        top = seed_parts(sc, _TODO, r, span, left, right)
        while top > 0:
            top -= 1
            ta, tb, mapped = pop_part(sc, _TODO, top)
            a = za + span * ta
            b = za + span * tb
            s0, s1, s2, b0, b1, b2, err, ab, rs = _gk15(a, b, mapped, k, delta, e, qa, qb, me, sc)
            budget -= 1
            tol = _RTOL_CUT * ab + floor * (b - a) + _ROUNDING * rs
            if keep_splitting(err, tol, ta, tb):
                if budget <= 0:  # not converging: the caller re-runs the zone
                    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
                top = split_part(sc, _TODO, top, left, right)
                continue
            T0 += s0
            T1 += s1
            T2 += s2
            B0 += b0
            B1 += b1
            B2 += b2
    return T0, T1, T2, B0, B1, B2, True
