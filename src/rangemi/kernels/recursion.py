"""Algorithm 1 (seed §3.4): the per-beam recursion, numerically stable.

Everything here works in **cell units** (a cell side is 1): rates ``lam`` are
λ·h, widths are in cells, the noise rate is Λ·h. Results in metres follow by
multiplying the MI by ``h**(n-1)`` (the lengths in ``E[Z^{n-1} ...]``); the
``ln h`` terms cancel between ``h(Z)`` and ``h(Z|M)``.

State
-----
Walking a beam backwards (from the wall beyond the map towards the sensor),
the thesis carries ``α_k ≈ E[Z^k I(Z)]`` and ``β_k ≈ E[Z^k]``. We carry
``a_k = α_k − (1 − ln Λ) β_k`` instead: the huge ``ln Λ`` parts of ``α`` and
``h(Z|M)`` then cancel *analytically* rather than in floating point, and the
MI of a beam is ``a_{n-1}`` directly. ``β_0 = 1`` always and is not stored.
With ``x = λw``, ``p = e^{-x}``, ``L = ln(λ/Λ)``, ``g_k = γ(k+1, x) / x^k``
(``γ`` the lower incomplete gamma function) the thesis's update becomes, by
linearity and the identities ``x g_{k+1} = (k+1) g_k − x^{k+1} p / x^k``,

    a_0 ← p a_0 − g_0 L
    a_1 ← p (a_1 + w a_0 + x b_1) + w g_1 (1 − L)
    b_1 ← p (b_1 + w) + w g_1
    a_2 ← p (a_2 + 2w a_1 + w² a_0 + x (b_2 + 2w b_1)) + w² g_2 (2 − L)
    b_2 ← p (b_2 + 2w b_1 + w²) + w² g_2

(the ``k``-th lines use the values of the cell behind). The wall (λ = Λ,
w → ∞) gives ``a_k = k·k!/Λ^k``, ``b_k = k!/Λ^k``.

Stability
---------
The textbook recurrence ``γ_j = j γ_{j−1} − p x^j`` cancels
catastrophically when ``x`` is small (near-free cells). Here
``g_0 = −expm1(−x)`` and ``p = 1 + expm1(−x)`` are exact, and ``g_1``,
``g_2`` come from their alternating power series
``g_k = x Σ_m (−x)^m / (m! (m+k+1))`` below a threshold and from the closed
forms ``g_1 = (g_0 − x p)/x``, ``g_2 = (2 g_1 − x p)/x`` above it, where the
cancellation costs at most a few units in the 15th digit. In 2-D (the hot
path) cells with ``x < TINY_X`` share one polynomial for ``e = expm1(−x)``
and ``g_1``; all others, opaque ones included, take one branch-free path
through the parts of an inlined table exponential (:func:`exp_parts`), so
that maps of mixed cells do not mispredict between tiers. Free cells (λ = 0)
take a short path; opaque cells give exactly the wall values (``e = −1``).
"""

from __future__ import annotations

import decimal
import math

import numpy as np

from .._numba import jit
from .fastlog import bits_to_float

__all__ = [
    "SERIES_3D",
    "SMALL_3D",
    "cell_terms2",
    "e3_series",
    "g_series",
    "gamma_terms",
    "line_mi",
    "line_mi_1d",
    "line_mi_2d",
    "line_mi_3d",
    "step1",
    "step1_lanes",
    "step2",
    "step2_p",
    "step2_pair",
    "step3",
    "step3_lanes",
    "wall1",
    "wall2",
    "wall3",
]

#: Below this x = λw, g_1 and g_2 (3-D) come from their series (16 terms).
SERIES_3D = 0.75

#: Below this x, e^{-x} − 1 (1-D, 3-D) comes from the polynomial Q, no libm.
SMALL_X = 0.25
_Q_TERMS = 12
_Q_COEF = np.array([(-1.0) ** m / math.factorial(m + 2) for m in range(_Q_TERMS)])
#: Below this x, eight terms of Q reach full precision (x^8/10! < 1.1e-17) and
#: give the 2-D terms; at and above it they come from the exponential's parts
#: (measured against mpmath: <= 4e-15 relative, the worst just above TINY_X).
TINY_X = 0.05
_Q0, _Q1, _Q2, _Q3, _Q4, _Q5, _Q6, _Q7 = (float(c) for c in _Q_COEF[:8])
#: Above this x, e^{-x} < 1e-307 is taken as 0: the cell is opaque.
WALL_X = 708.0
_INV_LN2 = 1.0 / math.log(2.0)
_LN2_HI = 0.6931471803691238  # ln 2 to 32 bits (exact products k * _LN2_HI)
_LN2_LO = 1.9082149292705877e-10


