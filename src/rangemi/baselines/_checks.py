"""Input checks shared by the baseline APIs: clear errors, never silent fixes."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._validation import as_float_array, check_positive, check_unit_interval
from ..grid import OccupancyGrid

__all__ = [
    "beam_edges",
    "beam_inputs",
    "beam_occupancy",
    "check_count",
    "check_delta",
    "check_grid",
    "check_sigma",
    "truncation",
]


def beam_occupancy(occupancy) -> np.ndarray:
    """Per-cell occupancy probabilities of one beam: 1-D, non-empty, in [0, 1]."""
    o = as_float_array(occupancy, "occupancy")
    if o.ndim != 1 or o.size == 0:
        raise ValueError(
            "occupancy must be a non-empty 1-D array (the cells along the beam, from the "
            f"sensor outward), got shape {o.shape}"
        )
    check_unit_interval(o, "occupancy")
    return o


def beam_edges(cells: int, cell_size, widths) -> np.ndarray:
    """Cell edges along the beam in metres (``cells + 1`` values from 0).

    ``widths`` (metres per cell) override ``cell_size`` when given.
    """
    if widths is None:
        return np.arange(cells + 1, dtype=np.float64) * check_positive(cell_size, "cell_size")
    w = as_float_array(widths, "widths")
    if w.shape != (cells,):
        raise ValueError(f"widths must hold one length per cell ({cells}), got shape {w.shape}")
    if (w <= 0).any():
        raise ValueError(
            f"widths must be > 0 metres, got a minimum of {w.min():g}; drop cells the beam "
            "does not cross"
        )
    return np.concatenate(([0.0], np.cumsum(w)))


def beam_inputs(occupancy, sigma, cell_size, widths, *, allow_zero: bool):
    """The checked ``(occupancy, sigma, edges)`` of a per-beam function."""
    o = beam_occupancy(occupancy)
    return o, check_sigma(sigma, allow_zero=allow_zero), beam_edges(o.size, cell_size, widths)


def check_sigma(sigma, *, allow_zero: bool) -> float:
    """Standard deviation of the range noise in metres."""
    if isinstance(sigma, bool) or not isinstance(sigma, numbers.Real):
        raise ValueError(f"sigma must be a number of metres, got {sigma!r}")
    sigma = float(sigma)
    if not math.isfinite(sigma) or sigma < 0.0 or (sigma == 0.0 and not allow_zero):
        need = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"sigma (metres) must be finite and {need}, got {sigma!r}")
    return sigma


def check_delta(value, name: str) -> float:
    """An inverse-sensor-model odds ratio: finite and > 0."""
    return check_positive(value, name)


def check_count(value, name: str) -> int:
    """A positive integer."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if value < 1:
        raise ValueError(f"{name} must be >= 1, got {value}")
    return int(value)


def check_grid(grid) -> OccupancyGrid:
    """The map argument of the whole-map functions."""
    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"grid must be a rangemi.OccupancyGrid, got {type(grid).__name__}; build one "
            "with OccupancyGrid.from_occupancy(...) or OccupancyGrid.load(path)"
        )
    return grid


def truncation(truncate, sigma: float, spacing: float, stds: float, cells: int) -> int:
    """Half-width of a truncated pair sum, in cells.

    ``None`` is exact (``cells``); ``"auto"`` keeps ``stds`` standard deviations
    of ``sigma`` at cell ``spacing`` (``⌊stds σ / spacing⌋ + 1``); an integer
    ``>= 0`` is taken as is (capped at ``cells``).
    """
    if truncate is None:
        return cells
    if isinstance(truncate, str):
        if truncate != "auto":
            raise ValueError(
                f"truncate must be None, 'auto' or a number of cells, got {truncate!r}"
            )
        return min(cells, math.floor(stds * sigma / spacing) + 1)
    if isinstance(truncate, bool) or not isinstance(truncate, (numbers.Integral, np.integer)):
        raise ValueError(f"truncate must be None, 'auto' or a number of cells, got {truncate!r}")
    if truncate < 0:
        raise ValueError(f"truncate (cells) must be >= 0, got {truncate}")
    return min(cells, int(truncate))
