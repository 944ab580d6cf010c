"""Algorithm 2 (seed §3.5) along one beam, and on 1-D maps.

The whole-map sweeps of Algorithm 2 run through the engine
(:mod:`rangemi.mi.engine`) like Algorithm 1's; this module holds the
per-beam API and the two-beam sweep of a 1-D map, both on the line kernel
:func:`rangemi.kernels.distorted.distorted_line`. The noise models and
their kernel tables are in :mod:`rangemi.mi.noise`.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_beam_cells, check_positive
from ..kernels.distorted import STATE, WORK_ROWS, distorted_line
from .engine import check_dimension
from .noise import UniformNoise, check_noise, check_work, noise_tables, table_steps

__all__ = ["distorted_beam_mutual_information", "distorted_line_map"]


def distorted_beam_mutual_information(
    vacancy, widths, *, noise, dimension=2, dtheta=1.0, step=None
) -> np.ndarray:
    """Algorithm 2 along one beam that the caller traced itself.

    Same conventions as :func:`rangemi.beam_mutual_information`, with
    symmetric bounded noise instead of the barely distorted one.

    Parameters
    ----------
    vacancy : array_like, shape (n,)
        Vacancy per metre (in [0, 1]) of the i-th cell along the beam, from
        the sensor outward (0 = occupied). Beyond the last cell lies an
        occupied wall.
    widths : array_like, shape (n,)
        Length of the beam inside each cell, metres (``>= 0``).
    noise : NoiseModel
        The range noise, e.g. ``GaussianNoise(0.05)``.
    dimension : {1, 2, 3}
        Dimension of the space: the volume element ``r^(n-1)``.
    dtheta : float
        Angular width of the beam (radians in 2-D, steradians in 3-D).
    step : float, optional
        Integration step in metres (default ``noise.default_step``); see
        :func:`noise_tables` (not used by exact uniform noise).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Element ``i`` is ``dθ`` times ``h(Z) − h(Z|M)`` (nats·m^(n-1)) of a
        beam that starts where the beam enters cell ``i``.

    Examples
    --------
    >>> from rangemi import GaussianNoise
    >>> mi = distorted_beam_mutual_information(
    ...     [1.0, 0.5, 0.5], [0.1, 0.1, 0.1], noise=GaussianNoise(0.02), dimension=1)
    >>> mi.shape
    (3,)
    """
    dimension = check_dimension(dimension)
    v, w = check_beam_cells(vacancy, widths)
    dtheta = check_positive(dtheta, "dtheta")
    noise = check_noise(noise)
    step = noise.default_step if step is None else check_positive(step, "step")
    # work in units of the step, so results scale exactly with the world
    K = table_steps(noise.half_width, step)
    unit = noise.half_width / K
    widest = float(w.max()) if w.size else 0.0
    check_work(noise, step, K, widest, isinstance(noise, UniformNoise) and noise.exact)
    tables = noise_tables(noise, unit, unit=unit)
    with np.errstate(divide="ignore"):
        rate = np.ascontiguousarray(-np.log(v) * unit)
    width = np.ascontiguousarray(w / unit)
    out = np.empty(v.size)
    if v.size:
        cols = tables.cols
        if tables.exact:  # room for every cell within 2Δ of another
            ends = np.cumsum(width)
            within = np.searchsorted(ends, ends + 2.0 * K, side="right") - np.arange(v.size)
            cols = max(cols, int(within.max()) + 8)
        st = np.zeros(STATE)
        work = np.zeros((WORK_ROWS, cols))
        distorted_line(
            rate,
            width,
            v.size,
            dimension,
            dtheta * unit ** (dimension - 1),
            tables.kern,
            tables.wallv,
            tables.params,
            st,
            work,
            out,
        )
    return out


def distorted_line_map(grid, tables):
    """Algorithm 2 on a 1-D map: the two beams (+x, -x) of every cell.

    ``tables`` are the noise's kernel tables in cell units
    (:meth:`rangemi.mi.engine.ScanSetup.tables`).
    """
    h = grid.resolution
    cols = tables.cols
    rate = np.ascontiguousarray(grid.rate.ravel() * h)
    n = grid.shape[0]
    st = np.zeros(STATE)
    work = np.zeros((WORK_ROWS, cols))
    ones = np.ones(n)
    fwd = np.empty(n)
    back = np.empty(n)
    distorted_line(rate, ones, n, 1, 1.0, tables.kern, tables.wallv, tables.params, st, work, fwd)
    distorted_line(
        rate[::-1].copy(), ones, n, 1, 1.0, tables.kern, tables.wallv, tables.params, st, work, back
    )
    return (fwd + back[::-1]).reshape(grid.shape)
