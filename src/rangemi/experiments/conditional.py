"""Thesis §5.4: the conditional MI bounds against a conditional Monte Carlo gain.

:func:`conditional_monte_carlo` estimates ``I(M; Z_x | Z_1 .. Z_k)`` at every
cell without any of the bounds' assumptions: sample a binary map from the
prior; the given scans (noiseless, from their positions) reveal the cells
their beams cross up to and including the first occupied one; those cells
become certain (free or occupied, as sampled) and every other cell keeps its
prior, which is the exact posterior of independent cells given the scans;
the gain of a scan at ``x`` is then the Monte Carlo gain of
:func:`rangemi.baselines.monte_carlo` on that posterior map (one map drawn
from it). The mean over samples is unbiased. It shares nothing with
:mod:`rangemi.mi.conditional`: the given scans are traced here with the
plain grid walk, the gain is counted by the baseline's kernels.

:func:`bounds_against_monte_carlo` compares the two. The bounds are in
nats·m (Algorithm 1 with the volume element), Monte Carlo counts nats of
revealed cells, so they are compared as *ratios* to their own unconditional
values, cell by cell: the share of what a scan at ``x`` would learn that the
given scans leave to learn.
"""

from __future__ import annotations

import numpy as np

from ..baselines import monte_carlo
from ..geometry import beam_directions
from ..grid import OccupancyGrid
from ..kernels.raycast import trace2d
from ..mi.conditional import conditional_mutual_information
from ..mi.information import mutual_information
from ..progress import as_progress

__all__ = [
    "RATIO_MARGIN",
    "bounds_against_monte_carlo",
    "bounds_room",
    "conditional_monte_carlo",
    "given_beams",
]

#: Margin (in ratio) within which a Monte Carlo ratio counts as "at the bounds":
#: its sampling error with a few hundred samples and the discrete count of cells.
RATIO_MARGIN = 0.05

#: A beam that only touches a cell at a corner (length below this, in cells) does not
#: reveal it (the baselines' rule).
_CORNER = 1e-9


def bounds_room(resolution: float = 0.1):
    """A free room open to unknown space above and below, with an inner wall.

    24 x 30 cells of ``resolution`` metres: walls left and right, a wall
    across the left two thirds of the middle, unknown space (mean free path
    1 m) outside the room's top and bottom edges. Scans see each other only
    partly, which is where the bounds differ.
    """
    p = np.full((24, 30), np.nan)
    p[3:20, 3:26] = 0.0
    p[12, 3:18] = 1.0
    p[3:20, 3] = p[3:20, 25] = 1.0
    return OccupancyGrid.from_occupancy(p, resolution, unknown=1.0)


def given_beams(grid, given, beams: int) -> list[np.ndarray]:
    """Flat indices of the cells each beam of each given scan crosses, in order.

    ``given`` are world positions (metres); every scan casts ``beams`` beams
    over the full circle to the map's edge. Corner touches are dropped.
    """
    ny, nx = grid.shape
    dirs, _ = beam_directions(2, beams)
    starts = grid.world_to_grid(np.asarray(given, dtype=float).reshape(-1, 2))
    idx = np.empty(nx + ny + 2, dtype=np.int64)
    w = np.empty(nx + ny + 2)
    out = []
    for x0, y0 in starts:
        for dx, dy in dirs:
            n = trace2d(ny, nx, float(x0), float(y0), float(dx), float(dy), np.inf, idx, w)
            out.append(idx[:n][w[:n] > _CORNER].copy())
    return out


def _revealed(beams_cells, occupied: np.ndarray) -> np.ndarray:
    """Cells the traced beams reveal in one sampled map (``occupied`` flat, bool)."""
    known = np.zeros(occupied.size, dtype=bool)
    for cells in beams_cells:
        hits = np.flatnonzero(occupied[cells])
        known[cells if hits.size == 0 else cells[: hits[0] + 1]] = True
    return known


