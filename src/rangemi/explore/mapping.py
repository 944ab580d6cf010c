"""Building the map from scans, and the exploration metrics.

The map is an :class:`~rangemi.OccupancyGrid`; an update returns a new grid
(grids are immutable). Cells the beams of a scan cross become free, the cell
a beam ends in becomes occupied, cells no beam reached keep what they had
(unknown cells their prior, see :meth:`World.unknown_grid
<rangemi.explore.world.World.unknown_grid>`).

* Exact ranges (``model=None``): crossed cells get ``λ = 0``, hit cells
  ``λ = ∞``, both become known. The world is binary, so a beam that runs
  any length through a cell proves the whole cell free, and an exact sensor
  never contradicts itself: known cells never change again.
* Noisy ranges (an :class:`InverseSensorModel`): the classic log-odds
  update. The cell's occupancy ``p = 1 - exp(-λ h)`` becomes
  ``logit(p) + k_free l_free + k_hit l_occ`` (``k`` the number of beams of
  the scan that crossed / ended in the cell), clamped to ``±clamp`` so that
  no cell becomes certain, and back to a rate. Every observed cell becomes
  known.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..grid import OccupancyGrid
from .kernels.scans import mark_beams
from .sensor import Scan

__all__ = ["InverseSensorModel", "coverage", "integrate_scan"]


@dataclass(frozen=True)
class InverseSensorModel:
    """Log-odds inverse sensor model for noisy ranges.

    Parameters
    ----------
    p_free : float in (0, 0.5)
        Occupancy probability a beam crossing a cell stands for.
    p_occupied : float in (0.5, 1)
        Occupancy probability a beam ending in a cell stands for.
    clamp : float
        Bound on the magnitude of a cell's log-odds (``> 0``).
    """

    p_free: float = 0.35
    p_occupied: float = 0.7
    clamp: float = 6.0

    def __post_init__(self):
        if not 0.0 < self.p_free < 0.5:
            raise ValueError(f"p_free must lie in (0, 0.5), got {self.p_free!r}")
        if not 0.5 < self.p_occupied < 1.0:
            raise ValueError(f"p_occupied must lie in (0.5, 1), got {self.p_occupied!r}")
        if not (math.isfinite(self.clamp) and self.clamp > 0):
            raise ValueError(f"clamp must be a finite log-odds > 0, got {self.clamp!r}")

    @property
    def l_free(self) -> float:
        """Log-odds a free crossing adds (negative)."""
        return math.log(self.p_free / (1.0 - self.p_free))

    @property
    def l_occupied(self) -> float:
        """Log-odds a hit adds (positive)."""
        return math.log(self.p_occupied / (1.0 - self.p_occupied))


def _check_geometry(grid: OccupancyGrid) -> None:
    if grid.ndim != 2:
        raise ValueError(f"exploration maps are 2-D, got a {grid.ndim}-D grid")
    if grid.yaw != 0.0:
        raise ValueError("exploration needs an unrotated map (origin yaw 0)")


def scan_counts(grid: OccupancyGrid, scan: Scan) -> tuple[np.ndarray, np.ndarray]:
    """Per cell ``[y, x]``: how many beams crossed it freely and how many ended in it."""
    _check_geometry(grid)
    ny, nx = grid.shape
    h = grid.resolution
    free = np.zeros(ny * nx, dtype=np.int32)
    hit = np.zeros(ny * nx, dtype=np.int32)
    x, y = scan.pose[0], scan.pose[1]
    ox, oy = grid.origin
    mark_beams(
        ny,
        nx,
        (x - ox) / h,
        (y - oy) / h,
        np.ascontiguousarray(scan.directions, dtype=np.float64),
        np.ascontiguousarray(scan.ranges, dtype=np.float64) / h,
        np.ascontiguousarray(scan.hits, dtype=np.bool_),
        free,
        hit,
    )
    return free.reshape(ny, nx), hit.reshape(ny, nx)


def integrate_scan(
    grid: OccupancyGrid, scan: Scan, model: InverseSensorModel | None = None
) -> OccupancyGrid:
    """The map after adding ``scan``.

    Parameters
    ----------
    grid : OccupancyGrid
        The current 2-D map (unrotated), same frame as the scan.
    scan : Scan
        A scan from :meth:`RangeSensor.scan <rangemi.explore.sensor.RangeSensor.scan>`.
    model : InverseSensorModel, optional
        ``None`` for exact ranges (cells become certainly free / occupied),
        else the log-odds model for noisy ranges.

    Returns
    -------
    OccupancyGrid
        A new grid; ``grid`` is unchanged.
    """
    free, hit = scan_counts(grid, scan)
    seen = (free > 0) | (hit > 0)
    rate = grid.rate.copy()
    known = grid.known | seen
    if model is None:
        rate[free > 0] = 0.0
        rate[hit > 0] = np.inf  # a hit cell is occupied in the world: it wins
        return grid.with_rate(rate, known=known)
    h = grid.resolution
    r = rate[seen] * h  # per-cell optical depth; p = 1 - exp(-r)
    with np.errstate(divide="ignore", over="ignore"):
        # logit(1 - e^-r) = ln(e^r - 1), computed stably at both ends
        logit = np.where(r > 30.0, r, np.log(np.expm1(r)))
    logit = logit + free[seen] * model.l_free + hit[seen] * model.l_occupied
    logit = np.clip(logit, -model.clamp, model.clamp)
    # back: e^r = 1 + e^logit  =>  r = log1p(exp(logit))
    rate[seen] = np.log1p(np.exp(logit)) / h
    return grid.with_rate(rate, known=known)


def coverage(grid: OccupancyGrid, target: np.ndarray) -> float:
    """Known fraction of the cells of ``target`` (the reachable free space).

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    target : ndarray of bool, shape like the map
        See :func:`rangemi.explore.world.reachable_free`.
    """
    if target.shape != grid.shape:
        raise ValueError(f"target has shape {target.shape}, the map {grid.shape}")
    total = int(np.count_nonzero(target))
    if total == 0:
        raise ValueError("target holds no cells; coverage of nothing is undefined")
    return int(np.count_nonzero(grid.known & target)) / total
