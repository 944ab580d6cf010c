"""Fields of view and conditional bounds: cost relative to one full-circle surface.

Run:  python benchmarks/bench_views.py [--maps ../shared/maps] [--repeat 3]

Targets (issue 4): all 64 orientations of a 90° sensor on building_31 (200
beams over the full circle) cost <= 2.5x one full-circle surface; conditioning
on 5 given scans adds <= 30 % to one surface. Times are the best of
``--repeat`` runs, CPU time of the process on one numba thread (robust on a
shared machine), and wall time on all threads. The one-thread figure is also
given in user time alone: the 64 orientations return a fresh 230 MB array, and
on some machines the kernel's work of faulting it in (huge-page compaction)
adds up to 0.5 s of system time, varying from run to run.
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from pathlib import Path

import numba
import numpy as np

import rangemi


def cpu_times(fn):
    """``(user + system, user)`` seconds of the process over one call."""
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    fn()
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    user = r1.ru_utime - r0.ru_utime
    return user + (r1.ru_stime - r0.ru_stime), user


def wall_time(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--maps", type=Path, default=Path(__file__).resolve().parents[1] / ".." / "shared" / "maps"
    )
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    grid = rangemi.load_map(args.maps / "building_31_incomplete.yaml", values="metre")
    free = np.argwhere(grid.vacancy.ravel().reshape(grid.shape) == 1.0)
    rng = np.random.default_rng(0)
    given = grid.cell_to_world(free[rng.choice(len(free), 5, replace=False)])
    cases = {
        "one full-circle surface": lambda: rangemi.mutual_information(grid, 200),
        "64 orientations, 90° fov": lambda: rangemi.mutual_information(
            grid, 200, fov=math.pi / 2, orientations=64
        ),
        "conditional bounds, 5 given scans": lambda: rangemi.conditional_mutual_information(
            grid, given, 200
        ),
        "one conditional bound (upper)": lambda: rangemi.conditional_mutual_information(
            grid, given, 200, bound="upper"
        ),
    }
    for fn in cases.values():  # compile / load caches
        fn()
    threads = numba.config.NUMBA_NUM_THREADS
    print(f"building_31_incomplete {grid.shape[0]} x {grid.shape[1]}, 200 beams")
    one = dict.fromkeys(cases, np.inf)
    user = dict.fromkeys(cases, np.inf)
    many = dict.fromkeys(cases, np.inf)
    # the cases alternate within each repeat, so that a busy spell of a shared
    # machine does not fall on one of them only; the best of each is kept
    for _ in range(args.repeat):
        for label, fn in cases.items():
            numba.set_num_threads(1)
            total, used = cpu_times(fn)
            one[label] = min(one[label], total)
            user[label] = min(user[label], used)
            numba.set_num_threads(threads)
            many[label] = min(many[label], wall_time(fn))
    first = next(iter(cases))
    for label in cases:
        print(
            f"  {label:34s} 1 thread {one[label]:6.3f} s ({one[label] / one[first]:.2f}x; "
            f"user {user[label] / user[first]:.2f}x)   "
            f"{threads} threads {many[label]:6.3f} s ({many[label] / many[first]:.2f}x)"
        )


if __name__ == "__main__":
    main()
