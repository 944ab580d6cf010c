"""One exploration planning decision on a 400 x 400 map, timed by its parts.

A decision is: traversable cells (inflation), geodesic distances (Dijkstra),
the MI of a scan at every cell and orientation (with the sensor's range), and
the choice (``--planner``, default ``rate``, the default of ``rangemi explore``;
for ``rate`` also the per-scan check of its stop rule, one range-limited view). The
map is a generated 400 x 400 office (0.05 m cells) after a short random walk
of scans, so it mixes free, occupied and unknown space as a real decision
does. Target (issue 7): the whole decision within 1 s on 2 cores with 36
orientations.

Run: ``python benchmarks/bench_planning.py [--fov 90] [--orientations 36]
[--beams 100] [--mi-beams N] [--max-range 8] [--planner rate] [--repeat 5]``: by
default the MI has the beams ``rangemi explore`` gives it for that sensor
(``ExplorationConfig.mi_beam_count``: 432 for 100 beams over 90° and 36 yaws). Prints the
best time of each part (after one warm-up call that compiles or loads the numba
kernels).
"""

from __future__ import annotations

import argparse
import inspect
import math
import time

import numba
import numpy as np

import rangemi
from rangemi.explore.generate import generate_world
from rangemi.explore.mapping import integrate_scan
from rangemi.explore.paths import geodesic, traversable
from rangemi.explore.planners import (
    GonzalezBanosLatombe,
    InformationRate,
    NearestFrontier,
    PlanningContext,
    ViewInformation,
)
from rangemi.explore.run import ExplorationConfig
from rangemi.explore.sensor import RangeSensor
from rangemi.explore.world import traversable_mask


def explored_map(seed: int = 0):
    world = generate_world("offices", (400, 400), 0.05, seed=seed)
    rng = np.random.default_rng(seed)
    ok = np.argwhere(traversable_mask(world.occupied, world.resolution, 0.2))
    grid = world.unknown_grid()
    sensor = RangeSensor(beams=200, max_range=6.0)
    iy, ix = ok[rng.integers(len(ok))]
    for _ in range(150):  # a random walk of scans
        grid = integrate_scan(grid, sensor.scan(world, (*world.cell_centre(iy, ix), 0.0)))
        near = ok[np.hypot(ok[:, 0] - iy, ok[:, 1] - ix) < 40]
        iy, ix = near[rng.integers(len(near))]
    return world, grid, (int(iy), int(ix))


def best_of(fn, repeat):
    fn()  # warm-up: compile / load caches
    times = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fov", type=float, default=90.0, help="field of view, degrees")
    ap.add_argument("--orientations", type=int, default=36)
    ap.add_argument("--beams", type=int, default=100, help="the sensor's beams over its fov")
    ap.add_argument(
        "--mi-beams", type=int, default=None, help="MI beams over the circle (default: as explore)"
    )
    ap.add_argument("--max-range", type=float, default=8.0, help="sensor range, m (0: none)")
    ap.add_argument("--planner", default="rate", choices=["rate", "gbl", "frontier"])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    if args.mi_beams is None:
        config = ExplorationConfig(
            beams=args.beams, fov=math.radians(args.fov), orientations=args.orientations
        )
        args.mi_beams = config.mi_beam_count

    _, grid, cell = explored_map()
    k = args.orientations
    has_fov = "fov" in inspect.signature(rangemi.mutual_information).parameters
    if has_fov:
        extra = {"fov": math.radians(args.fov), "orientations": k}
        if args.fov >= 360:
            extra, k = {}, 1
    else:
        print(
            "note: mutual_information has no fov/orientations yet; timing one full-circle "
            "surface (K = 1)"
        )
        extra, k = {}, 1
    max_range = args.max_range or None
    extra["max_range"] = max_range
    h = grid.resolution
    print(
        f"map {grid.shape[0]} x {grid.shape[1]} cells, known {grid.known.mean():.0%}, "
        f"{args.mi_beams} MI beams, K = {k}, fov {args.fov:g} deg, range {max_range} m, "
        f"numba threads {numba.get_num_threads()}"
    )

    t_trav, passable = best_of(lambda: traversable(grid, 0.2), args.repeat)
    passable[cell] = True
    t_dist, dist = best_of(lambda: geodesic(passable, cell, h), args.repeat)
    t_mi, mi = best_of(
        lambda: np.asarray(rangemi.mutual_information(grid, args.mi_beams, **extra)).reshape(
            k, *grid.shape
        ),
        args.repeat,
    )
    view = ViewInformation(args.mi_beams, max_range, math.radians(args.fov))
    planner = {
        "rate": InformationRate(view=view),
        "gbl": GonzalezBanosLatombe(0.5),
        "frontier": NearestFrontier(),
    }[args.planner]

    def choose():
        ctx = PlanningContext(
            grid=grid,
            distances=dist,
            information=mi,
            yaws=2 * math.pi * np.arange(k) / k,
            pose=(0.0, 0.0, 0.0),
            rng=np.random.default_rng(0),
            excluded=np.zeros(grid.shape, bool),
            min_information=1e-3 * float(mi.max()),
            radius=0.2,
        )
        return planner.choose(ctx)

    t_choose, goal = best_of(choose, args.repeat)
    everywhere = np.ones(grid.shape, dtype=bool)
    t_worst, _ = best_of(lambda: geodesic(everywhere, (200, 200), h), args.repeat)
    t_view, _ = best_of(lambda: view(grid, cell, 0.0), args.repeat)
    total = t_trav + t_dist + t_mi + t_choose
    cells = grid.size
    print(f"traversable (inflation)  {1e3 * t_trav:8.1f} ms")
    print(
        f"geodesic distances       {1e3 * t_dist:8.1f} ms  ({1e9 * t_dist / cells:.0f} ns per cell)"
    )
    print(
        f"MI surface(s)            {1e3 * t_mi:8.1f} ms  "
        f"({1e9 * t_mi / (cells * args.mi_beams):.1f} ns per cell-beam)"
    )
    print(f"choice ({args.planner:8s})        {1e3 * t_choose:8.1f} ms")
    print(f"one view (stop rule, per scan on the way) {1e3 * t_view:.2f} ms")
    print(f"(geodesic distances over an all-free 400 x 400 map: {1e3 * t_worst:.1f} ms)")
    print(f"one decision             {1e3 * total:8.1f} ms  (target <= 1000 ms)")
    print(f"goal: cell {goal.cell}, yaw {goal.yaw:.2f} rad, MI {goal.information:.1f} nats·m")


if __name__ == "__main__":
    main()
