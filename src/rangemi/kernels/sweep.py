"""Algorithm 1 at every cell: sweeps of parallel lines per beam direction (SPEC §3).

2-D: for direction ``u`` the lines are parallel to ``u`` and spaced
``|u_x| + |u_y|`` cells apart across it — the width of a unit square seen
across ``u`` — so every cell is crossed by exactly one line and the lines of
one direction write disjoint cells: they run in parallel without atomics.
Each line is traced backwards (from where a beam along ``u`` would leave the
map), carrying the recursion state of :mod:`.recursion`; the state after a
cell is the MI of a beam that enters the cell, added to it. All lines of a
direction are integer translates of one another, so they read one shared
walk (:func:`.lines.line_table`) instead of walking the grid; they run band
by band of :data:`BAND_ROWS` rows (cache reuse between neighbouring lines)
on the memory layout in which the walk is monotone
(:func:`.lines.direction_frame`, :mod:`.layouts`).

3-D (and Algorithm 2 in 3-D): :mod:`.sweep3` on the line families of :mod:`.lines3d`.

Inputs are cell-unit arrays (see :mod:`.recursion`); outputs are added into
``out`` (flat, C order) already multiplied by ``weights[d] * scale``.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import jit, pjit
from .lines import (
    LINE_OFFSET,
    band_count,
    band_window,
    direction_frame,
    line_layout_2d,
    line_table,
    line_window,
    y_major,
)
from .reach import (
    STORE_ROWS,
    reach_segment_1d,
    reach_segment_2d,
    reach_segment_weighted,
)
from .recursion import step1, step2, step2_pair, step2_weighted, wall1, wall2

__all__ = [
    "B1",
    "HI0",
    "HI1",
    "LINE_OFFSET",
    "LO0",
    "LO1",
    "NO_VOLUME",
    "STATE_2D",
    "VOLUME",
    "WEIGHTED_ONE",
    "WEIGHTED_PAIR",
    "line_layout_2d",
    "opposite_directions",
    "sweep1d",
    "sweep2d",
    "y_major",
]


@jit
def sweep1d(lam, logr, nx, lam_max, scale, out):
    """Both beams (+x and -x) of a 1-D map; ``out[i]`` += MI of the two beams."""
    a0 = wall1(lam_max)
    for i in range(nx - 1, -1, -1):  # beams towards +x: walk from the right end
        a0 = step1(a0, lam[i], 1.0, logr[i])
        out[i] += a0 * scale
    a0 = wall1(lam_max)
    for i in range(nx):  # beams towards -x
        a0 = step1(a0, lam[i], 1.0, logr[i])
        out[i] += a0 * scale


#: Rows of a band: lines are swept band by band (:func:`.lines.band_window`).
BAND_ROWS = 16


@jit(inline="always")
def _direction_plan(ny, nx, ux, uy):
    """Frame, line table and band count of one direction (see :mod:`.lines`):
    ``(layout, rows, cols, rel, width, col_starts, row_starts, geometry, bands)``."""
    layout, fx, fy, my, mx, off = direction_frame(ny, nx, ux, uy)
    rel, width, cols, rows, geometry = line_table(my, mx, fx, fy, off)
    return layout, my, mx, rel, width, cols, rows, geometry, band_count(my, BAND_ROWS, geometry)


@jit(inline="always")
def _segment(k, b, my, mx, cols, rows, geometry):
    """Walk indices ``[j0, j1)`` and cell offset of line ``k`` in band ``b``."""
    i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
    j0, j1 = band_window(k, b, my, BAND_ROWS, rows, geometry, i0, i1)
    return j0, j1, o


#: Modes of :func:`sweep2d`: what each line carries.
#: ``VOLUME``: Algorithm 1 with the volume element (one state ``a0, a1, b1``);
#: ``NO_VOLUME``: each beam summed as a 1-D measurement (``a0``);
#: ``WEIGHTED_PAIR``: conditional bounds, two states weighted by ``q_lo`` and
#: ``q_hi``; ``WEIGHTED_ONE``: one state weighted by ``q_lo``.
VOLUME, NO_VOLUME, WEIGHTED_PAIR, WEIGHTED_ONE = 0, 1, 2, 3

#: Slots of a line's recursion state in every mode (the widest: two weighted states).
LO0, LO1, HI0, HI1, B1 = 0, 1, 2, 3, 4
STATE_2D = 5


@jit(inline="always")
def _start_at_wall(st, lam_max, mode):
    """Set a line's recursion state ``st`` to that of a beam aimed into the wall."""
    if mode == NO_VOLUME:
        st[LO0] = wall1(lam_max)
    else:
        st[LO0], st[LO1], st[B1] = wall2(lam_max)
        st[HI0] = st[LO0]
        st[HI1] = st[LO1]