def _exp2_table():
    """``2^{-j/64}``, ``j < 64``, as double-doubles ``(hi, lo)`` (40 decimal digits)."""
    with decimal.localcontext() as ctx:
        ctx.prec = 40
        ln2 = decimal.Decimal(2).ln()
        exact = [(-j * ln2 / 64).exp() for j in range(64)]
        hi = np.array([float(v) for v in exact])
        lo = np.array([float(v - decimal.Decimal(h)) for v, h in zip(exact, hi, strict=True)])
    return hi, lo


#: e^{-x} = 2^{-k/64} e^{-r}: the table of 2^{-j/64} and ln 2 / 64 in two parts
_EXP_HI, _EXP_LO = _exp2_table()
_EXP_SCALE = 64.0 / math.log(2.0)
_STEP_HI = _LN2_HI / 64.0
_STEP_LO = _LN2_LO / 64.0

# series coefficients (-1)^m / (m! (m + k + 1)) of g_k / x, rows k = 1, 2
_TERMS = 16
_COEF = np.zeros((3, _TERMS))
for _k in (1, 2):
    for _m in range(_TERMS):
        _COEF[_k, _m] = (-1.0) ** _m / (math.factorial(_m) * (_m + _k + 1))


@jit(inline="always")
def g_series(k, x, terms):
    """``g_k(x) = γ(k+1, x)/x^k`` from its power series (``terms`` terms, small ``x``)."""
    s = 0.0
    for m in range(terms - 1, -1, -1):
        s = s * x + _COEF[k, m]
    return s * x


@jit(inline="always")
def exp_parts(x):
    """``(s, t_hi, t_lo, u)`` with ``e^{-x} = s (t_hi + t_lo) (1 + u)``, ``0 <= x <= WALL_X``.

    ``x = k ln 2 / 64 + r`` with ``|r| <= ln 2 / 128`` (Cody–Waite, two-part
    constant); ``t = 2^{-j/64}`` (``j = k mod 64``) from a double-double
    table, ``s = 2^{-(k div 64)}`` from the exponent bits, ``1 + u = e^{-r}``
    by its Taylor polynomial to ``r^6`` (error < 4e-17). Kept apart, the parts
    give ``e^{-x} − 1`` without cancellation (``s t_hi − 1`` is exact when
    ``s t_hi >= 1/2``).
    """
    k = int(x * _EXP_SCALE + 0.5)
    r = (x - k * _STEP_HI) - k * _STEP_LO
    r2 = r * r
    tail = (0.5 - r * (1.0 / 6.0)) + r2 * ((1.0 / 24.0 - r * (1.0 / 120.0)) + r2 * (1.0 / 720.0))
    s = bits_to_float(np.int64(1023 - (k >> 6)) << 52)
    return s, _EXP_HI[k & 63] * s, _EXP_LO[k & 63] * s, r2 * tail - r


@jit(inline="always")
def exp_neg(x):
    """``e^{-x}`` for ``0 <= x <= WALL_X``, inlined (no libm call), ~1 ulp."""
    _, hi, lo, u = exp_parts(x)
    return hi + (lo + hi * u)


@jit(inline="always")
def exp_pair(x):
    """``(e^{-x} − 1, e^{-x})`` for ``x >= 0``, both to full relative precision."""
    if x < SMALL_X:
        e = x * (x * q_poly(x) - 1.0)
        return e, 1.0 + e
    if x > WALL_X:
        return -1.0, 0.0
    p = exp_neg(x)  # x >= 0.25: p <= 0.78, so p - 1 loses nothing
    return p - 1.0, p


@jit(inline="always")
def gamma_terms(x):
    """``(p, g_0, g_1, g_2)`` at ``x = λw >= 0``, each to full double precision.

    ``p = e^{-x}``, ``g_k = γ(k+1, x) / x^k`` (0 at ``x = 0``).
    """
    e, p = exp_pair(x)
    g0 = -e
    if x < SERIES_3D:
        g1 = g_series(1, x, _TERMS)
        g2 = g_series(2, x, _TERMS)
    else:
        g1 = (g0 - x * p) / x
        g2 = (2.0 * g1 - x * p) / x
    return p, g0, g1, g2


