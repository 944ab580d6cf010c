"""Beam MI in the manner of Julian et al. (IJRR 2014): an integral over the reading.

Shannon MI of one beam with Gaussian range noise, written as the expected
information gain of the inverse-sensor-model update over the reading ``z``,

    I = ∫ p(z) C(z) dz,   p(z) = Σ_j P(e_j) N(z; μ_j, σ²),

with ``C(z) = C_k`` for a reading in cell k (FSMI's notation, see
:mod:`rangemi.baselines.fsmi`), integrated numerically over the beam. The
integral of each cell is ``C_k Σ_j P(e_j) G_kj``, so the result converges to
exact FSMI as the points per cell grow; the cost is O(n² λ_z) with λ_z the
points per cell. Like FSMI it has no volume element (thesis Remark 3.1).
"""

from __future__ import annotations

from .._validation import check_int
from .fsmi import fsmi_cell_terms
from .inputs import beam_inputs
from .kernels.julian import julian_beam_kernel

__all__ = ["julian_beam"]


def julian_beam(
    occupancy, *, sigma, delta_occ, delta_emp, cell_size=1.0, points_per_cell=50, max_range=None
):
    """Shannon MI (nats) of one beam by numerical integration over the reading.

    Parameters
    ----------
    occupancy : array_like, shape (n,)
        Occupancy probability of each cell along the beam, from the sensor
        outward, in [0, 1].
    sigma : float
        Standard deviation of the Gaussian range noise in metres (> 0).
    delta_occ, delta_emp : float
        Inverse sensor model odds ratios (> 0).
    cell_size : float
        Length of each cell along the beam in metres.
    points_per_cell : int
        Midpoint-rule samples of the reading per cell (λ_z).
    max_range : float, optional
        The sensor's range in metres: the beam is the cells it reaches within
        it (the last one cut there).

    Returns
    -------
    float
        ``∫_0^L p(z) C(z) dz`` over the beam's length ``L`` (readings beyond the
        beam carry no information, as in FSMI).
    """
    o, sigma, edges = beam_inputs(
        occupancy, sigma, cell_size, None, allow_zero=False, max_range=max_range
    )
    points = check_int(points_per_cell, "points_per_cell", minimum=1)
    terms = fsmi_cell_terms(o, delta_occ, delta_emp)
    return float(julian_beam_kernel(terms, edges, sigma, points))