@jit
def _sweep_segment(lam, logr, rel, width, i0, i1, off, wt, out, state, volume, reverse):
    """Run the recursion over walk entries ``[i0, i1)`` of a line table from
    ``state`` (updated in place), adding each cell's MI to ``out`` (cells
    ``rel[i] + off``); ``reverse`` walks them backwards (the opposite direction).

    ``volume=False`` drops the volume element (each beam summed as a 1-D
    measurement, Remark 3.1) for comparisons with earlier work.
    """
    first, last, step = (i1 - 1, i0 - 1, -1) if reverse else (i0, i1, 1)
    if volume:
        a0 = state[LO0]
        a1 = state[LO1]
        b1 = state[B1]
        for i in range(first, last, step):
            n = np.uint64(i)  # unsigned indices: no negative-index wrap-around code
            c = np.uint64(rel[n] + off)
            a0, a1, b1 = step2(a0, a1, b1, lam[c], width[n], logr[c])
            out[c] += a1 * wt
        state[LO0] = a0
        state[LO1] = a1
        state[B1] = b1
    else:
        a0 = state[LO0]
        for i in range(first, last, step):
            n = np.uint64(i)
            c = np.uint64(rel[n] + off)
            a0 = step1(a0, lam[c], width[n], logr[c])
            out[c] += a0 * wt
        state[LO0] = a0


@jit
def _sweep_segment_pair(
    lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse
):
    """:func:`_sweep_segment` carrying two states weighted by ``q_lo`` and ``q_hi``
    (``st`` slots :data:`LO0` .. :data:`B1`)."""
    first, last, step = (i1 - 1, i0 - 1, -1) if reverse else (i0, i1, 1)
    lo0 = st[LO0]
    lo1 = st[LO1]
    hi0 = st[HI0]
    hi1 = st[HI1]
    b1 = st[B1]
    for i in range(first, last, step):
        n = np.uint64(i)
        c = np.uint64(rel[n] + off)
        lo0, lo1, hi0, hi1, b1 = step2_pair(
            lo0, lo1, hi0, hi1, b1, lam[c], width[n], logr[c], q_lo[c], q_hi[c]
        )
        out_lo[c] += lo1 * wt
        out_hi[c] += hi1 * wt
    st[LO0] = lo0
    st[LO1] = lo1
    st[HI0] = hi0
    st[HI1] = hi1
    st[B1] = b1


@jit
def _sweep_segment_one(lam, logr, q, rel, width, i0, i1, off, wt, out, st, reverse):
    """:func:`_sweep_segment` with one state weighted by ``q`` (``st`` slots
    :data:`LO0`, :data:`LO1`, :data:`B1`)."""
    first, last, step = (i1 - 1, i0 - 1, -1) if reverse else (i0, i1, 1)
    a0 = st[LO0]
    a1 = st[LO1]
    b1 = st[B1]
    for i in range(first, last, step):
        n = np.uint64(i)
        c = np.uint64(rel[n] + off)
        a0, a1, b1 = step2_weighted(a0, a1, b1, lam[c], width[n], logr[c], q[c])
        out[c] += a1 * wt
    st[LO0] = a0
    st[LO1] = a1
    st[B1] = b1


@jit(inline="always")
def _sweep_line(
    lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse, mode
):
    """Walk entries ``[i0, i1)`` of one line in ``mode``, from state ``st``."""
    if mode == WEIGHTED_PAIR:
        _sweep_segment_pair(
            lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse
        )
    elif mode == WEIGHTED_ONE:
        _sweep_segment_one(lam, logr, q_lo, rel, width, i0, i1, off, wt, out_lo, st, reverse)
    else:
        _sweep_segment(lam, logr, rel, width, i0, i1, off, wt, out_lo, st, mode == VOLUME, reverse)


@jit(inline="always")
def _line_ends(width):
    """``ends[i]``: the widths of walk entries ``[0, i)`` (a line's length is a difference)."""
    ends = np.empty(width.shape[0] + 1)
    ends[0] = 0.0
    for i in range(width.shape[0]):
        ends[i + 1] = ends[i] + width[i]
    return ends


@jit(inline="always")
def _reach_line(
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
    mode,
):
    """One whole line in ``mode`` with the range ``reach`` (:mod:`.reach`)."""
    if mode == VOLUME:
        reach_segment_2d(
            lam, logr, rel, width, i0, i1, off, wt, out_lo, lam_max, reach, store, reverse
        )
    elif mode == NO_VOLUME:
        reach_segment_1d(
            lam,
            logr,
            rel,
            width,
            i0,
            i1,
            off,
            wt,
            out_lo,
            out_lo,
            lam_max,
            reach,
            store,
            reverse,
            False,
        )
    else:
        reach_segment_weighted(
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
            mode == WEIGHTED_PAIR,
        )