@jit(inline="always")
def wall1(lam_max):
    """State ``a_0`` of a 1-D beam aimed into the wall."""
    return 0.0


@jit(inline="always")
def step1(a0, lam, w, logr):
    """One cell (rate ``lam``, width ``w``, ``logr = ln(λ/Λ)``) of the 1-D recursion."""
    e, p = exp_pair(lam * w)
    return p * a0 + e * logr


@jit(inline="always")
def wall2(lam_max):
    """State ``(a_0, a_1, b_1)`` of a 2-D beam aimed into the wall."""
    inv = 1.0 / lam_max
    return 0.0, inv, inv


@jit(inline="always")
def q_poly(x):
    """``Q(x) = (e^{-x} − 1 + x) / x²`` for ``0 <= x < SMALL_X`` (Taylor, 1 ulp).

    Below :data:`TINY_X` (free and lightly occupied cells: the common case)
    eight terms in Estrin's scheme suffice; above, the full series.
    """
    if x < TINY_X:
        x2 = x * x
        x4 = x2 * x2
        low = (_Q0 + _Q1 * x) + x2 * (_Q2 + _Q3 * x)
        high = (_Q4 + _Q5 * x) + x2 * (_Q6 + _Q7 * x)
        return low + x4 * high
    s = 0.0
    for m in range(_Q_TERMS - 1, -1, -1):
        s = s * x + _Q_COEF[m]
    return s


@jit(inline="always")
def cell_terms2(x):
    """``(e, p, g_1)`` of one crossing at ``x = λw > 0``: ``e = e^{-x} − 1``, ``p = e^{-x}``.

    Small ``x`` use one polynomial ``Q`` for both ``e = −x + x² Q`` and
    ``g_1 = x (1 − Q (1 + x))`` (no cancellation, no libm call).
    """
    if x < TINY_X:
        q = q_poly(x)
        e = x * (x * q - 1.0)
        return e, 1.0 + e, x * (1.0 - q * (1.0 + x))
    # one branch-free path for every other cell, opaque ones included (their
    # branch would mispredict on maps of mixed cells)
    # opaque cells evaluate e^{-0} instead: near WALL_X the parts are subnormal
    # (a microcode assist per operation)
    _, hi, lo, u = exp_parts(x if x <= WALL_X else 0.0)
    tail = lo + hi * u
    p = 0.0 if x > WALL_X else hi + tail
    e = -1.0 if x > WALL_X else (hi - 1.0) + tail
    return e, p, (-e - x * p) / x


@jit(inline="always")
def step2_p(a0, a1, b1, lam, w, logr):
    """:func:`step2`, and the cell's ``p = e^{-λw}`` (``(a_0, a_1, b_1, p)``)."""
    x = lam * w
    if x == 0.0:
        return a0, a1 + w * a0, b1 + w, 1.0
    e, p, g1 = cell_terms2(x)
    wg = w * g1
    n0 = p * a0 + e * logr
    n1 = p * a1 + (p * (w * a0 + x * b1) + wg * (1.0 - logr))
    m1 = p * b1 + (p * w + wg)
    return n0, n1, m1, p


@jit(inline="always")
def step2(a0, a1, b1, lam, w, logr):
    """One cell of the recursion with the 2-D volume element.

    Written so that each state variable depends on its own previous value
    through a single multiply-add (short dependency chains).
    """
    n0, n1, m1, _ = step2_p(a0, a1, b1, lam, w, logr)
    return n0, n1, m1


@jit(inline="always")
def step2_weighted(a0, a1, b1, lam, w, logr, q):
    """:func:`step2` with the cell's information-bearing terms weighted by ``q``
    (one conditional bound, :mod:`rangemi.conditional`; see :func:`step2_pair`)."""
    x = lam * w
    if x == 0.0:
        return a0, a1 + w * a0, b1 + w
    e, p, g1 = cell_terms2(x)
    wg = w * g1
    # shaped like step2, the weight folded into the factors (2 % faster than
    # weighting the two terms afterwards)
    n0 = p * a0 + e * (q * logr)
    n1 = p * a1 + (p * (w * a0 + (q * x) * b1) + (q * wg) * (1.0 - logr))
    m1 = p * b1 + (p * w + wg)
    return n0, n1, m1


