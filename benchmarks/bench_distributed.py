"""rangemi.distributed against one process: an MI surface and an exploration grid.

Run: ``python benchmarks/bench_distributed.py [--size 4096] [--beams 200] [--workers 2]
[--runs 60] [--world 96]``.

* **surface**: ``rangemi.mutual_information`` of a random ``--size``² map (60 % free,
  30 % unknown, 10 % occupied, 5 cm cells), ``--beams`` beams, in this process with
  one numba thread, against :func:`rangemi.distributed.mutual_information` on a
  LocalCluster of ``--workers`` one-thread workers (the map sent once); wall
  clock of each, best of ``--repeat``, the two alternating; the largest resident
  memory of a worker (RSS, from the workers' own ``psutil``) and the result's
  largest difference from the local one;
* **grid**: ``--runs`` exploration runs (generated rooms worlds, frontier and rate
  planners, 8 m) serially in this process against
  :func:`rangemi.distributed.run_grid` on the same cluster.

Both sides compile or load the numba kernels before timing (a warm-up call).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numba
import numpy as np

import rangemi
from rangemi import distributed as rd
from rangemi.explore import ExplorationConfig, explore, generate_world


def _rss():
    import psutil

    return psutil.Process().memory_info().rss


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=4096)
    ap.add_argument("--beams", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--world", type=int, default=96, help="cells per side of the worlds")
    ap.add_argument("--no-surface", action="store_true")
    args = ap.parse_args()
    numba.set_num_threads(1)
    rng = np.random.default_rng(0)
    p = rng.choice([0.0, np.nan, 1.0], p=[0.6, 0.3, 0.1], size=(args.size, args.size))
    grid = rangemi.OccupancyGrid.from_occupancy(p, 0.05)
    client = rd.local_cluster(args.workers)
    try:
        if not args.no_surface:
            _surface(args, grid, p, client)
        _grid_runs(args, client)
    finally:
        client.shutdown()


def _surface(args, grid, p, client):
    """One surface locally and on the cluster, alternating."""
    small = rangemi.OccupancyGrid.from_occupancy(p[:64, :64], 0.05)
    rangemi.mutual_information(small, 8)
    rd.mutual_information(small, 8, client=client)
    local, dist = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        want = rangemi.mutual_information(grid, args.beams)
        local.append(time.perf_counter() - t)
        t = time.perf_counter()
        got = rd.mutual_information(grid, args.beams, client=client)
        dist.append(time.perf_counter() - t)
    rss = max(client.run(_rss).values())
    diff = float(np.abs(got - want).max() / want.max())
    print(
        f"surface {args.size}² x {args.beams} beams: one process {min(local):.1f} s, "
        f"{args.workers} workers {min(dist):.1f} s ({min(local) / min(dist):.2f}x); "
        f"largest worker RSS {rss / 2**30:.2f} GiB (map {grid.rate.nbytes / 2**30:.2f} GiB "
        f"as float64); max |difference| {diff:.1e} of the maximum"
    )


def _warm_explore():
    """One tiny run: loads the exploration kernels in this process."""
    explore(generate_world("rooms", (24, 24), 0.25, seed=0), ExplorationConfig(beams=24))


def _grid_runs(args, client):
    """The same grid of runs serially here and as tasks on the cluster."""
    _warm_explore()
    client.run(_warm_explore)
    shape = (args.world, args.world)
    worlds = [generate_world("rooms", shape, 0.2, seed=s) for s in range(args.runs // 2)]
    base = ExplorationConfig(max_range=8.0, beams=60)
    planners = ["frontier", "rate"]
    t = time.perf_counter()
    for w in worlds:
        for pl in planners:
            explore(w, replace(base, planner=pl, seed=0, start=None))
    serial = time.perf_counter() - t
    t = time.perf_counter()
    rd.run_grid(worlds, planners, 1, base, client=client)
    parallel = time.perf_counter() - t
    print(
        f"grid of {len(worlds) * len(planners)} runs: one process {serial:.1f} s, "
        f"{args.workers} workers {parallel:.1f} s ({serial / parallel:.2f}x)"
    )


if __name__ == "__main__":
    main()
