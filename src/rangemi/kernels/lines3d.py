"""The line family of a 3-D beam direction, and the one table its lines share.

For direction ``u`` let the *major* axis ``r`` be the axis of ``u``'s largest
component (ties: z, then x, then y) and ``p``, ``q`` the other two. The lines
of the direction are parallel to ``u`` and pass through the points of the
mid-plane ``r = N_r / 2`` whose ``p`` and ``q`` coordinates are half-integers
(the centres of the voxel faces there, cells have integer corners). So:

* **every voxel gets one value per direction, the width-weighted mean of its
  crossings, and the weights are a constant.** Line ``(a, b)`` is line
  ``(0, 0)`` translated by the integer vector ``(a, b, 0)``; the voxels of one
  layer ``R <= r < R + 1`` translated by all such vectors tile the layer, so
  the lengths of all lines inside any one voxel add up to the length of one
  line inside the layer, ``1 / |u_r|``. The mean is ``|u_r| Σ w MI``: no sums
  of widths per voxel, no division, no pass over the map. In each layer every
  voxel column holds the entry point of exactly one line, so no voxel is
  missed.
* **all lines are one walk.** Translating by an integer vector maps voxels onto
  voxels and voxel faces onto faces, so every line crosses the same widths
  through the same relative voxels: one exact walk of one base line through
  the slab ``0 <= r < N_r`` (:func:`line_table_3d`, at most ``3 N_r``
  entries) serves them all, and a line's part inside the grid is a
  contiguous window of it (:func:`line_window_3d`): each coordinate is
  monotone along the walk, so the window is found from the first entries at
  each ``p`` and ``q`` value.
* **neighbouring lines are SIMD lanes.** The grid is stored with ``p``
  fastest (then ``r``, then ``q``), so :data:`LANES` lines ``(i, j)``, ``i0 <=
  i < i0 + LANES`` find their voxels of any one walk entry side by side in
  memory and step together: one vector load per entry, the same width for
  all. Lanes outside the grid walk ghost voxels (:data:`PAD` on either side
  of every row, rate ``Λ``): a beam entering from one starts at the wall, as
  it should, and what is written there is never read
  (:func:`group_window_3d`).
* **every walk is monotone in memory.** Directions are swept in the frame of
  their major axis, mirrored so that the walk along ``-u`` (the order of the
  recursion) steps only forwards in ``p``, ``q`` and ``r`` or only backwards
  (:func:`frame_3d`); the grid is kept in each frame's layout
  (:func:`layout_index_3d`, :mod:`.layouts`). ``u`` and ``-u`` share a frame
  and their lines: one walks the table forwards, the other backwards.
* **lines run in parallel without sharing voxels.** In one layer a line
  occupies at most two consecutive ``q`` values (``|u_q| <= |u_r|``), so lines
  whose ``q`` offsets differ by three or more never meet: rows of lines are cut
  into blocks of at least two rows, even blocks run in parallel, then odd ones
  (:func:`row_blocks`).

The family is its own mirror image in every axis (half-integers and the
mid-plane are), so it does not depend on the frame's mirrorings.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import jit

__all__ = [
    "LANES",
    "LAYOUTS_3D",
    "MIRROR_BYTES",
    "PAD",
    "frame_3d",
    "group_window_3d",
    "layout_count_3d",
    "layout_index_3d",
    "layout_shape_3d",
    "layout_size_3d",
    "line_table_3d",
    "line_window_3d",
    "row_blocks",
    "storage_3d",
]

#: Neighbouring lines swept together (the SIMD lanes of :mod:`.sweep3`).
LANES = 16
#: Ghost voxels on either side of every row of a layout (room for a group's lanes).
PAD = LANES
#: Memory layouts of a 3-D grid: 4 mirrorings (``p``, ``q``) for each major axis.
LAYOUTS_3D = 12
#: Arrays in the twelve layouts are kept up to this many bytes together
#: (:func:`layout_count_3d`); beyond, three (one per major axis): a quarter of
#: the memory, 1.2-2x slower sweeps (walks stepping backwards in memory).
MIRROR_BYTES = 2**31

# slots of the geometry array of a table
_NP, _NQ, _NR, _PMAX, _QMAX, _ROW, _VP, _VQ = range(8)


def layout_count_3d(shape, arrays):
    """How many layouts ``arrays`` arrays of a grid of ``shape`` are kept in: 12
    (mirrored, :data:`MIRROR_BYTES`) or 3 (:func:`frame_3d`)."""
    need = LAYOUTS_3D * arrays * 8 * layout_size_3d(*shape)
    return LAYOUTS_3D if need <= MIRROR_BYTES else 3


@jit(inline="always")
def storage_3d(layout, layouts):
    """Row of layout ``layout`` in a ``(layouts, layout_size_3d)`` array."""
    return layout if layouts == LAYOUTS_3D else layout // 4


@jit(inline="always")
def frame_3d(ux, uy, uz, layouts):
    """The frame direction ``u`` is swept in: ``(layout, vp, vq, forward, dp, dq, dr)``.

    The major axis is ``m`` (0 = x, 1 = y, 2 = z); ``p`` and ``q`` are
    mirrored where ``fp``, ``fq``. In the frame the walk along ``-u`` is
    ``(dp, dq, dr)`` (all ``>= 0``, ``dr`` the largest) when ``forward``, its
    reverse otherwise. With ``layouts = 12`` the grid is stored mirrored:
    ``layout = 4 m + fp + 2 fq`` (:func:`layout_index_3d`) and ``vp = vq =
    0``; with 3, ``layout = 4 m`` and the walk steps backwards in memory along
    the axes ``vp = fp``, ``vq = fq``.
    """
    ax = abs(ux)
    ay = abs(uy)
    az = abs(uz)
    if az >= ax and az >= ay:
        m, up, uq, ur = 2, ux, uy, uz
    elif ax >= ay:
        m, up, uq, ur = 0, uy, uz, ux
    else:
        m, up, uq, ur = 1, ux, uz, uy
    # the walk is -u; a mirrored axis makes its component take the sign of the
    # r component
    fp = 1 if up * ur < 0.0 else 0
    fq = 1 if uq * ur < 0.0 else 0
    if layouts == LAYOUTS_3D:
        return 4 * m + fp + 2 * fq, 0, 0, ur < 0.0, abs(up), abs(uq), abs(ur)
    return 4 * m, fp, fq, ur < 0.0, abs(up), abs(uq), abs(ur)


@jit(inline="always")
def layout_shape_3d(layout, nz, ny, nx):
    """``(Np, Nq, Nr)``: the frame's extents for a grid of ``nz x ny x nx`` voxels."""
    m = layout // 4
    n_p = ny if m == 0 else nx
    n_q = ny if m == 2 else nz
    n_r = nz if m == 2 else (nx if m == 0 else ny)
    return n_p, n_q, n_r