@jit(inline="always")
def step2_pair(lo0, lo1, hi0, hi1, b1, lam, w, logr, q_lo, q_hi):
    """:func:`step2` for two states whose cells' information-bearing terms are
    weighted by ``q_lo`` and ``q_hi`` (conditional bounds, :mod:`rangemi.conditional`).

    With probability ``1 − q`` the cell is known: a beam stopping in or passing
    through it carries no information beyond the noise, while the transport
    (``p``, the shift by ``w``) and the moment ``b_1`` are unchanged. The cell's
    terms are computed once and shared by both states.
    """
    x = lam * w
    if x == 0.0:
        return lo0, lo1 + w * lo0, hi0, hi1 + w * hi0, b1 + w
    e, p, g1 = cell_terms2(x)
    wg = w * g1
    stop = e * logr
    info = p * x * b1 + wg * (1.0 - logr)
    pw = p * w
    return (
        p * lo0 + q_lo * stop,
        p * lo1 + (pw * lo0 + q_lo * info),
        p * hi0 + q_hi * stop,
        p * hi1 + (pw * hi0 + q_hi * info),
        p * b1 + (pw + wg),
    )


@jit(inline="always")
def wall3(lam_max):
    """State ``(a_0, a_1, a_2, b_1, b_2)`` of a 3-D beam aimed into the wall."""
    inv = 1.0 / lam_max
    return 0.0, inv, 4.0 * inv * inv, inv, 2.0 * inv * inv


@jit(inline="always")
def step3(a0, a1, a2, b1, b2, lam, w, logr):
    """One cell of the recursion with the 3-D volume element."""
    x = lam * w
    ww = w * w
    if x == 0.0:
        return (
            a0,
            a1 + w * a0,
            a2 + 2.0 * w * a1 + ww * a0,
            b1 + w,
            b2 + 2.0 * w * b1 + ww,
        )
    p, g0, g1, g2 = gamma_terms(x)
    wg1 = w * g1
    wg2 = ww * g2
    n2 = p * (a2 + 2.0 * w * a1 + ww * a0 + x * (b2 + 2.0 * w * b1)) + wg2 * (2.0 - logr)
    m2 = p * (b2 + 2.0 * w * b1 + ww) + wg2
    n1 = p * (a1 + w * a0 + x * b1) + wg1 * (1.0 - logr)
    m1 = p * (b1 + w) + wg1
    n0 = p * a0 - g0 * logr
    return n0, n1, n2, m1, m2


#: Below this x, :func:`step3_table` takes its terms from one positive series.
SMALL_3D = 0.25
# E_3(x) = Σ_m x^m / (m + 3)!: 12 terms reach full precision below SMALL_3D
# (x^12 / 15! < 1e-19 of E_3(0) = 1/6)
_E0, _E1, _E2, _E3, _E4, _E5, _E6, _E7, _E8, _E9, _E10, _E11 = (
    1.0 / math.factorial(m + 3) for m in range(12)
)


@jit(inline="always")
def e3_series(x):
    """``E_3(x) = Σ_m x^m / (m + 3)! = (e^x − 1 − x − x²/2) / x³`` for ``0 <= x < SMALL_3D``
    (Estrin's scheme: short dependency chains)."""
    x2 = x * x
    x4 = x2 * x2
    low = (_E0 + _E1 * x) + x2 * (_E2 + _E3 * x)
    mid = (_E4 + _E5 * x) + x2 * (_E6 + _E7 * x)
    high = (_E8 + _E9 * x) + x2 * (_E10 + _E11 * x)
    return low + x4 * (mid + x4 * high)


@jit(inline="always")
def _lane_terms(x):
    """``(p, px, g_0, g_1, g_2)`` of a crossing at ``x = λw`` for :func:`step3_lanes`.

    ``γ(k+1, x) = k! e^{-x} Σ_{j>k} x^j / j!``, so with ``E_k(x) = Σ_m x^m /
    (m + k)!`` (positive series: no cancellation), ``E_2 = 1/2 + x E_3``,
    ``E_1 = 1 + x E_2`` and ``e^{-x} = 1 / (1 + x E_1)``: ``g_0 = p x E_1``,
    ``g_1 = p x E_2``, ``g_2 = 2 p x E_3`` (full precision below
    :data:`SMALL_3D`; x = 0 gives the free cell exactly). Opaque crossings
    (``x > WALL_X``) take ``p = 0``, ``g_0 = 1``, ``g_1 = 1/x``, ``g_2 = 2/x²``
    from the same division (their series overflows harmlessly: it is not used).
    """
    opaque = x > WALL_X
    e3 = e3_series(x)
    e2 = 0.5 + x * e3
    e1 = 1.0 + x * e2
    r = 1.0 / (x if opaque else 1.0 + x * e1)
    p = 0.0 if opaque else r
    px = 0.0 if opaque else r * x
    g0 = 1.0 if opaque else px * e1
    g1 = r if opaque else px * e2
    g2 = 2.0 * (r * r if opaque else px * e3)
    return p, px, g0, g1, g2


