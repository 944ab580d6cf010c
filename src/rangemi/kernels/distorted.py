"""Algorithm 2 (seed §3.5): the per-beam recursion for symmetric bounded noise.

Only arrays and scalars in, arrays out; :mod:`rangemi.noise` builds the
tables and validates input. Lengths are in any one unit (the API uses metres,
the map sweeps cell sides): rates ``lam`` per that unit, widths, the step
``dr`` and the noise all in it.

What is carried
---------------
Walking a beam backwards from the wall beyond its last cell, for the beam that
starts where it enters the current cell ``a`` (the cell behind is ``b``):

* ``A_k ≈ E[Z^k I(Z)]`` and ``M_k ≈ E[Z^k]`` for ``k < n``;
* the density ``f_Z`` itself, sampled on a grid of step ``dr`` that is fixed
  along the line (nodes at distances ``m dr`` before the wall), only on the
  few nodes a later cell can still touch: ``[U - Δ, U + Δ]`` around the
  current cell entry ``U``, with its logarithm.

The update
----------
With ``p = e^{-λw}``, the range density of ``a`` is ``λe^{-λρ}`` on the cell
plus ``p f_{R_b}(ρ - w)``; convolving with the noise,
``f_{Z_a}(z) = E(z) + p f_{Z_b}(z - w)``, where ``E`` (the cell's own piece
convolved with ``f_N``) vanishes outside ``[-Δ, w + Δ]`` (Lemma 3.6). Hence,
with ``φ(f) = f ln f``,

    A_k(a) = p Σ_i C(k,i) w^{k-i} (A_i(b) + λw M_i(b))
             + ∫_{-Δ}^{w+Δ} z^k [φ(p f_{Z_b}(z - w)) − φ(f_{Z_a}(z))] dz
    M_k(a) = p Σ_i C(k,i) w^{k-i} M_i(b) + ∫_{-Δ}^{w+Δ} z^k E(z) dz

exactly: the first line is ``-∫ φ(p f_{Z_b}(z-w)) z^k dz`` in closed form,
the second the correction inside the constant-size window. (The thesis's
lines 15-16 are the two halves of this one integral.) The MI of the beam is
Lemma 3.4 with Lemma 3.5: ``A_{n-1} − E[I(N)] M_{n-1}`` in 1-D/2-D and
``A_2 − E[I(N)] (M_2 − E[N²]) − E[N² I(N)]`` in 3-D. The moments start at a
wall from the exact constants and are then updated by node sums only, so the
result scales exactly with the length unit (the ``ln`` of the unit enters
``A`` and ``E[I(N)] M`` alike) and the quadrature errors of ``A`` and ``M``
partly cancel.

Numerics
--------
* **Convolution.** ``E`` at the nodes is computed from a cached kernel: the
  cell is cut at the grid nodes into bins; on each bin the noise density
  ``f_N(u - u_m)`` is replaced by its Chebyshev interpolant (tables built
  once per noise model and step), so a bin enters only through a few
  moments of ``λe^{-λρ}`` on it, in closed form (incomplete gammas, shared by
  all full bins of a cell). Because ``Δ`` is a whole number of steps, the
  truncation points of ``f_N`` fall on bin edges and every interpolated piece
  is smooth. Pieces that vary slowly within a step (``λ dr < QUINTIC``) use
  the cubic interpolant (~4e-6 of the peak for a Gaussian at ``dr = σ/4``,
  and its error averages out over the bin); steeper ones meet the kernel
  nearly pointwise and use the quintic one (~2e-9). An occupied wall (a
  point mass) is placed half a step off the node grid and uses the exact
  node values of ``f_N``: its jumps at ``±Δ`` then fall midway between
  nodes, where the node sum is exact to first order.
* **Quadrature.** The window integrand vanishes at both ends and is smooth
  between (Gaussian smoothing), so the plain node sum ``dr Σ`` (trapezoid) is
  spectrally accurate; the remaining error comes from the ``e^{-Δ²/2σ²}``
  jumps of the truncated density seen through point-like features. Steep
  cells (``λ dr >= STEEP``) that hide what lies behind them move the node
  grid to suit their entry (:func:`_ramp_offset`, :func:`_resample`).
* **Logarithms.** One new ``ln f_Z`` per node and cell dominates the cost; it
  is computed by a branch-free vectorisable ``ln`` (exponent bits + odd
  series, |error| < 1e-15) over the window at once.
* **Uniform noise** (``params[MODE] == EXACT_BOX``): the window integrals
  ``W_k``, ``V_k`` come from :mod:`.box` (exact ``f_Z`` from the range CDF,
  adaptive Gauss–Kronrod between the kinks) instead of the node grid; the
  recursion, the start at a wall and the MI are the same.
* Free cells (``λ = 0``) cost O(n²): ``f_Z`` does not change along the line.
  Occupied cells (``λ = ∞``) restart the line at a new wall. Cells wider
  than ``SUB_BINS`` steps are processed as equal pieces of the same rate.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit
from .box import box_near, box_piece, box_push, box_start, box_start_empty
from .fastlog import fast_ln
from .params import (
    ENTROPY,
    EXACT_BOX,
    INV_STEP,
    MODE,
    STEP,
    STEPS,
    VARIANCE,
    VARIANCE_INFO,
)
from .raycast import trace2d

__all__ = [
    "MOMENTS",
    "ORDERS",
    "OWN_ROW",
    "STATE",
    "SUB_BINS",
    "WORK_ROWS",
    "Q",
    "distorted_advance",
    "distorted_line",
    "distorted_line_backward",
    "distorted_mi",
    "distorted_node",
    "distorted_nodes",
    "distorted_own",
    "distorted_position",
    "distorted_start",
    "distorted_start_empty",
    "distorted_step",
    "distorted_trace_line_2d",
    "piece_window",
    "regular_piece",
    "work_columns",
]

#: Orders of the Chebyshev interpolants in the kernel tables, stacked by row:
#: rows ``0..3`` are the cubic interpolants, rows ``4..9`` the quintic ones.
ORDERS = (4, 6)
#: Rows of the kernel tables.
Q = sum(ORDERS)
#: Pieces with ``λ dr`` at least this use the quintic tables.
QUINTIC = 0.25
#: Cells wider than this many integration steps are cut into equal pieces.
SUB_BINS = 64
#: A piece is steep when ``λ dr`` reaches this: nearly a point mass on the grid.
STEEP = 0.5
#: ...and then, if ``λ w`` reaches this (what lies behind is seen through
#: ``e^{-λw} <= 0.6``), the node grid is moved to suit its entry.
REGRID_X = 0.5
#: Rows of the ``work`` scratch array (see :func:`work_columns`).
WORK_ROWS = 7
#: Length of the ``state`` array.
STATE = 11
#: Relative size (to the terms ``h(Z)``, ``h(Z|M)`` whose difference it is) within
#: which an MI is rounding of 0 and is returned as 0 (docs/noise.md).
ROUNDING = 1e-12

# state slots (_NEAR: distance from the beam's start to its nearest partly free cell)
_A0, _A1, _A2, _M0, _M1, _M2, _U, _OFF, _HI, _OPEN, _NEAR = range(STATE)
#: ``st[:MOMENTS]`` are the moments ``(A_0, A_1, A_2, M_0, M_1, M_2)`` of the beam.
MOMENTS = 6
# work rows: f_Z and its log, scratch, G = f_R ⋆ (f_N ln f_N) and its scratch
_F, _LF, _E, _KC, _G, _KG, _EG = range(WORK_ROWS)
#: G is kept from this many nodes below a beam's entry up (room for the
#: stencil of :func:`_resample`); the 2-D term needs it on ``z <= dr``.
G_BELOW = 8

# series of G_r(x)/x = Σ_k (-x)^k / (k! (k + r + 1)), used below x = 0.1
_SERIES_X = 0.1
_NSER = 9
_SER = np.array([[1.0 / (math.factorial(k) * (k + r + 1)) for k in range(_NSER)] for r in range(4)])
# ...and of G_4, G_5 below x = 1 (18 terms), where the recurrence would lose r!/x^r
_SERIES_X5 = 1.0
_NSER5 = 18
_SER5 = np.array(
    [[1.0 / (math.factorial(k) * (k + r + 1)) for k in range(_NSER5)] for r in range(4, 6)]
)


def work_columns(K, sub_bins=SUB_BINS):
    """Columns of the ``work`` scratch for ``K = Δ/dr`` (a ring of windows)."""
    window = sub_bins + 2 * K + 4
    return 4 * window


@borrowing_jit
def _write_wall(st, work, wallv, K):
    """Put ``f_Z = f_N`` of a beam into a wall into the buffers.

    The wall sits half a step above node 0 (``U = dr/2``), so the jumps of
    ``f_Z`` at the wall ``± Δ`` fall midway between nodes, where the node
    sum is exact to first order; ``wallv`` holds ``f_N`` at nodes
    ``-K+1 .. K`` (then ``f_N ln f_N`` there: ``G`` of the wall).
    """
    n2 = np.uint64(2 * K)
    for j in range(2 * K):
        ju = np.uint64(j)
        v = wallv[ju]
        work[_F, ju] = v
        work[_LF, ju] = fast_ln(v)
        work[_G, ju] = wallv[n2 + ju]
    st[_OFF] = -K + 1  # node index stored at F[0]
    st[_HI] = K  # highest node written


@jit(inline="always")
def distorted_start(st, work, wallv, params):
    """Reset ``st`` to a beam aimed into a wall (the line's far end): ``Z = N``.

    ``A = (E[I(N)], 0, E[N² I(N)])``, ``M = (1, 0, E[N²])``. The wall's
    ``f_Z`` is written to ``work`` when the first piece needs it.
    """
    K = int(params[STEPS])
    st[_A0] = params[ENTROPY]
    st[_A1] = 0.0
    st[_A2] = params[VARIANCE_INFO]
    st[_M0] = 1.0
    st[_M1] = 0.0
    st[_M2] = params[VARIANCE]
    st[_OPEN] = 0.0
    st[_NEAR] = math.inf  # a wall alone: no 2-D term (see _near_grid)
    st[_OFF] = -K + 1
    st[_HI] = K
    st[_U] = 0.5 * params[STEP]  # the wall, half a step above node 0
    if params[MODE] == EXACT_BOX:
        st[_OFF] = box_start(work)  # the stack of cells behind, see .box


@jit(inline="always")
def distorted_start_empty(st, work, params, u):
    """Reset ``st`` to a beam with nothing beyond (a no-return end, :mod:`.distorted_range`).

    ``A = M = 0`` and an empty buffer (``f_Z = G = 0``, filled on demand), its
    node grid placed so that the end sits at ``u`` (distance before the far
    wall, in the frame of a line's unlimited pass: :func:`distorted_position`).
    """
    for k in range(MOMENTS):
        st[k] = 0.0
    st[_U] = u
    st[_NEAR] = math.inf
    st[_OPEN] = 1.0  # the buffer is valid ...
    if params[MODE] == EXACT_BOX:
        st[_OFF] = box_start_empty(work)
    else:  # ... and empty (zero-filled from below the first piece's window on)
        off = math.floor(u * params[INV_STEP]) - params[STEPS] - 2.0
        st[_OFF] = off
        st[_HI] = off - 1.0


#: The row of ``work`` into which :func:`distorted_own` writes a piece's own density
#: convolved with the noise, on the nodes ``piece_window(...)`` of the piece (after
#: :func:`distorted_step` over a regular piece it holds that piece's, too).
OWN_ROW = _KC


@jit(inline="always")
def regular_piece(lam, w, params):
    """Whether a cell is stepped as one piece on the fixed node grid (partly free,
    not wider than :data:`SUB_BINS` steps, not steep enough to move the grid)."""
    if not (lam > 0.0 and lam < math.inf and w > 0.0) or params[MODE] == EXACT_BOX:
        return False
    dr = params[STEP]
    if w > SUB_BINS * dr:
        return False
    return not (lam * dr >= STEEP and lam * w >= REGRID_X)


@jit(inline="always")
def piece_window(u_lo, u_hi, params):
    """``(mlo, mhi)``: the nodes of the window of a regular piece on ``[u_lo, u_hi]``."""
    inv_dr = params[INV_STEP]
    K = int(params[STEPS])
    j_lo = int(math.floor(u_lo * inv_dr))
    j_hi = int(math.ceil(u_hi * inv_dr)) - 1
    if j_hi < j_lo:
        j_hi = j_lo
    return j_lo - K + 1, j_hi + K


@borrowing_jit
def distorted_own(work, kern, params, lam, u_lo, u_hi, shift, phase, cached):
    """The own density of a piece (rate ``lam``, from ``u_lo`` to its entry ``u_hi``)
    convolved with the noise, as :func:`distorted_step` computes it, into
    ``work[OWN_ROW, t]`` for the nodes ``mlo + t`` of :func:`piece_window` with
    ``t ≡ phase`` modulo ``2**shift`` (only those: ``shift = phase = 0`` gives
    all). For the part of a cell beyond a maximum range, on the coarse nodes of
    :mod:`.distorted_range`. Its scratch row (the other row it writes) keeps the
    kernel of a full bin of the rate ``cached`` (``-1``: none) between calls;
    returns the rate it keeps."""
    dr = params[STEP]
    K = int(params[STEPS])
    n2 = 2 * K
    step = 1 << shift
    inv_h = 2.0 * params[INV_STEP]
    q5 = lam * dr >= QUINTIC
    mlo, mhi = piece_window(u_lo, u_hi, params)
    j_lo = mlo + K - 1
    j_hi = mhi - K
    for t in range(mhi - mlo + 1):
        work[_KC, np.uint64(t)] = 0.0
    scale = 1.0
    j = j_hi
    beta = u_hi
    L = beta - max(u_lo, j * dr)
    if L > 0.0:
        c = (j + 0.5) * dr
        m0, m1, m2, m3, m4, m5, pb = _bin_moments(lam * L, L * inv_h, (beta - c) * inv_h, q5)
        s0 = j - K + 1 - mlo
        d0 = (phase - s0) & (step - 1)
        _combine_every(work, _KC, s0, kern, d0, n2, step, m0, m1, m2, m3, m4, m5, q5)
        scale = pb
    j -= 1
    nfull = j - j_lo
    if nfull > 0:
        if lam != cached:  # the kernel of a full bin (and e^{-λ dr}) depend on the rate alone
            m0, m1, m2, m3, m4, m5, rho = _bin_moments(lam * dr, 2.0, 1.0, q5)
            _combine(work, _E, 0, kern, 0, 0, n2, m0, m1, m2, m3, m4, m5, q5, False)
            work[_E, np.uint64(n2)] = rho
            cached = lam
        rho = work[_E, np.uint64(n2)]
        for _ in range(nfull):
            sb = j - K + 1 - mlo
            s = np.uint64(sb)
            for d in range((phase - sb) & (step - 1), n2, step):
                du = np.uint64(d)
                work[_KC, s + du] += scale * work[_E, du]
            scale *= rho
            j -= 1
    if j >= j_lo:
        beta = (j + 1) * dr
        L = beta - u_lo
        if L > 0.0:
            c = (j + 0.5) * dr
            m0, m1, m2, m3, m4, m5, pb = _bin_moments(lam * L, L * inv_h, (beta - c) * inv_h, q5)
            s0 = j - K + 1 - mlo
            d0 = (phase - s0) & (step - 1)
            _combine_every(
                work,
                _KC,
                s0,
                kern,
                d0,
                n2,
                step,
                m0 * scale,
                m1 * scale,
                m2 * scale,
                m3 * scale,
                m4 * scale,
                m5 * scale,
                q5,
            )
    return cached


@jit(inline="always")
def _combine_every(out, row, start, kern, d0, n2, step, a0, a1, a2, a3, a4, a5, quintic):
    """:func:`_combine` of ``f_N`` (accumulating) for every ``step``-th tap from ``d0``."""
    s = np.uint64(start)
    r = np.uint64(row)
    k = np.uint64(4) if quintic else np.uint64(0)
    for d in range(d0, n2, step):
        du = np.uint64(d)
        out[r, s + du] += _taps(kern, k, du, a0, a1, a2, a3, a4, a5, quintic)


@jit(inline="always")
def _taps(kern, k, du, a0, a1, a2, a3, a4, a5, quintic):
    """``Σ_q a_q kern[k + q, du]`` over ``q < 6`` (``quintic``) or ``q < 4``."""
    v = (
        a0 * kern[k, du]
        + a1 * kern[k + np.uint64(1), du]
        + a2 * kern[k + np.uint64(2), du]
        + a3 * kern[k + np.uint64(3), du]
    )
    if quintic:
        v = v + a4 * kern[k + np.uint64(4), du] + a5 * kern[k + np.uint64(5), du]
    return v


@jit(inline="always")
def distorted_nodes(st, work, wallv, params, m0, shift, count, dst, row_f, row_lf, d0):
    """Copy ``f_Z`` and ``ln f_Z`` of the beam of ``st`` at the nodes
    ``m0 + (t << shift)``, ``t < count``, into ``dst[row_f, d0 + t]`` and
    ``dst[row_lf, d0 + t]``, as :func:`distorted_node` reads them (a plain
    strided copy where they lie in the buffer)."""
    off = int(st[_OFF])
    if st[_OPEN] != 0.0 and m0 >= off:
        # the nodes up to the highest written, then zeros
        n_in = min(count, max(0, ((int(st[_HI]) - m0) >> shift) + 1))
        src = m0 - off
        rf = np.uint64(row_f)
        rl = np.uint64(row_lf)
        for t in range(n_in):
            su = np.uint64(src + (t << shift))
            du = np.uint64(d0 + t)
            dst[rf, du] = work[_F, su]
            dst[rl, du] = work[_LF, su]
        for t in range(n_in, count):
            du = np.uint64(d0 + t)
            dst[rf, du] = 0.0
            dst[rl, du] = 0.0
        return
    for t in range(count):
        f, lf = distorted_node(st, work, wallv, params, m0 + (t << shift))
        du = np.uint64(d0 + t)
        dst[row_f, du] = f
        dst[row_lf, du] = lf


@jit(inline="always")
def distorted_node(st, work, wallv, params, m):
    """``(f_Z, ln f_Z)`` of the beam of ``st`` at node ``m`` of its grid, and ``(0, 0)``
    where ``f_Z`` is 0 (nodes never written; ``ln`` is that of the node grid's
    buffer, finite). The wall of a beam whose buffer is not written yet (only free
    cells since the wall) is read from ``wallv``. Node grid only (not
    :data:`EXACT_BOX`); for the range kernel (:mod:`.distorted_range`)."""
    if st[_OPEN] == 0.0:
        t = m + int(params[STEPS]) - 1
        if t < 0 or t >= wallv.shape[0] // 2:
            return 0.0, 0.0
        v = wallv[np.uint64(t)]
        return v, fast_ln(v)
    off = int(st[_OFF])
    if m < off or m > int(st[_HI]):
        return 0.0, 0.0
    mu = np.uint64(m - off)
    return work[_F, mu], work[_LF, mu]


@jit(inline="always")
def distorted_position(st):
    """Where the beam of ``st`` starts: distance before the far wall in the frame of
    its node grid (see :func:`distorted_start_empty`)."""
    return st[_U]


@jit(inline="always")
def _exp_moments(x, quintic):
    """``(e^{-x}, G_0..G_5)`` with ``G_r = γ(r+1, x)/x^r = x ∫_0^1 e^{-xs} s^r ds``.

    ``G_4``, ``G_5`` only when ``quintic`` (else zero). A short alternating
    series below ``x = 0.1`` (9 terms, relative error < 1e-13; 18 terms below
    ``x = 1`` for ``G_4``, ``G_5``), the upward recurrence
    ``G_r = r G_{r-1}/x - e^{-x}`` above (error amplification ``r!/x^r`` <= 6e3
    for ``G_3`` at ``x = 0.1``, <= 120 for ``G_5`` at ``x = 1``). Cheaper than
    :func:`.recursion.gamma_terms`, which the MI itself needs to full
    precision; bin moments only feed the kernel.
    """
    p = math.exp(-x)
    g4 = 0.0
    g5 = 0.0
    if quintic and x < _SERIES_X5:
        y = -x
        s4 = _SER5[0, _NSER5 - 1]
        s5 = _SER5[1, _NSER5 - 1]
        for k in range(_NSER5 - 2, -1, -1):
            s4 = s4 * y + _SER5[0, k]
            s5 = s5 * y + _SER5[1, k]
        g4 = x * s4
        g5 = x * s5
    if x < _SERIES_X:
        y = -x
        s0 = _SER[0, _NSER - 1]
        s1 = _SER[1, _NSER - 1]
        s2 = _SER[2, _NSER - 1]
        s3 = _SER[3, _NSER - 1]
        for k in range(_NSER - 2, -1, -1):
            s0 = s0 * y + _SER[0, k]
            s1 = s1 * y + _SER[1, k]
            s2 = s2 * y + _SER[2, k]
            s3 = s3 * y + _SER[3, k]
        return p, x * s0, x * s1, x * s2, x * s3, g4, g5
    ix = 1.0 / x
    g0 = 1.0 - p
    g1 = g0 * ix - p
    g2 = 2.0 * g1 * ix - p
    g3 = 3.0 * g2 * ix - p
    if quintic and x >= _SERIES_X5:
        g4 = 4.0 * g3 * ix - p
        g5 = 5.0 * g4 * ix - p
    return p, g0, g1, g2, g3, g4, g5


@jit(inline="always")
def _bin_moments(x, L_over_h, delta_hat, quintic):
    """Scaled moments ``∫ λe^{-λv} ((δ - v)/h)^q dv`` over ``v ∈ [0, L]``.

    ``q < 4``, or ``q < 6`` when ``quintic`` (else ``m4 = m5 = 0``); ``x = λL``,
    ``L_over_h = L/h`` and ``delta_hat = δ/h`` with ``h = dr/2``. Returns
    ``(m0, m1, m2, m3, m4, m5, e^{-x})``.
    """
    p, g0, g1, g2, g3, g4, g5 = _exp_moments(x, quintic)
    lh = L_over_h
    c1 = lh * g1
    c2 = lh * lh * g2
    c3 = lh * lh * lh * g3
    d = delta_hat
    m0 = g0
    m1 = d * g0 - c1
    m2 = d * (d * g0 - 2.0 * c1) + c2
    m3 = d * (d * (d * g0 - 3.0 * c1) + 3.0 * c2) - c3
    m4 = 0.0
    m5 = 0.0
    if quintic:
        c4 = lh * lh * lh * lh * g4
        c5 = lh * lh * lh * lh * lh * g5
        m4 = d * (d * (d * (d * g0 - 4.0 * c1) + 6.0 * c2) - 4.0 * c3) + c4
        m5 = d * (d * (d * (d * (d * g0 - 5.0 * c1) + 10.0 * c2) - 10.0 * c3) + 5.0 * c4) - c5
    return m0, m1, m2, m3, m4, m5, p


@jit(inline="always")
def _combine(out, row, start, kern, krow, d0, n2, a0, a1, a2, a3, a4, a5, quintic, accumulate):
    """``out[row, start + d] (+)= Σ_q a_q kern[krow + q, d]`` for taps ``d0 <= d < 2K``
    of one bin.

    Rows ``krow + 0..3`` of ``kern`` are the cubic interpolants, ``krow + 4..9``
    the quintic ones (used with all six moments when ``quintic``); ``krow`` is
    0 for ``f_N`` and :data:`Q` for ``f_N ln f_N``.
    """
    s = np.uint64(start)
    r = np.uint64(row)
    k = np.uint64(krow)
    if quintic:
        k4 = k + np.uint64(4)
        for d in range(d0, n2):
            du = np.uint64(d)
            v = _taps(kern, k4, du, a0, a1, a2, a3, a4, a5, True)
            if accumulate:
                out[r, s + du] += v
            else:
                out[r, s + du] = v
    else:
        for d in range(d0, n2):
            du = np.uint64(d)
            v = _taps(kern, k, du, a0, a1, a2, a3, 0.0, 0.0, False)
            if accumulate:
                out[r, s + du] += v
            else:
                out[r, s + du] = v


@jit
def _ramp_offset(a):
    """Where a steep piece's entry should sit between nodes, in steps.

    Seen through the truncation jumps of ``f_N``, a piece of rate λ makes
    ``f_Z`` ramp like ``1 - e^{-λs}`` away from its entry ``± Δ``. The node
    sum of a ramp whose start lies ``θ`` steps above the next node errs by
    ``J dr (1/2 - θ + 1/a - e^{-aθ}/(1 - e^{-a}))`` (``a = λ dr``); this returns
    the ``θ`` that zeroes it (``1/2`` for a sharp jump, ``1/2 + 1/a`` for
    large ``a``), by Newton's method.
    """
    if a > 40.0:
        return 0.5 + 1.0 / a
    q = 1.0 / -math.expm1(-a)
    th = 0.5 + 1.0 / a
    if th > 1.0:
        th = 1.0
    for _ in range(30):
        e = math.exp(-a * th) * q
        f = 0.5 - th + 1.0 / a - e
        df = -1.0 + a * e
        step = f / df
        th -= step
        if abs(step) < 1e-13:
            break
    return th


@borrowing_jit
def _resample(work, row, with_log, phi, m_from, m_to, lo, off, hi):
    """Re-sample the buffered ``f_Z`` (``row`` :data:`_F`, with its log) or ``G``
    (row :data:`_G`) on nodes shifted by ``phi`` steps.

    Node ``m`` of the new grid sits where the old grid had ``m + phi``; the
    value comes from 6-point (quintic) Lagrange interpolation of the old
    nodes (zero above ``hi``, clamped below ``lo >= off``, the lowest valid
    node), for ``m_from <= m <= m_to``.

    Why: a steep cell (``λ dr >= STEEP``) is nearly a point mass, and the
    truncation jumps of ``f_N`` then make ``f_Z`` ramp steeply at its entry
    ``± Δ``; the node sum errs to first order in ``dr`` unless the ramps sit
    at the right place between nodes (:func:`_ramp_offset`), as walls do.
    Moving the grid costs the interpolation error of the buffer, which
    enters multiplied by ``e^{-λw} <= e^{-REGRID_X}``.
    """
    if m_to < m_from:
        return
    base = int(math.floor(phi))
    t = phi - base
    # Lagrange weights on the nodes -2..3 around t in [0, 1)
    tm2 = t + 2.0
    tm1 = t + 1.0
    tp1 = t - 1.0
    tp2 = t - 2.0
    tp3 = t - 3.0
    c0 = -tm1 * t * tp1 * tp2 * tp3 / 120.0
    c1 = tm2 * t * tp1 * tp2 * tp3 / 24.0
    c2 = -tm2 * tm1 * tp1 * tp2 * tp3 / 12.0
    c3 = tm2 * tm1 * t * tp2 * tp3 / 12.0
    c4 = -tm2 * tm1 * t * tp1 * tp3 / 24.0
    c5 = tm2 * tm1 * t * tp1 * tp2 / 120.0
    n_old = m_to + 5 - m_from + 1
    # copy the old values the stencils need into the KC row
    ru = np.uint64(row)
    first = m_from + base - 2
    for q in range(n_old):
        i = first + q
        if i > hi:
            v = 0.0
        elif i < lo:
            v = work[ru, np.uint64(lo - off)]
        else:
            v = work[ru, np.uint64(i - off)]
        work[_KC, np.uint64(q)] = v
    for m in range(m_from, m_to + 1):
        q = np.uint64(m - m_from)
        v = (
            c0 * work[_KC, q]
            + c1 * work[_KC, q + np.uint64(1)]
            + c2 * work[_KC, q + np.uint64(2)]
            + c3 * work[_KC, q + np.uint64(3)]
            + c4 * work[_KC, q + np.uint64(4)]
            + c5 * work[_KC, q + np.uint64(5)]
        )
        mu = np.uint64(m - off)
        if with_log:
            v = v if v > 0.0 else 0.0
            work[ru, mu] = v
            work[_LF, mu] = fast_ln(v)
        else:
            work[ru, mu] = v


@jit(inline="always")
def _piece(st, work, kern, wallv, params, lam, w, dimension):
    """Advance the state over one piece (rate ``lam`` finite > 0, width ``w``).

    In 2-D it also carries ``G = f_R ⋆ (f_N ln f_N)`` on the nodes from
    :data:`G_BELOW` below the entry up (the beam's readings ``z < 0``), for
    :func:`_near_grid`.
    """
    dr = params[STEP]
    K = int(params[STEPS])
    n2 = 2 * K
    cap = work.shape[1]
    g2 = dimension == 2
    if st[_OPEN] == 0.0:
        _write_wall(st, work, wallv, K)
        st[_OPEN] = 1.0
    inv_dr = params[INV_STEP]
    inv_h = 2.0 * inv_dr
    u_lo = st[_U]  # far boundary of the piece (distance before the wall)
    u_hi = u_lo + w  # where the beam enters the piece
    x = lam * w
    # lowest node where G is valid (it was kept from G_BELOW below the old entry)
    g_lo_old = int(math.floor(u_lo * inv_dr)) - G_BELOW
    # a piece whose density varies within a step meets the kernel nearly
    # pointwise, where the cubic interpolant's error does not average out
    q5 = lam * dr >= QUINTIC
    phi = 0.0
    if lam * dr >= STEEP and x >= REGRID_X:
        # a steep piece hiding what lies behind it: move the node grid so that
        # its entry sits half a step off a node (see _resample)
        t0 = u_hi * inv_dr - _ramp_offset(lam * dr)
        phi = t0 - math.floor(t0 + 0.5)  # in [-1/2, 1/2)
        u_lo -= phi * dr
        u_hi = u_lo + w
        st[_U] = u_lo
    j_lo = int(math.floor(u_lo * inv_dr))
    j_hi = int(math.ceil(u_hi * inv_dr)) - 1
    if j_hi < j_lo:
        j_hi = j_lo
    mlo = j_lo - K + 1
    mhi = j_hi + K
    nn = mhi - mlo + 1
    # G is needed from G_BELOW below the new entry up
    mg = int(math.floor(u_hi * inv_dr)) - G_BELOW
    if mg < mlo:
        mg = mlo
    tg = mg - mlo  # first E-row index of G
    # ---- ring buffer: make room for nodes mlo..mhi
    off = int(st[_OFF])
    hi = int(st[_HI])
    if hi < mlo - 1:
        hi = mlo - 1  # nothing valid is left inside the window
    if mhi - off >= cap:
        src = np.uint64(mlo - off)
        for t in range(hi - mlo + 1):
            tu = np.uint64(t)
            work[_F, tu] = work[_F, src + tu]
            work[_LF, tu] = work[_LF, src + tu]
            work[_G, tu] = work[_G, src + tu]
        off = mlo
        st[_OFF] = off
    hi_old = hi
    if mhi > hi:
        z0u = np.uint64(hi + 1 - off)
        for t in range(mhi - hi):
            tu = np.uint64(t)
            work[_F, z0u + tu] = 0.0
            work[_LF, z0u + tu] = 0.0
            work[_G, z0u + tu] = 0.0
        hi = mhi
        st[_HI] = hi
    if phi != 0.0:
        _resample(work, _F, True, phi, mlo, min(hi_old + 1, mhi), off, off, hi_old)
        if g2:
            lo = max(g_lo_old, off)
            _resample(work, _G, False, phi, mg, min(hi_old + 1, mhi), lo, off, hi_old)
    # ---- E: the piece's own density convolved with the noise, at nodes mlo..mhi
    # (and in 2-D its convolution with f_N ln f_N at nodes mg..mhi, row _EG)
    for t in range(nn):
        work[_E, np.uint64(t)] = 0.0
    if g2:
        for t in range(tg, nn):
            work[_EG, np.uint64(t)] = 0.0
    # bins from the entry (top, u_hi) downwards; scale = e^{-λ (u_hi - β)}
    scale = 1.0
    j = j_hi
    beta = u_hi
    alpha = max(u_lo, j * dr)
    L = beta - alpha
    if L > 0.0:
        c = (j + 0.5) * dr
        m0, m1, m2, m3, m4, m5, pb = _bin_moments(lam * L, L * inv_h, (beta - c) * inv_h, q5)
        s0 = j - K + 1 - mlo
        _combine(work, _E, s0, kern, 0, 0, n2, m0, m1, m2, m3, m4, m5, q5, True)
        if g2 and tg - s0 < n2:
            d0 = max(0, tg - s0)
            _combine(work, _EG, s0, kern, Q, d0, n2, m0, m1, m2, m3, m4, m5, q5, True)
        scale = pb
    j -= 1
    nfull = j - j_lo  # full bins j_hi-1 .. j_lo+1
    if nfull > 0:
        m0, m1, m2, m3, m4, m5, rho = _bin_moments(lam * dr, 2.0, 1.0, q5)
        _combine(work, _KC, 0, kern, 0, 0, n2, m0, m1, m2, m3, m4, m5, q5, False)
        # G taps of the full bins start at d0 = tg - s (largest for the lowest bin)
        dg = max(0, tg - (j - K + 1 - mlo))
        if g2 and dg < n2:
            _combine(work, _KG, 0, kern, Q, dg, n2, m0, m1, m2, m3, m4, m5, q5, False)
        for _ in range(nfull):
            sb = j - K + 1 - mlo
            s = np.uint64(sb)
            for d in range(n2):
                du = np.uint64(d)
                work[_E, s + du] += scale * work[_KC, du]
            if g2 and tg - sb < n2:
                for d in range(max(0, tg - sb), n2):
                    du = np.uint64(d)
                    work[_EG, s + du] += scale * work[_KG, du]
            scale *= rho
            j -= 1
    if j >= j_lo:  # bottom bin: [u_lo, (j_lo + 1) dr]
        beta = (j + 1) * dr
        L = beta - u_lo
        if L > 0.0:
            c = (j + 0.5) * dr
            m0, m1, m2, m3, m4, m5, pb = _bin_moments(lam * L, L * inv_h, (beta - c) * inv_h, q5)
            m0 *= scale
            m1 *= scale
            m2 *= scale
            m3 *= scale
            m4 *= scale
            m5 *= scale
            s0 = j - K + 1 - mlo
            _combine(work, _E, s0, kern, 0, 0, n2, m0, m1, m2, m3, m4, m5, q5, True)
            if g2 and tg - s0 < n2:
                d0 = max(0, tg - s0)
                _combine(work, _EG, s0, kern, Q, d0, n2, m0, m1, m2, m3, m4, m5, q5, True)
            scale *= pb
    p = scale  # e^{-λw}, the product of the bins' factors
    # ---- f_Z of a = E + p f_Z of b, its log, and the window integrand Δφ
    o = np.uint64(mlo - off)
    for t in range(nn):
        tu = np.uint64(t)
        fb = work[_F, o + tu]
        ev = work[_E, tu]
        work[_KC, tu] = ev  # keep E for its moments
        v = ev + p * fb
        v = v if v > 0.0 else 0.0
        lv = fast_ln(v)
        # φ(p f_b) - φ(f_a), φ(f) = f ln f, ln(p f_b) = ln f_b - λw
        work[_E, tu] = p * fb * (work[_LF, o + tu] - x) - v * lv
        work[_F, o + tu] = v
        work[_LF, o + tu] = lv
    if g2:  # G of a = its own part + p G of b
        for t in range(tg, nn):
            tu = np.uint64(t)
            work[_G, o + tu] = work[_EG, tu] + p * work[_G, o + tu]
    # node sums of Δφ z^k (s) and E z^k (e), with node t at z = z0 - t dr
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    e0 = 0.0
    e1 = 0.0
    e2 = 0.0
    if dimension == 1:
        for t in range(nn):
            tu = np.uint64(t)
            s0 += work[_E, tu]
            e0 += work[_KC, tu]
    elif dimension == 2:
        for t in range(nn):
            tu = np.uint64(t)
            dlt = work[_E, tu]
            ev = work[_KC, tu]
            s0 += dlt
            s1 += dlt * t
            e0 += ev
            e1 += ev * t
    else:
        for t in range(nn):
            tu = np.uint64(t)
            dlt = work[_E, tu]
            ev = work[_KC, tu]
            q = dlt * t
            r = ev * t
            s0 += dlt
            s1 += q
            s2 += q * t
            e0 += ev
            e1 += r
            e2 += r * t
    z0 = u_hi - mlo * dr
    W0 = s0 * dr
    W1 = (z0 * s0 - dr * s1) * dr
    W2 = (z0 * z0 * s0 - 2.0 * z0 * dr * s1 + dr * dr * s2) * dr
    V0 = e0 * dr
    V1 = (z0 * e0 - dr * e1) * dr
    V2 = (z0 * z0 * e0 - 2.0 * z0 * dr * e1 + dr * dr * e2) * dr
    _advance(st, w, p, x, W0, W1, W2, V0, V1, V2, dimension)
    st[_U] = u_hi


@jit(inline="always")
def _advance(st, w, p, x, W0, W1, W2, V0, V1, V2, dimension):
    """The recursion over one piece (Lemma 3.6 and Corollary 3.3 on node sums).

    ``A_k ← p Σ_i C(k,i) w^{k-i} (A_i + λw M_i) + W_k`` and
    ``M_k ← p Σ_i C(k,i) w^{k-i} M_i + V_k``, with ``W``/``V`` the window's
    node sums of ``Δφ z^k`` and ``E z^k``.
    """
    A0 = st[_A0]
    A1 = st[_A1]
    A2 = st[_A2]
    M0 = st[_M0]
    M1 = st[_M1]
    M2 = st[_M2]
    ww = w * w
    if dimension >= 3:
        Z2 = M2 + 2.0 * w * M1 + ww * M0
        st[_A2] = p * (A2 + 2.0 * w * A1 + ww * A0 + x * Z2) + W2
        st[_M2] = p * Z2 + V2
    if dimension >= 2:
        Z1 = M1 + w * M0
        st[_A1] = p * (A1 + w * A0 + x * Z1) + W1
        st[_M1] = p * Z1 + V1
    st[_A0] = p * (A0 + x * M0) + W0
    st[_M0] = p * M0 + V0


@jit(inline="always")
def _free(st, w, dimension):
    """Advance over a free piece (λ = 0): shift the moments, f_Z unchanged."""
    _advance(st, w, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, dimension)
    st[_U] = st[_U] + w


@jit(inline="always")
def _near_grid(st, work, params):
    """The 2-D term of readings ``z < 0``: ``2∫_{-Δ}^0 |z| [G(z) − φ(f_Z(z))] dz``.

    The volume element of a reading ``z`` is ``|z|`` (a reading ``z < 0`` is a
    point ``|z|`` behind the sensor); the recursion's moments carry ``z``, and
    ``|z| − z = 2|z|`` below 0 adds ``−2∫_{z<0} |z| φ(f_Z)`` to ``h(Z)`` and
    ``−2∫_{z<0} |z| G`` to ``h(Z|M)``, with ``G = f_R ⋆ (f_N ln f_N)``
    (``G − φ(f_Z) = f_Z KL(f_{R|z} ‖ f_R) >= 0``). Node sum over the nodes
    ``z < 0`` plus the Euler–Maclaurin term of the kink of ``|z|`` at ``z = 0``
    (``θ`` steps above the first node below it): ``dr² D(0) B_2(θ)``, ``B_2`` the
    Bernoulli polynomial, ``D(0)`` interpolated between the nodes beside 0.
    """
    dr = params[STEP]
    K = int(params[STEPS])
    off = int(st[_OFF])
    hi = int(st[_HI])
    x = st[_U] * params[INV_STEP]
    fl = int(math.floor(x))
    m0 = fl + 1  # first node with z < 0
    if fl > hi:
        return 0.0
    top = fl + K + 1
    if top > hi:
        top = hi
    s = 0.0
    for m in range(m0, top + 1):
        mu = np.uint64(m - off)
        s += (m - x) * (work[_G, mu] - work[_F, mu] * work[_LF, mu])
    d_below = 0.0
    if m0 <= hi:
        mu = np.uint64(m0 - off)
        d_below = work[_G, mu] - work[_F, mu] * work[_LF, mu]
    d_above = d_below
    if fl >= off:
        mu = np.uint64(fl - off)
        d_above = work[_G, mu] - work[_F, mu] * work[_LF, mu]  # z in [0, dr)
    th = m0 - x  # z of node m0 is -th dr, th in (0, 1]
    d_zero = th * d_above + (1.0 - th) * d_below
    return dr * dr * (2.0 * s + d_zero * (th * th - th + 1.0 / 6.0))


@jit(inline="always")
def _rounded(mi, size):
    """``mi``, or 0 where it is of rounding size against ``size`` (the terms whose
    difference it is): the MI of a beam is ``>= 0``, and a difference of two
    computed entropies that are equal to rounding is 0 (docs/noise.md)."""
    if abs(mi) <= ROUNDING * size:
        return 0.0
    return mi


@borrowing_jit
def _wide_cell(st, work, kern, wallv, params, lam, w, dimension):
    """A cell wider than :data:`SUB_BINS` steps: equal pieces of the same rate."""
    pieces = int(math.ceil(w / (SUB_BINS * params[STEP])))
    ws = w / pieces
    for _ in range(pieces):
        _piece(st, work, kern, wallv, params, lam, ws, dimension)


@jit(inline="always")
def distorted_step(st, work, kern, wallv, params, lam, w, dimension):
    """Advance the state over one cell and return the MI of a beam entering it.

    Parameters
    ----------
    st, work : float64 arrays
        State (length :data:`STATE`) and scratch (``(WORK_ROWS, cols)``, see
        :func:`work_columns`), initialised by :func:`distorted_start`.
    kern : float64 array, shape (Q, 2K)
        Chebyshev kernel tables of the noise (built by :mod:`rangemi.noise`).
    wallv : float64 array, shape (2K,)
        ``f_N`` at the nodes ``-K+1..K`` seen from a wall half a step above
        node 0: ``f_N((m - 1/2) dr)``.
    params : float64 array
        See :data:`PARAMS` (built by :func:`rangemi.noise.noise_tables`).
    lam, w : float
        Rate (``inf`` = occupied) and width of the beam in the cell.
    dimension : int
        1, 2 or 3 (volume element ``r^(n-1)``).

    Returns
    -------
    float
        ``h(Z) − h(Z|M)`` (per unit dθ) of a beam starting at the cell entry.
    """
    distorted_advance(st, work, kern, wallv, params, lam, w, dimension)
    if lam == math.inf:
        return 0.0
    return distorted_mi(st, work, params, dimension)


@jit(inline="always")
def distorted_advance(st, work, kern, wallv, params, lam, w, dimension):
    """:func:`distorted_step` without the MI: only the state, for a beam whose MI
    is not wanted at this cell (the zone re-run of :mod:`.distorted_range`)."""
    exact = params[MODE] == EXACT_BOX
    if lam == 0.0:
        if w > 0.0:
            _free(st, w, dimension)
            st[_NEAR] += w
    elif lam == math.inf:
        distorted_start(st, work, wallv, params)
        return
    elif w > 0.0:
        if exact:
            p, x, W0, W1, W2, V0, V1, V2 = box_piece(work, int(st[_OFF]), params, lam, w, dimension)
            _advance(st, w, p, x, W0, W1, W2, V0, V1, V2, dimension)
        elif w > SUB_BINS * params[STEP]:
            _wide_cell(st, work, kern, wallv, params, lam, w, dimension)
        else:
            _piece(st, work, kern, wallv, params, lam, w, dimension)
        st[_NEAR] = 0.0
    if exact and w > 0.0:  # the cell joins the stack of cells behind the next one
        st[_OFF] = box_push(work, int(st[_OFF]), lam, w, 2.0 * params[STEPS] * params[STEP])


@jit(inline="always")
def distorted_mi(st, work, params, dimension):
    """The MI (per unit dθ) of the beam whose state ``st`` / ``work`` hold.

    Lemma 3.4 with ``E[R^k] = E[Z^k]`` (``− E[N²]`` for ``k = 2``) from the node
    sums; in 2-D plus the term of the readings ``z < 0`` (:func:`_near_grid`,
    :func:`rangemi.kernels.box.box_near`) while a partly free cell lies within
    ``Δ`` (and two steps) of the start. A result of rounding size
    (:data:`ROUNDING` of the terms it is the difference of) is 0.
    """
    EI = params[ENTROPY]
    if dimension == 1:
        mi = st[_A0] - EI * st[_M0]
        return _rounded(mi, abs(st[_A0]) + abs(EI * st[_M0]))
    if dimension == 2:
        mi = st[_A1] - EI * st[_M1]
        size = abs(st[_A1]) + abs(EI * st[_M1])
        if st[_NEAR] < (params[STEPS] + 2.0) * params[STEP]:
            c = 0.0
            if params[MODE] == EXACT_BOX:
                c = box_near(work, int(st[_OFF]), params)
            elif st[_OPEN] != 0.0:
                c = _near_grid(st, work, params)
            mi += c
            size += abs(c)
        return _rounded(mi, size)
    mi = st[_A2] - EI * (st[_M2] - params[VARIANCE] * st[_M0]) - params[VARIANCE_INFO] * st[_M0]
    size = abs(st[_A2]) + abs(EI * st[_M2]) + abs(params[VARIANCE_INFO] * st[_M0])
    return _rounded(mi, size)


@borrowing_jit
def distorted_line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, out):
    """Algorithm 2 along one line of cells given in beam order.

    ``rate[i]``/``width[i]`` describe the i-th cell from the sensor outward
    (``inf`` = occupied); beyond cell ``n-1`` lies an occupied wall. Cells are
    processed from ``n-1`` down to 0; ``out[i] = dtheta * MI`` of a beam that
    starts where the line enters cell ``i``. Allocation-free: ``st`` and
    ``work`` are caller scratch (see :func:`distorted_step`).
    """
    _line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, out, False)


@borrowing_jit
def _line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, out, backward):
    distorted_start(st, work, wallv, params)
    for k in range(n):
        i = k if backward else n - 1 - k
        out[i] = dtheta * distorted_step(
            st, work, kern, wallv, params, rate[i], width[i], dimension
        )


@borrowing_jit
def distorted_line_backward(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, out):
    """As :func:`distorted_line` with the cells in backward order (farthest first).

    Suits sweeps that trace each line from its far end, like
    :mod:`rangemi.kernels.sweep`: ``out[i]`` belongs to ``rate[i]``.
    """
    _line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, out, True)


@borrowing_jit
def distorted_trace_line_2d(
    rate, ny, nx, ux, uy, x0, y0, wt, out, idx, wid, kern, wallv, params, st, work, dimension
):
    """Trace one 2-D line backwards from ``(x0, y0)`` and add ``wt`` × its MI to its cells.

    The Algorithm 2 twin of the Algorithm 1 sweep's line step
    (:func:`rangemi.kernels.sweep._sweep_line`): ``rate`` is flat ``[y, x]``
    in cell units, ``idx``/``wid`` the traversal scratch, ``st``/``work``
    the kernel scratch of one worker. ``dimension`` 2 (volume element) or 1
    (none, Remark 3.1).
    """
    m = trace2d(ny, nx, x0, y0, -ux, -uy, np.inf, idx, wid)
    distorted_start(st, work, wallv, params)
    for i in range(m):
        j = idx[i]
        out[j] += wt * distorted_step(st, work, kern, wallv, params, rate[j], wid[i], dimension)
