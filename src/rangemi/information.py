"""Mutual information between an occupancy map and a range scan (Algorithm 1).

``I(M; Z_x) = Σ_θ I_θ(x) dθ`` (Theorem 3.1), each beam's term from the
recursion of :mod:`rangemi.kernels.recursion`, every cell of the map at once
by sweeping parallel lines per direction (:mod:`rangemi.kernels.sweep`).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._validation import check_beam_cells, check_positive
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
    vacancy,
    widths,
    *,
    dimension=2,
    dtheta=1.0,
    noise_rate=DEFAULT_NOISE_RATE,
    noise=None,
    step=None,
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
    if noise is not None:
        from .noise import distorted_beam_mutual_information

        return distorted_beam_mutual_information(
            vacancy, widths, noise=noise, dimension=dimension, dtheta=dtheta, step=step
        )
    dimension = _check_dimension(dimension)
    v, w = check_beam_cells(vacancy, widths)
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
        if beams != 2:
            raise ValueError("a 1-D scan has exactly 2 beams (towards -x and +x); pass beams=2")
        return 2
    if isinstance(beams, bool) or not isinstance(beams, numbers.Integral) or beams < 1:
        raise ValueError(f"beams must be a positive integer, got {beams!r}")
    return int(beams)


def _check_grid(grid):
    from .grid import OccupancyGrid

    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"grid must be an OccupancyGrid, got {type(grid).__name__}; build one with "
            "OccupancyGrid.from_occupancy / from_vacancy / load"
        )
    return grid


def _layouts(flat, shape):
    """``(4, size)``: a 2-D grid's cells in the four memory layouts of the sweeps
    (:mod:`rangemi.kernels.layouts`)."""
    from .kernels.layouts import fill_layouts

    out = np.empty((4, flat.size))
    fill_layouts(np.ascontiguousarray(flat, dtype=np.float64), shape[0], shape[1], out)
    return out


def _merge_layouts(out, shape):
    """The sum of the four layouts of :func:`_layouts`, flat in the grid's layout."""
    from .kernels.layouts import merge_layouts

    total = np.empty(out.shape[1])
    merge_layouts(out, shape[0], shape[1], total)
    return total


