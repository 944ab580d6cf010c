"""Algorithm 2 (seed §3.5) along one beam, and on 1-D maps.

The whole-map sweeps of Algorithm 2 run through the engine
(:mod:`rangemi.mi.engine`) like Algorithm 1's; this module holds the
per-beam API and the two-beam sweep of a 1-D map, both on the line kernel
:func:`rangemi.kernels.distorted_range.distorted_line_range` (which is
:func:`rangemi.kernels.distorted.distorted_line` for an unlimited range). The noise models and
their kernel tables are in :mod:`rangemi.mi.noise`.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_beam_cells, check_max_range, check_positive
from ..kernels.distorted_range import distorted_line_range, range_scratch
from .engine import check_dimension
from .noise import UniformNoise, check_noise, check_work, noise_tables, table_steps

__all__ = ["distorted_beam_mutual_information", "distorted_line_map"]


def distorted_beam_mutual_information(
    vacancy, widths, *, noise, dimension=2, dtheta=1.0, step=None, max_range=None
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
    max_range : float, optional
        The sensor's maximum range in metres (``None``: unlimited). A beam that
        travels that far without a return reports a **no-return symbol**
        (probability ``P(R >= max_range)``, weight ``max_range^(n-1)``) instead
        of a noisy range (:mod:`rangemi.kernels.distorted_range`); beams that
        meet an occupied cell or the wall beyond the last cell first are
        unaffected.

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
    max_range = check_max_range(max_range)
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
        reach = np.inf if max_range is None else max_range / unit
        st, work = range_scratch(cols, v.size, tables.params, reach)
        distorted_line_range(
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
            reach,
            out,
        )
    return out


def distorted_line_map(grid, tables, reach=np.inf):
    """Algorithm 2 on a 1-D map: the two beams (+x, -x) of every cell.

    ``tables`` are the noise's kernel tables in cell units
    (:meth:`rangemi.mi.engine.ScanSetup.tables`); ``reach`` the sensor's
    maximum range in cells (``max_range / resolution``; ``inf``: unlimited).
    """
    reach = float(reach)
    if not reach > 0.0:  # NaN too
        raise ValueError(f"reach must be > 0 cells (inf: unlimited), got {reach!r}")
    h = grid.resolution
    cols = tables.cols
    rate = np.ascontiguousarray(grid.rate.ravel() * h)
    n = grid.shape[0]
    st, work = range_scratch(cols, n, tables.params, reach)
    ones = np.ones(n)
    fwd = np.empty(n)
    back = np.empty(n)
    k, wv, pr = tables.kern, tables.wallv, tables.params
    distorted_line_range(rate, ones, n, 1, 1.0, k, wv, pr, st, work, reach, fwd)
    distorted_line_range(rate[::-1].copy(), ones, n, 1, 1.0, k, wv, pr, st, work, reach, back)
    return (fwd + back[::-1]).reshape(grid.shape)
