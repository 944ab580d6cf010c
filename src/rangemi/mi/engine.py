"""The MI engine: sweeps of parallel lines per beam direction, shared by every MI call.

This is the documented inner API of :mod:`rangemi.mi`. The public functions
(:func:`rangemi.mutual_information`, :class:`rangemi.SurfacePlan`,
:func:`rangemi.conditional_mutual_information`) validate their input once and
then use:

* :class:`ScanSetup` — the checked options of a scan (directions, their
  weights ``dθ``, field-of-view windows, noise) for maps of one dimension;
  the noise kernel tables are built once per cell size;
* :class:`Sweeper` — the work arrays of one map and the kernel calls that add
  a batch of directions to one or two accumulated surfaces;
* :func:`sweep_all` — every direction of a setup swept in order, with
  per-orientation window sums and progress reports.

Kernels (:mod:`rangemi.kernels`) take arrays and scalars in **cell units**
(rates λ·h, widths in cells); everything here converts from metres.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .._validation import check_bool, check_cells, check_int, check_max_range, check_positive
from ..defaults import DEFAULT_BEAMS
from ..geometry import beam_directions, check_beam_count
from ..kernels import sweep, sweep3
from ..kernels.distorted_sweep import sweep2d_distorted
from ..kernels.layouts import (
    add_layout,
    add_layout_3d,
    add_rows,
    cell_layouts,
    fill_layouts,
    fill_layouts_3d,
    merge_layouts,
    merge_layouts_3d,
)
from ..kernels.lines import direction_frame
from ..kernels.lines3d import frame_3d, layout_count_3d, layout_size_3d, storage_3d
from .noise import check_noise, noise_tables
from .views import view_windows

__all__ = [
    "BATCHES",
    "BATCH_SECONDS",
    "ScanSetup",
    "Sweeper",
    "batch_stops",
    "cell_terms",
    "check_beams",
    "check_dimension",
    "directions_and_windows",
    "paired_order",
    "surface",
    "sweep_all",
    "sweep_order",
]


def check_dimension(dimension) -> int:
    """The dimension of a beam's space: 1, 2 or 3."""
    return check_int(dimension, "dimension", minimum=1, maximum=3)


def check_beams(beams, ndim: int) -> int:
    """Beams of a full scan on an ``ndim``-D map (``None``: the default)."""
    if beams is None:
        return 2 if ndim == 1 else DEFAULT_BEAMS
    if ndim == 1:
        if beams != 2:
            raise ValueError("a 1-D scan has exactly 2 beams (towards -x and +x); pass beams=2")
        return 2
    return check_beam_count(beams)


def cell_terms(rate, noise_rate):
    """Clipped rates λ (same units as ``noise_rate``) and ``ln(λ/Λ)`` (0 where λ = 0)."""
    lam = np.minimum(rate, noise_rate)
    with np.errstate(divide="ignore"):
        logr = np.log(lam) - math.log(noise_rate)
    logr[lam == noise_rate] = 0.0
    logr[lam == 0.0] = 0.0  # multiplied by g_0 = 0 there
    return np.ascontiguousarray(lam), np.ascontiguousarray(logr)


def directions_and_windows(ndim, beams, fov, orientations):
    """The full scan's directions, their weights ``dθ`` and the field-of-view
    windows (:class:`rangemi.mi.views.ViewWindows`, ``None`` for a full scan)."""
    dirs, weights = beam_directions(ndim, beams)
    if fov is None and orientations is None:
        return dirs, weights, None
    if ndim == 1:
        raise ValueError("fov/orientations need a 2-D or 3-D map")
    if fov is None:
        fov = 2.0 * math.pi if ndim == 2 else (2.0 * math.pi, math.pi)
    windows = view_windows(ndim, dirs, fov, 1 if orientations is None else orientations)
    return dirs, weights, windows


