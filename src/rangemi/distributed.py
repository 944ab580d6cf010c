"""Beyond one machine: MI surfaces and experiment grids on dask.distributed.

Both decompose exactly:

* an MI surface is a sum over beam directions, so the directions are cut into
  batches (whole opposite pairs; for fields of view, ranges of the windows'
  order whose partial window sums add up), each worker sweeps its batches on
  the map it received once (scattered, not sent per task) and the client adds
  the partial surfaces: :func:`mutual_information`, :class:`DistributedPlan`
  (the map goes to the cluster once per call, as a task whose result the
  batches share, so a worker's death loses nothing);
* an exploration grid is a set of independent runs (world, planner, start),
  one task each, the client writing every file: :func:`run_grid`.

A worker that dies has its tasks re-run elsewhere by the scheduler (dask
retries them), so nothing is lost.

numba in dask, done right (:func:`connect` and :func:`local_cluster` do it):

* one numba thread per dask thread — every task of this module starts with
  ``numba.set_num_threads(1)`` (:func:`one_numba_thread`), and
  ``NUMBA_NUM_THREADS=1`` goes into every local worker's environment as the
  nanny's ``env`` so that no idle numba threads are launched. The variable
  alone is not enough: a worker process imports the client's main module
  before it sets ``env``, and a script that imports numba (or rangemi's
  kernels) at its top has fixed numba's thread count by then (measured: two
  numba threads per worker, two workers 1.6x instead of about 1.9x on two
  cores). Not through ``distributed.nanny.pre-spawn-environ``: the nanny
  writes that into the *client's* ``os.environ`` too, and numba in the client
  then refuses to compile anything once its own threads run;
* a shared ``NUMBA_CACHE_DIR``, so that workers load the compiled kernels
  instead of each compiling them.

Needs the optional extra ``pip install "rangemi[dask]"``.
"""

from __future__ import annotations

import math
import os
from contextlib import contextmanager

import numpy as np

from ._validation import check_int
from .defaults import DEFAULT_NOISE_RATE
from .grid import check_grid
from .mi.engine import ScanSetup, Sweeper, sweep_all, sweep_order
from .progress import as_progress

__all__ = [
    "DistributedPlan",
    "connect",
    "local_cluster",
    "mutual_information",
    "one_numba_thread",
    "run_grid",
    "session",
]

#: How long :func:`connect` waits for a scheduler to answer (seconds).
CONNECT_TIMEOUT = 10.0

_EXTRA = 'the dask scheduler needs the optional extra: pip install "rangemi[dask]"'


def _distributed():
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(_EXTRA) from exc
    return distributed


def _worker_environment(cache_dir=None) -> dict:
    """What every worker process needs before it imports numba: one numba thread,
    and the client's numba cache (``cache_dir``, else the client's
    ``NUMBA_CACHE_DIR``; else numba's default, beside the package's sources,
    which the workers share anyway)."""
    env = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    cache = cache_dir or os.environ.get("NUMBA_CACHE_DIR")
    if cache:
        env["NUMBA_CACHE_DIR"] = str(cache)
    return env


def local_cluster(workers: int, *, cache_dir=None, memory_limit="auto"):
    """A ``distributed.Client`` on a fresh LocalCluster of ``workers`` processes with
    one thread each (and one numba thread each, a shared numba cache).

    ``client.shutdown()`` stops the cluster with the client.
    """
    distributed = _distributed()

    workers = check_int(workers, "workers", minimum=1)
    cluster = distributed.LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        memory_limit=memory_limit,
        dashboard_address=":0",  # a free port: None meant the fixed 8787, and a second
        # cluster on the machine (another process, a parallel test) then failed to start
        env=_worker_environment(cache_dir),
    )
    return distributed.Client(cluster)


def connect(scheduler: str, *, timeout: float = CONNECT_TIMEOUT):
    """A client for ``scheduler``: ``"local:N"`` (a LocalCluster of N one-thread
    workers) or a scheduler address such as ``"tcp://host:8786"``.

    Raises
    ------
    ValueError
        The spec is neither, or the scheduler does not answer within
        ``timeout`` seconds (default :data:`CONNECT_TIMEOUT`).
    """
    _distributed()
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise ValueError(f"scheduler must be 'local:N' or an address, got {scheduler!r}")
    text = scheduler.strip()
    if text.startswith("local:") or text == "local":
        count = text.partition(":")[2] or str(os.cpu_count() or 1)
        try:
            workers = int(count)
        except ValueError:
            raise ValueError(f"'local:N' needs a number of workers, got {scheduler!r}") from None
        return local_cluster(workers)
    if "://" not in text:
        raise ValueError(
            f"scheduler {scheduler!r} is neither 'local:N' nor an address like tcp://host:8786"
        )
    distributed = _distributed()
    try:
        return distributed.Client(text, timeout=f"{timeout}s")
    except (OSError, TimeoutError) as exc:
        raise ValueError(
            f"no dask scheduler answered at {text} within {timeout:g} s; start one "
            "(dask scheduler) or use --scheduler local:N"
        ) from exc


