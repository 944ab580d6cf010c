"""Algorithm 2 with a maximum range: the no-return symbol, along one line (issue 15).

Only arrays and scalars, lengths in the tables' unit (cells for the sweeps),
like :mod:`.distorted`. The API and the sweeps pass ``reach`` = the maximum
range ``r_max`` in that unit (``inf``: none).

What is computed
----------------
The sensor reports ``Y = R + N`` when the true range ``R < r_max`` and a
distinct **no-return symbol** when ``R >= r_max`` (what lidars do: no return
within range is a special value, not a noisy ``r_max``). The symbol has
probability ``P = P(R >= r_max)``, a function of the map alone, and the weight
``r_max^(n-1)`` of "free up to r_max"; so, with ``f^c = (f_R 1_{R < r_max}) ⋆ f_N``,

    I = −∫ φ(f^c) |z|^(n−1) dz − E[h(N + R); R < r_max] − P ln P r_max^(n−1)

(``φ(f) = f ln f``). Beams that meet an occupied cell (or the map edge) before
``r_max`` never reach it: their MI is the unlimited one. A wall exactly at
``r_max`` is beyond range (``R = r_max`` is the symbol).

How
---
Walking the line from its far end (as :func:`.distorted.distorted_line`
does), the state of a beam is affine in the state behind it, with the linear
part ``p T(w) ⊗ U(λw)`` of :func:`.distorted._advance` and an offset (the
window integrals) that depends only on the cells within ``w + 2Δ`` of the
cell's entry (Lemma 3.6). For the beam starting at cell ``i`` with its cut at
``c = s_i + r_max`` inside cell ``j``:

* cells whose windows end ``2Δ`` (and two steps) before ``c`` have the offsets
  of the unlimited line; the others, ``l0 .. j`` (the *zone*), see the cut;
* so the truncated state at ``i`` is the unlimited one plus the linear part
  from ``i`` to ``l0`` applied to ``T − S_{l0}``: ``T`` the state of the
  truncated world at ``l0`` (the zone re-run with Algorithm 2's own step from
  an empty end at the cut: nothing beyond), ``S_{l0}`` the unlimited state
  there. The MI is linear in the state (Lemma 3.4), so
  ``I_i = I_i^∞ + lin(P T(W) ⊗ U(L) (T − S_{l0})) − P ln P r_max^(n−1)``;
* the re-run is placed on the unlimited pass's node grid (its end at the
  cut's position in that frame), so on the nodes below ``c − Δ`` it adds the
  same values as the unlimited pass and ``T − S_{l0}`` holds only what the cut
  changes. When the zone reaches the start (``r_max < 2Δ`` + a cell), the
  re-run is the whole truncated beam.

Exact shortcuts: the beam meets an occupied cell or the map edge before the
cut → the unlimited MI; no range mass before the cut (only free cells) → 0;
an opaque stretch (``e^{-λw} = 0``) before the zone → unlimited.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit
from .distorted import (
    DPHI_ROW,
    MOMENTS,
    OWN_ROW,
    STATE,
    SUB_BINS,
    WORK_ROWS,
    distorted_line,
    distorted_own,
    distorted_position,
    distorted_start,
    distorted_start_empty,
    distorted_step,
    piece_window,
    regular_piece,
)
from .fastlog import fast_ln
from .params import ENTROPY, EXACT_BOX, INV_STEP, MODE, STEP, STEPS, VARIANCE, VARIANCE_INFO

__all__ = [
    "RANGE_ROWS",
    "distorted_line_range",
    "distorted_line_range_rerun",
    "distorted_range_walk",
    "range_columns",
    "range_scratch",
]

# rows of work[2] (one column per cell boundary of the line, beam order):
# distance from the line's start, optical depth since the last occupied cell,
# the unlimited pass's node frame and whether a cell's window is kept, then
# the unlimited moments after each cell
_S, _X, _UA, _KEPT, _MOM = 0, 1, 2, 3, 4
#: Rows of each plane of the range kernel's ``work``.
RANGE_ROWS = max(WORK_ROWS, _MOM + MOMENTS)
#: Round-off bound (relative to the terms it is the difference of) within which
#: a range-limited MI is 0, as for :data:`.distorted.ROUNDING`.
_ROUNDING = 1e-12
#: A wall this close to the cut (relative to the range), to rounding of the sums
#: of widths that place both, is at the cut: beyond range.
_AT_CUT = 1e-12
# work[0]: the line's own scratch; work[1]: the zone's (re-run or replay, with
# the replayed f^c and its log in rows _FC, _LFC); work[2]: per cell; work[3]:
# the ring of kept windows (cell l in slot l % ring: E then Δφ, 2 * _window(params)
# columns per slot, slots packed along the rows)
_FC, _LFC = WORK_ROWS - 2, WORK_ROWS - 1


@jit(inline="always")
def _window(params):
    """Most nodes in the window of a regular piece (``SUB_BINS + 2K + 2``)."""
    return SUB_BINS + 2 * int(params[STEPS]) + 2


@jit(inline="always")
def _ring(params, reach):
    """Slots of the ring of kept windows: every cell a line crosses between a start and
    the end of its zone (3-D lines cross at most ``1.74 L + 3`` unit cells in ``L``)."""
    if params[MODE] == EXACT_BOX or not reach < math.inf:
        return 0
    span = reach + 2.0 * params[STEPS] * params[STEP] + 2.0 * params[STEP] + 2.0
    return int(math.ceil(1.74 * span)) + 4


@jit(inline="always")
def range_columns(cols, n, params, reach):
    """Columns of the range kernel's ``work`` for lines of up to ``n`` cells,
    ``cols`` those of :func:`.distorted.distorted_line`'s scratch."""
    c = max(cols, n + 2)
    ring = _ring(params, reach)
    if ring > 0:
        per_row = max(1, c // (2 * _window(params)))
        rows = (ring + per_row - 1) // per_row
        if rows > RANGE_ROWS:
            c = max(c, (ring + RANGE_ROWS - 1) // RANGE_ROWS * 2 * _window(params))
    return c


def range_scratch(cols, n, params, reach):
    """``(st, work)`` for :func:`distorted_line_range`: shapes ``(2, STATE)`` and
    ``(4, RANGE_ROWS, range_columns(...))`` (the line's own state and scratch,
    those of the zone, one column per cell, the ring of kept windows)."""
    shape = (4, RANGE_ROWS, range_columns(int(cols), int(n), params, float(reach)))
    return np.zeros((2, STATE)), np.zeros(shape)


@jit(inline="always")
def _carried(P, W, L, A0, A1, A2, M0, M1, M2, params, dimension):
    """``(a, b)`` with ``a − b`` the MI of the state ``(A, M)`` carried by the linear
    part ``P T(W) ⊗ U(L)`` (no offsets) of a stretch of cells (Lemma 3.4)."""
    EI = params[ENTROPY]
    if dimension == 1:
        return P * (A0 + L * M0), EI * P * M0
    Z1 = M1 + W * M0
    if dimension == 2:
        return P * (A1 + W * A0 + L * Z1), EI * P * Z1
    Z2 = M2 + 2.0 * W * M1 + W * W * M0
    a = P * (A2 + 2.0 * W * A1 + W * W * A0 + L * Z2)
    b = EI * P * (Z2 - params[VARIANCE] * M0) + params[VARIANCE_INFO] * P * M0
    return a, b


@jit(inline="always")
def _transport(p, w, x, A0, A1, A2, M0, M1, M2):
    """The linear part of one cell (:func:`.distorted._advance` without offsets)."""
    Z1 = M1 + w * M0
    Z2 = M2 + 2.0 * w * M1 + w * w * M0
    return (
        p * (A0 + x * M0),
        p * (A1 + w * A0 + x * Z1),
        p * (A2 + 2.0 * w * A1 + w * w * A0 + x * Z2),
        p * M0,
        p * Z1,
        p * Z2,
    )


@jit(inline="always")
def _slot(cell, ring, cols, nw):
    """``(row, column)`` of cell ``cell``'s kept window in ``work[3]``."""
    per_row = cols // (2 * nw)
    s = cell % ring
    return s // per_row, (s % per_row) * 2 * nw


@borrowing_jit
def _rerun(rate, width, kern, wallv, params, s1, w1, u_c, j, wp, l0, dimension):
    """The truncated world from an empty end at the cut (node frame position
    ``u_c``) over the cut cell's part ``wp`` in range and cells ``j-1 .. l0``:
    Algorithm 2's own step. Returns the MI of the beam entering ``l0``."""
    distorted_start_empty(s1, w1, params, u_c)
    v = distorted_step(s1, w1, kern, wallv, params, rate[j], wp, dimension)
    for k in range(j - 1, l0 - 1, -1):
        v = distorted_step(s1, w1, kern, wallv, params, rate[k], width[k], dimension)
    return v


@borrowing_jit
def _window_cut(rate, width, kern, params, cell, w1, store, ring, u_c, j, wp, l0):
    """``T − S_{l0}`` (moments) from the kept windows of the zone ``l0 .. j``.

    Only the nodes ``m < mZ`` (below ``u_c + Δ``: the set ``S``) see the cut.
    On a fixed node set the recursion's node sums telescope: the truncated
    world's offsets of the zone, carried to ``l0``, sum over ``S`` to the node
    sums of ``(−φ(f^c_{l0}), f^c_{l0}) z^k`` (nothing lies beyond the cut), and
    elsewhere they are the unlimited offsets. So
    ``T − S_{l0} = sums_S(f^c_{l0}) − Σ_l carried(offsets of l on S) − carried(S_{j+1})``
    with ``f^c_{l0} = Σ_l P(l0→l) E_l`` (kept own densities; the cut cell's part
    in range convolved afresh) on the ``2K`` nodes where it is not 0, and the
    unlimited offsets on ``S`` from the kept window integrands (no logarithms).
    """
    dr = params[STEP]
    inv_dr = params[INV_STEP]
    K = int(params[STEPS])
    nw = _window(params)
    cols = store.shape[1]
    jc = int(math.floor(u_c * inv_dr))
    mb = jc - K + 1  # lowest node of f^c
    mz = jc + K + 1  # nodes m >= mz do not see the cut
    x0 = cell[_X, l0]
    for q in range(2 * K):
        w1[_FC, np.uint64(q)] = 0.0
    # ---- the cut cell: its part in range (f^c), and its unlimited offsets on S
    lam = rate[j]
    u_hi = cell[_UA, j]
    Pj = math.exp(-(cell[_X, j] - x0))
    if lam > 0.0 and wp > 0.0:
        distorted_own(w1, kern, params, lam, u_c, u_hi)
        mlo_c, mhi_c = piece_window(u_c, u_hi, params)
        for m in range(max(mlo_c, mb), min(mhi_c, mz - 1) + 1):
            w1[_FC, np.uint64(m - mb)] += Pj * w1[OWN_ROW, np.uint64(m - mlo_c)]
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    if cell[_KEPT, j] != 0.0:
        mlo, mhi = piece_window(cell[_UA, j + 1], u_hi, params)
        r, c0 = _slot(j, ring, cols, nw)
        for m in range(mlo, min(mhi, mz - 1) + 1):
            t = np.uint64(c0 + m - mlo)
            a = store[r, t + np.uint64(nw)]
            e = store[r, t]
            z = u_hi - m * dr
            a0 += a
            a1 += a * z
            a2 += a * z * z
            e0 += e
            e1 += e * z
            e2 += e * z * z
    U0, U1, U2, V0, V1, V2 = a0 * dr, a1 * dr, a2 * dr, e0 * dr, e1 * dr, e2 * dr
    # ---- the zone's full cells, towards the start
    for k in range(j - 1, l0 - 1, -1):
        w = width[k]
        lam = rate[k]
        x = lam * w if lam > 0.0 else 0.0
        U0, U1, U2, V0, V1, V2 = _transport(math.exp(-x), w, x, U0, U1, U2, V0, V1, V2)
        if lam == 0.0 or w == 0.0:
            continue  # a free cell: no window
        u_hi = cell[_UA, k]
        mlo, mhi = piece_window(cell[_UA, k + 1], u_hi, params)
        r, c0 = _slot(k, ring, cols, nw)
        Pk = math.exp(-(cell[_X, k] - x0))
        a0 = a1 = a2 = e0 = e1 = e2 = 0.0
        for m in range(mlo, min(mhi, mz - 1) + 1):
            t = np.uint64(c0 + m - mlo)
            a = store[r, t + np.uint64(nw)]
            e = store[r, t]
            if m >= mb:
                w1[_FC, np.uint64(m - mb)] += Pk * e
            z = u_hi - m * dr
            a0 += a
            a1 += a * z
            a2 += a * z * z
            e0 += e
            e1 += e * z
            e2 += e * z * z
        U0 += a0 * dr
        U1 += a1 * dr
        U2 += a2 * dr
        V0 += e0 * dr
        V1 += e1 * dr
        V2 += e2 * dr
    # ---- the truncated density of the beam entering l0, on the nodes where it lives
    u0 = cell[_UA, l0]
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    for q in range(2 * K):
        f = w1[_FC, np.uint64(q)]
        f = f if f > 0.0 else 0.0
        a = -f * fast_ln(f)
        z = u0 - (mb + q) * dr
        a0 += a
        a1 += a * z
        a2 += a * z * z
        e0 += f
        e1 += f * z
        e2 += f * z * z
    # ---- minus the unlimited state beyond the cut cell, carried to l0
    B0, B1, B2, N0, N1, N2 = _transport(
        math.exp(-(cell[_X, j + 1] - x0)) if rate[j] < math.inf else 0.0,
        cell[_S, j + 1] - cell[_S, l0],
        cell[_X, j + 1] - x0,
        cell[_MOM, j + 1],
        cell[_MOM + 1, j + 1],
        cell[_MOM + 2, j + 1],
        cell[_MOM + 3, j + 1],
        cell[_MOM + 4, j + 1],
        cell[_MOM + 5, j + 1],
    )
    return (
        a0 * dr - U0 - B0,
        a1 * dr - U1 - B1,
        a2 * dr - U2 - B2,
        e0 * dr - V0 - N0,
        e1 * dr - V1 - N1,
        e2 * dr - V2 - N2,
    )


@borrowing_jit
def distorted_line_range(
    rate, width, n, dimension, dtheta, kern, wallv, params, st, work, reach, out
):
    """Algorithm 2 along one line of cells in beam order, with maximum range ``reach``.

    As :func:`.distorted.distorted_line` (``rate[i]``/``width[i]`` the i-th
    cell from the sensor outward, ``inf`` = occupied, an occupied wall beyond
    cell ``n-1``; ``out[i] = dtheta * MI`` of a beam entering cell ``i``), for
    a sensor that reports a no-return symbol when the range is ``>= reach``
    (same length unit; ``inf``: unlimited, exactly :func:`distorted_line`).
    ``st`` and ``work`` are caller scratch of :func:`range_scratch`'s shapes.
    """
    _range_line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, reach, out, True)


@borrowing_jit
def distorted_line_range_rerun(
    rate, width, n, dimension, dtheta, kern, wallv, params, st, work, reach, out
):
    """:func:`distorted_line_range` re-running every zone with Algorithm 2's own step
    (no kept windows): the plain form of the same numbers, for tests and timings."""
    _range_line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, reach, out, False)


