"""Mutual information between an occupancy map and a range scan (Algorithm 1).

``I(M; Z_x) = Σ_θ I_θ(x) dθ`` (Theorem 3.1), each beam's term from the
recursion of :mod:`rangemi.kernels.recursion`, every cell of the map at once
by sweeping parallel lines per direction (:mod:`rangemi.kernels.sweep`).
"""

from __future__ import annotations

import numpy as np

from .._validation import check_beam_cells, check_max_range, check_positive
from ..defaults import DEFAULT_BEAMS, DEFAULT_NOISE_RATE
from ..grid import check_grid
from ..kernels.reach import reach_line
from ..kernels.recursion import line_mi
from ..kernels.sweep import sweep1d
from ..progress import as_progress
from .distorted import distorted_beam_mutual_information, distorted_line_map
from .engine import ScanSetup, cell_terms, check_dimension, surface

__all__ = [
    "DEFAULT_BEAMS",
    "DEFAULT_NOISE_RATE",
    "beam_mutual_information",
    "distorted_mutual_information",
    "mutual_information",
]


def beam_mutual_information(
    vacancy,
    widths,
    *,
    dimension=2,
    dtheta=1.0,
    noise_rate=DEFAULT_NOISE_RATE,
    noise=None,
    step=None,
    max_range=None,
) -> np.ndarray:
    """Algorithm 1 (with ``noise``: Algorithm 2) along one beam traced by the caller.

    Parameters
    ----------
    vacancy : array_like, shape (n,)
        Vacancy per metre (in [0, 1]) of the i-th cell along the beam, from
        the sensor outward. Beyond the last cell lies an occupied wall.
    widths : array_like, shape (n,)
        Length of the beam inside each cell, in metres (``>= 0``).
    dimension : {1, 2, 3}
        Dimension of the space: sets the volume element ``r^(n-1)``.
    dtheta : float
        Angular width of the beam (radians in 2-D, steradians in 3-D).
    noise_rate : float
        Λ per metre of the barely distorted noise (SPEC §2).
    noise : NoiseModel, optional
        Symmetric bounded range noise (:class:`rangemi.GaussianNoise`,
        :class:`rangemi.UniformNoise`, ...): Algorithm 2 instead of Algorithm 1
        (``noise_rate`` is then unused).
    step : float, optional
        Algorithm 2's integration step in metres (default: the noise's).
    max_range : float, optional
        The sensor's range in metres (``None``: unlimited): a beam from cell
        ``i`` that reaches ``max_range`` reports "no return" there
        (docs/max_range.md).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Element ``i`` is ``dθ`` times the MI (nats; times metres^(n-1)) of a
        beam that starts where the beam enters cell ``i``.

    Examples
    --------
    >>> import numpy as np, rangemi
    >>> mi = rangemi.beam_mutual_information([1.0, 0.5, 0.5], [0.1, 0.1, 0.1], dimension=1)
    >>> mi.shape
    (3,)
    """
    max_range = check_max_range(max_range)
    if noise is not None:
        return distorted_beam_mutual_information(
            vacancy,
            widths,
            noise=noise,
            dimension=dimension,
            dtheta=dtheta,
            step=step,
            max_range=max_range,
        )
    dimension = check_dimension(dimension)
    v, w = check_beam_cells(vacancy, widths)
    dtheta = check_positive(dtheta, "dtheta")
    noise_rate = check_positive(noise_rate, "noise_rate")
    with np.errstate(divide="ignore"):
        rate = -np.log(v)
    lam, logr = cell_terms(rate, noise_rate)
    out = np.empty(v.size)
    if v.size and max_range is None:
        line_mi(dimension, lam, logr, w, v.size, noise_rate, out)
    elif v.size:
        reach_line(dimension, lam, logr, w, v.size, noise_rate, max_range, out)
    return out * dtheta


