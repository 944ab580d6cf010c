"""Algorithm 2 speed: ns per cell·beam with Gaussian noise (issue 5).

Run:  PYTHONPATH=src python benchmarks/bench_noise.py [--maps ../shared/maps] [--repeat 5]
      [--beams 100] [--truncate 6] [--step 0.25] [--uniform HALF_WIDTH [--grid]]
      (or set RANGEMI_SHARED_MAPS)

Map: ``classroom_incomplete_small`` (90 x 90, read with ``values="metre"``:
grey level = vacancy per metre, resolution 1 m), σ = 1 cell (truncated at
``--truncate`` σ, default 6 like :class:`rangemi.GaussianNoise`; 4 is the
thesis's), integration step ``--step`` cells (default 0.25), one core.
``--uniform D`` times uniform noise of half-width ``D`` cells instead: by
default integrated exactly between its kinks (``kernels.box``), with
``--grid`` on the node grid at its default step ``Δ/64``. Prints

* the full map: every cell, ``--beams`` directions, through
  :func:`rangemi.mi.information.distorted_mutual_information` on one thread (and
  ``rangemi.mutual_information(grid, beams, noise=...)`` once it takes it);
* the line kernel alone on the rows of the map (ns per cell);
* Algorithm 1 on the same map and core, and the ratio;
* the thesis author's C++ Algorithm 2 for reference: ~3.9 µs per cell·beam
  (SPEC §10); the target is <= 200 ns.

Best of ``--repeat`` runs (CPU time of this process, one thread). The machine
may be shared: ratios measured in the same run hold better than absolutes.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np

import rangemi
from rangemi._numba import jit
from rangemi.kernels.distorted import STATE, WORK_ROWS, distorted_line
from rangemi.mi.information import distorted_mutual_information
from rangemi.mi.noise import GaussianNoise, UniformNoise, noise_tables

AUTHOR_CPP_NS = 3900.0
TARGET_NS = 200.0


@jit(cache=False)
def _rows(rate2d, kern, wallv, params, st, work, out):
    ny, nx = rate2d.shape
    w = np.ones(nx)
    for y in range(ny):
        distorted_line(rate2d[y], w, nx, 2, 1.0, kern, wallv, params, st, work, out[y])


def best_cpu(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_maps = os.environ.get(
        "RANGEMI_SHARED_MAPS", Path(__file__).parents[1] / ".." / "shared" / "maps"
    )
    ap.add_argument("--maps", type=Path, default=Path(default_maps))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--beams", type=int, default=100)
    ap.add_argument("--truncate", type=float, default=6.0, help="Gaussian truncation, in σ")
    ap.add_argument("--step", type=float, default=0.25, help="integration step, in cells")
    ap.add_argument("--uniform", type=float, default=None, help="uniform noise, Δ in cells")
    ap.add_argument("--grid", action="store_true", help="uniform noise on the node grid")
    args = ap.parse_args(argv)
    path = args.maps / "classroom_incomplete_small.yaml"
    grid = rangemi.load_map(path, values="metre")
    ny, nx = grid.shape
    h = grid.resolution
    beams = args.beams
    numba.set_num_threads(1)
    if args.uniform is None:
        noise = GaussianNoise(1.0 * h, truncate=args.truncate)
        step = args.step * h
        what = f"sigma = 1 cell (truncated at {noise.truncate:g} sigma)"
    else:
        noise = UniformNoise(args.uniform * h, exact=not args.grid)
        step = None
        what = f"uniform noise, half-width {args.uniform:g} cell"
    tables = noise_tables(noise, step, unit=h)  # cell units, for the line kernel
    how = "exact between kinks" if tables.exact else f"step {tables.step:g} cell"
    print(f"classroom_incomplete_small: {ny} x {nx} cells, {beams} beams, {what}, {how}, 1 thread")
    free = np.mean(grid.rate == 0)
    occupied = np.mean(np.isinf(grid.rate))
    print(
        f"  cells: {free:.0%} free, {occupied:.0%} occupied, {1 - free - occupied:.0%} partly "
        "free (only these cost a window)"
    )

    def full_map():
        return distorted_mutual_information(grid, beams, noise=noise, step=step)

    t0 = time.perf_counter()
    full_map()
    print(f"  first call (compile or cache load + run): {time.perf_counter() - t0:.1f} s")
    t_map = best_cpu(full_map, args.repeat)
    ns_map = t_map / (grid.size * beams) * 1e9
    print(
        f"  full map, distorted_mutual_information: {t_map:.3f} s = {ns_map:.1f} ns per "
        f"cell·beam  (target <= {TARGET_NS:.0f}; the author's C++ ~{AUTHOR_CPP_NS:.0f}: "
        f"{AUTHOR_CPP_NS / ns_map:.0f}x faster)"
    )
    try:
        rangemi.mutual_information(grid, beams, noise=noise)
    except TypeError:
        pass  # mutual_information does not take noise= yet
    else:
        t_api = best_cpu(lambda: rangemi.mutual_information(grid, beams, noise=noise), args.repeat)
        print(
            f"  full map via mutual_information(noise=...): {t_api:.3f} s = "
            f"{t_api / (grid.size * beams) * 1e9:.1f} ns per cell·beam"
        )
    rate2d = np.ascontiguousarray(grid.rate * h)
    st = np.zeros(STATE)
    work = np.zeros((WORK_ROWS, tables.cols))
    rows_out = np.zeros((ny, nx))
    _rows(rate2d, tables.kern, tables.wallv, tables.params, st, work, rows_out)
    reps = max(1, beams // 10)

    def rows():
        for _ in range(reps):
            _rows(rate2d, tables.kern, tables.wallv, tables.params, st, work, rows_out)

    t_rows = best_cpu(rows, args.repeat) / reps
    print(f"  line kernel on the {ny} rows: {t_rows / grid.size * 1e9:.1f} ns per cell")
    rangemi.mutual_information(grid, beams)
    t_a1 = best_cpu(lambda: rangemi.mutual_information(grid, beams), args.repeat)
    ns_a1 = t_a1 / (grid.size * beams) * 1e9
    print(
        f"  Algorithm 1, same map and thread: {ns_a1:.2f} ns per cell·beam; Algorithm 2 / "
        f"Algorithm 1 = {ns_map / ns_a1:.0f}x (the author's C++: ~200x)"
    )


if __name__ == "__main__":
    main()
