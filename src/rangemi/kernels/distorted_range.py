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

* node grid (:func:`_window_cut`): with ``F_l`` the unlimited density of the
  beam entering ``l0`` due to the cells from ``l`` on and ``B`` the unlimited
  state beyond the cut cell carried to ``l0``, ``T − S_{l0} = ∫ z^k g − B`` with
  ``g = φ(F_{l0}) − φ(f^c) − φ(F_{j+1})``, which vanishes outside
  ``(c − Δ, s_{j+1} + Δ)``: one window. ``F_{l0}`` there is a multiple of the
  unlimited pass's *final* densities (copied once per node into a ring,
  :func:`_keep_final`), ``F_{j+1}`` of the density kept just before the pass
  steps the cut cell (:func:`_keep_behind`; :func:`_plan` marks those cells),
  and ``f^c = F_{l0} − F_{j+1} − P_c E`` (``E`` the cut cell's part beyond the
  cut, convolved afresh). Summed on every node this is the re-run's node sums
  telescoped; for smooth noise on every ``params[CUT_STRIDE]``-th node;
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
    MOMENTS,
    OWN_ROW,
    STATE,
    WORK_ROWS,
    distorted_advance,
    distorted_line,
    distorted_mi,
    distorted_nodes,
    distorted_own,
    distorted_position,
    distorted_start,
    distorted_start_empty,
    distorted_step,
    piece_window,
    regular_piece,
)
from .fastlog import fast_ln
from .params import (
    CUT_STRIDE,
    ENTROPY,
    EXACT_BOX,
    INV_STEP,
    MODE,
    STEP,
    STEPS,
    VARIANCE,
    VARIANCE_INFO,
)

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
# the unlimited pass's node frame and what the pass keeps of a cell (_ZONE, _CUT
# below), the unlimited moments after each cell; where the density kept behind a
# cut cell lies in the slots (row pair, column), a cell's e^{-λw},
# P(l0 → l) of the zone being replayed; and, per start cell, what its beam needs
# (_KIND) with its cut cell j and first zone cell l0
_S, _X, _UA, _KEPT, _MOM = 0, 1, 2, 3, 4
_SR, _SC, _PC, _PZ, _KIND, _J, _L0 = range(_MOM + MOMENTS, _MOM + MOMENTS + 7)
# ...and how many partly free cells before a cell are not regular pieces
_IRR = _L0 + 1
#: Rows of each plane of the range kernel's ``work``.
RANGE_ROWS = max(WORK_ROWS, _IRR + 1)
# what a beam needs: the unlimited MI (it stops before the cut, or an opaque
# stretch hides the zone), 0 (only free cells in range), the zone re-run, the
# zone replayed from kept densities (node grid), the window at the cut (box noise)
_UNLIMITED, _NOTHING, _RERUN, _REPLAY, _BOX_CUT = 0.0, 1.0, 2.0, 3.0, 4.0
# cell[_KEPT]: in a replayed zone (its final nodes are kept), and the cut cell of a
# replayed beam (the density behind it is kept too)
_ZONE, _CUT = 1.0, 2.0
#: Round-off bound (relative to the terms it is the difference of) within which
#: a range-limited MI is 0, as for :data:`.distorted.ROUNDING`.
_ROUNDING = 1e-12
#: A wall this close to the cut (relative to the range), to rounding of the sums
#: of widths that place both, is at the cut: beyond range.
_AT_CUT = 1e-12
# work[0]: the line's own scratch; work[1]: the zone's (re-run, or the window at
# the cut: F_{l0}, then f^c, in row _FW; φ(F_{l0}) − φ(F_{j+1}) in _GW; the
# cut cell's own density beyond the cut, −P_c E, in _MW; −φ(f^c) in _LFC);
# work[2]: per cell; work[3]: rows _FIN_F, _FIN_LF the *final* densities of the
# unlimited pass and their logs (a node is final once no nearer cell's window
# reaches it: ``f_l`` of the cell l that finalised it), a ring over the coarse
# nodes (every CUT_STRIDE-th); rows from _SLOT_ROW on: slots of the density
# behind each kept cut cell (f and ln f of the beam beyond it, in a pair of rows,
# on the coarse nodes from its far boundary's window up), packed along the rows
_FW, _GW, _MW, _LFC = 0, 1, 4, WORK_ROWS - 1
_FIN_F, _FIN_LF, _SLOT_ROW = 0, 1, 2
# node indices are >= -K - 8 in every frame; the bias makes them >= 0 for the ring
_BIAS_STEPS = 8