class _Sweeper:
    """Runs the direction sweeps of one map, accumulating one or two surfaces.

    ``q`` (a tuple of one or two flat per-cell weights, e.g. ``(q_lo, q_hi)``)
    switches to the conditional kernel, which yields one surface per weight.
    Surfaces are accumulated in the layouts the kernels use (2-D: four,
    :mod:`rangemi.kernels.layouts`) and read with :meth:`total`.
    """

    def __init__(
        self, grid, noise_rate, volume_element, q=None, noise=None, step=None, buffers=None
    ):
        import numba

        self.shape = grid.shape
        self.ndim = grid.ndim
        h = grid.resolution
        self.lam_max = noise_rate * h
        # ``buffers`` (a dict kept by a caller between maps of one shape) holds
        # the large work arrays, so that repeated surfaces reuse their memory
        self.buffers = {} if buffers is None else buffers
        if self.ndim == 2:
            from .kernels.layouts import cell_layouts

            # the 2-D kernels read and write the grid in four memory layouts
            self.lam_l = self._buffer("lam", (4, grid.size))
            self.logr_l = self._buffer("logr", (4, grid.size))
            rate = np.ascontiguousarray(grid.rate, dtype=np.float64).ravel()
            cell_layouts(rate, h, *self.shape, self.lam_max, self.lam_l, self.logr_l)
            self.lam, self.logr = self.lam_l[0], self.logr_l[0]
        else:
            self.lam, self.logr = _cell_terms(grid.rate.ravel() * h, self.lam_max)
        self.scale = h ** (self.ndim - 1) if volume_element else 1.0
        self.volume = volume_element
        self.q = q
        self.count = 1 if q is None else len(q)
        self.chunks = numba.get_num_threads()
        self.noise = None
        if noise is not None:
            if q is not None:
                raise ValueError(
                    "conditional bounds are implemented for the barely distorted sensor "
                    "(Algorithm 1) only; drop noise= or given="
                )
            from .noise import _check_noise, noise_tables

            self.noise = noise_tables(_check_noise(noise), step, unit=h)  # cell units
            self.noise_cols = self.noise.cols
            self.rate = np.ascontiguousarray(grid.rate.ravel() * h)
            if self.ndim == 2:
                ny, nx = self.shape
                self.rate_t = np.ascontiguousarray(self.rate.reshape(ny, nx).T).ravel()
                self.idx = np.empty((self.chunks, nx + ny + 4), dtype=np.int64)
                self.wid = np.empty((self.chunks, nx + ny + 4))
        if self.ndim == 2:
            self.out = self._buffer("out", (self.count, 4, grid.size), zero=True)
            if q is not None:
                self.q_l = [_layouts(a, self.shape) for a in q]
        else:
            self.out = self._buffer("out", (self.count, grid.size), zero=True)

    def _buffer(self, name, shape, zero=False):
        """A work array of ``shape`` from :attr:`buffers`, made (and kept) if missing."""
        a = self.buffers.get(name)
        if a is None or a.shape != shape:
            a = np.zeros(shape) if zero else np.empty(shape)
            self.buffers[name] = a
        elif zero:
            a.fill(0.0)
        return a

    def run(self, dirs, weights):
        """Add the directions ``dirs`` (weights ``dθ``) to the surfaces."""
        from .kernels import sweep

        dirs = np.ascontiguousarray(dirs, dtype=np.float64)
        weights = np.ascontiguousarray(weights, dtype=np.float64)
        if dirs.shape[0] == 0:
            return
        if self.noise is not None:
            self._run_distorted(dirs, weights)
        elif self.ndim == 2:
            ny, nx = self.shape
            partner = sweep.opposite_directions(dirs)
            if self.q is None:
                sweep.sweep2d(
                    self.lam_l,
                    self.logr_l,
                    ny,
                    nx,
                    dirs,
                    partner,
                    weights,
                    self.lam_max,
                    self.scale,
                    self.out[0],
                    self.chunks,
                    self.volume,
                )
            else:
                pair = len(self.q_l) == 2
                sweep.sweep2d_weighted(
                    self.lam_l,
                    self.logr_l,
                    self.q_l[0],
                    self.q_l[-1],
                    ny,
                    nx,
                    dirs,
                    partner,
                    weights,
                    self.lam_max,
                    self.scale,
                    self.out[0],
                    self.out[-1],
                    self.chunks,
                    pair,
                )
        else:
            if self.q is not None:
                raise ValueError("conditional bounds are implemented for 2-D maps only")
            nz, ny, nx = self.shape
            sweep.sweep3d(
                self.lam,
                self.logr,
                nz,
                ny,
                nx,
                dirs,
                weights,
                self.lam_max,
                self.scale,
                min(self.chunks, dirs.shape[0]),
                self.out[0],
                self.volume,
            )

    def _run_distorted(self, dirs, weights):
        from .kernels.distorted_sweep import sweep2d_distorted, sweep3d_distorted

        t = self.noise
        dimension = self.ndim if self.volume else 1
        if self.ndim == 2:
            ny, nx = self.shape
            sweep2d_distorted(
                self.rate,
                self.rate_t,
                ny,
                nx,
                dirs,
                weights,
                self.scale,
                self.out[0, 0],
                self.out[0, 2],
                self.idx,
                self.wid,
                t.kern,
                t.wallv,
                t.params,
                self.noise_cols,
                dimension,
            )
        else:
            nz, ny, nx = self.shape
            sweep3d_distorted(
                self.rate,
                nz,
                ny,
                nx,
                dirs,
                weights,
                self.scale,
                min(self.chunks, dirs.shape[0]),
                self.out[0],
                t.kern,
                t.wallv,
                t.params,
                self.noise_cols,
                dimension,
            )

    def layouts(self, dirs):
        """The memory layouts the kernels write for directions ``dirs`` (2-D; ``{0}`` in 3-D)."""
        if self.ndim != 2 or self.noise is not None:
            return {0, 2} if self.ndim == 2 else {0}
        from .kernels.lines import direction_frame

        ny, nx = self.shape
        return {int(direction_frame(ny, nx, float(u[0]), float(u[1]))[0]) for u in dirs}

    def fold(self, i, touched, prefix, results, events, written):
        """Add surface ``i`` swept since the last fold to ``prefix`` (emptying the
        accumulators), then ``sign * prefix`` to ``results[k]`` for each event;
        rows not yet in the set ``written`` are assigned instead (they start
        uninitialised: no zeroing pass, one page fault per page)."""
        from .kernels.layouts import add_layout, add_rows

        if self.ndim == 2:
            for layout in sorted(touched):
                add_layout(self.out[i], layout, *self.shape, prefix)
        else:
            prefix += self.out[i]
            self.out[i].fill(0.0)
        rows = np.array([k for k, _ in events], dtype=np.int64)
        signs = np.array([sign for _, sign in events], dtype=np.float64)
        first = np.zeros(rows.size, dtype=np.bool_)
        for e, k in enumerate(rows):
            if k not in written:
                first[e] = True
                written.add(int(k))
        add_rows(results, rows, signs, first, prefix)

    def total(self, i=0):
        """Surface ``i`` so far, flat, in the grid's layout."""
        if self.ndim == 2:
            return _merge_layouts(self.out[i], self.shape)
        return self.out[i].copy()


