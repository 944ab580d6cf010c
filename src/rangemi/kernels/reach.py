"""Algorithm 1 with a maximum range: every start cell of a line in O(1), whatever the range.

The sensor reports ``min(R, r_max)``. A beam that reaches ``r_max`` ends in
the same wall (rate ``Λ``) as a beam that reaches the map edge: with the
barely distorted noise this *is* the no-return reading — its contribution
``P ∫ Λe^{-Λt} [−ln P + Λt − 1] (r_max + t)^{n−1} dt`` is ``−P ln P
r_max^{n−1}`` up to ``O(P (1 + |ln P|) r_max^{n−2}/Λ)``, ``P = P(R >= r_max)``:
the noise entropy cancels and the no-return symbol carries the volume
element of ``r_max`` (docs/max_range.md). A range beyond the line's end
changes nothing.

How
---
Walking a line backwards (from its far end), the recursion of
:mod:`.recursion` gives at every position ``t`` the *unlimited* state
``U_t``. Every cell's update is affine, ``F(s) = A s + d``, and the linear
part of any composition of cells is ``e^{-L} T(W) U(L)`` (``W = Σw``, ``L =
Σλw``; ``T`` translates the moments by ``W``, ``U`` adds ``L b_k`` to
``a_k``). For start ``t`` let the range end in the cell at position ``c``
(``part`` of it within range, ``W`` the widths of the full cells between)
and ``V = F_c^{(part)}(wall)``; the range-limited state is the composition
of the full cells applied to ``V`` instead of to ``U_c``, so

    S_t = U_t − e^{-L} T(W) U(L) (U_c − V)

— one partial step from the wall, one exponential and a few products per
cell, with ``U_c`` and the running sum ``C = Σλw`` stored per position and
the cut found by a pointer that moves one way (amortised O(1) per cell,
independent of ``r_max``). Exact shortcuts: a cell with ``e^{-λw} = 0``
(occupied) in ``[c, t]`` means the beam never reaches the range (``S_t =
U_t``); free cells only in ``[c, t]`` give the wall's value; a window of
optical depth ``L > WALL_X`` is the unlimited value to ``e^{-708}``.

Accuracy: the subtraction loses nothing where the range hardly matters; where
nearly all of ``U_t`` lies beyond the range (a start in known free space with
unknown space beyond) its absolute error is a few units of the last digit of
``U_t`` (``S_t`` is clipped at 0: the MI of a beam is never negative).

Kernels take cell units (``lam`` = λh clipped at ``lam_max`` = Λh, widths in
cells, ``reach`` = r_max/h) and a line given as walk entries ``[i0, i1)`` of a
line table (:mod:`.lines`): entry ``i`` is cell ``rel[i] + off`` of width
``width[i]``, entries in walk order (from the far end), ``reverse`` walking
them backwards (the opposite direction). ``store`` is the caller's scratch of
at least ``i1 - i0`` rows and ``STORE_ROWS`` columns (one row per position).
"""

from __future__ import annotations

import numpy as np

from .._numba import jit
from .recursion import (
    WALL_X,
    exp_neg,
    step1,
    step2,
    step2_p,
    step2_pair,
    step2_weighted,
    step3,
    wall1,
    wall2,
    wall3,
)

__all__ = [
    "DEEP",
    "STORE_ROWS",
    "reach_line",
    "reach_segment_1d",
    "reach_segment_2d",
    "reach_segment_3d",
    "reach_segment_weighted",
    "reach_window_3d",
]

#: Columns of the per-position scratch (the widest case: two weighted states + sums).
STORE_ROWS = 8

#: A window this deep optically (``Σλw``) lets less than ``e^{-37} = 8.5e-17`` of the
#: beams reach the range: the range changes the MI by less than that share of the
#: state beyond it, and the unlimited value is kept.
DEEP = 37.0

# scratch columns: the stored unlimited state and the running optical depths
_S0, _S1, _S2, _S3, _S4, _C, _CLO, _CHI = range(STORE_ROWS)
# ...and (2-D) the running survival and its rescalings, in the weighted columns
_P, _K = _CLO, _CHI
#: The survival product is rescaled by 2^600 when it falls below 2^-600: a window
#: with e^{-depth} > e^{-DEEP} spans at most one rescaling.
_TINY = 2.0**-600
_RESCALE = 2.0**600
_UNSCALE = 2.0**-600