def _held(client, value):
    """``value`` on the cluster, sent once and shared by the tasks that need it.

    A task that returns it (not a plain scatter): the scheduler keeps the recipe,
    so if the worker holding it dies it is rebuilt elsewhere instead of lost.
    """
    return client.submit(_identity, value, pure=False)


def _identity(value):
    return value


def one_numba_thread() -> None:
    """Run this thread's numba kernels on one numba thread (the first call of every
    task here: dask's threads are the parallelism; numba's thread count is per
    calling thread)."""
    import numba

    numba.set_num_threads(1)


@contextmanager
def session(scheduler: str, *, timeout: float = CONNECT_TIMEOUT):
    """``with session("local:2") as client:`` — :func:`connect`, then on leaving:
    a LocalCluster it made is shut down, a remote scheduler only disconnected."""
    local = isinstance(scheduler, str) and scheduler.strip().startswith("local")
    client = connect(scheduler, timeout=timeout)
    try:
        yield client
    finally:
        if local:
            client.shutdown()
        else:
            client.close()


# ---------------------------------------------------------------------- MI surfaces
def _batches(setup, workers):
    """Position ranges ``[lo, hi)`` of the sweep order: one per worker, whole
    pairs of opposite directions (full circles).

    One batch per worker because a batch's fixed cost is large: its worker
    lays the map out for the kernels (on a 4096² map about a second and 1 GB
    of writes) and sends back a whole surface; with four batches per worker
    two workers ran 4096² x 200 beams only 1.33x faster than one process
    (benchmarks/bench_distributed.py). Directions cost about the same, so equal
    counts balance the workers.
    """
    order, ends = sweep_order(setup.dirs, setup.windows)
    n = order.size
    wanted = max(1, workers)
    per = max(1, math.ceil(n / wanted))
    cuts, last = [], 0
    for e in ends:
        if e - last >= per:
            cuts.append(e)
            last = e
    if not cuts or cuts[-1] != n:
        cuts.append(n)
    starts = [0, *cuts[:-1]]
    return list(zip(starts, cuts, strict=True))


def _partial(grid, setup, span, tables_unit):
    """One batch on a worker: the partial surface (or window sums) of ``span``."""
    one_numba_thread()
    sweeper = Sweeper(
        grid,
        setup.noise_rate,
        setup.volume_element,
        tables=setup.tables(tables_unit),
        reach=setup.reach(grid.resolution),
    )
    return sweep_all(sweeper, setup.dirs, setup.weights, setup.windows, span=span)[0]


class DistributedPlan:
    """MI surfaces of maps of one shape on a dask cluster (like :class:`rangemi.SurfacePlan`).

    The scan's directions, windows and noise tables are fixed once; every call
    scatters the map to the workers once and sums the partial surfaces of the
    direction batches. ``plan(grid)`` equals ``rangemi.mutual_information(grid,
    ...)`` for the same arguments up to the order of the floating-point sums
    (1e-12 relative).

    Parameters
    ----------
    shape : tuple of int
        ``(rows, cols)`` or ``(layers, rows, cols)``.
    beams, fov, orientations, noise_rate, noise, step, volume_element, max_range
        As in :func:`rangemi.mutual_information`.
    client : distributed.Client
        The cluster (:func:`connect`, :func:`local_cluster`).
    """

    def __init__(
        self,
        shape,
        beams=None,
        *,
        client,
        fov=None,
        orientations=None,
        noise_rate=DEFAULT_NOISE_RATE,
        noise=None,
        step=None,
        volume_element=True,
        max_range=None,
    ):
        _distributed()
        shape = tuple(int(n) for n in shape)
        if len(shape) not in (2, 3):
            raise ValueError("shape must be (rows, cols) or (layers, rows, cols)")
        self.shape = shape
        self.client = client
        self._setup = ScanSetup(
            len(shape),
            beams,
            fov=fov,
            orientations=orientations,
            noise_rate=noise_rate,
            noise=noise,
            step=step,
            volume_element=volume_element,
            max_range=max_range,
        )

    def __call__(self, grid, progress=None) -> np.ndarray:
        """The MI surface of ``grid`` (nats·m^(n-1)), computed by the cluster."""
        distributed = _distributed()
        grid = check_grid(grid)
        if grid.shape != self.shape:
            raise ValueError(f"this plan is for maps of shape {self.shape}, got {grid.shape}")
        progress = as_progress(progress)
        workers = max(1, len(self.client.scheduler_info()["workers"]))
        spans = _batches(self._setup, workers)
        remote = _held(self.client, grid)
        setup = _held(self.client, self._setup)
        futures = [
            self.client.submit(_partial, remote, setup, span, grid.resolution, pure=False)
            for span in spans
        ]
        total = None
        for done, future in enumerate(distributed.as_completed(futures), start=1):
            part = future.result()
            if total is None:
                total = part
            else:
                total += part
            if progress is not None:
                progress(done, len(futures), "direction batches")
        if self._setup.windows is not None:
            np.maximum(total, 0.0, out=total)
        return total[0] if self._setup.single else total


