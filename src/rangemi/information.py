"""Mutual information between an occupancy map and a range scan (Algorithm 1).

``I(M; Z_x) = Σ_θ I_θ(x) dθ`` (Theorem 3.1), each beam's term from the
recursion of :mod:`rangemi.kernels.recursion`, every cell of the map at once
by sweeping parallel lines per direction (:mod:`rangemi.kernels.sweep`).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._validation import as_float_array, check_positive, check_unit_interval
from .kernels.recursion import line_mi

__all__ = [
    "DEFAULT_BEAMS",
    "DEFAULT_NOISE_RATE",
    "beam_mutual_information",
    "mutual_information",
]

#: Beam directions of a full scan unless told otherwise (2-D and 3-D).
DEFAULT_BEAMS = 200

#: Λ of the barely distorted noise ``f_N(r) = Λ e^{-Λ r}`` (per metre), the
#: thesis author's value. Results grow like ``ln Λ`` for beams that may stop
#: in partly free cells: compare surfaces computed with the same Λ.
DEFAULT_NOISE_RATE = 9e100


def _check_dimension(dimension) -> int:
    if (
        isinstance(dimension, bool)
        or not isinstance(dimension, numbers.Integral)
        or not (1 <= dimension <= 3)
    ):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dimension!r}")
    return int(dimension)


def _cell_terms(rate, noise_rate):
    """Clipped rates λ (same units as ``noise_rate``) and ``ln(λ/Λ)`` (0 where λ = 0)."""
    lam = np.minimum(rate, noise_rate)
    with np.errstate(divide="ignore"):
        logr = np.log(lam) - math.log(noise_rate)
    logr[lam == noise_rate] = 0.0
    logr[lam == 0.0] = 0.0  # multiplied by g_0 = 0 there
    return np.ascontiguousarray(lam), np.ascontiguousarray(logr)


def beam_mutual_information(
    vacancy, widths, *, dimension=2, dtheta=1.0, noise_rate=DEFAULT_NOISE_RATE
) -> np.ndarray:
    """Algorithm 1 along one beam that the caller traced itself.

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
    dimension = _check_dimension(dimension)
    v = as_float_array(vacancy, "vacancy")
    w = as_float_array(widths, "widths")
    if v.ndim != 1 or w.shape != v.shape:
        raise ValueError(
            f"vacancy and widths must be 1-D arrays of one length, got {v.shape} and {w.shape}"
        )
    check_unit_interval(v, "vacancy")
    if (w < 0).any():
        raise ValueError("widths must be >= 0 (metres)")
    dtheta = check_positive(dtheta, "dtheta")
    noise_rate = check_positive(noise_rate, "noise_rate")
    with np.errstate(divide="ignore"):
        rate = -np.log(v)
    lam, logr = _cell_terms(rate, noise_rate)
    out = np.empty(v.size)
    if v.size:
        line_mi(dimension, lam, logr, w, v.size, noise_rate, out)
    return out * dtheta


def _check_beams(beams, ndim) -> int:
    if beams is None:
        return 2 if ndim == 1 else DEFAULT_BEAMS
    if ndim == 1:
        if beams not in (None, 2):
            raise ValueError("a 1-D scan has exactly 2 beams (towards -x and +x); pass beams=2")
        return 2
    if isinstance(beams, bool) or not isinstance(beams, numbers.Integral) or beams < 1:
        raise ValueError(f"beams must be a positive integer, got {beams!r}")
    return int(beams)