@jit(inline="always")
def layout_size_3d(nz, ny, nx):
    """Length of the arrays of :func:`layout_index_3d` (the largest of the layouts)."""
    size = 0
    for m in range(3):
        n_p, n_q, n_r = layout_shape_3d(4 * m, nz, ny, nx)
        size = max(size, n_q * n_r * (n_p + 2 * PAD))
    return size


@jit(inline="always")
def layout_index_3d(layout, z, y, x, nz, ny, nx):
    """Flat index of voxel ``(z, y, x)`` in ``layout``: ``(q' Nr + r) (Np + 2 PAD) + p' +
    PAD`` with ``r`` the major axis, ``p``, ``q`` the others (x before y before z),
    primed where mirrored (``p' = Np - 1 - p``); the rest are ghost voxels."""
    m = layout // 4
    n_p, n_q, n_r = layout_shape_3d(layout, nz, ny, nx)
    p = y if m == 0 else x
    q = y if m == 2 else z
    r = z if m == 2 else (x if m == 0 else y)
    if layout & 1:
        p = n_p - 1 - p
    if layout & 2:
        q = n_q - 1 - q
    return (q * n_r + r) * (n_p + 2 * PAD) + p + PAD


@jit(inline="always")
def _entry_offset(nr, s):
    """``[0, 1)`` offset of the base line's entry into layer 0 along one minor axis
    (slope ``s``): the line through the half-integer at the mid-plane ``nr / 2``."""
    c = 0.5 - 0.5 * nr * s
    return c - math.floor(c)


