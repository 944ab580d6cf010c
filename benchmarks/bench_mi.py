"""Algorithm 1 speed: ns per cell·beam on building_31 (2-D) and a 3-D voxel grid.

Run:  python benchmarks/bench_mi.py [--maps ../shared/maps] [--repeat 3]

Prints first-call time (compile or cache load), then the best of ``--repeat``
runs on 1 thread (CPU time of the process, robust on a busy machine, and
wall time) and on all threads (wall time); the speed-up compares wall times.
Both a fresh ``mutual_information`` call and a reused ``SurfacePlan`` (the
directions and work arrays kept between maps of one shape, as an exploration
loop uses it) are timed. Targets (issue 3): <= 5 ns per cell·beam on one core
for building_31 with 200 beams, and >= 1.7x faster on 2 cores.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numba
import numpy as np

import rangemi


def best_time(fn, repeat, clock):
    best = np.inf
    for _ in range(repeat):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best


def report(name, grid, beams, repeat):
    cells = grid.size
    t0 = time.perf_counter()
    rangemi.mutual_information(grid, beams)
    first = time.perf_counter() - t0
    threads = numba.config.NUMBA_NUM_THREADS
    plan = rangemi.SurfacePlan(grid.shape, beams)
    plan(grid)
    print(f"{name}: {' x '.join(map(str, grid.shape))} cells, {beams} beams")
    print(f"  first call (compile or cache load + run): {first:.2f} s")
    for label, run in (
        ("mutual_information", lambda: rangemi.mutual_information(grid, beams)),
        ("SurfacePlan, reused", lambda: plan(grid)),
    ):
        one = one_wall = many = np.inf
        # 1-thread and all-thread runs alternate, so that a busy spell of a
        # shared machine does not fall on one of them only; the best is kept
        for _ in range(repeat):
            numba.set_num_threads(1)
            one = min(one, best_time(run, 1, time.process_time))
            one_wall = min(one_wall, best_time(run, 1, time.perf_counter))
            numba.set_num_threads(threads)
            many = min(many, best_time(run, 1, time.perf_counter))
        ns1 = one / (cells * beams) * 1e9
        nsn = many / (cells * beams) * 1e9
        print(f"  {label}:")
        print(
            f"    1 thread : {one:.3f} s CPU = {ns1:.2f} ns per cell·beam ({one_wall:.3f} s wall)"
        )
        print(
            f"    {threads} threads: {many:.3f} s wall = {nsn:.2f} ns per cell·beam"
            f"  (speed-up {one_wall / many:.2f}x, wall over wall)"
        )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--maps", type=Path, default=Path(__file__).resolve().parents[1] / ".." / "shared" / "maps"
    )
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-3d", action="store_true")
    args = parser.parse_args()
    b31 = args.maps / "building_31_incomplete.yaml"
    if b31.exists():
        grid = rangemi.load_map(b31, values="metre")
        report("building_31_incomplete", grid, 200, args.repeat)
    else:
        print(f"{b31} not found: pass --maps DIR")
    if not args.skip_3d:
        rng = np.random.default_rng(0)
        p = np.where(rng.random((64, 128, 128)) < 0.6, 0.0, np.nan)
        p[:, :, 60:62] = 1.0
        grid = rangemi.OccupancyGrid.from_occupancy(p, 0.1, unknown=2.0)
        report("random voxels", grid, 1000, 1)


if __name__ == "__main__":
    main()