def _sweep_all(sweeper, dirs, weights, windows=None, progress=None):
    """Sweep every direction; with ``windows``, return the per-orientation sums.

    Returns a list (one per surface of the sweeper) of arrays shaped like the
    grid, or ``(K, *shape)`` with windows.
    """
    shape = sweeper.shape
    n = dirs.shape[0]
    if windows is None:
        order = np.arange(n)
        events = {}
    else:
        order = windows.order
        events = windows.events()
        # every window has an end event, so every row is written (its first event
        # assigns): the rows need no zeroing
        results = [np.empty((windows.start.size, sweeper.lam.size)) for _ in range(sweeper.count)]
        written = [set() for _ in range(sweeper.count)]
        # running sums of the surfaces over the directions swept so far; the
        # sweeper's accumulators are folded into them (and emptied) at events
        prefix = [np.zeros(sweeper.lam.size) for _ in range(sweeper.count)]
        touched = set()
    # stop at every event and every ~5 % of the directions (progress)
    stops = set(events)
    stops.add(order.size)
    if progress is not None:
        stops.update(range(0, order.size, max(1, order.size // 20)))
    done = 0
    for stop in sorted(s for s in stops if s > 0):
        sel = order[done:stop]
        sweeper.run(dirs[sel], weights[sel])
        if windows is not None:
            touched |= sweeper.layouts(dirs[sel])
        done = stop
        if stop in events:
            for i in range(sweeper.count):
                sweeper.fold(i, touched, prefix[i], results[i], events[stop], written[i])
            touched = set()
        if progress is not None:
            progress(done, order.size)
    if windows is None:
        return [sweeper.total(i).reshape(shape) for i in range(sweeper.count)]
    # rounding can leave tiny negative window sums: clip in place (the result
    # is K surfaces, often hundreds of megabytes)
    return [np.maximum(r, 0.0, out=r).reshape((-1, *shape)) for r in results]


def _directions_and_windows(ndim, beams, fov, orientations):
    from .geometry import beam_directions
    from .views import view_windows

    dirs, weights = beam_directions(ndim, beams)
    if fov is None and orientations is None:
        return dirs, weights, None
    if ndim == 1:
        raise ValueError("fov/orientations need a 2-D or 3-D map")
    if fov is None:
        fov = 2.0 * math.pi if ndim == 2 else (2.0 * math.pi, math.pi)
    windows = view_windows(ndim, dirs, fov, 1 if orientations is None else orientations)
    return dirs, weights, windows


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
    progress : callable, optional
        Called as ``progress(done, total)`` (directions) while computing.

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
    grid = _check_grid(grid)
    if grid.ndim > 1:
        from .plan import SurfacePlan  # validates the options; one plan, used once

        plan = SurfacePlan(
            grid.shape,
            beams,
            fov=fov,
            orientations=orientations,
            noise_rate=noise_rate,
            noise=noise,
            step=step,
            volume_element=volume_element,
        )
        return plan(grid, progress)
    _check_beams(beams, 1)
    noise_rate = check_positive(noise_rate, "noise_rate")
    if not isinstance(volume_element, bool):
        raise ValueError(f"volume_element must be True or False, got {volume_element!r}")
    if not volume_element:
        raise ValueError("volume_element=False needs a 2-D or 3-D map (1-D has none)")
    if fov is not None or orientations is not None:
        raise ValueError("fov/orientations need a 2-D or 3-D map")
    if noise is not None:
        from .noise import _distorted_line_map

        return _distorted_line_map(grid, noise, step)
    from .kernels import sweep

    h = grid.resolution
    lam, logr = _cell_terms(grid.rate.ravel() * h, noise_rate * h)
    out = np.zeros(grid.size)
    sweep.sweep1d(lam, logr, grid.shape[0], noise_rate * h, 1.0, out)
    return out.reshape(grid.shape)
