"""Where the robot may go and how far it is: geodesic distances on the known map.

The robot is a disc of radius ``radius`` metres. It may stand on a cell when
the cell is known free and its centre is at least ``radius + h/2`` from the
centre of every occupied **or unknown** cell (inflation,
:func:`~rangemi.explore.world.traversable_mask`): it never plans through
unknown space. It moves between the centres of 8-neighbouring cells without
cutting corners. Distances are metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import whole_steps
from ..grid import OccupancyGrid
from .kernels.paths import grid_dijkstra
from .world import traversable_mask

__all__ = [
    "DistanceField",
    "free_space",
    "geodesic",
    "polyline_prefix",
    "resample_path",
    "traversable",
]


def free_space(grid: OccupancyGrid, threshold: float = 0.5) -> np.ndarray:
    """Known cells whose occupancy probability is below ``threshold``."""
    return grid.known & (grid.occupancy < threshold)


def traversable(grid: OccupancyGrid, radius: float, threshold: float = 0.5) -> np.ndarray:
    """Cells the robot's centre may occupy: known free, clear of occupied and unknown.

    Parameters
    ----------
    grid : OccupancyGrid
        The robot's map (2-D).
    radius : float
        Robot radius in metres.
    threshold : float
        Occupancy probability below which a known cell counts as free.
    """
    return traversable_mask(~free_space(grid, threshold), grid.resolution, radius)


@dataclass(frozen=True)
class DistanceField:
    """Shortest-path lengths from one cell over passable cells.

    Attributes
    ----------
    distance : ndarray, shape [y, x]
        Metres, ``inf`` where unreachable.
    parent : ndarray of int64, shape [y, x]
        Flat index of the previous cell on a shortest path (-1: source or
        unreachable).
    source : (int, int)
        The source cell ``(iy, ix)``.
    """

    distance: np.ndarray
    parent: np.ndarray
    source: tuple[int, int]

    @property
    def reachable(self) -> np.ndarray:
        """True where a path exists."""
        return np.isfinite(self.distance)

    def path(self, iy: int, ix: int) -> np.ndarray:
        """Cells ``(iy, ix)`` of a shortest path from the source to ``[iy, ix]``.

        Returns
        -------
        ndarray of int64, shape (n, 2)
            From the source to the goal, both included.

        Raises
        ------
        ValueError
            If the goal is unreachable.
        """
        ny, nx = self.distance.shape
        if not (0 <= iy < ny and 0 <= ix < nx) or not math.isfinite(self.distance[iy, ix]):
            raise ValueError(f"cell ({iy}, {ix}) is not reachable from {self.source}")
        flat = self.parent.ravel()
        cells = [iy * nx + ix]
        while flat[cells[-1]] >= 0:
            cells.append(int(flat[cells[-1]]))
            if len(cells) > ny * nx:  # a cycle would be a bug in the kernel
                raise RuntimeError("shortest-path tree has a cycle")
        out = np.array(cells[::-1], dtype=np.int64)
        return np.stack([out // nx, out % nx], axis=1)


def geodesic(passable: np.ndarray, source, resolution: float) -> DistanceField:
    """Geodesic distances (metres) from cell ``source = (iy, ix)`` over ``passable``.

    8-connected, diagonal steps ``sqrt(2) h``, no corner cutting (see
    :mod:`rangemi.explore.path_kernels`). A source that is not passable
    reaches nothing.
    """
    passable = np.ascontiguousarray(passable, dtype=np.bool_)
    if passable.ndim != 2:
        raise ValueError(f"passable must be a 2-D mask [y, x], got shape {passable.shape}")
    iy, ix = (int(v) for v in source)
    ny, nx = passable.shape
    if not (0 <= iy < ny and 0 <= ix < nx):
        raise ValueError(f"source cell ({iy}, {ix}) lies outside the {ny} x {nx} grid")
    dist = np.empty((ny, nx))
    parent = np.empty((ny, nx), dtype=np.int64)
    grid_dijkstra(passable, iy, ix, dist, parent)
    dist *= resolution
    return DistanceField(dist, parent, (iy, ix))


def resample_path(points: np.ndarray, spacing: float):
    """Poses every ``spacing`` metres of arc length along a polyline, ending at its last point.

    The robot follows the polyline itself (through its vertices), so the
    distance it travels between two poses is the arc length between them,
    not the chord.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        World positions ``(x, y)``, the robot's current position first.
    spacing : float
        Metres of arc between consecutive poses (the last step may be shorter).

    Returns
    -------
    positions : ndarray, shape (m, 2)
        Positions after the first point (the last is the goal); empty if the
        polyline has no length.
    headings : ndarray, shape (m,)
        Direction of travel (radians) at each position.
    arc : ndarray, shape (m,)
        Arc length (metres) from the first point to each position.
    """
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a length > 0 in metres, got {spacing!r}")
    pts = np.asarray(points, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    keep = length > 0
    seg, length, starts = seg[keep], length[keep], pts[:-1][keep]
    if length.size == 0:
        return np.empty((0, 2)), np.empty(0), np.empty(0)
    cum = np.concatenate([[0.0], np.cumsum(length)])
    total = cum[-1]
    n = max(1, whole_steps(total, spacing))
    s = np.minimum(np.arange(1, n + 1) * spacing, total)
    s[-1] = total
    k = np.clip(np.searchsorted(cum, s, side="left") - 1, 0, length.size - 1)
    frac = (s - cum[k]) / length[k]
    positions = starts[k] + frac[:, None] * seg[k]
    positions[-1] = pts[-1]
    headings = np.arctan2(seg[k, 1], seg[k, 0])
    return positions, headings, s


def polyline_prefix(points: np.ndarray, arc: float) -> np.ndarray:
    """The vertices of a polyline up to arc length ``arc`` (metres), that point included."""
    pts = np.asarray(points, dtype=np.float64)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    k = int(np.searchsorted(cum, arc, side="right"))
    if k >= len(pts):
        return pts.copy()
    frac = (arc - cum[k - 1]) / seg[k - 1] if seg[k - 1] > 0 else 0.0
    return np.vstack([pts[:k], pts[k - 1] + frac * (pts[k] - pts[k - 1])])