@jit
def line_table_3d(n_p, n_q, n_r, dp, dq, dr, vp, vq):
    """The shared walk of the lines of a frame direction ``(dp, dq, dr)``.

    The base line enters layer 0 in voxel column ``(0, 0)`` and is walked along
    ``(dp, dq, dr)`` (all ``>= 0``, ``dr >= dp, dq``, unit length) to the far
    side of the slab ``0 <= r < n_r``; crossing parameters are computed afresh
    at every step, and crossings of zero length (a line through an edge) are
    left out. Line ``(i, j)`` crosses the voxels of the base line shifted by
    ``(i, j, 0)``; ``vp``, ``vq``: the frame's ``p``, ``q`` run backwards in
    memory (:func:`frame_3d`).

    Returns
    -------
    rel : int64 array
        ``(±Q n_r + R) (n_p + 2 PAD) ± P`` of each entry (``P, Q, R``: the
        base line's voxel, frame coordinates; minus where mirrored in memory;
        only windows are used).
    width : float64 array
        Length of the line inside each voxel (cell units).
    pstart, qstart : int64 arrays
        ``pstart[v]``: the first entry with ``P >= v`` (``v <= Pmax + 1``, the
        last = length); ``qstart`` likewise.
    geometry : int64 array
        ``(n_p, n_q, n_r, Pmax, Qmax, row, vp, vq)``: lines ``-Pmax <= i < n_p``
        and ``-Qmax <= j < n_q`` meet the grid; ``row = n_p + 2 PAD``.
    """
    sp = dp / dr
    sq = dq / dr
    p0 = _entry_offset(n_r, sp)
    q0 = _entry_offset(n_r, sq)
    inv = 1.0 / dr
    row = n_p + 2 * PAD
    room = n_r + int(math.ceil(n_r * sp)) + int(math.ceil(n_r * sq)) + 4
    rel = np.empty(room, dtype=np.int64)
    width = np.empty(room)
    pstart = np.empty(room + 1, dtype=np.int64)
    qstart = np.empty(room + 1, dtype=np.int64)
    pstart[0] = 0
    qstart[0] = 0
    big_p = 0
    big_q = 0
    big_r = 0
    last_p = 0
    last_q = 0
    t = 0.0
    n = 0
    while big_r < n_r:
        tp = (big_p + 1 - p0) / sp if sp > 0.0 else np.inf
        tq = (big_q + 1 - q0) / sq if sq > 0.0 else np.inf
        tr = float(big_r + 1)
        tn = min(tp, tq, tr)
        if tn > t:
            while last_p < big_p:
                last_p += 1
                pstart[last_p] = n
            while last_q < big_q:
                last_q += 1
                qstart[last_q] = n
            rel[n] = ((-big_q if vq else big_q) * n_r + big_r) * row + (-big_p if vp else big_p)
            width[n] = (tn - t) * inv
            n += 1
            t = tn
        if tp == tn:
            big_p += 1
        elif tq == tn:
            big_q += 1
        else:
            big_r += 1
    pstart[last_p + 1] = n
    qstart[last_q + 1] = n
    geometry = np.array((n_p, n_q, n_r, last_p, last_q, row, vp, vq), dtype=np.int64)
    return rel[:n], width[:n], pstart[: last_p + 2], qstart[: last_q + 2], geometry


