"""Algorithm 1 and 2 at every voxel of a 3-D map: the line families of :mod:`.lines3d`.

For each direction the lines of its family (parallel to ``u``, every one a
window of one table) are walked backwards from where a beam along ``u`` leaves
the grid, carrying the recursion state of :mod:`.recursion` (Algorithm 1) or
of :mod:`.distorted` (Algorithm 2); each crossing of width ``w`` adds
``|u_r| w MI`` to its voxel (the width-weighted mean of :mod:`.lines3d`).
The grid is read and written in the frame's memory layout (``(12 or 3,
layout_size_3d)`` arrays, :func:`.layouts.fill_layouts_3d`); a direction and
its opposite (``partner``) share the table, each line walked both ways.
Workers take whole directions, different layouts each (:func:`_owners`), or,
for a few directions, share each direction's rows of lines in two phases
(:func:`.lines3d.row_blocks`).

Algorithm 1 runs :data:`.lines3d.LANES` neighbouring lines at once
(:func:`_group`): per walk entry one branch-free pass over the lanes that
LLVM turns into SIMD code (:func:`.recursion.step3_lanes`: free, lightly
occupied and opaque voxels), and a scalar pass for the lanes whose voxel is
neither (:func:`.recursion.step3`), only where there is one. With a range,
and for Algorithm 2, each line runs on its own (its own window).

Inputs are cell-unit arrays; ``out`` receives ``Σ_d weights[d] scale I_d(x)``
in the layouts (summed by :func:`.layouts.add_layout_3d`).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import borrowing_jit, jit, pjit
from .distorted import STATE, WORK_ROWS, distorted_start, distorted_step
from .distorted_range import RANGE_ROWS, distorted_range_walk, range_columns
from .lines3d import (
    LANES,
    LAYOUTS_3D,
    frame_3d,
    group_window_3d,
    layout_shape_3d,
    line_table_3d,
    line_window_3d,
    row_blocks,
    storage_3d,
)
from .prefetch import prefetch
from .reach import STORE_ROWS, reach_segment_1d, reach_window_3d
from .recursion import (
    SMALL_3D,
    WALL_X,
    step1,
    step1_lanes,
    step3,
    step3_lanes,
    wall1,
    wall3,
)

__all__ = ["opposite_directions_3d", "sweep3d_lines", "sweep3d_lines_distorted"]

# rows of a group's scratch: the lanes' states
_A0, _A1, _A2, _B1, _B2 = range(5)
_ROWS = 5


@jit(inline="always")
def _plan(u, nz, ny, nx, chunks, layouts):
    """``(row, forward, dr, rel, width, pstart, qstart, geometry, bounds)`` of ``u`` on
    a grid stored in ``layouts`` layouts (``row``: the direction's)."""
    layout, vp, vq, forward, dp, dq, dr = frame_3d(u[0], u[1], u[2], layouts)
    n_p, n_q, n_r = layout_shape_3d(layout, nz, ny, nx)
    rel, width, pstart, qstart, geometry = line_table_3d(n_p, n_q, n_r, dp, dq, dr, vp, vq)
    bounds = row_blocks(qstart, geometry, 2 * chunks)
    row = storage_3d(layout, layouts)
    return row, forward, dr, rel, width, pstart, qstart, geometry, bounds


#: Walk entries ahead whose voxels :func:`_group` asks for (:mod:`.prefetch`).
AHEAD = 4


@jit(inline="always")
def _fetch(lam, logr, out, rel, k, base):
    """Ask for the cache lines of walk entry ``k``'s lanes in the three arrays."""
    f = np.uint64(rel[np.uint64(k)] + base)
    g = f + np.uint64(LANES - 1)
    prefetch(lam, f)
    prefetch(lam, g)
    prefetch(logr, f)
    prefetch(logr, g)
    prefetch(out, f)
    prefetch(out, g)


@borrowing_jit
def _group(lam, logr, rel, width, k0, k1, base, wt, out, lam_max, st, volume, reverse):
    """Algorithm 1 along walk entries ``[k0, k1)`` (backwards with ``reverse``) for the
    lanes of one group from the wall: lane ``l``'s voxel of entry ``k`` is ``rel[k] +
    base + l`` and gets ``wt w MI``. ``st`` is ``(5, lanes)`` scratch (the states)."""
    lanes = st.shape[1]  # not a constant to LLVM: the lane loops vectorise, not unroll
    first, last, step = (k1 - 1, k0 - 1, -1) if reverse else (k0, k1, 1)
    for ln in range(lanes):
        if volume:
            _keep(st, ln, wall3(lam_max))
        else:
            st[_A0, ln] = wall1(lam_max)
    for k in range(first, last, step):
        ahead = k + AHEAD * step
        _fetch(lam, logr, out, rel, ahead if k0 <= ahead < k1 else k, base)
        n = np.uint64(k)  # unsigned indices: no negative-index wrap-around code
        c = np.uint64(rel[n] + base)
        w = width[n]
        wtw = wt * w
        odd = False  # a voxel that the lane step cannot take (:func:`_odd`)
        for ln in range(lanes):
            odd |= _odd(lam[c + np.uint64(ln)] * w)
        if volume and not odd:
            for ln in range(lanes):
                j = c + np.uint64(ln)
                a0, a1, a2, b1, b2 = _state(st, ln)
                _keep(st, ln, step3_lanes(a0, a1, a2, b1, b2, lam[j], w, logr[j]))
                out[j] += wtw * st[_A2, ln]
        elif volume:
            for ln in range(lanes):
                j = c + np.uint64(ln)
                a0, a1, a2, b1, b2 = _state(st, ln)
                if _odd(lam[j] * w):
                    _keep(st, ln, step3(a0, a1, a2, b1, b2, lam[j], w, logr[j]))
                else:
                    _keep(st, ln, step3_lanes(a0, a1, a2, b1, b2, lam[j], w, logr[j]))
                out[j] += wtw * st[_A2, ln]
        elif not odd:
            for ln in range(lanes):
                j = c + np.uint64(ln)
                a0 = step1_lanes(st[_A0, ln], lam[j], w, logr[j])
                st[_A0, ln] = a0
                out[j] += wtw * a0
        else:
            for ln in range(lanes):
                j = c + np.uint64(ln)
                if _odd(lam[j] * w):
                    a0 = step1(st[_A0, ln], lam[j], w, logr[j])
                else:
                    a0 = step1_lanes(st[_A0, ln], lam[j], w, logr[j])
                st[_A0, ln] = a0
                out[j] += wtw * a0


@jit(inline="always")
def _state(st, ln):
    """The 3-D recursion state of lane ``ln``."""
    return st[_A0, ln], st[_A1, ln], st[_A2, ln], st[_B1, ln], st[_B2, ln]


@jit(inline="always")
def _keep(st, ln, state):
    """Store lane ``ln``'s new state ``(a0, a1, a2, b1, b2)``."""
    a0, a1, a2, b1, b2 = state
    st[_A0, ln] = a0
    st[_A1, ln] = a1
    st[_A2, ln] = a2
    st[_B1, ln] = b1
    st[_B2, ln] = b2


@jit(inline="always")
def _odd(x):
    """Whether a crossing of ``x = λw`` needs the full step (:func:`.recursion.step3`):
    neither lightly occupied (``x < SMALL_3D``) nor opaque (``x > WALL_X``)."""
    return (x >= SMALL_3D) & (x <= WALL_X)


@jit
def _line(lam, logr, rel, width, k0, k1, off, wt, out, lam_max, volume, reverse):
    """Algorithm 1 along walk entries ``[k0, k1)`` of one line (backwards with
    ``reverse``) from the wall: each voxel gets ``wt w MI``."""
    first, last, step = (k1 - 1, k0 - 1, -1) if reverse else (k0, k1, 1)
    if volume:
        a0, a1, a2, b1, b2 = wall3(lam_max)
        for k in range(first, last, step):
            n = np.uint64(k)
            c = np.uint64(rel[n] + off)
            w = width[n]
            a0, a1, a2, b1, b2 = step3(a0, a1, a2, b1, b2, lam[c], w, logr[c])
            out[c] += (wt * w) * a2
    else:
        a0 = wall1(lam_max)
        for k in range(first, last, step):
            n = np.uint64(k)
            c = np.uint64(rel[n] + off)
            w = width[n]
            a0 = step1(a0, lam[c], w, logr[c])
            out[c] += (wt * w) * a0


@jit(inline="always")
def _ranged_line(lam, logr, rel, width, k0, k1, off, wt, out, lam_max, reach, store, volume, rev):
    """:func:`_line` with the range ``reach`` (:mod:`.reach`; ``store`` the scratch)."""
    none = out[:0]  # no sums of widths
    if volume:
        reach_window_3d(
            lam, logr, rel, width, k0, k1, off, wt, out, none, lam_max, reach, store, rev, True
        )
    else:
        reach_segment_1d(
            lam, logr, rel, width, k0, k1, off, wt, out, none, lam_max, reach, store, rev, True
        )


@jit
def _ranged_group(
    lam,
    logr,
    rel,
    width,
    ends,
    i0,
    j,
    pstart,
    qstart,
    geometry,
    wt,
    out,
    lam_max,
    reach,
    store,
    volume,
    reverse,
):
    """The lanes of a group one line at a time: lines longer than ``reach`` range-limited."""
    for ln in range(LANES):
        k0, k1, off = line_window_3d(i0 + ln, j, pstart, qstart, geometry)
        if k0 >= k1:
            continue
        if ends[k1] - ends[k0] > reach:
            _ranged_line(
                lam, logr, rel, width, k0, k1, off, wt, out, lam_max, reach, store, volume, reverse
            )
        else:
            _line(lam, logr, rel, width, k0, k1, off, wt, out, lam_max, volume, reverse)


#: Directions are shared among the workers whole (no barriers between them) when
#: the busiest worker gets at most this much more than an equal share of the work;
#: otherwise each direction's rows of lines are (:func:`.lines3d.row_blocks`).
BALANCE = 1.15


@jit
def _owners(dirs, partner, chunks, layouts):
    """``owner[d]``: the worker that sweeps direction ``d`` whole, or an empty array.

    Directions of different layouts read and write different arrays, so the
    workers may take whole layouts: greedily, the costliest first (a
    direction's cost is its crossings per voxel, ``1 + (dp + dq) / dr``). Empty
    when that would leave the work less even than :data:`BALANCE` allows.
    """
    n = dirs.shape[0]
    cost = np.zeros(LAYOUTS_3D)
    which = np.empty(n, dtype=np.int64)
    for d in range(n):
        layout, _, _, _, dp, dq, dr = frame_3d(dirs[d, 0], dirs[d, 1], dirs[d, 2], layouts)
        which[d] = layout
        if not 0 <= partner[d] < d:
            cost[layout] += (1.0 + (dp + dq) / dr) * (2.0 if partner[d] >= 0 else 1.0)
    load = np.zeros(chunks)
    worker = np.full(LAYOUTS_3D, -1)
    for layout in np.argsort(-cost):
        if cost[layout] > 0.0:
            c = np.argmin(load)
            worker[layout] = c
            load[c] += cost[layout]
    if load.max() > BALANCE * load.sum() / chunks:
        return np.empty(0, dtype=np.int64)
    return worker[which]


@jit
def _rows(
    lam,
    logr,
    out,
    rel,
    width,
    ends,
    pstart,
    qstart,
    geometry,
    j0,
    j1,
    forward,
    wt,
    wt_back,
    sweeps,
    lam_max,
    reach,
    volume,
    st,
    store,
):
    """Rows ``j0 <= j < j1`` of lines of one direction (and its partner if ``sweeps`` is
    2), group by group of :data:`.lines3d.LANES` lines."""
    n_p = geometry[0]
    low = -geometry[3]
    groups = (n_p - low + LANES - 1) // LANES
    for j in range(j0, j1):
        for g in range(groups):
            i0 = low + g * LANES
            k0, k1, base = group_window_3d(i0, j, pstart, qstart, geometry)
            if k0 >= k1:
                continue
            for back in range(sweeps):
                # the partner (back == 1) walks the lines the other way
                rev = forward == (back == 1)
                w_line = wt_back if back == 1 else wt
                if ends[k1] - ends[k0] > reach:
                    _ranged_group(
                        lam,
                        logr,
                        rel,
                        width,
                        ends,
                        i0,
                        j,
                        pstart,
                        qstart,
                        geometry,
                        w_line,
                        out,
                        lam_max,
                        reach,
                        store,
                        volume,
                        rev,
                    )
                else:
                    _group(
                        lam,
                        logr,
                        rel,
                        width,
                        k0,
                        k1,
                        base,
                        w_line,
                        out,
                        lam_max,
                        st,
                        volume,
                        rev,
                    )


@jit
def _direction(
    lam,
    logr,
    out,
    nz,
    ny,
    nx,
    dirs,
    partner,
    weights,
    d,
    lam_max,
    scale,
    reach,
    volume,
    chunks,
    block,
):
    """Direction ``d`` (and its partner): every row of lines if ``block < 0``, else the
    rows of run ``block`` of :func:`.lines3d.row_blocks` for ``chunks`` workers."""
    q = partner[d]
    layout, forward, dr, rel, width, pstart, qstart, geometry, bounds = _plan(
        dirs[d], nz, ny, nx, chunks, out.shape[0]
    )
    if block >= bounds.size - 1:
        return
    j0, j1 = (bounds[0], bounds[-1]) if block < 0 else (bounds[block], bounds[block + 1])
    ends = np.empty(width.size + 1)
    ends[0] = 0.0
    for k in range(width.size):
        ends[k + 1] = ends[k] + width[k]
    st = np.empty((_ROWS, LANES))
    store = np.empty((width.size + 1 if reach < np.inf else 1, STORE_ROWS))
    _rows(
        lam[layout],
        logr[layout],
        out[layout],
        rel,
        width,
        ends,
        pstart,
        qstart,
        geometry,
        j0,
        j1,
        forward,
        weights[d] * scale * dr,
        weights[q] * scale * dr if q >= 0 else 0.0,
        2 if q >= 0 else 1,
        lam_max,
        reach,
        volume,
        st,
        store,
    )


@pjit
def sweep3d_lines(
    lam, logr, nz, ny, nx, dirs, partner, weights, lam_max, scale, out, chunks, volume, reach
):
    """Add ``Σ_d weights[d] scale I_d(x)`` (Algorithm 1) to ``out`` for every voxel.

    ``lam``, ``logr`` (clipped at ``lam_max``, cell units; ghost voxels
    ``lam_max`` and 0) and ``out`` are ``(12 or 3, layout_size_3d)``: the grid
    in the layouts of :mod:`.lines3d`. ``partner[d]``: the direction opposite
    to ``d`` (``-1``: none), swept with it. ``volume=False`` drops the volume
    element; ``reach`` is the range in cells (``inf``: unlimited;
    :mod:`.reach`). ``chunks`` workers share the directions by layout
    (:func:`_owners`) or, where that is uneven (few directions), the rows of
    lines of each direction, even runs of rows in parallel, then odd ones.
    """
    n = dirs.shape[0]
    owner = _owners(dirs, partner, chunks, out.shape[0])
    if owner.size > 0:
        for c in prange(chunks):
            for d in range(n):
                if owner[d] == c and not 0 <= partner[d] < d:
                    _direction(
                        lam,
                        logr,
                        out,
                        nz,
                        ny,
                        nx,
                        dirs,
                        partner,
                        weights,
                        d,
                        lam_max,
                        scale,
                        reach,
                        volume,
                        chunks,
                        -1,
                    )
        return
    for d in range(n):
        if 0 <= partner[d] < d:
            continue  # swept with its partner
        for phase in range(2):
            for c in prange(chunks):
                _direction(
                    lam,
                    logr,
                    out,
                    nz,
                    ny,
                    nx,
                    dirs,
                    partner,
                    weights,
                    d,
                    lam_max,
                    scale,
                    reach,
                    volume,
                    chunks,
                    2 * c + phase,
                )


@pjit
def sweep3d_lines_distorted(
    rate,
    nz,
    ny,
    nx,
    dirs,
    weights,
    scale,
    out,
    chunks,
    kern,
    wallv,
    params,
    work_cols,
    dimension,
    reach=np.inf,
):
    """Add ``Σ_d weights[d] scale I_d(x)`` (Algorithm 2) to ``out`` for every voxel.

    ``rate`` (cell units) and ``out`` are ``(12 or 3, layout_size_3d)`` (the
    layouts of :mod:`.lines3d`); the noise tables ``kern``, ``wallv``,
    ``params`` of :mod:`.distorted` with ``work_cols`` columns of scratch;
    ``dimension`` 3, or 1 for no volume element; ``reach`` the sensor's
    maximum range in cells (``inf``: unlimited), its no-return symbol as in
    :mod:`.distorted_range`. The lines of :func:`sweep3d_lines`, one direction
    and one line at a time.
    """
    limited = reach < np.inf
    room = nx + ny + nz + 4
    for d in range(dirs.shape[0]):
        layout, forward, dr, rel, width, pstart, qstart, geometry, bounds = _plan(
            dirs[d], nz, ny, nx, chunks, out.shape[0]
        )
        wt = weights[d] * scale * dr
        n_p = geometry[0]
        low = -geometry[3]
        rate_l = rate[layout]
        out_l = out[layout]
        blocks = bounds.size - 1
        half = (blocks + 1) // 2
        for phase in range(2 if blocks > 1 else 1):
            for c in prange(half):
                s = 2 * c + phase
                if s >= blocks:
                    continue
                st = np.zeros(STATE)
                work = np.zeros((WORK_ROWS, work_cols))
                cols = range_columns(work_cols, room, params, reach) if limited else 1
                rst = np.zeros((2, STATE))
                rwork = np.zeros((4, RANGE_ROWS, cols))
                line = np.zeros((3, room if limited else 1))
                idx = np.zeros(room if limited else 1, dtype=np.int64)
                wid = np.zeros(room if limited else 1)
                for j in range(bounds[s], bounds[s + 1]):
                    for i in range(low, n_p):
                        k0, k1, off = line_window_3d(i, j, pstart, qstart, geometry)
                        if k0 < k1 and limited:
                            _distorted_range_line(
                                rate_l,
                                rel,
                                width,
                                k0,
                                k1,
                                off,
                                wt,
                                out_l,
                                kern,
                                wallv,
                                params,
                                rst,
                                rwork,
                                reach,
                                dimension,
                                not forward,
                                idx,
                                wid,
                                line,
                            )
                        elif k0 < k1:
                            _distorted_line(
                                rate_l,
                                rel,
                                width,
                                k0,
                                k1,
                                off,
                                wt,
                                out_l,
                                kern,
                                wallv,
                                params,
                                st,
                                work,
                                dimension,
                                not forward,
                            )


@borrowing_jit
def _distorted_line(
    rate, rel, width, k0, k1, off, wt, out, kern, wallv, params, st, work, dimension, reverse
):
    """Algorithm 2 along walk entries ``[k0, k1)``: each voxel gets ``wt w MI``."""
    distorted_start(st, work, wallv, params)
    first, last, step = (k1 - 1, k0 - 1, -1) if reverse else (k0, k1, 1)
    for k in range(first, last, step):
        n = np.uint64(k)
        c = np.uint64(rel[n] + off)
        w = width[n]
        mi = distorted_step(st, work, kern, wallv, params, rate[c], w, dimension)
        out[c] += (wt * w) * mi


@borrowing_jit
def _distorted_range_line(
    rate,
    rel,
    width,
    k0,
    k1,
    off,
    wt,
    out,
    kern,
    wallv,
    params,
    st,
    work,
    reach,
    dimension,
    reverse,
    idx,
    wid,
    line,
):
    """:func:`_distorted_line` with a maximum range ``reach`` (cells): the walk
    entries gathered in walk order and run by :func:`.distorted_range_walk`."""
    first, last, step = (k1 - 1, k0 - 1, -1) if reverse else (k0, k1, 1)
    m = 0
    for k in range(first, last, step):
        n = np.uint64(k)
        idx[m] = rel[n] + off
        wid[m] = width[n]
        m += 1
    distorted_range_walk(rate, idx, wid, m, kern, wallv, params, st, work, reach, dimension, line)
    for b in range(m):
        out[np.uint64(idx[b])] += (wt * wid[b]) * line[2, m - 1 - b]


def opposite_directions_3d(dirs):
    """``partner[d]``: the index of the direction exactly opposite to ``dirs[d]``, or -1.

    Opposite directions share their lines (:mod:`.lines3d`). The Fibonacci
    directions of a full scan have no exact opposites; other sets may.
    """
    index = {tuple(float(c) for c in u): i for i, u in enumerate(dirs)}
    partner = np.full(len(dirs), -1, dtype=np.int64)
    for i, u in enumerate(dirs):
        j = index.get(tuple(-float(c) for c in u), -1)
        if j >= 0 and j != i:
            partner[i] = j
    return partner
