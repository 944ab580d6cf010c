"""MI without the volume element: the per-beam 1-D sum (thesis Remark 3.1).

Julian et al., CSQMI and FSMI add up the MI of 1-D range measurements along
each beam of a scan; the thesis shows that a radial scan needs the volume
element ``r^{n-1}`` (Theorem 3.1). :func:`no_volume_element` is Algorithm 1
with n = 1 on every beam, summed over the beams of the scan with their
angular weights dθ — the same sweep, geometry and noise model as
:func:`rangemi.mutual_information`, only the volume element left out — so
that the volume-element experiment compares like with like.
"""

from __future__ import annotations

import numpy as np

from ..defaults import DEFAULT_NOISE_RATE
from ..grid import check_grid
from ..mi.information import mutual_information

__all__ = ["no_volume_element"]


def no_volume_element(grid, beams=None, *, noise_rate=DEFAULT_NOISE_RATE) -> np.ndarray:
    """Algorithm 1 with n = 1 on every beam, summed over the beams of a scan.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre (``inf`` = occupied).
    beams : int, optional
        Number of beam directions, as in :func:`rangemi.mutual_information`
        (default 200 in 2-D and 3-D, 2 in 1-D).
    noise_rate : float
        Λ per metre of the barely distorted noise ``Λ e^{-Λ r}`` (SPEC §2).

    Returns
    -------
    numpy.ndarray
        Shaped like the grid (``[y, x]`` / ``[z, y, x]``): ``Σ_θ I_θ dθ`` in
        nats (times radians in 2-D, steradians in 3-D), ``I_θ`` the 1-D MI of
        each beam. In 1-D this is Algorithm 1 itself (there is no volume
        element to leave out).
    """
    grid = check_grid(grid)
    if grid.ndim == 1:
        return mutual_information(grid, beams, noise_rate=noise_rate)
    return mutual_information(grid, beams, noise_rate=noise_rate, volume_element=False)