@borrowing_jit
def _range_line(rate, width, n, dimension, dtheta, kern, wallv, params, st, work, reach, out, fast):
    if not reach < math.inf:
        distorted_line(rate, width, n, dimension, dtheta, kern, wallv, params, st[0], work[0], out)
        return
    s0 = st[0]
    w0 = work[0]
    s1 = st[1]
    w1 = work[1]
    cell = work[2]
    store = work[3]
    dr = params[STEP]
    margin = 2.0 * params[STEPS] * dr + 2.0 * dr  # 2Δ and two steps of node rounding
    vol = reach ** (dimension - 1)
    nw = _window(params)
    ring = _ring(params, reach) if fast else 0
    if ring > 0:  # what work[3] holds
        ring = min(ring, store.shape[0] * (store.shape[1] // (2 * nw)))
    # ---- positions and optical depths (reset after each occupied cell)
    cell[_S, 0] = 0.0
    cell[_X, 0] = 0.0
    for i in range(n):
        cell[_S, i + 1] = cell[_S, i] + width[i]
        lam = rate[i]
        if lam == math.inf:
            cell[_X, i + 1] = 0.0
        elif lam > 0.0 and width[i] > 0.0:
            cell[_X, i + 1] = cell[_X, i] + lam * width[i]
        else:
            cell[_X, i + 1] = cell[_X, i]
    distorted_start(s0, w0, wallv, params)
    cell[_UA, n] = distorted_position(s0)
    for k in range(MOMENTS):
        cell[_MOM + k, n] = s0[k]
    wall = n  # first occupied cell at or after i (n: the map edge)
    j = n - 1  # the cell holding the cut
    l0 = n - 1  # first cell of the zone
    for i in range(n - 1, -1, -1):
        # ---- the unlimited line, one cell further: its moments, frame and window
        mi_unl = distorted_step(s0, w0, kern, wallv, params, rate[i], width[i], dimension)
        for k in range(MOMENTS):
            cell[_MOM + k, i] = s0[k]
        cell[_UA, i] = distorted_position(s0)
        cell[_KEPT, i] = 0.0
        if ring > 0 and regular_piece(rate[i], width[i], params):
            mlo, mhi = piece_window(cell[_UA, i + 1], cell[_UA, i], params)
            r, c0 = _slot(i, ring, store.shape[1], nw)
            for t in range(mhi - mlo + 1):
                tu = np.uint64(t)
                store[r, np.uint64(c0) + tu] = w0[OWN_ROW, tu]
                store[r, np.uint64(c0 + nw) + tu] = w0[DPHI_ROW, tu]
            cell[_KEPT, i] = 1.0
        # ---- the beam starting at cell i
        if rate[i] == math.inf:
            wall = i
        c = cell[_S, i] + reach
        if rate[i] == math.inf or c - cell[_S, wall] > _AT_CUT * c:
            # stopped before the cut; a wall at c (to rounding of the sums) is beyond range
            out[i] = dtheta * mi_unl
            continue
        while j > i and (j >= wall or cell[_S, j] >= c):
            j -= 1
        wp = c - cell[_S, j]
        if wp > width[j]:
            wp = width[j]
        xc = cell[_X, j] - cell[_X, i]
        if rate[j] > 0.0:
            xc += rate[j] * wp
        if xc <= 0.0:  # only free cells within range: the symbol for sure
            out[i] = 0.0
            continue
        sym = math.exp(-xc) * xc * vol  # −P ln P r_max^(n−1)
        if l0 > j:
            l0 = j
        while l0 > i and cell[_S, l0] + margin > c:
            l0 -= 1
        L = cell[_X, l0] - cell[_X, i]
        P = math.exp(-L)
        if l0 > i and P == 0.0:  # an opaque stretch hides the zone
            out[i] = dtheta * mi_unl
            continue
        u_c = cell[_UA, j + 1] + (width[j] - wp)  # the cut in the unlimited node frame
        replay = l0 > i and ring > 0 and j - i < ring
        if replay:  # every zone cell free or kept (and the cut cell's part regular)
            for k in range(l0, j + 1):
                if rate[k] > 0.0 and width[k] > 0.0 and cell[_KEPT, k] == 0.0:
                    replay = False
                    break
        W = cell[_S, l0] - cell[_S, i]
        aS, bS = _carried(
            P,
            W,
            L,
            cell[_MOM, l0],
            cell[_MOM + 1, l0],
            cell[_MOM + 2, l0],
            cell[_MOM + 3, l0],
            cell[_MOM + 4, l0],
            cell[_MOM + 5, l0],
            params,
            dimension,
        )
        if replay:
            d0, d1, d2, n0, n1, n2 = _window_cut(
                rate, width, kern, params, cell, w1, store, ring, u_c, j, wp, l0
            )
            ad, bd = _carried(P, W, L, d0, d1, d2, n0, n1, n2, params, dimension)
            mi = mi_unl + (ad - bd) + sym
            size = abs(mi_unl) + abs(aS) + abs(bS) + abs(ad) + abs(bd) + abs(sym)
        else:
            v = _rerun(rate, width, kern, wallv, params, s1, w1, u_c, j, wp, l0, dimension)
            if l0 == i:  # the zone reaches the start: v is the truncated beam's MI
                mi = v + sym
                size = abs(v) + abs(sym)
            else:
                aT, bT = _carried(
                    P, W, L, s1[0], s1[1], s1[2], s1[3], s1[4], s1[5], params, dimension
                )
                mi = mi_unl + ((aT - aS) - (bT - bS)) + sym
                size = abs(mi_unl) + abs(aT) + abs(aS) + abs(bT) + abs(bS) + abs(sym)
        if abs(mi) <= _ROUNDING * size:
            mi = 0.0
        out[i] = dtheta * mi


@borrowing_jit
def distorted_range_walk(rate, idx, wid, m, kern, wallv, params, st, work, reach, dimension, line):
    """:func:`distorted_line_range` along a traced line given in walk order.

    ``idx[:m]``/``wid[:m]`` are the cells and widths of a line traced backwards
    from its far end (as the sweeps trace them; a beam along the direction
    goes from ``idx[m-1]`` to ``idx[0]``), ``rate`` the map's flat rates.
    ``line`` is ``(3, >= m)`` scratch: the line in beam order, then its MI per
    unit dθ, so that walk cell ``k`` gets ``line[2, m - 1 - k]``.
    """
    for b in range(m):
        k = m - 1 - b
        line[0, b] = rate[idx[k]]
        line[1, b] = wid[k]
    distorted_line_range(
        line[0], line[1], m, dimension, 1.0, kern, wallv, params, st, work, reach, line[2]
    )