class ScanSetup:
    """The checked options of a scan at every cell of ``ndim``-D maps.

    Parameters are those of :func:`rangemi.mutual_information`; they are
    validated here, once. ``single`` is True when a field of view was given
    without ``orientations`` (one surface, not a stack of one).
    """

    def __init__(
        self,
        ndim,
        beams,
        *,
        fov,
        orientations,
        noise_rate,
        noise,
        step,
        volume_element,
        max_range=None,
    ):
        self.ndim = ndim
        self.beams = check_beams(beams, ndim)
        self.noise_rate = check_positive(noise_rate, "noise_rate")
        self.volume_element = check_bool(volume_element, "volume_element")
        if ndim == 1 and not volume_element:
            raise ValueError("volume_element=False needs a 2-D or 3-D map (1-D has none)")
        self.noise = None if noise is None else check_noise(noise)
        self.step = None if step is None else check_positive(step, "step")
        self.max_range = check_max_range(max_range)
        self.single = fov is not None and orientations is None
        self.dirs, self.weights, self.windows = directions_and_windows(
            ndim, self.beams, fov, orientations
        )
        self._tables = {}

    def reach(self, resolution) -> float:
        """The range in cells of side ``resolution`` (``inf``: unlimited)."""
        return math.inf if self.max_range is None else self.max_range / resolution

    def tables(self, resolution):
        """The noise kernel tables in units of cells of side ``resolution`` (cached)."""
        if self.noise is None:
            return None
        tables = self._tables.get(resolution)
        if tables is None:
            tables = noise_tables(self.noise, self.step, unit=resolution)
            self._tables[resolution] = tables
        return tables


def layouts(flat, shape):
    """``(4, size)``: a 2-D grid's cells in the four memory layouts of the sweeps
    (:mod:`rangemi.kernels.layouts`)."""
    out = np.empty((4, flat.size))
    fill_layouts(np.ascontiguousarray(flat, dtype=np.float64), shape[0], shape[1], out)
    return out


