"""numba kernel: single-source shortest paths on an 8-connected grid.

Dijkstra's algorithm with an indexed binary heap (decrease-key), so memory
stays one heap slot per cell. Steps to the 4 neighbours cost 1, diagonal
steps ``sqrt(2)`` (cell units); a diagonal step is allowed only when both
cells it passes between are passable too (no cutting corners), so a path of
passable cells never crosses a blocked cell.
"""

from __future__ import annotations

import math

import numpy as np

from ..._numba import jit

__all__ = ["grid_dijkstra"]

_SQRT2 = math.sqrt(2.0)


@jit
def _sift_up(heap, pos, key, i):
    c = heap[i]
    k = key[c]
    while i > 0:
        p = (i - 1) >> 1
        if key[heap[p]] <= k:
            break
        heap[i] = heap[p]
        pos[heap[i]] = i
        i = p
    heap[i] = c
    pos[c] = i


@jit
def _sift_down(heap, pos, key, n, i):
    c = heap[i]
    k = key[c]
    while True:
        child = 2 * i + 1
        if child >= n:
            break
        if child + 1 < n and key[heap[child + 1]] < key[heap[child]]:
            child += 1
        if key[heap[child]] >= k:
            break
        heap[i] = heap[child]
        pos[heap[i]] = i
        i = child
    heap[i] = c
    pos[c] = i


@jit
def grid_dijkstra(passable, start_y, start_x, dist, parent):
    """Shortest path lengths (cell units) from ``[start_y, start_x]``.

    Parameters
    ----------
    passable : 2-D bool array [y, x]
    start_y, start_x : int
        Source cell (must be passable, else nothing is reached).
    dist : 2-D float array [y, x], output
        Path length to every cell, ``inf`` where unreachable.
    parent : 2-D int64 array [y, x], output
        Flat index ``y * nx + x`` of the previous cell on a shortest path,
        -1 for the source and for unreachable cells.
    """
    ny, nx = passable.shape
    key = dist.ravel()
    par = parent.ravel()
    free = passable.ravel()
    key[:] = np.inf
    par[:] = -1
    if not passable[start_y, start_x]:
        return
    heap = np.empty(ny * nx, dtype=np.int64)
    pos = np.full(ny * nx, -1, dtype=np.int64)  # -1 never queued, -2 settled
    s = start_y * nx + start_x
    key[s] = 0.0
    heap[0] = s
    pos[s] = 0
    n = 1
    dys = (-1, -1, -1, 0, 0, 1, 1, 1)
    dxs = (-1, 0, 1, -1, 1, -1, 0, 1)
    while n > 0:
        c = heap[0]
        pos[c] = -2
        n -= 1
        if n > 0:
            heap[0] = heap[n]
            pos[heap[0]] = 0
            _sift_down(heap, pos, key, n, 0)
        d = key[c]
        y = c // nx
        x = c - y * nx
        for k in range(8):
            yy = y + dys[k]
            xx = x + dxs[k]
            if yy < 0 or yy >= ny or xx < 0 or xx >= nx:
                continue
            cc = yy * nx + xx
            if not free[cc] or pos[cc] == -2:
                continue
            if dys[k] != 0 and dxs[k] != 0:
                if not (free[y * nx + xx] and free[yy * nx + x]):
                    continue
                nd = d + _SQRT2
            else:
                nd = d + 1.0
            if nd < key[cc]:
                key[cc] = nd
                par[cc] = c
                if pos[cc] == -1:
                    heap[n] = cc
                    pos[cc] = n
                    n += 1
                _sift_up(heap, pos, key, pos[cc])