@jit(inline="always")
def _axis_window(i, n, last, start):
    """Entries ``[k0, k1)`` of the walk whose coordinate ``V + i`` lies in ``[0, n)``."""
    lo = max(-i, 0)
    hi = min(n - 1 - i, last)
    if lo > hi:
        return 0, 0
    return start[lo], start[hi + 1]


@jit(inline="always")
def line_window_3d(i, j, pstart, qstart, geometry):
    """Walk entries ``[k0, k1)`` and the voxel offset of line ``(i, j)`` in the grid.

    The voxels of the line are ``rel[k] + offset`` for ``k0 <= k < k1``
    (``k1 <= k0``: the line misses the grid), in the frame's layout.
    """
    k0, k1 = _axis_window(i, geometry[_NP], geometry[_PMAX], pstart)
    if k0 >= k1:
        return 0, 0, 0
    m0, m1 = _axis_window(j, geometry[_NQ], geometry[_QMAX], qstart)
    p = geometry[_NP] - 1 - i if geometry[_VP] else i
    return max(k0, m0), min(k1, m1), _row_offset(j, geometry) + p + PAD


@jit(inline="always")
def _row_offset(j, geometry):
    """Memory offset of the rows of lines ``(., j)`` (their ``q = j`` slab)."""
    q = geometry[_NQ] - 1 - j if geometry[_VQ] else j
    return q * geometry[_NR] * geometry[_ROW]


@jit(inline="always")
def group_window_3d(i0, j, pstart, qstart, geometry):
    """Walk entries ``[k0, k1)`` where some line ``(i, j)``, ``i0 <= i < i0 + LANES``,
    is inside the grid, and the offset of the group: lane ``l`` (line ``i0 + l``, or
    ``i0 + LANES - 1 - l`` where ``p`` runs backwards in memory) is at ``rel[k] +
    offset + l`` (a ghost voxel outside its own window)."""
    k0, k1 = _axis_window(i0 + LANES - 1, geometry[_NP] + LANES - 1, geometry[_PMAX], pstart)
    if k0 >= k1:
        return 0, 0, 0
    m0, m1 = _axis_window(j, geometry[_NQ], geometry[_QMAX], qstart)
    p = geometry[_NP] - i0 - LANES if geometry[_VP] else i0
    return max(k0, m0), min(k1, m1), _row_offset(j, geometry) + p + PAD


@jit
def row_blocks(qstart, geometry, blocks):
    """Bounds of ``<= blocks`` runs of rows ``j`` (lines ``(i, j)`` for all ``i``) of
    about equal work, each of at least two rows, for the two parallel phases.

    Returns ``bounds`` (rows ``bounds[s] <= j < bounds[s + 1]``, ``j`` from
    ``-Qmax``); its length minus one is the number of runs, even unless there is
    one. A row's work is its part of the walk (``n_p`` times: every voxel of the
    slab at that ``q`` offset).
    """
    n_q = geometry[_NQ]
    last = geometry[_QMAX]
    rows = n_q + last
    blocks = min(blocks, rows // 2)
    if blocks >= 2:
        blocks -= blocks % 2
    else:
        blocks = 1
    cum = np.empty(rows + 1)
    cum[0] = 0.0
    for r in range(rows):
        k0, k1 = _axis_window(r - last, n_q, last, qstart)
        cum[r + 1] = cum[r] + max(k1 - k0, 0)
    bounds = np.empty(blocks + 1, dtype=np.int64)
    bounds[0] = 0
    r = 0
    for s in range(1, blocks):
        goal = cum[rows] * s / blocks
        while r < rows and cum[r] < goal:
            r += 1
        r = min(max(r, bounds[s - 1] + 2), rows - 2 * (blocks - s))
        bounds[s] = r
    bounds[blocks] = rows
    bounds -= last
    return bounds
