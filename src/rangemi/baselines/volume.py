"""MI without the volume element: the per-beam 1-D sum (thesis Remark 3.1).

Julian et al., CSQMI and FSMI add up the MI of 1-D range measurements along
each beam of a scan; the thesis shows that a radial scan needs the volume
element ``r^{n-1}`` (Theorem 3.1). This module keeps the 1-D variant of
Algorithm 1: every beam's MI computed with the n = 1 recursion and summed
over the beams of the scan with their angular weights dθ, so that it can be
compared with the n = 2 (or 3) result of :func:`rangemi.mutual_information`.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_positive
from ._cast import cast_map, scan_directions
from ._cast_kernels import RECURSION_1D
from ._checks import check_count, check_grid
from ._volume_kernels import volume_terms

__all__ = ["no_volume_element"]

#: The noise rate Λ (per metre) of the barely distorted sensor, as in the thesis.
DEFAULT_NOISE_RATE = 9e100


def no_volume_element(grid, beams=200, *, noise_rate=DEFAULT_NOISE_RATE) -> np.ndarray:
    """Algorithm 1 with n = 1 on every beam, summed over the beams of a scan.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre (``inf`` = occupied).
    beams : int
        Number of beam directions (:func:`rangemi.geometry.beam_directions`).
    noise_rate : float
        Λ per metre of the barely distorted noise ``Λ e^{-Λ r}``; rates are
        clipped to Λ (SPEC §2).

    Returns
    -------
    numpy.ndarray
        Shaped like the grid: ``Σ_θ I_θ dθ`` in nats, with ``I_θ`` the 1-D MI
        of the beam (no volume element) and dθ the beam's angle (2-D,
        radians) or solid angle (3-D, steradians).

    Notes
    -----
    Each cell casts its own beams from its centre through the exact
    traversal; beyond the map edge everything is occupied. The per-cell terms
    ``[min(λ, Λ), 1 + ln(λ/Λ)]`` are computed once per map.
    """
    grid = check_grid(grid)
    beams = check_count(beams, "beams")
    noise_rate = check_positive(noise_rate, "noise_rate")
    dirs, dtheta = scan_directions(grid.ndim, beams)
    terms = np.empty((grid.size, 2))
    volume_terms(np.ascontiguousarray(grid.rate).ravel(), noise_rate, terms)
    tables = np.zeros((beams, 2, 1))
    return cast_map(grid, dirs, dtheta, RECURSION_1D, terms, tables, np.zeros(beams))
