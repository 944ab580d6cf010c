"""Inputs of the per-beam baseline functions: one beam's cells and the noise.

The generic checks (whole numbers, positive lengths, the map argument) are
:mod:`rangemi._validation`'s and :func:`rangemi.grid.check_grid`; this
module holds what only the baselines take: a beam as per-cell occupancy
probabilities and edges, the noise σ, and the truncation of pair sums.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._validation import (
    as_float_array,
    check_int,
    check_max_range,
    check_nonnegative,
    check_positive,
    check_unit_interval,
)

__all__ = [
    "beam_edges",
    "beam_inputs",
    "beam_occupancy",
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


def beam_inputs(occupancy, sigma, cell_size, widths, *, allow_zero: bool, max_range=None):
    """The checked ``(occupancy, sigma, edges)`` of a per-beam function.

    With ``max_range`` (metres) the beam is the cells it reaches within range: the
    cells that start beyond it are dropped and the last one ends at the range.
    """
    o = beam_occupancy(occupancy)
    sigma = check_sigma(sigma, allow_zero=allow_zero)
    edges = beam_edges(o.size, cell_size, widths)
    max_range = check_max_range(max_range)
    if max_range is not None and edges[-1] > max_range:
        keep = int(np.searchsorted(edges, max_range, side="left"))  # cells starting before it
        o = o[:keep]
        edges = np.append(edges[:keep], max_range)
    return o, sigma, edges


def check_sigma(sigma, *, allow_zero: bool) -> float:
    """Standard deviation of the range noise in metres (``> 0``, or ``>= 0``)."""
    check = check_nonnegative if allow_zero else check_positive
    return check(sigma, "sigma (metres)")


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
    return min(cells, check_int(truncate, "truncate (cells)", minimum=0))
