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
The recursion for ``a`` follows from the thesis's by linearity:

    a_k ← p Σ_i C(k,i) w^{k-i} (a_i + x b_i) + λ^{-k} (γ_{k+1} − γ_k (1 + ln(λ/Λ)))
    b_k ← p Σ_i C(k,i) w^{k-i} b_i         + λ^{-k} γ_k

with ``x = λw``, ``p = e^{-x}``, ``γ_k = γ(k+1, x)`` the lower incomplete
gamma function. The wall (λ = Λ, w → ∞) gives ``a_k = k·k!/Λ^k`` and
``b_k = k!/Λ^k``.

Stability
---------
We never form ``λ^{-k} γ_k`` from the textbook recurrence, which cancels
catastrophically when ``x`` is small (near-free cells). Instead
``g_k(x) = γ(k+1, x) / x^k`` (so ``λ^{-k} γ_k = w^k g_k`` and
``λ^{-k} γ_{k+1} = w^k x g_{k+1}``) is computed

* for ``x < 1`` from the positive series
  ``g_k = k! e^{-x} Σ_{m≥1} x^m / (m+k)!`` for the highest ``k`` and the
  *downward* recurrence ``g_{k-1} = x (g_k + e^{-x}) / k`` (sums of positive
  terms, full relative precision down to ``x = 1e-300``);
* for ``x >= 1`` from ``g_0 = 1 − e^{-x}`` and the upward recurrence
  ``g_k = k g_{k-1} / x − e^{-x}``, stable there.

Free cells (λ = 0) skip the gamma terms (their limit is 0); in cells so
occupied that ``e^{-x}`` underflows, nothing behind them is seen and
``g_k = k!/x^k`` exactly, so the state restarts at
``a_k = k! (k − ln(λ/Λ)) / λ^k``, ``b_k = k!/λ^k`` (the wall when λ = Λ).
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import jit

__all__ = [
    "SERIES_THRESHOLD",
    "gamma_terms",
    "line_mi",
    "line_mi_1d",
    "line_mi_2d",
    "line_mi_3d",
    "step1",
    "step2",
    "step3",
    "wall1",
    "wall2",
    "wall3",
]

#: Below this x = λw the gamma terms come from the series.
SERIES_THRESHOLD = 1.0
#: Above this x, e^{-x} is exactly 0 in float64: the cell acts as a wall.
WALL_X = 746.0

# 1/(m+k)! for the series, m = 1..M, k = 0..3 (rows k)
_M = 20
_INV_FACT = np.zeros((4, _M + 1))
_FACT = np.array([1.0, 1.0, 2.0, 6.0])
for _k in range(4):
    for _m in range(1, _M + 1):
        _INV_FACT[_k, _m] = 1.0 / math.factorial(_m + _k)


@jit
def _series_terms(x):
    """Terms of the series that reach full double precision at ``x < 1``."""
    if x < 1e-4:
        return 4
    if x < 0.01:
        return 6
    if x < 0.1:
        return 9
    return _M


@jit
def gamma_terms(x, top):
    """``(e^{-x}, g_0, g_1, g_2, g_3)`` with ``g_k = γ(k+1, x) / x^k``, for ``x > 0``.

    Only ``g_0 .. g_top`` are computed (``top <= 3``); the rest are 0.
    """
    p = math.exp(-x)
    g0 = g1 = g2 = g3 = 0.0
    if x < SERIES_THRESHOLD:
        s = 0.0
        for m in range(_series_terms(x), 0, -1):
            s = (s + _INV_FACT[top, m]) * x
        cur = _FACT[top] * p * s
        for k in range(top, -1, -1):
            if k == 3:
                g3 = cur
            elif k == 2:
                g2 = cur
            elif k == 1:
                g1 = cur
            else:
                g0 = cur
            if k > 0:
                cur = x * (cur + p) / k
    else:
        g0 = -math.expm1(-x)
        if top >= 1:
            g1 = g0 / x - p
        if top >= 2:
            g2 = 2.0 * g1 / x - p
        if top >= 3:
            g3 = 3.0 * g2 / x - p
    return p, g0, g1, g2, g3


@jit
def wall1(lam_max):
    """State ``a_0`` of a 1-D beam aimed into the wall."""
    return 0.0


@jit
def step1(a0, lam, w, logr):
    """One cell (rate ``lam``, width ``w``, ``ln(λ/Λ)``) of the 1-D recursion."""
    x = lam * w
    if x == 0.0:
        return a0
    if x > WALL_X:
        return -logr
    p, g0, g1, _, _ = gamma_terms(x, 1)
    return p * (a0 + x) + x * g1 - g0 * (1.0 + logr)


@jit
def wall2(lam_max):
    """State ``(a_0, a_1, b_1)`` of a 2-D beam aimed into the wall."""
    inv = 1.0 / lam_max
    return 0.0, inv, inv


@jit
def step2(a0, a1, b1, lam, w, logr):
    """One cell of the recursion with the 2-D volume element."""
    x = lam * w
    if x == 0.0:
        return a0, a1 + w * a0, b1 + w
    if x > WALL_X:
        inv = 1.0 / lam
        return -logr, (1.0 - logr) * inv, inv
    p, g0, g1, g2, _ = gamma_terms(x, 2)
    c = 1.0 + logr
    n1 = p * (a1 + w * a0 + x * (b1 + w)) + w * (x * g2 - g1 * c)
    m1 = p * (b1 + w) + w * g1
    n0 = p * (a0 + x) + x * g1 - g0 * c
    return n0, n1, m1


@jit
def wall3(lam_max):
    """State ``(a_0, a_1, a_2, b_1, b_2)`` of a 3-D beam aimed into the wall."""
    inv = 1.0 / lam_max
    return 0.0, inv, 4.0 * inv * inv, inv, 2.0 * inv * inv


@jit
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
    if x > WALL_X:
        r = 1.0 / lam
        return -logr, (1.0 - logr) * r, 2.0 * (2.0 - logr) * r * r, r, 2.0 * r * r
    p, g0, g1, g2, g3 = gamma_terms(x, 3)
    c = 1.0 + logr
    n2 = p * (a2 + 2.0 * w * a1 + ww * a0 + x * (b2 + 2.0 * w * b1 + ww)) + ww * (
        x * g3 - g2 * c
    )
    m2 = p * (b2 + 2.0 * w * b1 + ww) + ww * g2
    n1 = p * (a1 + w * a0 + x * (b1 + w)) + w * (x * g2 - g1 * c)
    m1 = p * (b1 + w) + w * g1
    n0 = p * (a0 + x) + x * g1 - g0 * c
    return n0, n1, n2, m1, m2


@jit
def line_mi_1d(lam, logr, width, n, lam_max, out):
    """Algorithm 1 in 1-D along one beam, cells given in beam order.

    Parameters
    ----------
    lam : float64 array
        Rate of each cell in cell units (λh), already clipped to ``lam_max``.
    logr : float64 array
        ``ln(λ/Λ)`` of each cell (``-inf`` for λ = 0).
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
