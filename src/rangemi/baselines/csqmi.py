"""CSQMI, the Cauchy–Schwarz quadratic mutual information of Charrow et al. (ICRA 2015).

A beam over cells 1..n with occupancy ``o_i`` has the events ``e_j`` (first
hit in cell j, ``P(e_j) = o_j Π_{l<j}(1 - o_l)``) and ``e_0`` (no hit,
``P(e_0) = Π (1 - o_l)``). Given the event the reading is Gaussian, centred
on the centre of the hit cell; **the no-hit event reads at the end of the
beam** (the sensor's maximum range, here the end of the last cell). CSQMI is
the Cauchy–Schwarz divergence between ``p(m, z)`` and ``p(m) p(z)``:

    I = ln ∫Σ_m p(m,z)² dz + ln ∫Σ_m p(m)² p(z)² dz - 2 ln ∫Σ_m p(m,z) p(m) p(z) dz,

which for independent cells has the closed form of SPEC §7 (the kernel
module shows the form used). Nats; lengths in metres.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import check_beam_count
from ..grid import check_grid
from .cast import beam_capacity, beam_spacing, cast_map, reach_cells, scan_directions
from .inputs import beam_inputs, check_sigma, truncation
from .kernels.cast import CSQMI
from .kernels.csqmi import csqmi_beam_kernel, csqmi_terms
from .kernels.fsmi import REACH_CUTOFF

__all__ = ["csqmi", "csqmi_beam", "csqmi_cell_terms"]

#: "auto" truncation keeps 4 standard deviations of the pair kernel N (std √2 σ).
TRUNCATE_STDS = 4.0 * math.sqrt(2.0)


def csqmi_cell_terms(occupancy) -> np.ndarray:
    """CSQMI's per-cell terms ``[o, 1 - o, (1-o)²/q, o²/q]`` (``q = o² + (1-o)²``), ``(n, 4)``."""
    o = np.ascontiguousarray(occupancy, dtype=np.float64).ravel()
    out = np.empty((o.size, 4))
    csqmi_terms(o, out)
    return out


def csqmi_beam(
    occupancy, *, sigma, cell_size=1.0, widths=None, truncate=None, max_range=None
) -> float:
    """Cauchy–Schwarz quadratic MI (nats) between the map and one beam.

    Parameters
    ----------
    occupancy : array_like, shape (n,)
        Occupancy probability of each cell along the beam, from the sensor
        outward, in [0, 1].
    sigma : float
        Standard deviation of the Gaussian range noise in metres (> 0).
    cell_size : float
        Length of every cell along the beam in metres (when ``widths`` is None).
    widths : array_like, shape (n,), optional
        Length of each cell in metres; overrides ``cell_size``.
    truncate : None, int or "auto"
        Keep only pairs of events at most ``truncate`` cells apart (O(n·truncate));
        ``None`` is exact (O(n²)); ``"auto"`` is Charrow's
        ``B = ⌊4√2 σ/h⌋ + 1`` (``h`` the mean cell length). The no-hit event
        counts as the cell after the last.
    max_range : float, optional
        The sensor's range in metres: the beam is the cells it reaches within
        it (the last one cut there; the no-hit event reads at the range).

    Returns
    -------
    float
        CSQMI in nats. The no-hit event's reading lies at the end of the beam,
        ``Σ widths`` metres from the sensor.

    Raises
    ------
    ValueError
        Occupancy not a non-empty 1-D array in [0, 1], ``sigma <= 0``,
        non-positive lengths, a bad ``truncate``.
    """
    o, sigma, edges = beam_inputs(
        occupancy, sigma, cell_size, widths, allow_zero=False, max_range=max_range
    )
    trunc = truncation(truncate, sigma, edges[-1] / o.size, TRUNCATE_STDS, o.size)
    centres = 0.5 * (edges[:-1] + edges[1:])
    return float(csqmi_beam_kernel(csqmi_cell_terms(o), centres, edges[-1], sigma, trunc))


def csqmi(grid, beams=200, *, sigma, truncate="auto", max_range=None):
    """CSQMI at every cell of a map: each cell casts its own beams from its centre.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D); each cell's occupancy is ``grid.occupancy``.
    beams : int
        Number of beam directions (:func:`rangemi.geometry.beam_directions`).
    sigma : float
        Range noise standard deviation in metres (> 0).
    truncate : None, int or "auto"
        As in :func:`csqmi_beam`; default ``"auto"`` (Charrow's O(n) form).
        ``None`` is exact and O(n²) per beam: slow on large maps.

    Returns
    -------
    numpy.ndarray
        Shaped like the grid: the sum over the beams of each beam's CSQMI (nats).

    Notes
    -----
    Every beam starts at the cell centre and runs to the map edge through the
    cells of the exact traversal (its own cell first; corner touches
    skipped), which are placed along the beam at the direction's mean crossing
    length ``h / Σ|d_a|``; the no-hit event reads at the map edge. The pair
    kernel is then one table per direction and the per-cell terms are
    computed once per map; the sweep is parallel over cells.
    """
    grid = check_grid(grid)
    beams = check_beam_count(beams)
    sigma = check_sigma(sigma, allow_zero=False)
    reach = reach_cells(grid, max_range)
    dirs, _ = scan_directions(grid.ndim, beams)
    terms = csqmi_cell_terms(grid.occupancy)
    cap = beam_capacity(grid.shape)
    spacing = beam_spacing(dirs, grid.resolution)
    d = np.arange(cap, dtype=np.float64)
    norm = 1.0 / math.sqrt(4.0 * math.pi * sigma * sigma)
    tables = np.empty((beams, 2, cap))
    truncs = np.empty(beams, dtype=np.int64)
    for b in range(beams):
        s = spacing[b]
        tables[b, 0] = norm * np.exp(-((d * s) ** 2) / (4.0 * sigma * sigma))
        tables[b, 1] = norm * np.exp(-(((d - 0.5) * s) ** 2) / (4.0 * sigma * sigma))
        truncs[b] = truncation(truncate, sigma, s, TRUNCATE_STDS, cap)
    tables[tables < REACH_CUTOFF * norm] = 0.0  # no denormal arithmetic in the far tails
    return cast_map(grid, dirs, np.ones(beams), CSQMI, terms, tables, truncs, reach)
