"""The planners x worlds table of issues 7 and 15: distance to 90 % and 95 % coverage.

Runs every planner from the same ``--seeds`` starts in each world of
``../shared/maps/worlds`` (coarsened to about ``--cell`` metres so that the
table finishes on a small machine) and in generated worlds (``--generated``
kinds x ``--gen-seeds``, ``--gen-shape`` cells of ``--cell`` metres), appends
one JSON line per run to ``OUT/runs.jsonl`` (a rerun skips what is there, so
it can be resumed), and writes ``OUT/table.md`` / ``OUT/table.csv`` from all
lines.

Run: ``python benchmarks/explore_table.py --out /tmp/table [--planners
rate,frontier,gbl] [--seeds 5] [--max-range 8] [--fov 360] [--cell 0.2]
[--generated rooms,caves,offices --gen-seeds 1,2] [--horizon inf --tag=-plain]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from dataclasses import replace
from pathlib import Path

from rangemi.defaults import EXPLORE
from rangemi.explore.compare import summarise, write_table
from rangemi.explore.generate import generate_world
from rangemi.explore.run import ExplorationConfig, explore
from rangemi.explore.world import load_world

WORLDS = (
    Path(
        os.environ.get("RANGEMI_SHARED_MAPS", Path(__file__).parents[1] / ".." / "shared" / "maps")
    )
    / "worlds"
)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--planners", default="rate,nbv,gbl,conditional,frontier,random")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--max-range", type=float, default=8.0)
    ap.add_argument("--fov", type=float, default=360.0, help="field of view, degrees")
    ap.add_argument("--cell", type=float, default=0.2, help="target cell size (m)")
    ap.add_argument("--beams", type=int, default=100)
    ap.add_argument("--worlds", default="", help="comma-separated stems (default: all)")
    ap.add_argument("--generated", default="", help="generated kinds, e.g. rooms,caves,offices")
    ap.add_argument("--gen-seeds", default="1,2", help="seeds of the generated worlds")
    ap.add_argument("--gen-shape", default="160x160", help="cells of the generated worlds")
    ap.add_argument("--eta", type=float, default=0.5, help="η of gbl and conditional")
    ap.add_argument(
        "--horizon",
        type=float,
        default=EXPLORE["rate_horizon"],
        help="rate's horizon in sensor ranges (inf: the plain rate)",
    )
    ap.add_argument("--tag", default="", help="appended to planner names in the table")
    args = ap.parse_args()

    args.out.mkdir(parents=True, exist_ok=True)
    lines = args.out / "runs.jsonl"
    done = set()
    if lines.exists():
        for line in lines.read_text().splitlines():
            r = json.loads(line)
            done.add((r["world"], r["planner"], r["seed"]))
    planners = [p for p in args.planners.split(",") if p]
    paths = sorted(WORLDS.glob("*.yaml"))
    if args.worlds:
        paths = [p for p in paths if p.stem in args.worlds.split(",")]
    base = ExplorationConfig(
        beams=args.beams,
        max_range=args.max_range,
        eta=args.eta,
        rate_horizon=args.horizon,
        fov=math.radians(args.fov),
    )

    def worlds():
        for path in paths:
            fine = load_world(path)
            yield fine.coarsened(max(1, round(args.cell / fine.resolution)))
        shape = tuple(int(v) for v in args.gen_shape.split("x"))
        for kind in filter(None, args.generated.split(",")):
            for g in (int(v) for v in args.gen_seeds.split(",")):
                yield generate_world(kind, shape, args.cell, seed=g, name=f"{kind}-{g}")

    for world in worlds():
        for seed in range(args.seeds):
            for planner in planners:
                label = planner + args.tag
                if (world.name, label, seed) in done:
                    continue
                t = time.perf_counter()
                result = explore(world, replace(base, planner=planner, seed=seed))
                s = result.summary
                row = {
                    "world": world.name,
                    "planner": label,
                    "seed": seed,
                    "eta": args.eta,
                    "resolution": world.resolution,
                    "shape": list(world.shape),
                    "max_range": args.max_range,
                    "fov": args.fov,
                    "summary": s,
                }
                with lines.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                d95 = s["distance_to_95"]
                print(
                    f"{world.name:22s} {label:12s} seed {seed}: "
                    f"90 % at {s['distance_to_90'] or math.nan:7.1f} m, "
                    f"95 % at {d95 or math.nan:7.1f} m, {s['decisions']:4d} decisions, "
                    f"{s['stop_reason']}, {time.perf_counter() - t:6.1f} s",
                    flush=True,
                )
    runs = [json.loads(line) for line in lines.read_text().splitlines()]
    rows = summarise(runs)
    write_table(rows, args.out / "table.csv", args.out / "table.md")
    print((args.out / "table.md").read_text())


if __name__ == "__main__":
    main()