@pjit
def sweep2d(
    lam,
    logr,
    q_lo,
    q_hi,
    ny,
    nx,
    dirs,
    partner,
    weights,
    lam_max,
    scale,
    out_lo,
    out_hi,
    chunks,
    mode,
    reach,
):
    """Add ``Σ_d weights[d] scale I_d(x)`` to ``out_lo`` for every cell (2-D).

    ``lam``, ``logr``, the weights ``q_lo``, ``q_hi`` and the outputs are
    ``(4, ny * nx)``: the grid in the four memory layouts of
    :func:`.lines.direction_frame`; the caller adds the layouts of the outputs
    back together. ``mode`` (:data:`VOLUME`, :data:`NO_VOLUME`,
    :data:`WEIGHTED_PAIR`, :data:`WEIGHTED_ONE`) says what each line carries:
    the conditional modes weight the cells' information terms by ``q_lo``
    (into ``out_lo``) and ``q_hi`` (into ``out_hi``); the others ignore
    ``q_lo``, ``q_hi`` and ``out_hi``.

    Lines of a direction are shared among ``chunks`` parallel workers; all of
    them read one table of the direction (:func:`.lines.line_table`) and run
    band by band. ``partner[d]`` is the index of the direction opposite to
    ``d`` (``-1`` if none, or at 45° where the tie-breaking offset makes the
    lines differ): the pair shares one table and each line is walked both
    ways at once (see :func:`opposite_directions`).

    ``reach`` is the sensor's range in cells (``inf``: unlimited): lines
    longer than it run the range-limited kernels of :mod:`.reach`, whole
    lines at a time (they keep a store per position).
    """
    for d in range(dirs.shape[0]):
        q = partner[d]
        if 0 <= q < d:
            continue  # swept with its partner
        wt = weights[d] * scale
        layout, my, mx, rel, width, cols, rows, geometry, bands = _direction_plan(
            ny, nx, dirs[d, 0], dirs[d, 1]
        )
        count = geometry[0]
        lam_l = lam[layout]
        logr_l = logr[layout]
        q_lo_l = q_lo[layout]
        q_hi_l = q_hi[layout]
        out_lo_l = out_lo[layout]
        out_hi_l = out_hi[layout]
        ranged = reach < np.inf
        if q >= 0 or ranged:
            # whole lines: for u, then (its cells in cache) backwards for -u
            sweeps = 2 if q >= 0 else 1
            wt_back = weights[q] * scale if q >= 0 else 0.0
            ends = _line_ends(width) if ranged else width[:1]
            for c in prange(chunks):
                st = np.empty(STATE_2D)
                store = np.empty((width.shape[0] + 1 if ranged else 1, STORE_ROWS))
                for k in range(c * count // chunks, (c + 1) * count // chunks):
                    i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
                    if i0 >= i1:
                        continue
                    long = ranged and ends[i1] - ends[i0] > reach
                    for back in range(sweeps):
                        reverse = back == 1
                        wt_line = wt_back if reverse else wt
                        if long:
                            _reach_line(
                                lam_l,
                                logr_l,
                                q_lo_l,
                                q_hi_l,
                                rel,
                                width,
                                i0,
                                i1,
                                o,
                                wt_line,
                                out_lo_l,
                                out_hi_l,
                                lam_max,
                                reach,
                                store,
                                reverse,
                                mode,
                            )
                            continue
                        _start_at_wall(st, lam_max, mode)
                        _sweep_line(
                            lam_l,
                            logr_l,
                            q_lo_l,
                            q_hi_l,
                            rel,
                            width,
                            i0,
                            i1,
                            o,
                            wt_line,
                            out_lo_l,
                            out_hi_l,
                            st,
                            reverse,
                            mode,
                        )
            continue
        for c in prange(chunks):
            # a contiguous block of lines per worker: neighbouring lines write
            # neighbouring cells, so interleaving them would share cache lines
            k0 = c * count // chunks
            k1 = (c + 1) * count // chunks
            state = np.empty((k1 - k0, STATE_2D))
            for k in range(k1 - k0):
                _start_at_wall(state[k], lam_max, mode)
            for b in range(bands):
                for k in range(k0, k1):
                    j0, j1, o = _segment(k, b, my, mx, cols, rows, geometry)
                    if j0 < j1:
                        _sweep_line(
                            lam_l,
                            logr_l,
                            q_lo_l,
                            q_hi_l,
                            rel,
                            width,
                            j0,
                            j1,
                            o,
                            wt,
                            out_lo_l,
                            out_hi_l,
                            state[k - k0],
                            False,
                            mode,
                        )


def opposite_directions(dirs):
    """``partner[d]``: the index of the direction exactly opposite to ``dirs[d]``, or -1.

    Opposite directions share their lines (the layout of lines is symmetric)
    except at 45°, whose tie-breaking offset moves the lines of ``u`` and
    ``-u`` apart; those stay unpaired.
    """
    index = {(float(x), float(y)): i for i, (x, y) in enumerate(dirs)}
    partner = np.full(len(dirs), -1, dtype=np.int64)
    for i, (x, y) in enumerate(dirs):
        if abs(x) == abs(y):
            continue
        j = index.get((-float(x), -float(y)), -1)
        if j >= 0 and j != i:
            partner[i] = j
    return partner
