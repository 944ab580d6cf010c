"""Algorithm 2 with a maximum range: cost against the unlimited Algorithm 2 (issue 15).

Run:  PYTHONPATH=src python benchmarks/bench_distorted_max_range.py [--maps ../shared/maps]
      [--rounds 5] [--ranges 40,160,600] [--lines 24] [--beams 8] [--noises ...] [--no-map]
      (or set RANGEMI_SHARED_MAPS)

For ``building_31_incomplete`` (693 x 648, 5 cm) and ``classroom_incomplete_small``
(90 x 90, ``values="metre"``) and the noises of the issue (Gaussian σ = 1/4, 1/2
and 1 cell at 6σ; uniform Δ = 1 cell, exact), one numba thread, prints

* **lines**: the line kernel on ``--lines`` rows and as many columns of the
  map (beam order), :func:`distorted_line_range` at each ``--ranges`` (cells)
  against :func:`distorted_line` (ns per cell, ratio);
* **map**: the whole-map 2-D sweep (the engine's ``Sweeper`` and ``sweep_all``,
  ``--beams`` directions) with ``reach`` against without (ratio) — what
  ``mutual_information(noise=..., max_range=...)`` costs;

and the share of start cells whose beam reaches the cut (the rest take an
exact shortcut: a wall or the map edge first, or only free cells in range).
Each figure is the best of ``--rounds`` rounds in which the compared cases
alternate (CPU time of this process): the machine may be shared, so ratios
hold better than absolutes.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np

import rangemi
from rangemi.kernels.distorted import STATE, WORK_ROWS, distorted_line
from rangemi.kernels.distorted_range import distorted_line_range, range_scratch
from rangemi.mi.noise import GaussianNoise, UniformNoise, noise_tables

NOISES = {
    "gauss 1/4": lambda h: GaussianNoise(0.25 * h),
    "gauss 1/2": lambda h: GaussianNoise(0.5 * h),
    "gauss 1": lambda h: GaussianNoise(1.0 * h),
    "uniform 1": lambda h: UniformNoise(1.0 * h),
}
MAPS = {
    "building_31": ("building_31_incomplete.yaml", {"values": "metre"}),
    "classroom_small": ("classroom_incomplete_small.yaml", {"values": "metre"}),
}


def _lines(grid, count):
    """``count`` rows and ``count`` columns of the map: (rates in cells, widths 1)."""
    rate = grid.rate * grid.resolution
    ny, nx = rate.shape
    out = []
    for y in np.linspace(0, ny - 1, count).astype(int):
        out.append(np.ascontiguousarray(rate[y]))
    for x in np.linspace(0, nx - 1, count).astype(int):
        out.append(np.ascontiguousarray(rate[::-1, x]))
    return out


def _reached(line, reach):
    """Start cells whose beam reaches the cut with range mass before it."""
    n = line.size
    s = np.arange(n + 1, dtype=float)
    hit = 0
    for i in range(n):
        c = s[i] + reach
        if c > n:
            continue
        seg = line[i : int(min(n, np.ceil(c)))]
        if np.isinf(seg).any() or not (seg > 0).any():
            continue
        hit += 1
    return hit


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_maps = os.environ.get(
        "RANGEMI_SHARED_MAPS", Path(__file__).parents[1] / ".." / "shared" / "maps"
    )
    ap.add_argument("--maps", type=Path, default=Path(default_maps))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--ranges", default="40,160,600", help="maximum ranges, in cells")
    ap.add_argument("--lines", type=int, default=24, help="rows (and columns) per map")
    ap.add_argument("--beams", type=int, default=8, help="directions of the map sweep")
    ap.add_argument("--noises", default=",".join(NOISES))
    ap.add_argument("--maps-only", default=",".join(MAPS), help="which maps")
    ap.add_argument("--no-map", action="store_true", help="only the line kernel")
    args = ap.parse_args(argv)
    ranges = [float(r) for r in args.ranges.split(",")]
    numba.set_num_threads(1)
    print(f"1 thread, best of {args.rounds} alternating rounds; ratios = limited / unlimited")
    for name in args.maps_only.split(","):
        fname, kw = MAPS[name]
        grid = rangemi.load_map(args.maps / fname, **kw)
        h = grid.resolution
        lines = _lines(grid, args.lines)
        cells = sum(x.size for x in lines)
        print(f"\n{name}: {grid.shape[0]} x {grid.shape[1]}; {len(lines)} lines, {cells} cells")
        for label in args.noises.split(","):
            noise = NOISES[label](h)
            t = noise_tables(noise, unit=h)
            n_max = max(x.size for x in lines)
            st = np.zeros(STATE)
            work = np.zeros((WORK_ROWS, t.cols))
            rst, rwork = range_scratch(t.cols, n_max, t.params, max(ranges))
            out = np.empty(n_max)

            def unlimited(t=t, st=st, work=work, out=out, lines=lines):
                for x in lines:
                    w = np.ones(x.size)
                    distorted_line(x, w, x.size, 2, 1.0, t.kern, t.wallv, t.params, st, work, out)

            def limited(reach, t=t, rst=rst, rwork=rwork, out=out, lines=lines):
                for x in lines:
                    w = np.ones(x.size)
                    distorted_line_range(
                        x, w, x.size, 2, 1.0, t.kern, t.wallv, t.params, rst, rwork, reach, out
                    )

            cases = [("unlimited", unlimited)] + [
                (f"r_max {r:g}", lambda r=r: limited(r)) for r in ranges
            ]
            best = _alternate(cases, args.rounds)
            base = best["unlimited"]
            row = [f"  lines {label:10s} unlimited {base / cells * 1e9:7.1f} ns/cell"]
            for r in ranges:
                key = f"r_max {r:g}"
                share = sum(_reached(x, r) for x in lines) / cells
                row.append(f"{key}: {best[key] / base:5.2f}x ({share:4.0%} reach)")
            print(" | ".join(row), flush=True)
            if args.no_map:
                continue
            best = _alternate(_map_cases(grid, t, args.beams, ranges), args.rounds)
            base = best["unlimited"]
            row = [f"  map   {label:10s} unlimited {base:7.3f} s {args.beams} beams"]
            row += [f"r_max {r:g}: {best[f'r_max {r:g}'] / base:5.2f}x" for r in ranges]
            print(" | ".join(row), flush=True)


def _alternate(cases, rounds):
    """Best CPU time of each case over ``rounds`` rounds, the cases alternating."""
    for _, fn in cases:
        fn()  # compile / warm
    best = {name: np.inf for name, _ in cases}
    for _ in range(rounds):
        for name, fn in cases:
            t0 = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - t0)
    return best


def _map_cases(grid, t, beams, ranges):
    """The 2-D map sweep without and with each range (the engine's sweeps)."""
    from rangemi.defaults import DEFAULT_NOISE_RATE
    from rangemi.geometry import beam_directions
    from rangemi.mi.engine import Sweeper, sweep_all

    dirs, weights = beam_directions(2, beams)

    def run(reach):  # cells
        sweeper = Sweeper(grid, DEFAULT_NOISE_RATE, True, tables=t, reach=reach)
        sweep_all(sweeper, dirs, weights)

    return [("unlimited", lambda: run(np.inf))] + [
        (f"r_max {r:g}", lambda r=r: run(r)) for r in ranges
    ]


if __name__ == "__main__":
    main()
