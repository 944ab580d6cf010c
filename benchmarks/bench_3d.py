"""3-D Algorithm 1 speed: ns per voxel·direction, the line families against the old lattice.

Run:  python benchmarks/bench_3d.py [--shape 64,128,128] [--beams 1000] [--repeat 3]

The map is the random voxel grid of ``bench_mi.py`` (60 % free, the rest
unknown, an occupied wall two voxels thick). Timed, alternating in one
process so that a busy spell of a shared machine falls on every case:

* ``new``: :func:`rangemi.mutual_information` with ``--beams`` directions (the
  line families of :mod:`rangemi.kernels.sweep3`, layouts built per call);
* ``old``: the former lattice kernel :func:`rangemi.kernels.lattice.sweep3d` on
  every ``--old-every``-th of those directions (it is ~10x slower; the figure
  per voxel·direction does not depend on how many are swept).

One thread: best CPU time of the process (and its wall time); all threads:
best wall time, the speed-up wall over wall, and the CPU time of all threads
together (on a machine whose cores other jobs share, the wall-clock speed-up
says little; ``threads x CPU(1) / CPU(all)`` is what the threads would give on
idle cores if memory kept up). The load average of the machine is printed
before and after. ``--max-range`` (metres) times both with a range. Target
(issue 19): <= 12 ns per voxel·direction on one thread at 128 x 128 x 64 with
1000 directions, >= 1.7x on two threads.
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np

import rangemi
from rangemi.geometry import beam_directions
from rangemi.kernels import lattice
from rangemi.mi.engine import cell_terms


def random_voxels(shape, seed=0):
    """The benchmark grid: 60 % free voxels, the rest unknown, a wall at x = 60-61."""
    rng = np.random.default_rng(seed)
    p = np.where(rng.random(shape) < 0.6, 0.0, np.nan)
    p[:, :, 60:62] = 1.0
    return rangemi.OccupancyGrid.from_occupancy(p, 0.1, unknown=2.0)


def old_sweep(grid, dirs, weights, max_range=None):
    """The former 3-D sweep (lattice lines traced per direction), as the engine called it."""
    h = grid.resolution
    reach = np.inf if max_range is None else max_range / h
    lam_max = rangemi.DEFAULT_NOISE_RATE * h
    lam, logr = cell_terms(grid.rate.ravel() * h, lam_max)
    out = np.zeros(grid.size)
    chunks = min(numba.get_num_threads(), dirs.shape[0])
    lattice.sweep3d(lam, logr, *grid.shape, dirs, weights, lam_max, h * h, chunks, out, True, reach)
    return out


def timed(fn, clock):
    t0 = clock()
    fn()
    return clock() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", default="64,128,128", help="nz,ny,nx")
    parser.add_argument("--beams", type=int, default=1000)
    parser.add_argument("--old-every", type=int, default=10)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-range", type=float, default=None, help="metres")
    args = parser.parse_args()
    shape = tuple(int(v) for v in args.shape.split(","))
    grid = random_voxels(shape)
    dirs, weights = beam_directions(3, args.beams)
    sub = np.ascontiguousarray(dirs[:: args.old_every])
    r = args.max_range
    cases = {
        "new": (lambda: rangemi.mutual_information(grid, args.beams, max_range=r), args.beams),
        "old": (lambda: old_sweep(grid, sub, weights[:: args.old_every], r), sub.shape[0]),
    }
    threads = numba.config.NUMBA_NUM_THREADS
    print(
        f"random voxels {' x '.join(map(str, shape))} ({grid.size} voxels), {args.beams} beams"
        + ("" if r is None else f", max_range {r} m ({r / grid.resolution:g} voxels)")
    )
    print(f"load average before: {' '.join(f'{v:.1f}' for v in os.getloadavg())}")
    for name, (run, _) in cases.items():  # compile or load the caches
        numba.set_num_threads(1)
        t = timed(run, time.perf_counter)
        print(f"  {name}: first call {t:.2f} s")
    best = {(name, key): np.inf for name in cases for key in ("cpu1", "wall1", "wall", "cpu")}
    for _ in range(args.repeat):
        for name, (run, _) in cases.items():
            numba.set_num_threads(1)
            t0, c0 = time.perf_counter(), time.process_time()
            run()
            best[name, "cpu1"] = min(best[name, "cpu1"], time.process_time() - c0)
            best[name, "wall1"] = min(best[name, "wall1"], time.perf_counter() - t0)
            numba.set_num_threads(threads)
            t0, c0 = time.perf_counter(), time.process_time()
            run()
            best[name, "cpu"] = min(best[name, "cpu"], time.process_time() - c0)
            best[name, "wall"] = min(best[name, "wall"], time.perf_counter() - t0)
    numba.set_num_threads(threads)
    print(f"load average after: {' '.join(f'{v:.1f}' for v in os.getloadavg())}")
    ns = {}
    for name, (_, count) in cases.items():
        per = grid.size * count / 1e9
        ns[name] = best[name, "cpu1"] / per
        speedup = best[name, "wall1"] / best[name, "wall"]
        ideal = threads * best[name, "cpu1"] / best[name, "cpu"]
        print(
            f"  {name} ({count} directions): 1 thread {ns[name]:.2f} ns per voxel·direction "
            f"(CPU; wall {best[name, 'wall1'] / per:.2f}); {threads} threads "
            f"{best[name, 'wall'] / per:.2f} ns wall (speed-up {speedup:.2f}x), "
            f"CPU {best[name, 'cpu'] / per:.2f} ns (on idle cores {ideal:.2f}x)"
        )
    print(f"  old / new, one thread (CPU): {ns['old'] / ns['new']:.2f}x")


if __name__ == "__main__":
    main()
