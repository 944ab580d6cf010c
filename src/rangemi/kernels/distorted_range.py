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

Cost: ``T − S_{l0}`` without re-running the zone (what the re-run,
:func:`distorted_line_range_rerun`, spends ~5 unlimited steps per beam on):

* node grid (:func:`_window_cut`): on a fixed node set the zone's offsets
  telescope, so ``T − S_{l0}`` is the node sums of ``φ(f^c_{l0})`` on the ``2K``
  nodes of the cut's window (the one integral taken anew, ``f^c`` from the zone
  cells' kept own densities) minus the zone's unlimited offsets below
  ``c + Δ`` and the state beyond the cut cell. The unlimited pass keeps, for
  the cells of zones only (:func:`_plan` finds them from the line before the
  pass), each window's own density and its *cumulative* node sums
  (:func:`_keep`): a zone takes a cell's offsets below its cut as one entry;
* box noise (:func:`.box_cut.box_cut`): with ``f = g + b + h`` (in range, the
  rest of the cut cell, beyond it), ``T − S_{l0}`` is minus the state beyond
  the cut cell plus ``∫ z^k [φ(f) − φ(g) − φ(h)]`` over ``[c − Δ, c + e + Δ]``,
  ``e`` the rest of the cut cell: one window integrated exactly.