def mutual_information(
    grid,
    beams=None,
    *,
    fov=None,
    orientations=None,
    noise_rate=DEFAULT_NOISE_RATE,
    noise=None,
    step=None,
    volume_element=True,
    max_range=None,
    progress=None,
) -> np.ndarray:
    """MI between the map and a scan taken at every cell (Algorithm 1 or 2).

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre.
    beams : int, optional
        Number of beam directions of a *full* scan: evenly spaced angles over
        the circle in 2-D, a Fibonacci lattice over the sphere in 3-D (each
        with its share of solid angle), the two directions ±x in 1-D.
        Default :data:`DEFAULT_BEAMS` (200) in 2-D and 3-D, 2 in 1-D.
    fov : float or (float, float), optional
        Field of view of the sensor, radians: 2-D a sector (e.g. ``pi/2``),
        3-D ``(horizontal, vertical)`` of a depth camera (azimuth within ±h/2
        of the yaw, elevation within ±v/2). The sector is covered by the
        ``round(fov beams / 2π)`` beams of the full scan nearest the yaw.
        Default: the full circle / sphere.
    orientations : int, optional
        Compute the MI for this many sensor yaws, evenly spaced from 0 and
        quantised to beam directions (:func:`rangemi.orientation_yaws`); the
        result then has shape ``(orientations, *grid.shape)``. All yaws cost
        about one full scan (sliding window over the directions, SPEC §4).
    noise_rate : float
        Λ per metre of the barely distorted range noise (SPEC §2). The MI of
        beams that may end in partly free space grows like ``ln Λ``.
    noise : NoiseModel, optional
        Symmetric bounded range noise (e.g. ``rangemi.GaussianNoise(0.05)``,
        σ in metres): Algorithm 2 (SPEC §5) instead of Algorithm 1;
        ``noise_rate`` is then unused.
    step : float, optional
        Algorithm 2's integration step in metres (default: the noise's own,
        σ/4 for a Gaussian); smaller is slower and more accurate.
    volume_element : bool
        ``False`` sums the beams as 1-D measurements, without the radial
        volume element (how earlier works sum a scan, Remark 3.1); for
        comparisons only (2-D and 3-D). Values are then in nats.
    max_range : float, optional
        The sensor's maximum range in metres (``None``, the default:
        unlimited). It reports ``min(R, max_range)``: a beam that meets
        nothing within range returns "no return", which tells that the beam
        was free up to there (docs/max_range.md). The cost does not grow
        with the range; a range beyond the map's diagonal changes nothing.
    progress : callable, optional
        Called as ``progress(done, total, label)`` after each batch of beam
        directions (:mod:`rangemi.progress`).

    Returns
    -------
    numpy.ndarray
        ``I(M; Z_x)`` at every cell, shaped like the grid (``[y, x]`` /
        ``[z, y, x]``, row 0 at the origin), or ``(orientations, *shape)``;
        in nats·m^(n-1) (the thesis's volume element ``r^(n-1) dr dθ`` makes
        2-D values nats·metres and 3-D values nats·m²). The scan of cell
        ``x`` starts where each beam enters the cell (Remark 3.2).

    Notes
    -----
    Cost ``O(n² |Θ| |M|)``: one sweep of parallel lines per direction, each
    line walked backwards once (SPEC §3). Lines of one direction run in
    parallel (numba threads, see ``numba.set_num_threads``).

    Examples
    --------
    >>> import numpy as np, rangemi
    >>> p = np.full((20, 30), np.nan); p[5:15, 5:15] = 0.0
    >>> grid = rangemi.OccupancyGrid.from_occupancy(p, 0.1, unknown=2.0)
    >>> rangemi.mutual_information(grid, 64).shape
    (20, 30)
    >>> rangemi.mutual_information(grid, 64, fov=np.pi / 2, orientations=8).shape
    (8, 20, 30)
    """
    grid = check_grid(grid)
    setup = ScanSetup(
        grid.ndim,
        beams,
        fov=fov,
        orientations=orientations,
        noise_rate=noise_rate,
        noise=noise,
        step=step,
        volume_element=volume_element,
        max_range=max_range,
    )
    if grid.ndim == 1:
        return _line_map(grid, setup)
    return surface(grid, setup, as_progress(progress))


def _line_map(grid, setup):
    """A 1-D map's MI: the two beams (+x, -x) of every cell."""
    h = grid.resolution
    if setup.noise is not None:
        return distorted_line_map(grid, setup.tables(h), setup.reach(h))
    lam, logr = cell_terms(grid.rate.ravel() * h, setup.noise_rate * h)
    n = grid.shape[0]
    reach = setup.reach(h)
    if reach == np.inf:
        out = np.zeros(grid.size)
        sweep1d(lam, logr, n, setup.noise_rate * h, 1.0, out)
        return out.reshape(grid.shape)
    ones = np.ones(n)
    fwd = np.empty(n)
    back = np.empty(n)
    reach_line(1, lam, logr, ones, n, setup.noise_rate * h, reach, fwd)
    reach_line(1, lam[::-1].copy(), logr[::-1].copy(), ones, n, setup.noise_rate * h, reach, back)
    return (fwd + back[::-1]).reshape(grid.shape)


def distorted_mutual_information(
    grid, beams=None, *, noise, step=None, volume_element=True, progress=None
) -> np.ndarray:
    """MI between the map and a full scan with symmetric bounded noise, at every cell.

    Algorithm 2 (Theorem 3.4) over the parallel line sweeps of Algorithm 1:
    the same beams and layout as :func:`rangemi.mutual_information`, each
    line walked backwards once with the distorted line kernel.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre.
    beams : int, optional
        Beam directions (default as :func:`rangemi.mutual_information`).
    noise : NoiseModel
        The range noise, lengths in metres.
    step : float, optional
        Integration step in metres (default ``noise.default_step``, σ/4 for
        a Gaussian); see :func:`noise_tables`.
    volume_element : bool
        ``False`` sums the beams as 1-D measurements (Remark 3.1).
    progress : callable, optional
        ``progress(done, total, label)`` (:mod:`rangemi.progress`).

    Returns
    -------
    numpy.ndarray
        ``I(M; Z_x)`` at every cell, shaped like the grid, nats·m^(n-1).

    Notes
    -----
    Cost per cell and beam: O(n²) for free and occupied cells, O((w + 2Δ)/dr)
    for partly free ones (a window of the sampled ``f_Z``).
    """
    if noise is None:
        raise ValueError("noise must be a NoiseModel, e.g. rangemi.GaussianNoise(0.05)")
    return mutual_information(
        grid,
        beams,
        noise=noise,
        step=step,
        volume_element=volume_element,
        progress=progress,
    )
