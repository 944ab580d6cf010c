"""Beams from cell centres: the traversal every per-cell baseline kernel uses."""

from __future__ import annotations

from ..._numba import jit
from ...kernels.raycast import trace2d, trace3d

__all__ = ["trace_from_cell_2d", "trace_from_cell_3d"]


@jit(inline="always")
def trace_from_cell_2d(ny, nx, c, dx, dy, reach, idx, w):
    """Cells of the beam ``(dx, dy)`` from the centre of flat cell ``c`` to the map
    edge or ``reach`` cells away (``inf``: unlimited), whichever comes first."""
    y = c // nx
    x = c - y * nx
    return trace2d(ny, nx, x + 0.5, y + 0.5, dx, dy, reach, idx, w)


@jit(inline="always")
def trace_from_cell_3d(nz, ny, nx, c, dx, dy, dz, reach, idx, w):
    """3-D twin of :func:`trace_from_cell_2d` (flat index ``(z*ny + y)*nx + x``)."""
    z = c // (ny * nx)
    y = (c // nx) % ny
    x = c % nx
    return trace3d(nz, ny, nx, x + 0.5, y + 0.5, z + 0.5, dx, dy, dz, reach, idx, w)
