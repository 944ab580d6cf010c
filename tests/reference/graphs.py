"""Shortest paths on an 8-connected grid by scipy's sparse-graph Dijkstra (reference)."""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra


def grid_graph(passable):
    """Sparse graph of passable cells: 4-steps cost 1, diagonals sqrt(2) without cutting corners."""
    ny, nx = passable.shape
    rows, cols, vals = [], [], []
    for y in range(ny):
        for x in range(nx):
            if not passable[y, x]:
                continue
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    yy, xx = y + dy, x + dx
                    if (dy, dx) == (0, 0) or not (0 <= yy < ny and 0 <= xx < nx):
                        continue
                    if not passable[yy, xx]:
                        continue
                    if dy and dx and not (passable[y, xx] and passable[yy, x]):
                        continue
                    rows.append(y * nx + x)
                    cols.append(yy * nx + xx)
                    vals.append(math.sqrt(2.0) if dy and dx else 1.0)
    n = ny * nx
    return coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()


def reference_distances(passable, source):
    """Path lengths (cells) from ``source = (iy, ix)``; inf where unreachable."""
    ny, nx = passable.shape
    if not passable[source]:
        return np.full((ny, nx), np.inf)
    d = dijkstra(grid_graph(passable), indices=source[0] * nx + source[1])
    return d.reshape(ny, nx)