@jit(inline="always")
def _cut(s, w, reach, beyond, c, width, first, step):
    """Move the cut for the next start (its cell of width ``w`` joins the window):
    returns ``(s, beyond, c)``: the widths ``s`` of the full cells of the window,
    whether the range still reaches past the line's far end, and the cut's
    position ``c`` (``s <= reach < s + width(c)``). Amortised O(1)."""
    s += w
    while s > reach:
        if beyond:
            beyond = False
        else:
            c += np.uint64(1)
        s -= width[np.uint64(first + step * np.int64(c))]
    return s, beyond, c


@jit
def reach_segment_2d(lam, logr, rel, width, i0, i1, off, wt, out, lam_max, reach, store, reverse):
    """Range-limited Algorithm 1 with the 2-D volume element along one line.

    Adds ``wt`` times the MI of a beam entering each cell to ``out[cell]``.
    """
    inv = 1.0 / lam_max
    a0, a1, b1 = wall2(lam_max)
    first = i1 - 1 if reverse else i0
    step = -1 if reverse else 1
    c = np.uint64(0)  # the cut's position, valid once ``beyond`` is False
    beyond = True  # the range reaches past the line's far end
    s = 0.0
    total = 0.0  # Σλw since the last occupied cell
    survive = 1.0  # Π e^{-λw} since then, times 2^(SCALE_BITS rescaled)
    rescaled = 0.0
    block = -1  # last position of an occupied cell
    solid = -1  # last position of a cell with λw > 0
    for k in range(i1 - i0):
        t = np.uint64(k)
        i = np.uint64(first + step * k)
        cell = np.uint64(rel[i] + off)
        lam_c = lam[cell]
        w = width[i]
        x = lam_c * w
        a0, a1, b1, p = step2_p(a0, a1, b1, lam_c, w, logr[cell])
        total += x
        survive *= p
        if x > WALL_X:  # occupied (e^{-λw} = 0): nothing passes
            block = k
            total = 0.0
            survive = 1.0
            rescaled = 0.0
        elif x > DEEP:  # a window across this cell is deeper than DEEP: its e is never
            survive = 1.0  # formed, and the product must not underflow (e^{-x} * 2^-600)
            rescaled = 0.0
        elif survive < _TINY:
            survive *= _RESCALE
            rescaled += 1.0
        if x > 0.0:
            solid = k
        store[t, _S0] = a0
        store[t, _S1] = a1
        store[t, _S2] = b1
        store[t, _C] = total
        store[t, _P] = survive
        store[t, _K] = rescaled
        s, beyond, c = _cut(s, w, reach, beyond, c, width, first, step)
        value = a1
        if not beyond and block < np.int64(c):
            if solid < np.int64(c):  # free cells only: the wall, carried
                value = inv
            else:
                depth = total - store[c, _C]
                if depth <= DEEP:
                    # e^{-depth} from the products (no exponential): one rescaling at most
                    e = survive / store[c, _P]
                    if rescaled != store[c, _K]:
                        e *= _UNSCALE
                    j = np.uint64(first + step * np.int64(c))
                    cj = np.uint64(rel[j] + off)
                    v0, v1, v2 = step2(0.0, inv, inv, lam[cj], reach - s, logr[cj])
                    d0 = store[c, _S0] - v0
                    d1 = store[c, _S1] - v1
                    d2 = store[c, _S2] - v2
                    value = max(a1 - e * (d1 + depth * d2 + s * d0), 0.0)
        out[cell] += value * wt


@jit
def reach_segment_1d(
    lam, logr, rel, width, i0, i1, off, wt, out, den, lam_max, reach, store, reverse, by_width
):
    """:func:`reach_segment_2d` without the volume element (the state ``a_0``).

    With ``by_width`` (3-D lines) each cell gets ``out[cell] += wt w MI``
    instead of ``wt MI``, and ``den[cell] += w`` unless ``den`` is empty (the
    lattice's sums of widths, :func:`.lattice.fold_direction`).
    """
    a0 = wall1(lam_max)
    first = i1 - 1 if reverse else i0
    step = -1 if reverse else 1
    c = np.uint64(0)
    beyond = True
    s = 0.0
    total = 0.0
    block = -1
    solid = -1
    for k in range(i1 - i0):
        t = np.uint64(k)
        i = np.uint64(first + step * k)
        cell = np.uint64(rel[i] + off)
        lam_c = lam[cell]
        w = width[i]
        x = lam_c * w
        a0 = step1(a0, lam_c, w, logr[cell])
        total += x
        if x > WALL_X:
            block = k
            total = 0.0
        if x > 0.0:
            solid = k
        store[t, _S0] = a0
        store[t, _C] = total
        s, beyond, c = _cut(s, w, reach, beyond, c, width, first, step)
        value = a0
        if not beyond and block < np.int64(c):
            if solid < np.int64(c):
                value = 0.0
            else:
                depth = total - store[c, _C]
                if depth <= DEEP:
                    cj = np.uint64(rel[np.uint64(first + step * np.int64(c))] + off)
                    v0 = step1(0.0, lam[cj], reach - s, logr[cj])
                    value = max(a0 - exp_neg(depth) * (store[c, _S0] - v0), 0.0)
        if by_width:
            out[cell] += (wt * w) * value
            if den.shape[0] > 0:
                den[cell] += w
        else:
            out[cell] += value * wt