class Sweeper:
    """Runs the direction sweeps of one map, accumulating one or two surfaces.

    Parameters
    ----------
    grid : OccupancyGrid
        The (checked) map.
    noise_rate : float
        Λ per metre of the barely distorted noise.
    volume_element : bool
        Whether beams carry the volume element ``r^(n-1)``.
    q : tuple of ndarray, optional
        One or two flat per-cell weights (e.g. ``(q_lo, q_hi)``): the
        conditional kernel, one surface per weight.
    tables : NoiseTables, optional
        Algorithm 2's kernel tables in cell units (:meth:`ScanSetup.tables`).
    buffers : dict, optional
        Large work arrays kept by a caller between maps of one shape.
    reach : float
        The sensor's range in cells (``inf``: unlimited; :meth:`ScanSetup.reach`).

    Surfaces are accumulated in the layouts the kernels use (2-D: four,
    :mod:`rangemi.kernels.layouts`; 3-D: twelve, or three for large grids,
    :mod:`rangemi.kernels.lines3d`) and read with :meth:`total`.
    """

    def __init__(
        self, grid, noise_rate, volume_element, q=None, tables=None, buffers=None, reach=math.inf
    ):
        self.shape = grid.shape
        self.reach = float(reach)
        self.ndim = grid.ndim
        h = grid.resolution
        self.lam_max = noise_rate * h
        self.buffers = {} if buffers is None else buffers
        if self.ndim == 2:
            # the 2-D kernels read and write the grid in four memory layouts
            self.lam_l = self._buffer("lam", (4, grid.size))
            self.logr_l = self._buffer("logr", (4, grid.size))
            rate = np.ascontiguousarray(grid.rate, dtype=np.float64).ravel()
            cell_layouts(rate, h, *self.shape, self.lam_max, self.lam_l, self.logr_l)
            self.lam, self.logr = self.lam_l[0], self.logr_l[0]
        else:
            self.lam, self.logr = cell_terms(grid.rate.ravel() * h, self.lam_max)
        if self.ndim == 3:
            # the 3-D kernels read and write the grid in the layouts of the line
            # frames (12, or 3 for large grids)
            self.layouts_3d = layout_count_3d(self.shape, 3 if tables is None else 2)
            if tables is None:
                self.lam_l = self._layouts_3d("lam", self.lam, self.lam_max)
                self.logr_l = self._layouts_3d("logr", self.logr, 0.0)
        self.scale = h ** (self.ndim - 1) if volume_element else 1.0
        self.volume = volume_element
        self.q = q
        self.count = 1 if q is None else len(q)
        self.chunks = numba.get_num_threads()
        self.noise = tables
        if tables is not None:
            if q is not None:
                raise ValueError(
                    "conditional bounds are implemented for the barely distorted sensor "
                    "(Algorithm 1) only; drop noise= or given="
                )
            self.rate = np.ascontiguousarray(grid.rate.ravel() * h)
            if self.ndim == 3:
                self.rate_l = self._layouts_3d("rate", self.rate, math.inf)
            if self.ndim == 2:
                ny, nx = self.shape
                self.rate_t = np.ascontiguousarray(self.rate.reshape(ny, nx).T).ravel()
                self.idx = np.empty((self.chunks, nx + ny + 4), dtype=np.int64)
                self.wid = np.empty((self.chunks, nx + ny + 4))
        if self.ndim == 2:
            self.out = self._buffer("out", (self.count, 4, grid.size), zero=True)
            if q is not None:
                self.q_l = [layouts(a, self.shape) for a in q]
        else:
            if q is not None:
                raise ValueError("conditional bounds are implemented for 2-D maps only")
            if self.ndim == 3:
                shape = (self.count, self.layouts_3d, layout_size_3d(*self.shape))
            else:
                shape = (self.count, grid.size)
            self.out = self._buffer("out", shape, zero=True)

    def _buffer(self, name, shape, zero=False):
        """A work array of ``shape`` from :attr:`buffers`, made (and kept) if missing."""
        a = self.buffers.get(name)
        if a is None or a.shape != shape:
            a = np.zeros(shape) if zero else np.empty(shape)
            self.buffers[name] = a
        elif zero:
            a.fill(0.0)
        return a

    def _layouts_3d(self, name, flat, ghost):
        """``flat`` (a 3-D grid, C order) in the layouts of :mod:`rangemi.kernels.lines3d`,
        its ghost voxels set to ``ghost``."""
        a = self._buffer(name, (self.layouts_3d, layout_size_3d(*self.shape)))
        fill_layouts_3d(flat, *self.shape, a, ghost)
        return a

    @property
    def cells(self) -> int:
        """Cells of the map."""
        return self.lam.size

    def cost(self) -> float:
        """Estimated seconds (one core) a direction takes: what sizes the batches."""
        if self.noise is None:
            per_cell = COST_PLAIN if self.reach == math.inf else COST_RANGED
        else:
            per_cell = COST_EXACT_BOX if self.noise.exact else COST_NOISY
            if self.reach != math.inf:
                per_cell *= RANGED_NOISY_FACTOR
        return per_cell * self.cells * self.count

    def run(self, dirs, weights):
        """Add the directions ``dirs`` (weights ``dθ``) to the surfaces."""
        dirs = np.ascontiguousarray(dirs, dtype=np.float64)
        weights = np.ascontiguousarray(weights, dtype=np.float64)
        if dirs.shape[0] == 0:
            return
        if self.ndim == 3:
            self._run_3d(dirs, weights)
        elif self.noise is not None:
            self._run_distorted(dirs, weights)
        elif self.ndim == 2:
            self._run_2d(dirs, weights)
        else:
            self._run_3d(dirs, weights)

    def _run_3d(self, dirs, weights):
        nz, ny, nx = self.shape
        t = self.noise
        if t is None:
            sweep3.sweep3d_lines(
                self.lam_l,
                self.logr_l,
                nz,
                ny,
                nx,
                dirs,
                sweep3.opposite_directions_3d(dirs),
                weights,
                self.lam_max,
                self.scale,
                self.out[0],
                self.chunks,
                self.volume,
                self.reach,
            )
            return
        sweep3.sweep3d_lines_distorted(
            self.rate_l,
            nz,
            ny,
            nx,
            dirs,
            weights,
            self.scale,
            self.out[0],
            self.chunks,
            t.kern,
            t.wallv,
            t.params,
            t.cols,
            3 if self.volume else 1,
            self.reach,
        )

    def _run_2d(self, dirs, weights):
        ny, nx = self.shape
        if self.q is None:
            mode = sweep.VOLUME if self.volume else sweep.NO_VOLUME
            q_lo = q_hi = self.lam_l  # not read in these modes
        else:
            mode = sweep.WEIGHTED_PAIR if len(self.q_l) == 2 else sweep.WEIGHTED_ONE
            q_lo, q_hi = self.q_l[0], self.q_l[-1]
        sweep.sweep2d(
            self.lam_l,
            self.logr_l,
            q_lo,
            q_hi,
            ny,
            nx,
            dirs,
            sweep.opposite_directions(dirs),
            weights,
            self.lam_max,
            self.scale,
            self.out[0],
            self.out[-1],
            self.chunks,
            mode,
            self.reach,
        )

    def _run_distorted(self, dirs, weights):
        t = self.noise
        dimension = self.ndim if self.volume else 1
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
            t.cols,
            dimension,
            self.reach,
        )

    def layouts(self, dirs):
        """The memory layouts the kernels write for directions ``dirs``."""
        if self.ndim == 3:
            n = self.layouts_3d
            return {int(storage_3d(frame_3d(*(float(c) for c in u), n)[0], n)) for u in dirs}
        if self.ndim != 2 or self.noise is not None:
            return {0, 2} if self.ndim == 2 else {0}
        ny, nx = self.shape
        return {int(direction_frame(ny, nx, float(u[0]), float(u[1]))[0]) for u in dirs}

    def fold(self, i, touched, prefix, results, events, written):
        """Add surface ``i`` swept since the last fold to ``prefix`` (emptying the
        accumulators), then ``sign * prefix`` to ``results[k]`` for each event;
        rows not yet in the set ``written`` are assigned instead (they start
        uninitialised: no zeroing pass, one page fault per page)."""
        if self.ndim == 2:
            for layout in sorted(touched):
                add_layout(self.out[i], layout, *self.shape, prefix)
        elif self.ndim == 3:
            for layout in sorted(touched):
                add_layout_3d(self.out[i], layout, *self.shape, prefix)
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
            total = np.empty(self.cells)
            merge_layouts(self.out[i], self.shape[0], self.shape[1], total)
            return total
        if self.ndim == 3:
            total = np.empty(self.cells)
            merge_layouts_3d(self.out[i], *self.shape, total)
            return total
        return self.out[i].copy()


