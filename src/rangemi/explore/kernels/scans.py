"""numba kernels of the simulated range sensor and of the scan-to-map update.

Arrays and scalars only, everything in **cell units** (one cell = 1) with
continuous cell coordinates ``(x, y)``: cell ``[iy, ix]`` spans
``[ix, ix + 1) x [iy, iy + 1)``. Flat indices are ``iy * nx + ix``.

Both kernels walk each beam with :func:`rangemi.kernels.raycast.trace2d`
and accumulate the distance travelled the same way (``s += w``, in the same
order), so the mapper finds exactly the cell the sensor stopped at.

A beam stops at the first occupied cell it runs through for more than
``ENDPOINT_SLACK`` cells. Cells it only touches at a corner (widths of
order 1e-14 from rounding) are ignored by both kernels, so a beam through
the exact corner point between two diagonal wall cells passes; whatever it
then maps is still free in the world, and the planner's paths never cut
such corners.
"""

from __future__ import annotations

import numpy as np

from ..._numba import jit
from ...kernels.raycast import trace2d

__all__ = ["cast_beams", "mark_beams"]

#: Widths at most this (cells) are corner touches, not crossings; it is also
#: the slack when comparing a travelled length with a range read back from
#: metres (ranges round-trip through ``* h`` and ``/ h``).
ENDPOINT_SLACK = 1e-9


@jit
def cast_beams(occupied, x0, y0, dirs, max_length, ranges, hits):
    """Ranges of beams from ``(x0, y0)`` along ``dirs`` in the grid ``occupied``.

    Parameters
    ----------
    occupied : 2-D bool array [y, x]
        Ground truth; outside the array counts as occupied.
    x0, y0 : float
        Sensor position, cell units.
    dirs : (B, 2) float array
        Unit directions ``(dx, dy)``.
    max_length : float
        Maximum range, cell units.
    ranges : (B,) float array, output
        Distance to the first occupied cell (or the map edge), else ``max_length``.
    hits : (B,) bool array, output
        True where the beam hit something (a cell or the edge) within range.
    """
    ny, nx = occupied.shape
    flat = occupied.ravel()
    cap = nx + ny + 4
    idx = np.empty(cap, dtype=np.int64)
    w = np.empty(cap, dtype=np.float64)
    for b in range(dirs.shape[0]):
        n = trace2d(ny, nx, x0, y0, dirs[b, 0], dirs[b, 1], max_length, idx, w)
        s = 0.0
        hit = False
        for i in range(n):
            if flat[idx[i]] and w[i] > ENDPOINT_SLACK:
                hit = True
                break
            s += w[i]
        if not hit and s < max_length - ENDPOINT_SLACK * max(1.0, max_length):
            hit = True  # left the map: the outside is occupied
        ranges[b] = s if hit else max_length
        hits[b] = hit


@jit
def mark_beams(ny, nx, x0, y0, dirs, ranges, hits, free_count, hit_count, touched):
    """Count, per cell, the beams that crossed it freely and that ended in it.

    ``free_count`` and ``hit_count`` (flat int arrays of ``ny * nx``) are
    incremented. A cell is crossed freely when the beam runs more than
    ``ENDPOINT_SLACK`` through it before its endpoint; the endpoint cell of
    a beam that hit is the first such cell reaching past the range.

    ``touched`` (flat int64) receives, in order, the flat index of every cell
    whose two counts were both zero before this call (the cells the scan
    reached, each once) when it is large enough for them all (``ny * nx`` or
    ``len(dirs) * (nx + ny + 4)``, whichever is less, always is); pass an
    empty array not to list them.
    Returns how many cells were listed (0 when ``touched`` is empty).
    """
    cap = nx + ny + 4
    idx = np.empty(cap, dtype=np.int64)
    w = np.empty(cap, dtype=np.float64)
    listing = touched.size > 0
    listed = 0
    for b in range(dirs.shape[0]):
        r = ranges[b]
        hit = hits[b]
        length = r + 2.0 if hit else r
        n = trace2d(ny, nx, x0, y0, dirs[b, 0], dirs[b, 1], length, idx, w)
        s = 0.0
        for i in range(n):
            wi = w[i]
            if wi > ENDPOINT_SLACK:
                cell = idx[i]
                if listing and free_count[cell] == 0 and hit_count[cell] == 0:
                    touched[listed] = cell
                    listed += 1
                if hit and s + wi > r + ENDPOINT_SLACK:
                    hit_count[cell] += 1
                    break
                free_count[cell] += 1
            s += wi
    return listed