@jit(inline="always")
def step1_lanes(a0, lam, w, logr):
    """:func:`step1` without branches, for SIMD lanes (:mod:`.sweep3`); only for
    ``λw < SMALL_3D`` or ``λw > WALL_X``."""
    p, _, g0, _, _ = _lane_terms(lam * w)
    return p * a0 - g0 * logr


@jit(inline="always")
def step3_lanes(a0, a1, a2, b1, b2, lam, w, logr):
    """:func:`step3` without branches, for SIMD lanes (:mod:`.sweep3`); only for
    ``λw < SMALL_3D`` or ``λw > WALL_X``.

    The update is expanded so that each new state variable is its old value
    times ``p`` plus products of the others with per-voxel factors (short
    dependency chains from voxel to voxel).
    """
    p, px, g0, g1, g2 = _lane_terms(lam * w)
    ww = w * w
    pw = p * w
    pw2 = 2.0 * pw
    pww = p * ww
    wg1 = w * g1
    wg2 = ww * g2
    n0 = p * a0 - g0 * logr
    n1 = p * a1 + (pw * a0 + px * b1 + wg1 * (1.0 - logr))
    m1 = p * b1 + (pw + wg1)
    n2 = p * a2 + ((pw2 * a1 + pww * a0) + px * (b2 + (2.0 * w) * b1) + wg2 * (2.0 - logr))
    m2 = p * b2 + (pw2 * b1 + (pww + wg2))
    return n0, n1, n2, m1, m2


@jit
def line_mi_1d(lam, logr, width, n, lam_max, out):
    """Algorithm 1 in 1-D along one beam, cells given in beam order.

    Parameters
    ----------
    lam : float64 array
        Rate of each cell in cell units (λh), already clipped to ``lam_max``.
    logr : float64 array
        ``ln(λ/Λ)`` of each cell; any finite value where λ = 0 (its factor
        vanishes there).
    width : float64 array
        Width of the beam in each cell (cell units).
    n : int
        Number of cells; cell ``n-1`` is the farthest, a wall lies beyond.
    lam_max : float
        Noise rate Λ in cell units.
    out : float64 array
        Receives the MI of a beam entering each cell (the state ``a_{n-1}``).
    """
    a0 = wall1(lam_max)
    for i in range(n - 1, -1, -1):
        a0 = step1(a0, lam[i], width[i], logr[i])
        out[i] = a0


@jit
def line_mi_2d(lam, logr, width, n, lam_max, out):
    """Algorithm 1 with the 2-D volume element; see :func:`line_mi_1d`.

    ``out[i]`` is ``a_1`` in cell units (times ``dθ h`` for nats·m).
    """
    a0, a1, b1 = wall2(lam_max)
    for i in range(n - 1, -1, -1):
        a0, a1, b1 = step2(a0, a1, b1, lam[i], width[i], logr[i])
        out[i] = a1


@jit
def line_mi_3d(lam, logr, width, n, lam_max, out):
    """Algorithm 1 with the 3-D volume element; see :func:`line_mi_1d`.

    ``out[i]`` is ``a_2`` in cell units (times ``dθ h²``).
    """
    a0, a1, a2, b1, b2 = wall3(lam_max)
    for i in range(n - 1, -1, -1):
        a0, a1, a2, b1, b2 = step3(a0, a1, a2, b1, b2, lam[i], width[i], logr[i])
        out[i] = a2


@jit
def line_mi(dimension, lam, logr, width, n, lam_max, out):
    """Dispatch to the 1-, 2- or 3-D line recursion."""
    if dimension == 1:
        line_mi_1d(lam, logr, width, n, lam_max, out)
    elif dimension == 2:
        line_mi_2d(lam, logr, width, n, lam_max, out)
    else:
        line_mi_3d(lam, logr, width, n, lam_max, out)