@jit
def reach_segment_3d(lam, logr, idx, wid, m, lam_max, reach, store, num, den, by_width):
    """:func:`reach_window_3d` along a traced line: cells ``idx[:m]``, widths
    ``wid[:m]`` in walk order (from the far end). With ``by_width`` each cell
    ``j`` gets ``num[j] += w MI``, ``den[j] += w`` (the width-weighted mean of
    :func:`.lattice.fold_direction`); without, ``num[j] += MI``."""
    reach_window_3d(
        lam, logr, idx, wid, 0, m, 0, 1.0, num, den, lam_max, reach, store, False, by_width
    )


@jit
def reach_window_3d(
    lam, logr, rel, width, i0, i1, off, wt, out, den, lam_max, reach, store, reverse, by_width
):
    """:func:`reach_segment_2d` with the 3-D volume element (the state ``a_2``).

    Each cell gets ``out[cell] += wt MI``; with ``by_width`` (3-D lines,
    :mod:`.sweep3`) ``out[cell] += wt w MI`` instead, and ``den[cell] += w``
    unless ``den`` is empty.
    """
    inv = 1.0 / lam_max
    a0, a1, a2, b1, b2 = wall3(lam_max)
    first = i1 - 1 if reverse else i0
    step = -1 if reverse else 1
    c = np.uint64(0)
    beyond = True
    s = 0.0
    total = 0.0
    block = -1
    solid = -1
    for k in range(i1 - i0):
        t = np.uint64(k)
        i = np.uint64(first + step * k)
        cell = np.uint64(rel[i] + off)
        lam_c = lam[cell]
        w = width[i]
        x = lam_c * w
        a0, a1, a2, b1, b2 = step3(a0, a1, a2, b1, b2, lam_c, w, logr[cell])
        total += x
        if x > WALL_X:
            block = k
            total = 0.0
        if x > 0.0:
            solid = k
        store[t, _S0] = a0
        store[t, _S1] = a1
        store[t, _S2] = a2
        store[t, _S3] = b1
        store[t, _S4] = b2
        store[t, _C] = total
        s, beyond, c = _cut(s, w, reach, beyond, c, width, first, step)
        value = a2
        if not beyond and block < np.int64(c):
            if solid < np.int64(c):  # the wall carried through free cells
                value = 4.0 * inv * inv + 2.0 * reach * inv
            else:
                depth = total - store[c, _C]
                if depth <= DEEP:
                    cj = np.uint64(rel[np.uint64(first + step * np.int64(c))] + off)
                    v0, v1, v2, u1, u2 = step3(
                        0.0,
                        inv,
                        4.0 * inv * inv,
                        inv,
                        2.0 * inv * inv,
                        lam[cj],
                        reach - s,
                        logr[cj],
                    )
                    d0 = store[c, _S0] - v0
                    d1 = store[c, _S1] - v1
                    d2 = store[c, _S2] - v2
                    e1 = store[c, _S3] - u1
                    e2 = store[c, _S4] - u2
                    lin = d2 + 2.0 * s * d1 + s * s * d0 + depth * (e2 + 2.0 * s * e1)
                    value = max(a2 - exp_neg(depth) * lin, 0.0)
        if by_width:
            out[cell] += (wt * w) * value
            if den.shape[0] > 0:
                den[cell] += w
        else:
            out[cell] += value * wt


