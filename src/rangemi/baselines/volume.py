"""MI without the volume element: the per-beam 1-D sum (thesis Remark 3.1).

Julian et al., CSQMI and FSMI add up the MI of 1-D range measurements along
each beam of a scan; the thesis shows that a radial scan needs the volume
element ``r^{n-1}`` (Theorem 3.1). This module keeps the 1-D variant of
Algorithm 1: every beam's MI from the n = 1 recursion, summed over the beams
of the scan with their angular weights dθ, so that it can be compared with
the n = 2 (or 3) result of :func:`rangemi.mutual_information`.
"""

from __future__ import annotations

import numba
import numpy as np

from .._validation import check_positive
from ..information import DEFAULT_NOISE_RATE, _cell_terms, mutual_information
from ._cast import cast_map, scan_directions
from ._cast_kernels import RECURSION_1D
from ._checks import check_count, check_grid
from ._volume_kernels import sweep2d_no_volume

__all__ = ["no_volume_element"]


def no_volume_element(grid, beams=200, *, noise_rate=DEFAULT_NOISE_RATE) -> np.ndarray:
    """Algorithm 1 with n = 1 on every beam, summed over the beams of a scan.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre (``inf`` = occupied).
    beams : int
        Number of beam directions (:func:`rangemi.geometry.beam_directions`);
        2 in 1-D.
    noise_rate : float
        Λ per metre of the barely distorted noise ``Λ e^{-Λ r}``; rates are
        clipped to Λ (SPEC §2).

    Returns
    -------
    numpy.ndarray
        Shaped like the grid: ``Σ_θ I_θ dθ`` in nats (times radians in 2-D,
        steradians in 3-D), ``I_θ`` the 1-D MI of the beam — no volume element.

    Notes
    -----
    2-D uses the parallel-line sweep of Algorithm 1 (the beam of a cell
    starts where it enters the cell, Remark 3.2), so it differs from
    :func:`rangemi.mutual_information` only by the volume element; in 1-D
    the two are the same. 3-D casts every voxel's beams from its centre
    through the exact traversal (O(l) per beam). Beyond the map edge
    everything is occupied.
    """
    grid = check_grid(grid)
    if grid.ndim == 1:
        return mutual_information(grid, beams, noise_rate=noise_rate)
    beams = check_count(beams, "beams")
    noise_rate = check_positive(noise_rate, "noise_rate")
    h = grid.resolution
    lam, logr = _cell_terms(np.ascontiguousarray(grid.rate).ravel() * h, noise_rate * h)
    dirs, dtheta = scan_directions(grid.ndim, beams)
    if grid.ndim == 3:
        terms = np.ascontiguousarray(np.stack([lam, logr], axis=1))
        tables = np.zeros((beams, 2, 1))
        return cast_map(grid, dirs, dtheta, RECURSION_1D, terms, tables, np.zeros(beams))
    ny, nx = grid.shape
    chunks = numba.get_num_threads()
    out = np.zeros(grid.size)
    sweep2d_no_volume(
        lam,
        logr,
        ny,
        nx,
        dirs,
        dtheta,
        out,
        np.empty((chunks, nx + ny + 4), dtype=np.int64),
        np.empty((chunks, nx + ny + 4)),
    )
    return out.reshape(grid.shape)