@jit(inline="always")
def _shift(params):
    """``log2`` of the cut window's node stride (``params[CUT_STRIDE]``, a power of two)."""
    stride = int(params[CUT_STRIDE])
    k = 0
    while (1 << (k + 1)) <= stride:
        k += 1
    return k


@jit(inline="always")
def _bias(params, shift):
    """A multiple of the stride that makes every node index non-negative."""
    return (int(params[STEPS]) + _BIAS_STEPS) << shift


@jit(inline="always")
def _coarse_up(m, bias, shift):
    """The first coarse node (a multiple of the stride) at or above node ``m``."""
    return (((m + bias + (1 << shift) - 1) >> shift) << shift) - bias


@jit(inline="always")
def _final_edge(params, u):
    """First node that is not final after the step of the cell entered at ``u``:
    the lowest node of the next (nearer) cell's window."""
    return int(math.floor(u * params[INV_STEP])) - int(params[STEPS]) + 1


@jit(inline="always")
def _slot_width(params):
    """Columns of one kept density: the coarse nodes of the ``2K + 2`` nodes above
    a cut cell's far window edge (``f`` in one row of a pair, ``ln f`` in the other)."""
    return ((2 * int(params[STEPS]) + 2) >> _shift(params)) + 2


@jit(inline="always")
def _ring(params, reach):
    """Slots of kept densities: every cell a line crosses between a start and the end
    of its zone (3-D lines cross at most ``1.74 L + 3`` unit cells in ``L``)."""
    if params[MODE] == EXACT_BOX or not reach < math.inf:
        return 0
    span = reach + 2.0 * params[STEPS] * params[STEP] + 2.0 * params[STEP] + 2.0
    return int(math.ceil(1.74 * span)) + 4


@jit(inline="always")
def _final_nodes(params, reach):
    """Coarse nodes of the ring of final densities (a power of two): those from a
    cut cell's far window edge to a start's, for cells of up to 2 length units."""
    if params[MODE] == EXACT_BOX or not reach < math.inf:
        return 0
    dr = params[STEP]
    span = reach + 2.0 * params[STEPS] * dr + 8.0 * dr * params[CUT_STRIDE] + 2.0
    need = int(math.ceil(span / (dr * params[CUT_STRIDE]))) + 4
    size = 1
    while size < need:
        size *= 2
    return size


