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
  known. A cell seen for the first time starts from the log-odds of its
  rate (the unknown prior), or from ``initial_log_odds`` when the model sets
  one (0: the classic occupancy-grid prior p = 1/2, for real sensors).

:class:`MapBuilder` applies the same updates in place, touching only the
cells a scan reaches: what long logs of real scans need (a big map, thousands
of scans), where :func:`integrate_scan` copies the whole grid every scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..grid import OccupancyGrid
from .kernels.scans import mark_beams
from .sensor import Scan

__all__ = ["InverseSensorModel", "MapBuilder", "coverage", "integrate_scan"]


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
    initial_log_odds : float, optional
        Log-odds an unknown cell starts from when a beam first reaches it
        (within ``±clamp``). ``None`` (the default): the log-odds of its
        rate, i.e. of the unknown prior. ``0.0`` is the classic p = 1/2.
    """

    p_free: float = 0.35
    p_occupied: float = 0.7
    clamp: float = 6.0
    initial_log_odds: float | None = None

    def __post_init__(self):
        if not 0.0 < self.p_free < 0.5:
            raise ValueError(f"p_free must lie in (0, 0.5), got {self.p_free!r}")
        if not 0.5 < self.p_occupied < 1.0:
            raise ValueError(f"p_occupied must lie in (0.5, 1), got {self.p_occupied!r}")
        if not (math.isfinite(self.clamp) and self.clamp > 0):
            raise ValueError(f"clamp must be a finite log-odds > 0, got {self.clamp!r}")
        start = self.initial_log_odds
        if start is not None and not (math.isfinite(start) and abs(start) <= self.clamp):
            raise ValueError(
                f"initial_log_odds must be None or a log-odds within ±clamp ({self.clamp:g}), "
                f"got {start!r}"
            )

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


def _trace(grid: OccupancyGrid, scan: Scan, free, hit, touched) -> int:
    """Run :func:`mark_beams` for ``scan`` on the flat counts of ``grid``'s shape."""
    ny, nx = grid.shape
    h = grid.resolution
    ox, oy = grid.origin
    return mark_beams(
        ny,
        nx,
        (scan.pose[0] - ox) / h,
        (scan.pose[1] - oy) / h,
        np.ascontiguousarray(scan.directions, dtype=np.float64),
        np.ascontiguousarray(scan.ranges, dtype=np.float64) / h,
        np.ascontiguousarray(scan.hits, dtype=np.bool_),
        free,
        hit,
        touched,
    )


def scan_counts(grid: OccupancyGrid, scan: Scan) -> tuple[np.ndarray, np.ndarray]:
    """Per cell ``[y, x]``: how many beams crossed it freely and how many ended in it."""
    _check_geometry(grid)
    free = np.zeros(grid.size, dtype=np.int32)
    hit = np.zeros(grid.size, dtype=np.int32)
    _trace(grid, scan, free, hit, np.empty(0, dtype=np.int64))
    return free.reshape(grid.shape), hit.reshape(grid.shape)


def updated_rates(rate, known, free, hit, resolution: float, model=None) -> np.ndarray:
    """The rates (per metre) of cells a scan reached, after the scan.

    Parameters
    ----------
    rate, known : ndarray
        The cells' rates and known flags before the scan (1-D, one per cell).
    free, hit : ndarray of int
        Beams of the scan that crossed each cell freely / ended in it (not
        both zero).
    resolution : float
        Cell side in metres.
    model : InverseSensorModel, optional
        ``None``: exact ranges (hit cells occupied, crossed cells free).
    """
    if model is None:
        return np.where(hit > 0, np.inf, 0.0)  # a hit cell is occupied in the world: it wins
    r = rate * resolution  # per-cell optical depth; p = 1 - exp(-r)
    with np.errstate(divide="ignore", over="ignore"):
        # logit(1 - e^-r) = ln(e^r - 1), computed stably at both ends
        logit = np.where(r > 30.0, r, np.log(np.expm1(r)))
    if model.initial_log_odds is not None:
        logit = np.where(known, logit, model.initial_log_odds)
    logit = logit + free * model.l_free + hit * model.l_occupied
    logit = np.clip(logit, -model.clamp, model.clamp)
    # back: e^r = 1 + e^logit  =>  r = log1p(exp(logit))
    return np.log1p(np.exp(logit)) / resolution


def integrate_scan(
    grid: OccupancyGrid, scan: Scan, model: InverseSensorModel | None = None
) -> OccupancyGrid:
    """The map after adding ``scan``.

    Parameters
    ----------
    grid : OccupancyGrid
        The current 2-D map (unrotated), same frame as the scan.
    scan : Scan
        A scan from :meth:`RangeSensor.scan <rangemi.explore.sensor.RangeSensor.scan>`
        or :meth:`Scan.from_ranges <rangemi.explore.sensor.Scan.from_ranges>`.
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
    rate[seen] = updated_rates(
        rate[seen], grid.known[seen], free[seen], hit[seen], grid.resolution, model
    )
    return grid.with_rate(rate, known=grid.known | seen)


class MapBuilder:
    """A map built scan by scan in place: :func:`integrate_scan`'s updates, per scan
    only on the cells the scan reaches.

    Parameters
    ----------
    grid : OccupancyGrid
        The starting map (2-D, unrotated; usually all unknown). Not changed.
    model : InverseSensorModel, optional
        As for :func:`integrate_scan`.

    Examples
    --------
    >>> import numpy as np, rangemi
    >>> from rangemi.explore.sensor import Scan
    >>> empty = rangemi.OccupancyGrid.from_occupancy(np.full((40, 40), np.nan), 0.1)
    >>> builder = MapBuilder(empty)
    >>> scan = Scan.from_ranges((2.0, 2.0, 0.0), np.linspace(-1.5, 1.5, 31), np.full(31, 1.0), 5.0)
    >>> builder.add(scan) > 0, builder.scans
    (True, 1)
    >>> bool(builder.grid.known.any())
    True
    """

    def __init__(self, grid: OccupancyGrid, model: InverseSensorModel | None = None):
        _check_geometry(grid)
        self._start = grid
        self._rate = grid.rate.ravel().copy()
        self._known = grid.known.ravel().copy()
        self._free = np.zeros(grid.size, dtype=np.int32)
        self._hit = np.zeros(grid.size, dtype=np.int32)
        self._touched = np.empty(0, dtype=np.int64)
        self.model = model
        self.scans = 0

    def add(self, scan: Scan) -> int:
        """Add ``scan`` (same frame as the map); returns how many cells it reached."""
        ny, nx = self._start.shape
        need = min(len(scan.ranges) * (nx + ny + 4), self._start.size)  # each cell once
        if self._touched.size < need:
            self._touched = np.empty(need, dtype=np.int64)
        n = _trace(self._start, scan, self._free, self._hit, self._touched)
        cells = self._touched[:n]
        self._rate[cells] = updated_rates(
            self._rate[cells],
            self._known[cells],
            self._free[cells],
            self._hit[cells],
            self._start.resolution,
            self.model,
        )
        self._known[cells] = True
        self._free[cells] = 0
        self._hit[cells] = 0
        self.scans += 1
        return int(n)

    @property
    def grid(self) -> OccupancyGrid:
        """The map so far (a new, immutable grid)."""
        shape = self._start.shape
        return self._start.with_rate(self._rate.reshape(shape), self._known.reshape(shape))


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
