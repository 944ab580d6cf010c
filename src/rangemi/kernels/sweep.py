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

3-D: lines on a square lattice of spacing :data:`LATTICE_3D` < 1/√2 across
``u`` (so every voxel's inscribed ball, hence the voxel, is crossed); each
voxel receives the width-weighted mean of the values of its crossings, one
value per direction. Directions are shared out between threads, each with
its own accumulators, summed at the end.

Inputs are cell-unit arrays (see :mod:`.recursion`); outputs are added into
``out`` (flat, C order) already multiplied by ``weights[d] * scale``.
"""

from __future__ import annotations

import math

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
from .raycast import trace3d
from .recursion import step1, step2, step2_pair, step2_weighted, step3, wall1, wall2, wall3

__all__ = [
    "LATTICE_3D",
    "LINE_OFFSET",
    "line_layout_2d",
    "opposite_directions",
    "sweep1d",
    "sweep2d",
    "sweep2d_weighted",
    "sweep3d",
    "y_major",
]

#: Lattice spacing (cells) of the 3-D lines across a direction.
LATTICE_3D = 0.7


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


@jit(inline="always")
def _start_at_wall(state, lam_max, volume):
    """Set a line's recursion ``state`` to that of a beam aimed into the wall."""
    state[0], state[1], state[2] = wall2(lam_max)
    if not volume:
        state[0] = wall1(lam_max)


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
        a0 = state[0]
        a1 = state[1]
        b1 = state[2]
        for i in range(first, last, step):
            n = np.uint64(i)  # unsigned indices: no negative-index wrap-around code
            c = np.uint64(rel[n] + off)
            a0, a1, b1 = step2(a0, a1, b1, lam[c], width[n], logr[c])
            out[c] += a1 * wt
        state[0] = a0
        state[1] = a1
        state[2] = b1
    else:
        a0 = state[0]
        for i in range(first, last, step):
            n = np.uint64(i)
            c = np.uint64(rel[n] + off)
            a0 = step1(a0, lam[c], width[n], logr[c])
            out[c] += a0 * wt
        state[0] = a0


@pjit
def sweep2d(lam, logr, ny, nx, dirs, partner, weights, lam_max, scale, out, chunks, volume):
    """Add ``Σ_d weights[d] scale I_d(x)`` to ``out`` for every cell (2-D).

    ``lam``, ``logr`` and ``out`` are ``(4, ny * nx)``: the grid in the four
    memory layouts of :func:`.lines.direction_frame`; the caller adds the
    layouts of ``out`` back together. Lines of a direction are shared among
    ``chunks`` parallel workers; all of them read one table of the direction
    (:func:`.lines.line_table`) and run band by band. ``partner[d]`` is the
    index of the direction opposite to ``d`` (``-1`` if none, or at 45°
    where the tie-breaking offset makes the lines differ): the pair shares
    one table and each line is walked both ways at once (see
    :func:`opposite_directions`).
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
        out_l = out[layout]
        if q >= 0:
            # each line for u, then (its cells in cache) backwards for -u
            wt_back = weights[q] * scale
            for c in prange(chunks):
                state = np.empty(3)
                for k in range(c * count // chunks, (c + 1) * count // chunks):
                    i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
                    if i0 < i1:
                        _start_at_wall(state, lam_max, volume)
                        _sweep_segment(
                            lam_l, logr_l, rel, width, i0, i1, o, wt, out_l, state, volume, False
                        )
                        _start_at_wall(state, lam_max, volume)
                        _sweep_segment(
                            lam_l,
                            logr_l,
                            rel,
                            width,
                            i0,
                            i1,
                            o,
                            wt_back,
                            out_l,
                            state,
                            volume,
                            True,
                        )
            continue
        for c in prange(chunks):
            # a contiguous block of lines per worker: neighbouring lines write
            # neighbouring cells, so interleaving them would share cache lines
            k0 = c * count // chunks
            k1 = (c + 1) * count // chunks
            state = np.empty((k1 - k0, 3))
            for k in range(k1 - k0):
                _start_at_wall(state[k], lam_max, volume)
            for b in range(bands):
                for k in range(k0, k1):
                    j0, j1, o = _segment(k, b, my, mx, cols, rows, geometry)
                    if j0 < j1:
                        _sweep_segment(
                            lam_l,
                            logr_l,
                            rel,
                            width,
                            j0,
                            j1,
                            o,
                            wt,
                            out_l,
                            state[k - k0],
                            volume,
                            False,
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


@jit
def _sweep_segment_pair(
    lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse
):
    """:func:`_sweep_segment` carrying two states weighted by ``q_lo`` and ``q_hi``
    (``st`` = ``(lo0, lo1, hi0, hi1, b1)``)."""
    first, last, step = (i1 - 1, i0 - 1, -1) if reverse else (i0, i1, 1)
    lo0 = st[0]
    lo1 = st[1]
    hi0 = st[2]
    hi1 = st[3]
    b1 = st[4]
    for i in range(first, last, step):
        n = np.uint64(i)
        c = np.uint64(rel[n] + off)
        lo0, lo1, hi0, hi1, b1 = step2_pair(
            lo0, lo1, hi0, hi1, b1, lam[c], width[n], logr[c], q_lo[c], q_hi[c]
        )
        out_lo[c] += lo1 * wt
        out_hi[c] += hi1 * wt
    st[0] = lo0
    st[1] = lo1
    st[2] = hi0
    st[3] = hi1
    st[4] = b1


@jit
def _sweep_segment_one(lam, logr, q, rel, width, i0, i1, off, wt, out, st, reverse):
    """:func:`_sweep_segment` with one state weighted by ``q`` (``st`` = ``(a0, a1, -,
    -, b1)``)."""
    first, last, step = (i1 - 1, i0 - 1, -1) if reverse else (i0, i1, 1)
    a0 = st[0]
    a1 = st[1]
    b1 = st[4]
    for i in range(first, last, step):
        n = np.uint64(i)
        c = np.uint64(rel[n] + off)
        a0, a1, b1 = step2_weighted(a0, a1, b1, lam[c], width[n], logr[c], q[c])
        out[c] += a1 * wt
    st[0] = a0
    st[1] = a1
    st[4] = b1


@jit(inline="always")
def _sweep_segment_weighted(
    lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse, pair
):
    """Two weighted states (``pair``) or one (``q_lo`` into ``out_lo``)."""
    if pair:
        _sweep_segment_pair(
            lam, logr, q_lo, q_hi, rel, width, i0, i1, off, wt, out_lo, out_hi, st, reverse
        )
    else:
        _sweep_segment_one(lam, logr, q_lo, rel, width, i0, i1, off, wt, out_lo, st, reverse)


@jit(inline="always")
def _start_pair_at_wall(st, lam_max):
    """Set both states of a weighted line to that of a beam aimed into the wall."""
    st[0], st[1], st[4] = wall2(lam_max)
    st[2] = st[0]
    st[3] = st[1]


@pjit
def sweep2d_weighted(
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
    pair,
):
    """:func:`sweep2d` for conditional bounds: two surfaces in one pass, the cells'
    information terms weighted by ``q_lo`` (lower bound) and ``q_hi`` (upper),
    or with ``pair=False`` one surface weighted by ``q_lo`` (``q_hi``/``out_hi``
    unused); all arrays in the four layouts. Opposite directions (``partner``)
    walk each line both ways, as in :func:`sweep2d`."""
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
        if q >= 0:
            wt_back = weights[q] * scale
            for c in prange(chunks):
                st = np.empty(5)
                for k in range(c * count // chunks, (c + 1) * count // chunks):
                    i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
                    if i0 < i1:
                        for back in (False, True):
                            _start_pair_at_wall(st, lam_max)
                            _sweep_segment_weighted(
                                lam_l,
                                logr_l,
                                q_lo_l,
                                q_hi_l,
                                rel,
                                width,
                                i0,
                                i1,
                                o,
                                wt_back if back else wt,
                                out_lo_l,
                                out_hi_l,
                                st,
                                back,
                                pair,
                            )
            continue
        for c in prange(chunks):
            k0 = c * count // chunks
            k1 = (c + 1) * count // chunks
            state = np.empty((k1 - k0, 5))
            for k in range(k1 - k0):
                _start_pair_at_wall(state[k], lam_max)
            for b in range(bands):
                for k in range(k0, k1):
                    j0, j1, o = _segment(k, b, my, mx, cols, rows, geometry)
                    if j0 < j1:
                        _sweep_segment_weighted(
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
                            pair,
                        )


@jit
def _perpendicular_basis(u):
    """Two unit vectors orthogonal to ``u`` and to each other."""
    ax = np.abs(u)
    if ax[0] <= ax[1] and ax[0] <= ax[2]:
        t = np.array((1.0, 0.0, 0.0))
    elif ax[1] <= ax[2]:
        t = np.array((0.0, 1.0, 0.0))
    else:
        t = np.array((0.0, 0.0, 1.0))
    e1 = np.cross(u, t)
    e1 /= math.sqrt((e1 * e1).sum())
    e2 = np.cross(u, e1)
    return e1, e2


@jit(inline="always")
def lattice_3d(nz, ny, nx):
    """``(centre, far, steps)`` of the 3-D line lattice: lines start ``far`` beyond
    the centre along the direction, ``|ia|, |ib| <= steps`` lattice steps across."""
    centre = np.array((0.5 * nx, 0.5 * ny, 0.5 * nz))
    far = float(nx + ny + nz + 3)
    half = 0.5 * math.sqrt(float(nx * nx + ny * ny + nz * nz))
    return centre, far, int(half / LATTICE_3D) + 1


@jit(inline="always")
def lattice_start(centre, far, u, e1, e2, ia, ib):
    """Where lattice line ``(ia, ib)`` of direction ``u`` starts (traced along ``-u``):
    ``(x, y, z)`` as scalars (array arithmetic would allocate per line)."""
    a = (ia + LINE_OFFSET) * LATTICE_3D
    b = (ib + 2.0 * LINE_OFFSET) * LATTICE_3D
    return (
        centre[0] + a * e1[0] + b * e2[0] + far * u[0],
        centre[1] + a * e1[1] + b * e2[1] + far * u[1],
        centre[2] + a * e1[2] + b * e2[2] + far * u[2],
    )


@jit(inline="always")
def lattice_scratch(nz, ny, nx):
    """A worker's ``(num, den, idx, wid)``: width-weighted sums and widths per voxel
    (zeroed) and the traversal buffers of one line."""
    size = nz * ny * nx
    room = nx + ny + nz + 4
    return np.zeros(size), np.zeros(size), np.empty(room, dtype=np.int64), np.empty(room)


@jit(inline="always")
def add_chunks(acc, out):
    """``out += Σ_c acc[c]``: the workers' private accumulators, summed in order."""
    for c in range(acc.shape[0]):
        for j in range(out.size):
            out[j] += acc[c, j]


@jit(inline="always")
def fold_direction(acc, num, den, wt):
    """``acc += wt * num / den`` where voxels were crossed, then clear ``num``/``den``:
    each voxel gets the width-weighted mean of its crossings for one direction."""
    for j in range(num.size):
        if den[j] > 0.0:
            acc[j] += wt * num[j] / den[j]
        num[j] = 0.0
        den[j] = 0.0


@pjit
def sweep3d(lam, logr, nz, ny, nx, dirs, weights, lam_max, scale, chunks, out, volume):
    """Add ``Σ_d weights[d] scale I_d(x)`` to ``out`` for every voxel (3-D).

    Directions are shared among ``chunks`` workers with private accumulators.
    """
    acc = np.zeros((chunks, nz * ny * nx))
    for c in prange(chunks):
        num, den, idx, wid = lattice_scratch(nz, ny, nx)
        centre, far, steps = lattice_3d(nz, ny, nx)
        for d in range(c, dirs.shape[0], chunks):
            u = dirs[d].copy()
            e1, e2 = _perpendicular_basis(u)
            for ia in range(-steps, steps + 1):
                for ib in range(-steps, steps + 1):
                    px, py, pz = lattice_start(centre, far, u, e1, e2, ia, ib)
                    m = trace3d(nz, ny, nx, px, py, pz, -u[0], -u[1], -u[2], np.inf, idx, wid)
                    if volume:
                        a0, a1, a2, b1, b2 = wall3(lam_max)
                        for i in range(m):
                            j = idx[i]
                            w = wid[i]
                            a0, a1, a2, b1, b2 = step3(a0, a1, a2, b1, b2, lam[j], w, logr[j])
                            num[j] += w * a2
                            den[j] += w
                    else:
                        a0 = wall1(lam_max)
                        for i in range(m):
                            j = idx[i]
                            w = wid[i]
                            a0 = step1(a0, lam[j], w, logr[j])
                            num[j] += w * a0
                            den[j] += w
            fold_direction(acc[c], num, den, weights[d] * scale)
    add_chunks(acc, out)