@jit(inline="always")
def range_columns(cols, n, params, reach):
    """Columns of the range kernel's ``work`` for lines of up to ``n`` cells,
    ``cols`` those of :func:`.distorted.distorted_line`'s scratch. A range longer
    than such a line of unit cells (``1.74 n`` in 3-D) needs no more room: the
    kernel re-runs the zone of any beam its ring cannot hold (wider cells)."""
    c = max(cols, n + 2)
    if reach < math.inf:
        reach = min(reach, 1.74 * n + 2.0)
    ring = _ring(params, reach)
    if ring > 0:
        pairs = (RANGE_ROWS - _SLOT_ROW) // 2
        c = max(c, _final_nodes(params, reach), (ring + pairs - 1) // pairs * _slot_width(params))
    return c


def range_scratch(cols, n, params, reach):
    """``(st, work)`` for :func:`distorted_line_range`: shapes ``(2, STATE)`` and
    ``(4, RANGE_ROWS, range_columns(...))`` (the line's own state and scratch,
    those of the zone, one column per cell, the kept densities)."""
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
    """The slot after slot ``s`` at ``(row r, column c0)`` (slots ``width`` columns
    wide, ``per_row`` to a row, ``ring`` in all): ``(s, r, c0)``."""
    s += 1
    if s == ring:
        return 0, 0, 0
    if c0 + 2 * width > per_row * width:
        return s, r + 1, 0
    return s, r, c0 + width


@jit(inline="always")
def _keep_final(st, w0, wallv, params, store, m_from, m_to, mask):
    """Copy the coarse nodes ``m_from <= m < m_to`` of the unlimited beam (just
    final) into the ring of final densities."""
    shift = _shift(params)
    bias = _bias(params, shift)
    m0 = _coarse_up(m_from, bias, shift)
    if m0 < m_to:
        count = ((m_to - m0 - 1) >> shift) + 1
        d0 = ((m0 + bias) >> shift) & mask
        first = min(count, mask + 1 - d0)  # up to the ring's end, then from its start
        distorted_nodes(st, w0, wallv, params, m0, shift, first, store, _FIN_F, _FIN_LF, d0)
        if first < count:
            m1 = m0 + (first << shift)
            rest = count - first
            distorted_nodes(st, w0, wallv, params, m1, shift, rest, store, _FIN_F, _FIN_LF, 0)


@jit(inline="always")
def _keep_behind(st, w0, wallv, params, cell, store, j, r, c0):
    """Before the unlimited pass steps the cut cell ``j``: keep the density of the
    beam beyond it (``f_{j+1}``, and its log) on the coarse nodes from its far
    window edge up, in the slot at ``(row pair r, column c0)``."""
    shift = _shift(params)
    bias = _bias(params, shift)
    m0 = _coarse_up(_final_edge(params, cell[_UA, j + 1]), bias, shift)
    row = _SLOT_ROW + 2 * r
    count = _slot_width(params)
    distorted_nodes(st, w0, wallv, params, m0, shift, count, store, row, row + 1, c0)
    cell[_SR, j] = r
    cell[_SC, j] = c0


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
def _window_cut(
    rate, width, kern, params, cell, w1, store, u_c, j, wp, l0, mask, cached, dimension
):
    """``T − S_{l0}`` (moments) from one window at the cut, on the coarse nodes.

    With ``F_l`` the unlimited density of the beam entering ``l0`` due to the
    cells from ``l`` on, ``f^c`` the truncated one and ``B`` the unlimited state
    beyond the cut cell carried to ``l0``: ``T − S_{l0} = ∫ z^k g − B`` with
    ``g = φ(F_{l0}) − φ(f^c) − φ(F_{j+1})`` (``A``) and ``g = −P_c E`` (``M``;
    ``E`` the own density of the cut cell's part beyond the cut, ``P_c`` the
    survival to the cut), since
    ``S_{j+1} = −∫ z^k φ(F_{j+1})``. ``g`` vanishes outside
    ``(c − Δ, s_{j+1} + Δ)`` (below, ``f^c = F_{l0}`` and ``F_{j+1} = 0``; above,
    ``f^c = 0`` and ``F_{l0} = F_{j+1}``), smoothly, and it is smooth between
    (all three are densities convolved with the noise), so its node sum on every
    ``CUT_STRIDE``-th node is as good as on every node for smooth noise. There
    ``F_{l0}`` is ``P(l0 → l)`` times the final density ``f_l`` of the cell
    ``l`` that finalised the node (the ring of final densities), ``F_{j+1}`` is
    ``P(l0 → j+1)`` times the kept density behind ``j``, and
    ``f^c = F_{l0} − F_{j+1} − P_c E``: no window of the zone is revisited, and
    one logarithm per coarse node is new. Also returned: the rate whose full-bin
    kernel ``w1`` keeps, and the survival ``P(l0 → c)`` to the cut.
    """
    dr = params[STEP]
    inv_dr = params[INV_STEP]
    K = int(params[STEPS])
    shift = _shift(params)
    stride = 1 << shift
    bias = _bias(params, shift)
    h = stride * dr
    jc = int(math.floor(u_c * inv_dr))
    mb = jc - K + 1  # lowest node of f^c
    mz = jc + K + 1  # nodes m >= mz do not see the cut
    u1 = cell[_UA, j + 1]
    lo = _coarse_up(_final_edge(params, u1), bias, shift)
    nq = (mz - lo + stride - 1) >> shift if mz > lo else 0
    # ---- P(l0 → k) for k = l0 .. j+1, from the cells' e^{-λw}
    cell[_PZ, l0] = 1.0
    for k in range(l0, j + 1):
        cell[_PZ, k + 1] = cell[_PZ, k] * cell[_PC, k]
    Pj = cell[_PZ, j]
    P1 = cell[_PZ, j + 1]
    x0 = cell[_X, l0]
    lnP1 = x0 - cell[_X, j + 1]
    # ---- the cut cell's own density beyond the cut (scratch rows _E, _KC)
    lam = rate[j]
    own = lam > 0.0 and width[j] > 0.0 and wp < width[j]
    elo = 1
    ehi = 0
    Pc = Pj  # P(l0 → c), the cut, where the cut cell's part beyond it is convolved
    p_cut = P1 if wp == width[j] else Pj  # P(l0 → c) (a free cut cell: P_j)
    if own:
        elo, ehi = piece_window(u1, u_c, params)
        cached = distorted_own(w1, kern, params, lam, u1, u_c, shift, lo - elo, cached)
        Pc = Pj * math.exp(-lam * wp)
        p_cut = Pc
    # ---- F_{l0} and φ(F_{l0}) from the final densities, cell by cell
    k = j
    q = 0
    while q < nq:
        m = lo + (q << shift)
        while k > l0 and _final_edge(params, cell[_UA, k]) <= m:
            k -= 1
        top = nq
        if k > l0:  # the coarse nodes below the cell's final edge
            top = min(nq, (_final_edge(params, cell[_UA, k]) - lo + stride - 1) >> shift)
        Pk = cell[_PZ, k]
        lnPk = x0 - cell[_X, k]
        while q < top:  # up to the ring's end, then from its start
            r0 = (((lo + bias) >> shift) + q) & mask
            seg = min(top - q, mask + 1 - r0)
            d = r0 - q
            for t in range(q, q + seg):
                tu = np.uint64(t)
                r = np.uint64(d + t)
                f = store[_FIN_F, r] * Pk
                w1[_FW, tu] = f
                w1[_GW, tu] = f * (store[_FIN_LF, r] + lnPk)
                w1[_MW, tu] = 0.0
            q += seg
    # ---- minus F_{j+1} (kept behind j) where it lives, and φ(F_{j+1})
    row = np.uint64(_SLOT_ROW + 2 * int(cell[_SR, j]))
    c0 = np.uint64(cell[_SC, j])
    for t in range(min(nq, _slot_width(params))):
        tu = np.uint64(t)
        f1 = store[row, c0 + tu] * P1
        w1[_GW, tu] -= f1 * (store[row + np.uint64(1), c0 + tu] + lnP1)
        w1[_FW, tu] -= f1
    # ---- minus the cut cell's own part beyond the cut (its nodes elo..ehi)
    if own:
        t0 = max(0, (elo - lo + stride - 1) >> shift)
        t1 = min(nq, ((ehi - lo) >> shift) + 1)
        base = lo - elo
        for t in range(t0, t1):
            tu = np.uint64(t)
            e = Pc * w1[OWN_ROW, np.uint64(base + (t << shift))]
            w1[_FW, tu] -= e
            w1[_MW, tu] = -e
    # ---- f^c: 0 below the cut's window; −φ(f^c), a loop of logarithms that vectorises
    tb = min(nq, max(0, (mb - lo + stride - 1) >> shift))
    for t in range(tb):
        w1[_FW, np.uint64(t)] = 0.0
    for t in range(nq):
        tu = np.uint64(t)
        f = w1[_FW, tu]
        f = f if f > 0.0 else 0.0
        w1[_LFC, tu] = -f * fast_ln(f)
    # ---- the node sums of g z^k, z = z0 - t h from the entry of l0
    a0 = a1 = a2 = e0 = e1 = e2 = 0.0
    for t in range(nq):
        tu = np.uint64(t)
        g = w1[_GW, tu] + w1[_LFC, tu]
        gm = w1[_MW, tu]
        a0 += g
        e0 += gm
        if dimension >= 2:
            a1 += g * t
            e1 += gm * t
            if dimension >= 3:
                a2 += g * t * t
                e2 += gm * t * t
    z0 = cell[_UA, l0] - lo * dr
    A0 = a0 * h
    M0 = e0 * h
    A1 = (z0 * a0 - h * a1) * h
    M1 = (z0 * e0 - h * e1) * h
    A2 = (z0 * z0 * a0 - 2.0 * z0 * h * a1 + h * h * a2) * h
    M2 = (z0 * z0 * e0 - 2.0 * z0 * h * e1 + h * h * e2) * h
    # ---- minus the unlimited state beyond the cut cell, carried to l0
    B0, B1, B2, N0, N1, N2 = _beyond_cut(cell, j, l0, P1)
    return A0 - B0, A1 - B1, A2 - B2, M0 - N0, M1 - N1, M2 - N2, cached, p_cut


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
def _plan(rate, width, n, params, cell, reach, margin, ring, span, box):
    """What each start cell's beam needs (``cell[_KIND]``, with its cut cell and
    first zone cell in ``cell[_J]``, ``cell[_L0]``), and behind which cells the
    unlimited pass keeps the density (``cell[_KEPT]``: the cut cells of replayed
    beams) and which cells' final nodes (the cells of replayed zones). From the
    positions and optical depths alone, before the pass;
    ``span``: the length the ring of final densities holds; ``box``: beams whose
    zone does not reach the start take the window at the cut
    (:func:`.box_cut.box_cut`). Returns whether any beam is replayed."""
    wall = n  # first occupied cell at or after i (n: the map edge)
    j = n - 1  # the cell holding the cut
    l0 = n - 1  # first cell of the zone
    any_replay = False
    low = n  # lowest cell marked as a zone cell so far
    cell[_IRR, 0] = 0.0
    for i in range(n):
        odd = rate[i] > 0.0 and width[i] > 0.0 and not regular_piece(rate[i], width[i], params)
        cell[_IRR, i + 1] = cell[_IRR, i] + (1.0 if odd else 0.0)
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
        fits = j - i < ring and cell[_S, j + 1] - cell[_S, i] < span
        kind = _REPLAY if l0 > i and fits else _RERUN
        if box and l0 > i:
            cell[_KIND, i] = _BOX_CUT
            continue
        if cell[_IRR, j + 1] > cell[_IRR, l0]:  # a partly free zone cell not a regular piece
            kind = _RERUN
        cell[_KIND, i] = kind
        if kind == _REPLAY:
            for k in range(min(j, low - 1), l0 - 1, -1):
                cell[_KEPT, k] = _ZONE
            low = min(low, l0)
            cell[_KEPT, j] = _CUT
            any_replay = True
    return any_replay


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
    sw = _slot_width(params)
    ring = _ring(params, reach) if fast else 0
    per_row = store.shape[1] // sw
    ring = min(ring, (store.shape[0] - _SLOT_ROW) // 2 * per_row)  # what work[3] holds
    slot, sr, sc = ring - 1, 0, 0  # the slot last written (the next is slot 0)
    nodes = _final_nodes(params, reach) if fast else 0
    while nodes > store.shape[1]:
        nodes //= 2
    mask = nodes - 1
    cached = -1.0  # the rate whose full-bin kernel work[1] keeps (distorted_own)
    # the length of line whose final nodes the ring holds, less the margins
    span = (nodes - 4) * params[CUT_STRIDE] * dr - 2.0 * params[STEPS] * dr - 4.0 * dr
    # ---- positions, optical depths (reset after each occupied cell), e^{-λw}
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
    keep = _plan(rate, width, n, params, cell, reach, margin, ring, span, box) and not box
    if keep:
        for i in range(n):
            lam = rate[i]
            if cell[_KEPT, i] != 0.0:
                cell[_PC, i] = math.exp(-lam * width[i]) if lam > 0.0 and width[i] > 0.0 else 1.0
    distorted_start(s0, w0, wallv, params)
    cell[_UA, n] = distorted_position(s0)
    for k in range(MOMENTS):
        cell[_MOM + k, n] = s0[k]
    for i in range(n - 1, -1, -1):
        # ---- the unlimited line, one cell further: its moments, frame, final nodes
        if keep and cell[_KEPT, i] == _CUT:  # a cut cell: the density behind it
            slot, sr, sc = _next_slot(slot, sr, sc, ring, per_row, sw)
            _keep_behind(s0, w0, wallv, params, cell, store, i, sr, sc)
        mi_unl = distorted_step(s0, w0, kern, wallv, params, rate[i], width[i], dimension)
        for k in range(MOMENTS):
            cell[_MOM + k, i] = s0[k]
        cell[_UA, i] = distorted_position(s0)
        if keep and cell[_KEPT, i] != 0.0:  # a zone cell: the nodes it finalises
            m_from = _final_edge(params, cell[_UA, i + 1])
            m_to = _final_edge(params, cell[_UA, i])
            _keep_final(s0, w0, wallv, params, store, m_from, m_to, mask)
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
        p_cut = -1.0  # P(l0 → c) where the window at the cut gives it
        if kind == _BOX_CUT:
            d0, d1, d2, n0, n1, n2, ok = _box_window(
                rate, width, n, params, cell, w1, c, j, wp, l0, dimension
            )
        elif ok:
            d0, d1, d2, n0, n1, n2, cached, p_cut = _window_cut(
                rate, width, kern, params, cell, w1, store, u_c, j, wp, l0, mask, cached, dimension
            )
        # the symbol's −P ln P r_max^(n−1), P = P(i → c) = P(i → l0) P(l0 → c)
        sym = (P * p_cut if p_cut >= 0.0 else math.exp(-xc)) * xc * vol
        if ok:
            ad, bd = _carried(P, W, L, d0, d1, d2, n0, n1, n2, params, dimension)
            mi = mi_unl + (ad - bd) + sym
            size = abs(mi_unl) + abs(aS) + abs(bS) + abs(ad) + abs(bd) + abs(sym)
        else:
            v = _rerun(rate, width, kern, wallv, params, s1, w1, u_c, j, wp, l0, dimension, l0 == i)
            cached = -1.0  # the re-run used the scratch of the windows at the cut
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
