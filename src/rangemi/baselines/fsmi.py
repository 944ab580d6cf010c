"""FSMI, the fast Shannon mutual information of Zhang et al. (ICRA 2019, IJRR 2020).

A beam crosses cells 1..n with occupancy probabilities ``o_i`` (odds
``r_i = o_i / (1 - o_i)``); the first hit is in cell j with probability
``P(e_j) = o_j Π_{l<j} (1 - o_l)``. A reading in cell k updates the cells
before it with the inverse sensor model's empty odds ratio ``δ_emp`` and cell
k with ``δ_occ``; the information gained is

    C_k = f(δ_occ, r_k) + Σ_{i<k} f(δ_emp, r_i),
    f(δ, r) = ln((r + 1)/(r + 1/δ)) - ln(δ)/(rδ + 1),

``f`` being the KL divergence from a cell's prior to its posterior. FSMI's
Theorem 1 is ``I = Σ_j Σ_k P(e_j) C_k G_kj`` with ``G_kj`` the mass of the
reading's Gaussian ``N(μ_j, σ²)`` over cell k (SPEC §7). Only hits inside the
beam count: the no-hit event (the beam leaves the map) gains nothing.
Everything is in nats and metres.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_positive
from ..geometry import check_beam_count
from ..grid import check_grid
from .cast import beam_capacity, beam_spacing, cast_map, reach_cells, scan_directions
from .inputs import beam_inputs, check_sigma, truncation
from .kernels.cast import FSMI_GAUSS, FSMI_NOISELESS
from .kernels.fsmi import REACH_CUTOFF, fsmi_beam_kernel, fsmi_terms

__all__ = ["fsmi", "fsmi_beam", "fsmi_cell_terms"]

#: "auto" truncation keeps this many standard deviations of the reading's Gaussian.
TRUNCATE_STDS = 4.0


def fsmi_cell_terms(occupancy, delta_occ=1.5, delta_emp=1 / 1.5) -> np.ndarray:
    """FSMI's per-cell terms ``[o, 1 - o, f(δ_emp, r), f(δ_occ, r)]``, shape ``(n, 4)``.

    Computed once per map (or beam) and read by every beam that crosses the
    cell. ``f`` is written in ``o`` so that ``o = 0`` and ``o = 1`` need no
    clipping (both give ``f = 0``).
    """
    o = np.ascontiguousarray(occupancy, dtype=np.float64).ravel()
    out = np.empty((o.size, 4))
    fsmi_terms(
        o, check_positive(delta_occ, "delta_occ"), check_positive(delta_emp, "delta_emp"), out
    )
    return out


def fsmi_beam(
    occupancy,
    *,
    sigma=0.0,
    delta_occ=1.5,
    delta_emp=1 / 1.5,
    cell_size=1.0,
    widths=None,
    truncate=None,
    max_range=None,
) -> float:
    """FSMI mutual information (nats) between the map and one beam.

    Parameters
    ----------
    occupancy : array_like, shape (n,)
        Occupancy probability of each cell along the beam, from the sensor
        outward, in [0, 1].
    sigma : float
        Standard deviation of the Gaussian range noise in metres. ``0`` is the
        noiseless O(n) form ``Σ_j P(e_j) C_j`` (``G`` the identity).
    delta_occ, delta_emp : float
        Inverse sensor model odds ratios for the hit cell and the cells before
        it (> 0; defaults 1.5 and 1/1.5 as in the thesis's timings).
    cell_size : float
        Length of every cell along the beam in metres (when ``widths`` is None).
    widths : array_like, shape (n,), optional
        Length of each cell along the beam in metres; overrides ``cell_size``.
        The reading's Gaussian for a hit in cell j is centred on the centre of
        cell j and ``G_kj`` is its exact mass (erf) over cell k.
    truncate : None, int or "auto"
        Keep only ``|k - j| <= truncate`` cells (O(n·truncate)); ``None`` is
        exact (O(n²)); ``"auto"`` keeps 4σ (``⌊4σ/h⌋ + 1`` cells, ``h`` the
        mean cell length). Ignored when ``sigma == 0``.
    max_range : float, optional
        The sensor's range in metres: the beam is the cells it reaches within
        it (the last one cut there); ``None``: all of them.

    Returns
    -------
    float
        ``Σ_j Σ_k P(e_j) C_k G_kj`` in nats.

    Raises
    ------
    ValueError
        Occupancy not a non-empty 1-D array in [0, 1], negative ``sigma``,
        non-positive odds ratios or lengths, a bad ``truncate``.
    """
    o, sigma, edges = beam_inputs(
        occupancy, sigma, cell_size, widths, allow_zero=True, max_range=max_range
    )
    terms = fsmi_cell_terms(o, delta_occ, delta_emp)
    trunc = o.size
    if sigma > 0.0:
        trunc = truncation(truncate, sigma, edges[-1] / o.size, TRUNCATE_STDS, o.size)
    else:
        truncation(truncate, 1.0, 1.0, TRUNCATE_STDS, o.size)  # validate only
    return float(fsmi_beam_kernel(terms, edges, sigma, trunc))


def gaussian_mass_table(spacing: float, sigma: float, size: int) -> np.ndarray:
    """``g[d]``: mass of ``N(0, σ²)`` over the cell ``d`` spacings from the centre one."""
    from scipy.special import ndtr

    d = np.arange(size, dtype=np.float64)
    mass = ndtr((d + 0.5) * spacing / sigma) - ndtr((d - 0.5) * spacing / sigma)
    mass[mass < REACH_CUTOFF] = 0.0  # no denormal arithmetic in the far tails
    return mass


def fsmi(
    grid,
    beams=200,
    *,
    sigma=0.0,
    delta_occ=1.5,
    delta_emp=1 / 1.5,
    truncate=None,
    max_range=None,
):
    """FSMI at every cell of a map: each cell casts its own beams from its centre.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D); each cell's occupancy is ``grid.occupancy``
        (``1 - exp(-λh)``).
    beams : int
        Number of beam directions (:func:`rangemi.geometry.beam_directions`):
        evenly spaced angles in 2-D, a Fibonacci lattice in 3-D, 2 in 1-D.
    sigma, delta_occ, delta_emp, truncate
        As in :func:`fsmi_beam`. The default is the noiseless O(n) form.
    max_range : float, optional
        The sensor's range in metres: beams stop this far from the cell
        centre (the cells they reach are the beam, as in Zhang et al.);
        ``None`` runs them to the map edge.

    Returns
    -------
    numpy.ndarray
        Shaped like the grid (``[y, x]`` / ``[z, y, x]``): the sum over the
        beams of each beam's FSMI, in nats.

    Notes
    -----
    Every beam starts at the cell centre and runs to the map edge through the
    cells of the exact traversal (:func:`rangemi.kernels.raycast.trace2d`),
    its own cell first; cells the beam only touches at a corner are skipped.
    With noise, the crossed cells are placed along the beam at the mean
    crossing length ``h / Σ|d_a|`` of the direction, so that ``G`` is one
    table per direction. The per-cell terms ``f(δ, r)`` are computed once per
    map; the sweep is parallel over cells (numba threads).
    """
    grid = check_grid(grid)
    beams = check_beam_count(beams)
    sigma = check_sigma(sigma, allow_zero=True)
    reach = reach_cells(grid, max_range)
    dirs, _ = scan_directions(grid.ndim, beams)
    terms = fsmi_cell_terms(grid.occupancy, delta_occ, delta_emp)
    cap = beam_capacity(grid.shape)
    weights = np.ones(beams)
    if sigma == 0.0:
        truncation(truncate, 1.0, 1.0, TRUNCATE_STDS, cap)  # validate only
        tables = np.zeros((beams, 2, 1))
        return cast_map(grid, dirs, weights, FSMI_NOISELESS, terms, tables, np.zeros(beams), reach)
    spacing = beam_spacing(dirs, grid.resolution)
    tables = np.zeros((beams, 2, cap))
    truncs = np.empty(beams, dtype=np.int64)
    for b in range(beams):
        tables[b, 0] = gaussian_mass_table(spacing[b], sigma, cap)
        truncs[b] = truncation(truncate, sigma, spacing[b], TRUNCATE_STDS, cap)
    return cast_map(grid, dirs, weights, FSMI_GAUSS, terms, tables, truncs, reach)
