"""Algorithm 2 speed: ns per cell·beam with Gaussian noise (issue 5).

Run:  PYTHONPATH=src python benchmarks/bench_noise.py [--maps ../shared/maps] [--repeat 5]
      [--beams 100]   (or set RANGEMI_SHARED_MAPS)

Map: ``classroom_incomplete_small`` (90 x 90, read with ``values="metre"``:
grey level = vacancy per metre, resolution 1 m), σ = 1 cell (truncated at
4σ), integration step 0.25 cell, one core. Prints

* the full map: every cell, ``--beams`` directions, through
  ``rangemi.mutual_information(grid, beams, noise=...)`` when it accepts
  ``noise=``, else through a serial sweep of the same parallel lines built
  here from the line kernel (:func:`rangemi.kernels.distorted.distorted_trace_line_2d`);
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
from rangemi.geometry import beam_directions
from rangemi.kernels.distorted import (
    STATE,
    WORK_ROWS,
    distorted_line,
    distorted_trace_line_2d,
    work_columns,
)
from rangemi.kernels.sweep import LINE_OFFSET, line_layout_2d, y_major
from rangemi.noise import GaussianNoise, noise_tables

AUTHOR_CPP_NS = 3900.0
TARGET_NS = 200.0


@jit(cache=False)
def _serial_sweep(rate, rate_t, ny, nx, dirs, weights, out, out_t, idx, wid, kern, wallv, params,
                  st, work):
    """Every line of every direction, one after the other (the layout of sweep2d)."""
    for d in range(dirs.shape[0]):
        wt = weights[d]
        transposed = y_major(dirs[d, 0], dirs[d, 1])
        off = LINE_OFFSET if abs(dirs[d, 0]) == abs(dirs[d, 1]) else 0.0
        if transposed:
            ux, uy, my, mx, off = dirs[d, 1], dirs[d, 0], nx, ny, -off
        else:
            ux, uy, my, mx = dirs[d, 0], dirs[d, 1], ny, nx
        count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, ux, uy, off)
        for k in range(count):
            s = s_first + k * spacing
            x0 = cx - s * uy + far * ux
            y0 = cy + s * ux + far * uy
            if transposed:
                distorted_trace_line_2d(rate_t, my, mx, ux, uy, x0, y0, wt, out_t, idx, wid,
                                        kern, wallv, params, st, work, 2)
            else:
                distorted_trace_line_2d(rate, my, mx, ux, uy, x0, y0, wt, out, idx, wid, kern,
                                        wallv, params, st, work, 2)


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
    args = ap.parse_args(argv)
    path = args.maps / "classroom_incomplete_small.yaml"
    grid = rangemi.OccupancyGrid.load(path, values="metre")
    ny, nx = grid.shape
    h = grid.resolution
    beams = args.beams
    numba.set_num_threads(1)
    sigma = 1.0 * h
    noise = GaussianNoise(sigma)
    # cell units: rates λh, widths in cells, the noise in cells
    tables = noise_tables(noise, 0.25 * h, unit=h)
    rate = np.ascontiguousarray(grid.rate.ravel() * h)
    rate_t = np.ascontiguousarray(grid.rate.T.ravel() * h)
    rate2d = np.ascontiguousarray(grid.rate * h)
    dirs, weights = beam_directions(2, beams)
    room = nx + ny + 4
    idx = np.empty(room, np.int64)
    wid = np.empty(room)
    st = np.zeros(STATE)
    work = np.zeros((WORK_ROWS, work_columns(tables.K)))
    out = np.zeros(grid.size)
    out_t = np.zeros(grid.size)
    print(f"classroom_incomplete_small: {ny} x {nx} cells, {beams} beams, sigma = 1 cell "
          f"(truncated at 4 sigma), step {tables.step:g} cell, 1 thread")
    free = np.mean(grid.rate == 0)
    occupied = np.mean(np.isinf(grid.rate))
    print(f"  cells: {free:.0%} free, {occupied:.0%} occupied, {1 - free - occupied:.0%} partly "
          "free (only these cost a window)")

    def sweep():
        out[:] = 0.0
        out_t[:] = 0.0
        _serial_sweep(rate, rate_t, ny, nx, dirs, weights, out, out_t, idx, wid, tables.kern,
                      tables.wallv, tables.params, st, work)

    t0 = time.perf_counter()
    sweep()
    print(f"  first call (compile + run): {time.perf_counter() - t0:.1f} s")
    api = None
    try:
        rangemi.mutual_information(grid, beams, noise=noise)
        api = lambda: rangemi.mutual_information(grid, beams, noise=noise)  # noqa: E731
    except TypeError:
        pass
    t_sweep = best_cpu(sweep, args.repeat)
    ns_sweep = t_sweep / (grid.size * beams) * 1e9
    print(f"  full map, serial sweep of the line kernel: {t_sweep:.3f} s = {ns_sweep:.1f} ns "
          f"per cell·beam  (target <= {TARGET_NS:.0f}; author's C++ ~{AUTHOR_CPP_NS:.0f}: "
          f"{AUTHOR_CPP_NS / ns_sweep:.0f}x faster)")
    if api is not None:
        t_api = best_cpu(api, args.repeat)
        print(f"  full map via mutual_information(noise=...): {t_api:.3f} s = "
              f"{t_api / (grid.size * beams) * 1e9:.1f} ns per cell·beam")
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
    print(f"  Algorithm 1, same map and thread: {ns_a1:.2f} ns per cell·beam; Algorithm 2 / "
          f"Algorithm 1 = {ns_sweep / ns_a1:.0f}x (the author's C++: ~200x)")


if __name__ == "__main__":
    main()
