"""Algorithm 2 at every cell: the parallel line sweeps of :mod:`.sweep` with the
distorted line kernel of :mod:`.distorted` (issue 5).

Same geometry as Algorithm 1's sweeps (SPEC §3): in 2-D the lines of one
direction cross every cell exactly once and run in parallel, directions
closer to the y axis on the transposed arrays (3-D: :mod:`.sweep3`, shared
with Algorithm 1). Inputs are in cell units (rates ``λh``, the noise tables built
with ``unit = h``); ``out`` receives ``Σ_d weights[d] scale I_d(x)``.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._numba import pjit
from .distorted import (
    STATE,
    WORK_ROWS,
    distorted_trace_line_2d,
)
from .distorted_range import RANGE_ROWS, distorted_range_walk, range_columns
from .raycast import trace2d
from .sweep import LINE_OFFSET, line_layout_2d, y_major

__all__ = ["sweep2d_distorted"]


@pjit
def sweep2d_distorted(
    rate,
    rate_t,
    ny,
    nx,
    dirs,
    weights,
    scale,
    out,
    out_t,
    idx_scratch,
    w_scratch,
    kern,
    wallv,
    params,
    work_cols,
    dimension,
    reach=np.inf,
):
    """Add ``Σ_d weights[d] scale I_d(x)`` (Algorithm 2) to ``out`` / ``out_t`` (2-D).

    ``rate_t``/``out_t`` are the transposed (flat ``[x, y]``) arrays for
    y-major directions; ``idx_scratch``/``w_scratch`` are ``(chunks, nx +
    ny + 4)``; each chunk allocates its own kernel scratch of ``work_cols``
    columns. ``dimension`` 2, or 1 for no volume element. ``reach`` is the
    sensor's maximum range in cells (``max_range / h``; ``inf``, the default:
    unlimited), its no-return symbol as in :mod:`.distorted_range`.
    """
    chunks = idx_scratch.shape[0]
    limited = reach < np.inf
    room = nx + ny + 4
    for d in range(dirs.shape[0]):
        wt = weights[d] * scale
        transposed = y_major(dirs[d, 0], dirs[d, 1])
        off = LINE_OFFSET if abs(dirs[d, 0]) == abs(dirs[d, 1]) else 0.0
        if transposed:
            ux, uy, my, mx, off = dirs[d, 1], dirs[d, 0], nx, ny, -off
        else:
            ux, uy, my, mx = dirs[d, 0], dirs[d, 1], ny, nx
        count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, ux, uy, off)
        for c in prange(chunks):
            idx = idx_scratch[c]
            wid = w_scratch[c]
            r = rate_t if transposed else rate
            o = out_t if transposed else out
            if limited:
                rst = np.zeros((2, STATE))
                rwork = np.zeros((4, RANGE_ROWS, range_columns(work_cols, room, params, reach)))
                line = np.zeros((3, room))
                for k in range(c * count // chunks, (c + 1) * count // chunks):
                    s = s_first + k * spacing
                    x0 = cx - s * uy + far * ux
                    y0 = cy + s * ux + far * uy
                    m = trace2d(my, mx, x0, y0, -ux, -uy, np.inf, idx, wid)
                    distorted_range_walk(
                        r, idx, wid, m, kern, wallv, params, rst, rwork, reach, dimension, line
                    )
                    for i in range(m):
                        o[idx[i]] += wt * line[2, m - 1 - i]
            else:
                st = np.zeros(STATE)
                work = np.zeros((WORK_ROWS, work_cols))
                # contiguous blocks of lines per worker (no cache lines shared)
                for k in range(c * count // chunks, (c + 1) * count // chunks):
                    s = s_first + k * spacing
                    x0 = cx - s * uy + far * ux
                    y0 = cy + s * ux + far * uy
                    distorted_trace_line_2d(
                        r,
                        my,
                        mx,
                        ux,
                        uy,
                        x0,
                        y0,
                        wt,
                        o,
                        idx,
                        wid,
                        kern,
                        wallv,
                        params,
                        st,
                        work,
                        dimension,
                    )
