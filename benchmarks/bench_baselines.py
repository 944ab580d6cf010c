"""ns per cell·beam of every baseline, with Algorithm 1 timed in the same run.

    python benchmarks/bench_baselines.py [--side 128] [--beams 200] [--threads N] [--clock cpu]

Every method computes the MI at every cell of the same random square map
(per-cell occupancy uniform in [0, 1]) with the same beams and numba threads;
compile time is excluded (a warm-up call on a small map), the best of a few
runs is kept. The baselines' ns per cell·beam grow with the side (a beam
visits O(side) cells), Algorithm 1's do not; the ratio column says how many
times slower than Algorithm 1 each method is on this map.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import numba
import numpy as np

from rangemi.baselines import (
    csqmi,
    csqmi_beam,
    fsmi,
    fsmi_beam,
    julian_beam,
    monte_carlo,
    no_volume_element,
)
from rangemi.experiments.speed import random_map
from rangemi.mi.information import mutual_information


def best(fn, repeats: int, clock=time.perf_counter) -> float:
    times = []
    for _ in range(repeats):
        start = clock()
        fn()
        times.append(clock() - start)
    return min(times)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=128, help="map side in cells")
    parser.add_argument("--beams", type=int, default=200)
    parser.add_argument("--threads", type=int, default=None, help="numba threads")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--sigma-cells", type=float, default=0.5, help="noise σ in cells")
    parser.add_argument(
        "--clock",
        choices=["wall", "cpu"],
        default="wall",
        help="elapsed time, or the process's CPU time (busy machines, 1 thread)",
    )
    args = parser.parse_args(argv)
    if args.threads:
        numba.set_num_threads(args.threads)
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    h = 0.05
    sigma = args.sigma_cells * h
    grid = random_map(args.side, 0, h)
    small = random_map(min(args.side, 48), 0, h)
    methods = {
        "Algorithm 1 (n = 2)": (grid, lambda g: mutual_information(g, args.beams)),
        "no volume element (n = 1)": (grid, lambda g: no_volume_element(g, args.beams)),
        "FSMI noiseless O(n)": (grid, lambda g: fsmi(g, args.beams)),
        "FSMI σ, truncated 4σ": (grid, lambda g: fsmi(g, args.beams, sigma=sigma, truncate="auto")),
        "CSQMI truncated (Charrow B)": (grid, lambda g: csqmi(g, args.beams, sigma=sigma)),
        "CSQMI exact O(n²) [48² map]": (
            small,
            lambda g: csqmi(g, args.beams, sigma=sigma, truncate=None),
        ),
        "Monte Carlo, per sample [48²]": (small, lambda g: monte_carlo(g, args.beams, 1, 0)),
    }
    warm = random_map(8, 1, h)
    for _, fn in methods.values():
        fn(warm)
    print(
        f"{args.side}x{args.side} random map, {args.beams} beams, "
        f"{numba.get_num_threads()} numba threads ({numba.threading_layer()})"
    )
    print(f"{'method':<32} {'seconds':>9} {'ns/cell·beam':>13} {'x Alg. 1':>9}")
    base = None
    for name, (g, fn) in methods.items():
        seconds = best(lambda g=g, fn=fn: fn(g), args.repeats if g.size < 70000 else 1, clock)
        ns = seconds / (g.size * args.beams) * 1e9
        if base is None:
            base = ns
        print(f"{name:<32} {seconds:>9.4f} {ns:>13.1f} {ns / base:>9.1f}")
    # per-beam functions: ns per beam of n cells
    rng = np.random.default_rng(0)
    o = rng.uniform(0, 1, 100)
    print("\nper-beam functions, a beam of 100 cells (µs per call):")
    for name, fn in (
        ("fsmi_beam noiseless", lambda: fsmi_beam(o)),
        ("fsmi_beam σ exact O(n²)", lambda: fsmi_beam(o, sigma=0.5)),
        ("csqmi_beam exact O(n²)", lambda: csqmi_beam(o, sigma=0.5)),
        ("csqmi_beam truncated", lambda: csqmi_beam(o, sigma=0.5, truncate="auto")),
        (
            "julian_beam, 50 points/cell",
            lambda: julian_beam(o, sigma=0.5, delta_occ=1.5, delta_emp=1 / 1.5),
        ),
    ):
        fn()
        seconds = best(fn, 20, clock)
        print(f"  {name:<30} {seconds * 1e6:>9.1f}")


if __name__ == "__main__":
    main()