def mutual_information(
    grid, beams=None, *, noise_rate=DEFAULT_NOISE_RATE, volume_element=True, progress=None
) -> np.ndarray:
    """MI between the map and a full scan taken at every cell (Algorithm 1).

    Parameters
    ----------
    grid : OccupancyGrid
        The map (1-, 2- or 3-D), rates λ per metre.
    beams : int, optional
        Number of beam directions: evenly spaced angles over the circle in
        2-D, a Fibonacci lattice over the sphere in 3-D (each with its share
        of solid angle), the two directions ±x in 1-D. Default
        :data:`DEFAULT_BEAMS` (200) in 2-D and 3-D, 2 in 1-D.
    noise_rate : float
        Λ per metre of the barely distorted range noise (SPEC §2). The MI of
        beams that may end in partly free space grows like ``ln Λ``.
    volume_element : bool
        ``False`` sums the beams of a 2-D scan as 1-D measurements, without
        the radial volume element (how earlier works sum a scan, Remark 3.1);
        for comparisons only (2-D and 3-D). Values are then in nats.
    progress : callable, optional
        Called as ``progress(done, total)`` (directions) while computing.

    Returns
    -------
    numpy.ndarray
        ``I(M; Z_x)`` at every cell, shaped like the grid (``[y, x]`` /
        ``[z, y, x]``, row 0 at the origin), in nats·m^(n-1) (the thesis's
        volume element ``r^(n-1) dr dθ`` makes 2-D values nats·metres and
        3-D values nats·m²). The scan of cell ``x`` starts where each beam
        enters the cell (Remark 3.2).

    Notes
    -----
    Cost ``O(n² |Θ| |M|)``: one sweep of parallel lines per direction, each
    line walked backwards once (SPEC §3). Lines of one direction run in
    parallel (numba threads, see ``numba.set_num_threads``).
    """
    from .grid import OccupancyGrid
    from .kernels import sweep

    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"grid must be an OccupancyGrid, got {type(grid).__name__}; build one with "
            "OccupancyGrid.from_occupancy / from_vacancy / load"
        )
    ndim = grid.ndim
    beams = _check_beams(beams, ndim)
    noise_rate = check_positive(noise_rate, "noise_rate")
    h = grid.resolution
    lam_max = noise_rate * h
    lam, logr = _cell_terms(grid.rate.ravel() * h, lam_max)
    out = np.zeros(grid.size)
    if not isinstance(volume_element, bool):
        raise ValueError(f"volume_element must be True or False, got {volume_element!r}")
    if not volume_element and ndim == 1:
        raise ValueError("volume_element=False needs a 2-D or 3-D map (1-D has none)")
    scale = h ** (ndim - 1) if volume_element else 1.0
    if ndim == 1:
        sweep.sweep1d(lam, logr, grid.shape[0], lam_max, scale, out)
        return out.reshape(grid.shape)
    from .geometry import beam_directions

    dirs, weights = beam_directions(ndim, beams)
    import numba

    chunks = numba.get_num_threads()
    batch = max(1, beams // 20) if progress is not None else beams
    if ndim == 2:
        ny, nx = grid.shape
        lam_t = np.ascontiguousarray(lam.reshape(ny, nx).T).ravel()
        logr_t = np.ascontiguousarray(logr.reshape(ny, nx).T).ravel()
        out_t = np.zeros(grid.size)
    for start in range(0, beams, batch):
        d = np.ascontiguousarray(dirs[start : start + batch])
        wt = np.ascontiguousarray(weights[start : start + batch])
        if ndim == 2:
            ny, nx = grid.shape
            room = nx + ny + 4
            idx = np.empty((chunks, room), dtype=np.int64)
            wid = np.empty((chunks, room))
            sweep.sweep2d(
                lam,
                logr,
                lam_t,
                logr_t,
                ny,
                nx,
                d,
                wt,
                lam_max,
                scale,
                out,
                out_t,
                idx,
                wid,
                volume_element,
            )
        else:
            nz, ny, nx = grid.shape
            sweep.sweep3d(
                lam,
                logr,
                nz,
                ny,
                nx,
                d,
                wt,
                lam_max,
                scale,
                min(chunks, d.shape[0]),
                out,
                volume_element,
            )
        if progress is not None:
            progress(min(start + batch, beams), beams)
    if ndim == 2:
        out += out_t.reshape(nx, ny).T.ravel()
    return out.reshape(grid.shape)