def mutual_information(grid, beams=None, *, client, progress=None, **options) -> np.ndarray:
    """:func:`rangemi.mutual_information` of a 2-D or 3-D ``grid`` on a dask cluster.

    Parameters
    ----------
    grid : OccupancyGrid
        A 2-D or 3-D map (1-D maps have two beams: compute them locally).
    beams : int, optional
        As in :func:`rangemi.mutual_information`.
    client : distributed.Client
        The cluster (:func:`connect`).
    progress : callable, optional
        ``progress(done, total, label)`` as direction batches complete.
    **options
        ``fov``, ``orientations``, ``noise_rate``, ``noise``, ``step``,
        ``volume_element``, ``max_range``: as in :func:`rangemi.mutual_information`.

    Returns
    -------
    numpy.ndarray
        The surface (or ``(orientations, *shape)``), equal to the local result up
        to the order of the floating-point sums.
    """
    grid = check_grid(grid)
    if grid.ndim == 1:
        raise ValueError("a 1-D map has two beams: compute it with rangemi.mutual_information")
    return DistributedPlan(grid.shape, beams, client=client, **options)(grid, progress)


# ---------------------------------------------------------------------- exploration grids
def _explore_task(world, config):
    from .explore.run import explore

    one_numba_thread()
    result = explore(world, config)
    return result


def run_grid(worlds, planners, seeds, base, *, client, on_result=None, progress=None):
    """:func:`rangemi.explore.run_grid` with every run a task on ``client``.

    Runs are independent and seeded exactly as in the serial grid, so the rows
    (and the tables made from them) are identical; results come back to the
    client, which alone calls ``on_result`` (e.g. to write the run's files).
    A run whose worker dies is re-run on another (dask retries it). With
    ``client=None`` the runs are made here, one after another
    (:func:`rangemi.explore.run_grid` itself; dask is not needed).

    Returns
    -------
    list of dict
        Per run: world, planner, seed, summary and log, in the serial grid's order.
    """
    from dataclasses import replace

    if client is None:
        from .explore.compare import run_grid as serial_grid

        return serial_grid(worlds, planners, seeds, base, on_result=on_result, progress=progress)
    distributed = _distributed()
    progress = as_progress(progress)
    seeds = list(range(seeds)) if isinstance(seeds, int) else list(seeds)
    if not seeds:
        raise ValueError("seeds must name at least one start")
    keys, futures = [], []
    remote = {w.name: _held(client, w) for w in worlds}
    for world in worlds:
        for seed in seeds:
            for planner in planners:
                cfg = replace(base, planner=planner, seed=seed, start=None)
                keys.append((world.name, planner, seed))
                futures.append(client.submit(_explore_task, remote[world.name], cfg, pure=False))
    index = {f.key: i for i, f in enumerate(futures)}
    rows = [None] * len(futures)
    for done, future in enumerate(distributed.as_completed(futures), start=1):
        result = future.result()
        i = index[future.key]
        name, planner, seed = keys[i]
        if on_result is not None:
            on_result(result)
        rows[i] = {
            "world": name,
            "planner": planner,
            "seed": seed,
            "summary": result.summary,
            "log": result.log,
        }
        if progress is not None:
            progress(done, len(futures), f"{name}/{planner}/{seed}")
    return rows
