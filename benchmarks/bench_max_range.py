"""What a sensor range costs: surfaces, views and conditional bounds with and without it.

Run:  python benchmarks/bench_max_range.py [--maps ../shared/maps] [--repeat 3]

building_31_incomplete (648 x 693 cells of 5 cm), 200 beams, one numba thread,
CPU time of the process, best of ``--repeat`` rounds in which every case runs
once (cases alternate, so a busy spell of a shared machine falls on all of
them). Prints each case's time and its ratio to the unlimited case of its
kind. Targets (issue 15): r_max = 2, 8 and 30 m each <= 1.5x the unlimited
surface, flat in r_max; 36 orientations of a 90° view with max_range <= 1.5x
the unlimited views.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numba
import numpy as np

import rangemi

RANGES = (None, 2.0, 8.0, 30.0)


def cases(grid, beams):
    """``{(kind, r_max): callable}``, every plan built (and compiled) beforehand."""
    out = {}
    given = [(10.0, 10.0), (20.0, 15.0)]
    for r in RANGES:
        plan = rangemi.SurfacePlan(grid.shape, beams, max_range=r)
        views = rangemi.SurfacePlan(
            grid.shape, beams, fov=math.pi / 2, orientations=36, max_range=r
        )
        out[("surface", r)] = lambda plan=plan: plan(grid)
        out[("views 36 x 90°", r)] = lambda views=views: views(grid)
        out[("upper bound, 2 scans", r)] = lambda r=r: rangemi.conditional_mutual_information(
            grid, given, beams, max_range=r, bound="upper"
        )
    for fn in out.values():
        fn()
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--maps", type=Path, default=Path(__file__).resolve().parents[1] / ".." / "shared" / "maps"
    )
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--beams", type=int, default=200)
    args = parser.parse_args()
    numba.set_num_threads(1)
    grid = rangemi.load_map(args.maps / "building_31_incomplete.yaml", values="metre")
    print(f"building_31_incomplete {grid.shape[0]} x {grid.shape[1]}, {args.beams} beams, 1 thread")
    todo = cases(grid, args.beams)
    best = {key: np.inf for key in todo}
    for _ in range(args.repeat):
        for key, fn in todo.items():
            t0 = time.process_time()
            fn()
            best[key] = min(best[key], time.process_time() - t0)
    for kind in dict.fromkeys(k for k, _ in todo):
        base = best[(kind, None)]
        row = ", ".join(
            f"{'unlimited' if r is None else f'{r:g} m'} {best[(kind, r)]:.3f} s"
            f" ({best[(kind, r)] / base:.2f}x)"
            for r in RANGES
        )
        print(f"  {kind:22s} {row}")


if __name__ == "__main__":
    main()