#: Directions are swept in at least this many batches: progress is reported (and
#: Ctrl-C lands) between them. Batches depend only on the directions and the
#: estimated work, never on whether anyone watches or on timings, so results are
#: the same with and without progress.
BATCHES = 20
#: ...and in batches of about this much estimated work (seconds on one core), so
#: that Ctrl-C stops a long computation within about a second.
BATCH_SECONDS = 0.25
#: Estimated cost per cell and direction (seconds, one core, generous): Algorithm 1,
#: Algorithm 1 with a range, Algorithm 2 on the node grid, exact uniform noise.
COST_PLAIN, COST_RANGED, COST_NOISY, COST_EXACT_BOX = 6e-9, 15e-9, 3e-7, 4e-6
#: Algorithm 2 with a short range re-runs the cells near each beam's cut (up to ~4x).
RANGED_NOISY_FACTOR = 4.0


def paired_order(dirs):
    """The directions in sweep order with each one followed by its opposite
    (:func:`rangemi.kernels.sweep.opposite_directions`), and the positions at
    which a batch may end without parting a pair."""
    if dirs.shape[1] == 2:
        partner = sweep.opposite_directions(dirs)
    elif dirs.shape[1] == 3:
        partner = sweep3.opposite_directions_3d(dirs)
    else:
        partner = np.full(len(dirs), -1)
    order, ends, seen = [], [], set()
    for i in range(len(dirs)):
        if i in seen:
            continue
        order.append(i)
        seen.add(i)
        j = int(partner[i])
        if j >= 0 and j not in seen:
            order.append(j)
            seen.add(j)
        ends.append(len(order))
    return np.array(order, dtype=np.int64), ends