def conditional_monte_carlo(grid, given, beams: int, samples: int, seed: int, *, progress=None):
    """Monte Carlo ``I(M; Z_x | scans at given)`` at every cell (nats), and its error.

    Parameters
    ----------
    grid : OccupancyGrid
        A 2-D map.
    given : array_like, shape (k, 2)
        World positions (metres) of the given scans (``k = 0``: the
        unconditional gain, up to sampling).
    beams : int
        Beams of every scan (given and candidate), full circle.
    samples : int
        Sampled maps.
    seed : int
        Seed of ``numpy.random.default_rng``.
    progress : callable, optional
        ``progress(done, total, label)`` after each sample.

    Returns
    -------
    mean, error : numpy.ndarray
        Shaped like the grid: the mean gain and its standard error.
    """
    progress = as_progress(progress)
    rng = np.random.default_rng(seed)
    traced = given_beams(grid, given, beams) if len(given) else []
    occupancy = grid.occupancy.ravel()
    total = np.zeros(grid.shape)
    total_sq = np.zeros(grid.shape)
    for s in range(samples):
        occupied = rng.random(occupancy.size) < occupancy
        known = _revealed(traced, occupied)
        rate = grid.rate.ravel().copy()
        rate[known] = np.where(occupied[known], np.inf, 0.0)
        posterior = grid.with_rate(rate.reshape(grid.shape))
        gain = monte_carlo(posterior, beams, 1, int(rng.integers(2**63)))
        total += gain
        total_sq += gain * gain
        if progress is not None:
            progress(s + 1, samples, f"sample {s + 1}/{samples}")
    mean = total / samples
    var = np.maximum(total_sq / samples - mean * mean, 0.0) * samples / max(samples - 1, 1)
    return mean, np.sqrt(var / samples)


def bounds_against_monte_carlo(
    grid,
    given,
    *,
    beams: int,
    samples: int,
    seed: int,
    margin: float = RATIO_MARGIN,
    unconditional=None,
    progress=None,
) -> dict:
    """Where the Monte Carlo conditional gain lies with respect to the two bounds.

    Cells compared: those whose unconditional Monte Carlo gain exceeds 1e-3
    of the largest (elsewhere both ratios are 0/0). Per cell, ratios to the
    unconditional value: ``monte_carlo`` (conditional over unconditional
    Monte Carlo gain), ``lower`` and ``upper`` (the bounds over
    :func:`rangemi.mutual_information`). The unconditional gain is
    :func:`rangemi.baselines.monte_carlo` with ``samples`` samples and
    ``seed + 1`` unless given as ``unconditional`` (to share it between
    several sets of given scans).

    Returns
    -------
    dict
        ``cells`` (k, 2) array indices, ``monte_carlo``, ``lower``, ``upper``
        ratios (k,), ``error`` (the Monte Carlo ratio's standard error),
        ``inside`` (the share with ``lower <= MC <= upper``),
        ``inside_margin`` (within ``margin``), ``below``/``above`` (the
        shares under the lower / over the upper bound by more than
        ``margin``), and the surfaces ``mc_given``, ``mc``, ``lower_mi``,
        ``upper_mi``, ``mi``.
    """
    mc = monte_carlo(grid, beams, samples, seed + 1) if unconditional is None else unconditional
    mc_given, err = conditional_monte_carlo(grid, given, beams, samples, seed, progress=progress)
    bounds = conditional_mutual_information(grid, given, beams)
    full = mutual_information(grid, beams)
    sel = mc > 1e-3 * mc.max()
    ratio = mc_given[sel] / mc[sel]
    low = bounds.lower[sel] / full[sel]
    high = bounds.upper[sel] / full[sel]
    return {
        "cells": np.argwhere(sel),
        "monte_carlo": ratio,
        "error": err[sel] / mc[sel],
        "lower": low,
        "upper": high,
        "inside": float(np.mean((ratio >= low) & (ratio <= high))),
        "inside_margin": float(np.mean((ratio >= low - margin) & (ratio <= high + margin))),
        "below": float(np.mean(ratio < low - margin)),
        "above": float(np.mean(ratio > high + margin)),
        "margin": margin,
        "mc": mc,
        "mc_given": mc_given,
        "lower_mi": bounds.lower,
        "upper_mi": bounds.upper,
        "mi": full,
    }