@jit
def reach_segment_weighted(
    lam,
    logr,
    q_lo,
    q_hi,
    rel,
    width,
    i0,
    i1,
    off,
    wt,
    out_lo,
    out_hi,
    lam_max,
    reach,
    store,
    reverse,
    pair,
):
    """:func:`reach_segment_2d` for the conditional bounds: the cells' information
    terms weighted by ``q_lo`` (into ``out_lo``) and, with ``pair``, by ``q_hi``
    (into ``out_hi``). The weighted update's linear part adds ``q λw b_1`` to
    ``a_1``, so each surface carries its own weighted depth ``Σ q λw``."""
    inv = 1.0 / lam_max
    lo0, lo1, b1 = wall2(lam_max)
    hi0 = lo0
    hi1 = lo1
    first = i1 - 1 if reverse else i0
    step = -1 if reverse else 1
    c = np.uint64(0)
    beyond = True
    s = 0.0
    total = 0.0
    total_lo = 0.0
    total_hi = 0.0
    block = -1
    solid = -1
    for k in range(i1 - i0):
        t = np.uint64(k)
        i = np.uint64(first + step * k)
        cell = np.uint64(rel[i] + off)
        lam_c = lam[cell]
        w = width[i]
        x = lam_c * w
        ql = q_lo[cell]
        qh = q_hi[cell]
        if pair:
            lo0, lo1, hi0, hi1, b1 = step2_pair(
                lo0, lo1, hi0, hi1, b1, lam_c, w, logr[cell], ql, qh
            )
        else:
            lo0, lo1, b1 = step2_weighted(lo0, lo1, b1, lam_c, w, logr[cell], ql)
        total += x
        total_lo += ql * x
        total_hi += qh * x
        if x > WALL_X:
            block = k
            total = 0.0
            total_lo = 0.0
            total_hi = 0.0
        if x > 0.0:
            solid = k
        store[t, _S0] = lo0
        store[t, _S1] = lo1
        store[t, _S2] = hi0
        store[t, _S3] = hi1
        store[t, _S4] = b1
        store[t, _C] = total
        store[t, _CLO] = total_lo
        store[t, _CHI] = total_hi
        s, beyond, c = _cut(s, w, reach, beyond, c, width, first, step)
        v_lo = lo1
        v_hi = hi1
        if not beyond and block < np.int64(c):
            if solid < np.int64(c):
                v_lo = inv
                v_hi = inv
            else:
                depth = total - store[c, _C]
                if depth <= DEEP:
                    cj = np.uint64(rel[np.uint64(first + step * np.int64(c))] + off)
                    part = reach - s
                    e = exp_neg(depth)
                    if pair:
                        l0, l1, h0, h1, u1 = step2_pair(
                            0.0, inv, 0.0, inv, inv, lam[cj], part, logr[cj], q_lo[cj], q_hi[cj]
                        )
                    else:
                        l0, l1, u1 = step2_weighted(
                            0.0, inv, inv, lam[cj], part, logr[cj], q_lo[cj]
                        )
                        h0 = l0
                        h1 = l1
                    db = store[c, _S4] - u1
                    dl = store[c, _S1] - l1 + s * (store[c, _S0] - l0)
                    dl += (total_lo - store[c, _CLO]) * db
                    v_lo = max(lo1 - e * dl, 0.0)
                    if pair:
                        dh = store[c, _S3] - h1 + s * (store[c, _S2] - h0)
                        dh += (total_hi - store[c, _CHI]) * db
                        v_hi = max(hi1 - e * dh, 0.0)
        out_lo[cell] += v_lo * wt
        if pair:
            out_hi[cell] += v_hi * wt


@jit
def reach_line(dimension, lam, logr, width, n, lam_max, reach, out):
    """Range-limited :func:`.recursion.line_mi` along one beam, cells in beam order
    (``out[i]``: the MI of a beam entering cell ``i``, cell units; ``reach`` cells)."""
    rel = np.arange(n)
    store = np.empty((max(n, 1), STORE_ROWS))
    out[:n] = 0.0
    if dimension == 1:
        reach_segment_1d(
            lam, logr, rel, width, 0, n, 0, 1.0, out, out, lam_max, reach, store, True, False
        )
    elif dimension == 2:
        reach_segment_2d(lam, logr, rel, width, 0, n, 0, 1.0, out, lam_max, reach, store, True)
    else:
        order = np.arange(n - 1, -1, -1)  # walk order: from the far end
        back = np.ascontiguousarray(width[:n][::-1])
        reach_segment_3d(lam, logr, order, back, n, lam_max, reach, store, out, out, False)