def batch_stops(ends, n, per_direction=0.0):
    """Stops taken from the allowed batch ``ends``: at least :data:`BATCHES` batches,
    each of at most :data:`BATCH_SECONDS` of estimated work (``per_direction``
    seconds a direction) unless a single pair of directions takes longer."""
    step = max(1, n // BATCHES)
    if per_direction > 0.0:
        step = max(1, min(step, int(BATCH_SECONDS / per_direction)))
    stops, last = set(), 0
    for end in ends:
        if end - last >= step:
            stops.add(end)
            last = end
    stops.add(n)
    return stops


def sweep_all(sweeper, dirs, weights, windows=None, progress=None, span=None):
    """Sweep every direction; with ``windows``, return the per-orientation sums.

    Parameters
    ----------
    sweeper : Sweeper
    dirs, weights : ndarray
        The directions and their ``dθ`` (:func:`directions_and_windows`).
    windows : ViewWindows, optional
        Field-of-view windows: one sum per orientation.
    progress : callable, optional
        ``progress(done, total, label)`` after each batch of directions
        (:mod:`rangemi.progress`).
    span : (int, int), optional
        Sweep only the positions ``[lo, hi)`` of the sweep order
        (:func:`sweep_order`) and return their *partial* sums, unclipped: the
        partial sums of a partition of the positions add up to the full
        result (a batch of a distributed computation).

    Returns
    -------
    list of ndarray
        One per surface of the sweeper, shaped like the grid, or
        ``(K, *shape)`` with windows.
    """
    shape = sweeper.shape
    order, ends = sweep_order(dirs, windows)
    lo, hi = (0, order.size) if span is None else span
    if windows is None:
        events = {}
    else:
        events = windows.events(lo, hi)
        count = windows.start.size
        # without a span every window has an end event, so every row is written
        # (its first event assigns) and the rows need no zeroing
        new = np.zeros if span is not None else np.empty
        results = [new((count, sweeper.cells)) for _ in range(sweeper.count)]
        written = [set(range(count)) if span is not None else set() for _ in results]
        # running sums of the surfaces over the directions swept so far; the
        # sweeper's accumulators are folded into them (and emptied) at events
        prefix = [np.zeros(sweeper.cells) for _ in range(sweeper.count)]
        touched = set()
    # stop at every event and between batches (progress, interrupts)
    inside = [e for e in ends if lo < e <= hi]
    stops = batch_stops([e - lo for e in inside], hi - lo, sweeper.cost())
    stops = {lo + s for s in stops} | set(events)
    done = lo
    for stop in sorted(s for s in stops if s > lo):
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
            progress(done - lo, hi - lo, "directions")
    if windows is None:
        return [sweeper.total(i).reshape(shape) for i in range(sweeper.count)]
    if span is None:
        # rounding can leave tiny negative window sums: clip in place (the result
        # is K surfaces, often hundreds of megabytes)
        for r in results:
            np.maximum(r, 0.0, out=r)
    return [r.reshape((-1, *shape)) for r in results]


def sweep_order(dirs, windows=None):
    """The directions' sweep order and the positions where a batch may end:
    opposite pairs kept together (:func:`paired_order`), or the windows' order
    (every position) for fields of view."""
    if windows is None:
        return paired_order(dirs)
    return windows.order, range(1, windows.order.size + 1)


def surface(grid, setup, progress=None, buffers=None):
    """The MI surface (or stack of views) of a 2-D or 3-D ``grid`` for ``setup``.

    Parameters
    ----------
    grid : OccupancyGrid
        A checked map of ``setup.ndim`` dimensions.
    setup : ScanSetup
    progress : Progress, optional
    buffers : dict, optional
        Work arrays kept between maps of one shape (:class:`rangemi.SurfacePlan`).
    """
    if setup.windows is not None:  # K surfaces: refused before allocating them
        check_cells((setup.windows.start.size, *grid.shape), "the MI at every orientation")
    sweeper = Sweeper(
        grid,
        setup.noise_rate,
        setup.volume_element,
        tables=setup.tables(grid.resolution),
        buffers=buffers,
        reach=setup.reach(grid.resolution),
    )
    result = sweep_all(sweeper, setup.dirs, setup.weights, setup.windows, progress)[0]
    return result[0] if setup.single else result
