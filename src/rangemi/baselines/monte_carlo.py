"""Monte Carlo expected information gain: the assumption-free arbiter (SPEC §7).

Sample binary maps from the per-cell occupancy probabilities; from a cell,
simulate a noiseless scan (every beam from the cell centre stops at the
first occupied cell of the sample); the scan reveals the cells its beams
cross and the cells they hit, and removes their prior binary entropy (cells
are independent, so the others keep theirs). The mean over samples estimates
the expected entropy reduction — the mutual information between the map and
the scan — in nats. Slow (O(samples · beams · l) per cell) but free of the
modelling choices of the other methods; it shows the volume element
directly, since beams fan out and reveal fewer cells per unit length far from
the sensor.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_int
from ..geometry import check_beam_count
from ..grid import check_grid
from .cast import parallel_chunks, reach_cells, scan_directions
from .kernels.monte_carlo import revealed_entropy_2d, revealed_entropy_3d

__all__ = ["monte_carlo"]

#: Sampled maps are drawn in batches of at most this many bytes (one per cell and sample).
SAMPLE_BYTES = 1 << 26


def _targets(grid, cells) -> np.ndarray:
    if cells is None:
        return np.arange(grid.size, dtype=np.int64)
    idx = np.asarray(cells)
    if idx.dtype.kind not in "iu" or idx.ndim != 2 or idx.shape[1] != grid.ndim:
        raise ValueError(
            f"cells must be an integer array of shape (k, {grid.ndim}) of array indices "
            f"([z,] [y,] x), got {idx.dtype} {idx.shape}"
        )
    if ((idx < 0) | (idx >= np.array(grid.shape))).any():
        raise ValueError(f"cells holds indices outside the map of shape {grid.shape}")
    return np.ascontiguousarray(np.ravel_multi_index(tuple(idx.T), grid.shape), dtype=np.int64)


def monte_carlo(grid, beams, samples, seed, *, cells=None, return_error=False, max_range=None):
    """Expected entropy reduction of a scan at every cell (or at ``cells``), by sampling.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D); cell c is occupied with probability
        ``grid.occupancy[c]`` and has prior entropy ``grid.cell_entropy()[c]``.
    beams : int
        Beams per scan (:func:`rangemi.geometry.beam_directions`: evenly spaced
        angles in 2-D, a Fibonacci lattice on the sphere in 3-D, use thousands
        there; 2 in 1-D).
    samples : int
        Number of sampled maps; every cell's scan sees the same samples.
    seed : int or numpy.random.Generator
        Seed of ``numpy.random.default_rng`` (pass it explicitly: results are
        reproducible).
    cells : array_like of int, shape (k, ndim), optional
        Array indices (``[z,] [y,] x``) of the cells to evaluate; default all.
    return_error : bool
        Also return the standard error of each estimate.
    max_range : float, optional
        The sensor's range in metres: a beam reveals the cells it crosses
        until it hits an occupied cell or has run ``max_range`` from the cell
        centre (the cell it stops in is revealed); ``None``: to the map edge.

    Returns
    -------
    mean : numpy.ndarray
        Shaped like the grid (or ``(k,)`` for ``cells``): mean revealed entropy
        in nats.
    error : numpy.ndarray
        Only with ``return_error``: standard error of the mean (0 for one sample).

    Notes
    -----
    Beams follow the exact traversal from the cell centre to the map edge;
    cells a beam only touches at a corner are neither revealed nor blocking.
    Each revealed cell counts once per scan, whichever beams reach it. The
    maps are drawn in batches (``rng.random((batch, *shape)) < occupancy``,
    the same stream as one draw per map) and every target's beams are traced
    once per batch.
    """
    grid = check_grid(grid)
    beams = check_beam_count(beams)
    samples = check_int(samples, "samples", minimum=1)
    rng = np.random.default_rng(seed)
    targets = _targets(grid, cells)
    reach = reach_cells(grid, max_range)
    dirs, _ = scan_directions(grid.ndim, beams)
    occupancy = grid.occupancy
    entropy = np.ascontiguousarray(grid.cell_entropy()).ravel()
    total = np.zeros(targets.size)
    total_sq = np.zeros(targets.size)
    shape = grid.shape
    chunks = parallel_chunks(targets.size)
    batch = max(1, min(samples, SAMPLE_BYTES // grid.size))
    done = 0
    while done < samples:
        k = min(batch, samples - done)
        occupied = (rng.random((k, *shape)) < occupancy).astype(np.uint8).reshape(k, -1)
        if grid.ndim == 3:
            revealed_entropy_3d(
                *shape, dirs, reach, occupied, entropy, targets, chunks, total, total_sq
            )
        else:
            ny, nx = (1, shape[0]) if grid.ndim == 1 else shape
            revealed_entropy_2d(
                ny, nx, dirs, reach, occupied, entropy, targets, chunks, total, total_sq
            )
        done += k
    mean = total / samples
    out = mean.reshape(shape) if cells is None else mean
    if not return_error:
        return out
    if samples == 1:
        err = np.zeros_like(mean)
    else:
        var = np.maximum(total_sq / samples - mean * mean, 0.0) * samples / (samples - 1)
        err = np.sqrt(var / samples)
    return out, (err.reshape(shape) if cells is None else err)