Exact shortcuts: the beam meets an occupied cell or the map edge before the
cut → the unlimited MI; no range mass before the cut (only free cells) → 0;
an opaque stretch (``e^{-λw} = 0``) before the zone → unlimited.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit
from .box_cut import box_cut
from .distorted import (
    DPHI_ROW,
    MOMENTS,
    OWN_ROW,
    STATE,
    SUB_BINS,
    WORK_ROWS,
    distorted_advance,
    distorted_line,
    distorted_mi,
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
# the unlimited pass's node frame and whether a cell's window is to be kept
# (a partly free cell in the zone of a replayed beam), the unlimited moments
# after each cell; where a kept window lies in the ring (row, column), a kept
# cell's e^{-λw}, P(l0 → l) of the zone being replayed; and, per start cell,
# what its beam needs (_KIND) with its cut cell j and first zone cell l0
_S, _X, _UA, _KEPT, _MOM = 0, 1, 2, 3, 4
_SR, _SC, _PC, _PZ, _KIND, _J, _L0 = range(_MOM + MOMENTS, _MOM + MOMENTS + 7)
#: Rows of each plane of the range kernel's ``work``.
RANGE_ROWS = max(WORK_ROWS, _L0 + 1)
# what a beam needs: the unlimited MI (it stops before the cut, or an opaque
# stretch hides the zone), 0 (only free cells in range), the zone re-run, the
# zone replayed from kept windows (node grid), the window at the cut (box noise)
_UNLIMITED, _NOTHING, _RERUN, _REPLAY, _BOX_CUT = 0.0, 1.0, 2.0, 3.0, 4.0
#: Round-off bound (relative to the terms it is the difference of) within which
#: a range-limited MI is 0, as for :data:`.distorted.ROUNDING`.
_ROUNDING = 1e-12
#: A wall this close to the cut (relative to the range), to rounding of the sums
#: of widths that place both, is at the cut: beyond range.
_AT_CUT = 1e-12
# work[0]: the line's own scratch; work[1]: the zone's (re-run or replay, with
# the replayed f^c and its φ in rows _FC, _LFC); work[2]: per cell; work[3]: the
# ring of kept windows, one slot of _SLOT windows per kept cell, slots packed
# along the rows: the cell's own density E, then the cumulative node sums of
# its window integrand Δφ z^q and of E z^q (q = 0, 1, 2; z from the cell's
# entry, from the lowest node up)
_FC, _LFC = WORK_ROWS - 2, WORK_ROWS - 1
_SLOT = 1 + MOMENTS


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
        c = max(c, _SLOT * _window(params))  # at least one slot to a row
        per_row = c // (_SLOT * _window(params))
        rows = (ring + per_row - 1) // per_row
        if rows > RANGE_ROWS:
            c = max(c, (ring + RANGE_ROWS - 1) // RANGE_ROWS * _SLOT * _window(params))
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
def _beyond_cut(cell, j, l0, p):
    """The unlimited state beyond the cut cell ``j`` (that of cell ``j + 1``),
    carried to the entry of ``l0`` with survival ``p`` (:func:`_transport`)."""
    return _transport(
        p,
        cell[_S, j + 1] - cell[_S, l0],
        cell[_X, j + 1] - cell[_X, l0],
        cell[_MOM, j + 1],
        cell[_MOM + 1, j + 1],
        cell[_MOM + 2, j + 1],
        cell[_MOM + 3, j + 1],
        cell[_MOM + 4, j + 1],
        cell[_MOM + 5, j + 1],
    )


@jit(inline="always")
def _next_slot(s, r, c0, ring, per_row, width):
    """The ring slot after slot ``s`` at ``(row r, column c0)`` (slots ``width``
    columns wide, ``per_row`` to a row, ``ring`` in all): ``(s, r, c0)``."""
    s += 1
    if s == ring:
        return 0, 0, 0
    if c0 + 2 * width > per_row * width:
        return s, r + 1, 0
    return s, r, c0 + width


@jit(inline="always")
def _keep(rate, width, params, cell, store, w0, i, r, c0, dimension):
    """Keep cell ``i``'s window (just stepped by the unlimited pass, ``w0``) in the
    ring slot at ``(row r, column c0)``: its own density ``E`` and the cumulative
    node sums of ``Δφ z^q`` and ``E z^q`` (``q < dimension``); and its ``e^{-λw}``.

    With the sums a zone takes a cell's offsets over the nodes below its cut
    (the set ``S`` of :func:`_window_cut`) as one entry instead of a pass."""
    dr = params[STEP]
    nw = np.uint64(_window(params))
    u_hi = cell[_UA, i]
    mlo, mhi = piece_window(cell[_UA, i + 1], u_hi, params)
    ru = np.uint64(r)
    cu = np.uint64(c0)
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    for m in range(mlo, mhi + 1):
        t = np.uint64(m - mlo)
        e = w0[OWN_ROW, t]
        a = w0[DPHI_ROW, t]
        q = cu + t
        store[ru, q] = e
        a0 += a
        e0 += e
        store[ru, q + nw] = a0
        store[ru, q + np.uint64(4) * nw] = e0
        if dimension >= 2:
            z = u_hi - m * dr
            a1 += a * z
            e1 += e * z
            store[ru, q + np.uint64(2) * nw] = a1
            store[ru, q + np.uint64(5) * nw] = e1
            if dimension >= 3:
                a2 += a * z * z
                e2 += e * z * z
                store[ru, q + np.uint64(3) * nw] = a2
                store[ru, q + np.uint64(6) * nw] = e2
    cell[_SR, i] = r
    cell[_SC, i] = c0
    cell[_PC, i] = math.exp(-rate[i] * width[i])


@jit(inline="always")
def _sums_below(params, cell, store, k, mz, dimension):
    """Kept cell ``k``'s window sums ``(Σ Δφ z^q, Σ E z^q) dr`` (``q < dimension``,
    0 above) over its nodes below ``mz`` (:func:`_keep`)."""
    dr = params[STEP]
    mlo, mhi = piece_window(cell[_UA, k + 1], cell[_UA, k], params)
    top = min(mhi, mz - 1) - mlo
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    if top >= 0:
        nw = np.uint64(_window(params))
        r = np.uint64(cell[_SR, k])
        q = np.uint64(cell[_SC, k]) + np.uint64(top) + nw
        a0 = store[r, q] * dr
        e0 = store[r, q + np.uint64(3) * nw] * dr
        if dimension >= 2:
            a1 = store[r, q + nw] * dr
            e1 = store[r, q + np.uint64(4) * nw] * dr
        if dimension >= 3:
            a2 = store[r, q + np.uint64(2) * nw] * dr
            e2 = store[r, q + np.uint64(5) * nw] * dr
    return a0, a1, a2, e0, e1, e2


@jit(inline="always")
def _gather(params, cell, store, w1, k, P, mb, mz):
    """``f^c += P E_k`` (kept cell ``k``'s own density) on the nodes ``mb .. mz-1``."""
    mlo, mhi = piece_window(cell[_UA, k + 1], cell[_UA, k], params)
    r = np.uint64(cell[_SR, k])
    c0 = np.uint64(cell[_SC, k])
    for m in range(max(mlo, mb), min(mhi, mz - 1) + 1):
        w1[_FC, np.uint64(m - mb)] += P * store[r, c0 + np.uint64(m - mlo)]


@borrowing_jit
def _rerun(rate, width, kern, wallv, params, s1, w1, u_c, j, wp, l0, dimension, mi):
    """The truncated world from an empty end at the cut (node frame position
    ``u_c``) over the cut cell's part ``wp`` in range and cells ``j-1 .. l0``:
    Algorithm 2's own step. Returns the MI of the beam entering ``l0`` when
    ``mi`` (else 0: only the state is wanted)."""
    distorted_start_empty(s1, w1, params, u_c)
    distorted_advance(s1, w1, kern, wallv, params, rate[j], wp, dimension)
    for k in range(j - 1, l0 - 1, -1):
        distorted_advance(s1, w1, kern, wallv, params, rate[k], width[k], dimension)
    return distorted_mi(s1, w1, params, dimension) if mi else 0.0


@borrowing_jit
def _window_cut(rate, width, kern, params, cell, w1, store, u_c, j, wp, l0, dimension):
    """``T − S_{l0}`` (moments) from the kept windows of the zone ``l0 .. j``.

    Only the nodes ``m < mZ`` (below ``u_c + Δ``: the set ``S``) see the cut.
    On a fixed node set the recursion's node sums telescope: the truncated
    world's offsets of the zone, carried to ``l0``, sum over ``S`` to the node
    sums of ``(−φ(f^c_{l0}), f^c_{l0}) z^k`` (nothing lies beyond the cut), and
    elsewhere they are the unlimited offsets. So
    ``T − S_{l0} = sums_S(f^c_{l0}) − Σ_l carried(offsets of l on S) − carried(S_{j+1})``
    with ``f^c_{l0} = Σ_l P(l0→l) E_l`` (kept own densities; the part of a cut
    cell in range convolved afresh, unless it is the whole cell) on the ``2K``
    nodes where it is not 0, and the unlimited offsets on ``S`` from the
    cumulative sums of the kept windows (:func:`_keep`), one entry per cell.
    """
    dr = params[STEP]
    inv_dr = params[INV_STEP]
    K = int(params[STEPS])
    jc = int(math.floor(u_c * inv_dr))
    mb = jc - K + 1  # lowest node of f^c
    mz = jc + K + 1  # nodes m >= mz do not see the cut
    for q in range(2 * K):
        w1[_FC, np.uint64(q)] = 0.0
    # ---- P(l0 → k) for k = l0 .. j+1, from the cells' e^{-λw}
    cell[_PZ, l0] = 1.0
    for k in range(l0, j + 1):
        p = cell[_PC, k] if rate[k] > 0.0 and width[k] > 0.0 else 1.0
        cell[_PZ, k + 1] = cell[_PZ, k] * p
    # ---- the cut cell: its part in range (f^c), and its unlimited offsets on S
    lam = rate[j]
    u_hi = cell[_UA, j]
    Pj = cell[_PZ, j]
    U0 = U1 = U2 = V0 = V1 = V2 = 0.0
    if lam > 0.0 and width[j] > 0.0:
        if wp == width[j]:  # the whole cell is in range: its kept E
            _gather(params, cell, store, w1, j, Pj, mb, mz)
        elif wp > 0.0:
            distorted_own(w1, kern, params, lam, u_c, u_hi)
            mlo_c, mhi_c = piece_window(u_c, u_hi, params)
            for m in range(max(mlo_c, mb), min(mhi_c, mz - 1) + 1):
                w1[_FC, np.uint64(m - mb)] += Pj * w1[OWN_ROW, np.uint64(m - mlo_c)]
        U0, U1, U2, V0, V1, V2 = _sums_below(params, cell, store, j, mz, dimension)
    # ---- the zone's full cells, towards the start
    for k in range(j - 1, l0 - 1, -1):
        w = width[k]
        lam = rate[k]
        if lam == 0.0 or w == 0.0:  # a free cell: no window
            U0, U1, U2, V0, V1, V2 = _transport(1.0, w, 0.0, U0, U1, U2, V0, V1, V2)
            continue
        U0, U1, U2, V0, V1, V2 = _transport(cell[_PC, k], w, lam * w, U0, U1, U2, V0, V1, V2)
        _gather(params, cell, store, w1, k, cell[_PZ, k], mb, mz)
        a0, a1, a2, e0, e1, e2 = _sums_below(params, cell, store, k, mz, dimension)
        U0 += a0
        U1 += a1
        U2 += a2
        V0 += e0
        V1 += e1
        V2 += e2
    # ---- the truncated density of the beam entering l0, on the nodes where it lives
    for q in range(2 * K):  # its φ first (a loop of logarithms that vectorises)
        qu = np.uint64(q)
        f = w1[_FC, qu]
        f = f if f > 0.0 else 0.0
        w1[_FC, qu] = f
        w1[_LFC, qu] = -f * fast_ln(f)
    z0 = cell[_UA, l0] - mb * dr
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    for q in range(2 * K):
        qu = np.uint64(q)
        f = w1[_FC, qu]
        a = w1[_LFC, qu]
        a0 += a
        e0 += f
        if dimension >= 2:
            z = z0 - q * dr
            a1 += a * z
            e1 += f * z
            if dimension >= 3:
                a2 += a * z * z
                e2 += f * z * z
    # ---- minus the unlimited state beyond the cut cell, carried to l0
    B0, B1, B2, N0, N1, N2 = _beyond_cut(cell, j, l0, cell[_PZ, j + 1])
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
def _box_window(rate, width, n, params, cell, w1, c, j, wp, l0, dimension):
    """``T − S_{l0}`` (moments) for box noise from the window at the cut
    (:func:`.box_cut.box_cut`, scratch ``w1``): ``−carried(S_{j+1})`` plus the
    window's ``α ∫ z^k ψ + α ln α ∫ z^k b̂`` (``A``) and ``−α ∫ z^k b̂`` (``M``),
    ``z`` from the entry of ``l0``. The last value is False where the window
    cannot be scaled (the zone is then re-run)."""
    T0, T1, T2, B0, B1, B2, ok = box_cut(
        rate, width, n, cell[_S], cell[_X], params, w1, c, j, wp, dimension
    )
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    x0 = cell[_X, l0]
    xc = cell[_X, j] + (rate[j] * wp if rate[j] > 0.0 else 0.0)
    alpha = math.exp(-(xc - x0)) * 0.5 / (params[STEPS] * params[STEP])
    la = math.log(alpha) if alpha > 0.0 else 0.0
    cp = c - cell[_S, l0]  # the cut from the entry of l0: z = cp + t
    Z0, Z1, Z2 = T0, cp * T0 + T1, cp * cp * T0 + 2.0 * cp * T1 + T2
    Y0, Y1, Y2 = B0, cp * B0 + B1, cp * cp * B0 + 2.0 * cp * B1 + B2
    C0, C1, C2, N0, N1, N2 = _beyond_cut(cell, j, l0, math.exp(-(cell[_X, j + 1] - x0)))
    return (
        alpha * (Z0 + la * Y0) - C0,
        alpha * (Z1 + la * Y1) - C1,
        alpha * (Z2 + la * Y2) - C2,
        -alpha * Y0 - N0,
        -alpha * Y1 - N1,
        -alpha * Y2 - N2,
        True,
    )


@borrowing_jit
def _plan(rate, width, n, params, cell, reach, margin, ring, box):
    """What each start cell's beam needs (``cell[_KIND]``, with its cut cell and
    first zone cell in ``cell[_J]``, ``cell[_L0]``), and which cells' windows the
    unlimited pass keeps (``cell[_KEPT]``: the partly free cells of replayed
    zones). From the positions and optical depths alone, before the pass;
    ``box``: beams whose zone does not reach the start take the window at the
    cut (:func:`.box_cut.box_cut`)."""
    wall = n  # first occupied cell at or after i (n: the map edge)
    j = n - 1  # the cell holding the cut
    l0 = n - 1  # first cell of the zone
    low = n  # lowest cell marked kept so far
    for i in range(n):
        cell[_KEPT, i] = 0.0
    for i in range(n - 1, -1, -1):
        cell[_KIND, i] = _UNLIMITED
        if rate[i] == math.inf:
            wall = i
            continue
        c = cell[_S, i] + reach
        if c - cell[_S, wall] > _AT_CUT * c:
            continue  # stopped before the cut; a wall at c (to rounding) is beyond range
        while j > i and (j >= wall or cell[_S, j] >= c):
            j -= 1
        wp = c - cell[_S, j]
        if wp > width[j]:
            wp = width[j]
        xc = cell[_X, j] - cell[_X, i]
        if rate[j] > 0.0:
            xc += rate[j] * wp
        if xc <= 0.0:  # only free cells within range: the symbol for sure
            cell[_KIND, i] = _NOTHING
            continue
        if l0 > j:
            l0 = j
        while l0 > i and cell[_S, l0] + margin > c:
            l0 -= 1
        cell[_J, i] = j
        cell[_L0, i] = l0
        kind = _REPLAY if l0 > i and j - i < ring else _RERUN
        if box and l0 > i:
            cell[_KIND, i] = _BOX_CUT
            continue
        for k in range(l0, j + 1):  # every partly free zone cell a regular piece
            free = not (rate[k] > 0.0 and width[k] > 0.0)
            if kind == _REPLAY and not free and not regular_piece(rate[k], width[k], params):
                kind = _RERUN
        cell[_KIND, i] = kind
        if kind == _REPLAY:
            for k in range(min(j, low - 1), l0 - 1, -1):
                if rate[k] > 0.0 and width[k] > 0.0:
                    cell[_KEPT, k] = 1.0
            low = min(low, l0)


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
    margin = 2.0 * params[STEPS] * dr  # 2Δ: a cell's offsets see F_R within w + 2Δ of its entry
    if params[MODE] != EXACT_BOX:
        margin += 2.0 * dr  # and two steps of node rounding
    vol = reach ** (dimension - 1)
    nw = _window(params)
    ring = _ring(params, reach) if fast else 0
    per_row = store.shape[1] // (_SLOT * nw)
    ring = min(ring, store.shape[0] * per_row)  # what work[3] holds
    slot, sr, sc = ring - 1, 0, 0  # the slot last written (the next is slot 0)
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
    box = fast and params[MODE] == EXACT_BOX
    _plan(rate, width, n, params, cell, reach, margin, ring, box)
    distorted_start(s0, w0, wallv, params)
    cell[_UA, n] = distorted_position(s0)
    for k in range(MOMENTS):
        cell[_MOM + k, n] = s0[k]
    for i in range(n - 1, -1, -1):
        # ---- the unlimited line, one cell further: its moments, frame and window
        mi_unl = distorted_step(s0, w0, kern, wallv, params, rate[i], width[i], dimension)
        for k in range(MOMENTS):
            cell[_MOM + k, i] = s0[k]
        cell[_UA, i] = distorted_position(s0)
        if cell[_KEPT, i] != 0.0:
            slot, sr, sc = _next_slot(slot, sr, sc, ring, per_row, _SLOT * nw)
            _keep(rate, width, params, cell, store, w0, i, sr, sc, dimension)
        # ---- the beam starting at cell i
        kind = cell[_KIND, i]
        if kind == _UNLIMITED:
            out[i] = dtheta * mi_unl
            continue
        if kind == _NOTHING:
            out[i] = 0.0
            continue
        j = int(cell[_J, i])
        l0 = int(cell[_L0, i])
        c = cell[_S, i] + reach
        wp = c - cell[_S, j]
        if wp > width[j]:
            wp = width[j]
        xc = cell[_X, j] - cell[_X, i]
        if rate[j] > 0.0:
            xc += rate[j] * wp
        sym = math.exp(-xc) * xc * vol  # −P ln P r_max^(n−1)
        L = cell[_X, l0] - cell[_X, i]
        P = math.exp(-L)
        if l0 > i and P == 0.0:  # an opaque stretch hides the zone
            out[i] = dtheta * mi_unl
            continue
        u_c = cell[_UA, j + 1] + (width[j] - wp)  # the cut in the unlimited node frame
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
        ok = kind == _REPLAY
        d0 = d1 = d2 = n0 = n1 = n2 = 0.0
        if kind == _BOX_CUT:
            d0, d1, d2, n0, n1, n2, ok = _box_window(
                rate, width, n, params, cell, w1, c, j, wp, l0, dimension
            )
        elif ok:
            d0, d1, d2, n0, n1, n2 = _window_cut(
                rate, width, kern, params, cell, w1, store, u_c, j, wp, l0, dimension
            )
        if ok:
            ad, bd = _carried(P, W, L, d0, d1, d2, n0, n1, n2, params, dimension)
            mi = mi_unl + (ad - bd) + sym
            size = abs(mi_unl) + abs(aS) + abs(bS) + abs(ad) + abs(bd) + abs(sym)
        else:
            v = _rerun(rate, width, kern, wallv, params, s1, w1, u_c, j, wp, l0, dimension, l0 == i)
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
