"""``rangemi explore WORLD -o RUN``: one robot explores a world; log, map and curves.

A WORLD is a ROS map_server YAML (or an image, read at 1 m per pixel) or a
generated world ``KIND[:NYxNX[:RESOLUTION[:SEED]]]`` with KIND one of
``rooms``, ``caves``, ``offices`` (e.g. ``rooms:80x80:0.1:3``).
"""

from __future__ import annotations

from pathlib import Path

import click

from ..defaults import EXPLORE
from .options import (
    PlannerChoice,
    check_run_folder,
    exploration_config,
    load_world,
    parse_start,
    run_folder_options,
    sensor_options,
)

__all__ = ["RUN_FILES", "command", "write_run"]

#: The files a run writes into its folder.
RUN_FILES = ("log.csv", "run.json", "map.png", "entropy.png")


@click.command("explore")
@click.argument("world")
@click.option("--planner", type=PlannerChoice(), default=EXPLORE["planner"], show_default=True)
@sensor_options
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Seeds the start, the random planner and the noise.",
)
@click.option("--start", default=None, help="Start X,Y in metres (default: random, seeded).")
@run_folder_options("the run: log.csv, run.json, map.png, entropy.png")
def command(world, planner, seed, start, out_dir, force, progress, coarsen, **sensor):
    """Explore WORLD with one robot and write the log, the map and the curves.

    WORLD is a map_server YAML or a generated world KIND[:NYxNX[:RES[:SEED]]].
    Ctrl-C stops the run: what was explored so far is written (stopped:
    interrupted in run.json) and the command exits with status 130.
    """
    from ..explore.run import ExplorationInterrupted, explore
    from .progress import progress_bar

    out = check_run_folder(out_dir, RUN_FILES, force)  # checked first, created last
    w = load_world(world, coarsen)
    cfg = exploration_config(planner, seed, parse_start(start), **sensor)
    try:
        with progress_bar(f"{w.name}/{planner}", percent=True, enabled=progress) as tick:
            result = explore(w, cfg, progress=tick)
    except ExplorationInterrupted as stop:
        if stop.result is not None:  # keep the run so far, then exit as interrupted
            write_run(stop.result, out, {"source": world, "coarsen": coarsen}, force)
        raise
    write_run(result, out, {"source": world, "coarsen": coarsen}, force)


def write_run(result, out: Path, extra: dict, force: bool) -> None:
    """Write a run's files (:data:`RUN_FILES`) into ``out`` (created) and say so."""
    from ..explore.output import write_log_csv, write_run_json
    from ..viz import save_figure
    from ..viz.explore import curves_figure, run_figure

    out.mkdir(parents=True, exist_ok=True)
    write_log_csv(result, out / "log.csv", overwrite=force)
    write_run_json(result, out / "run.json", extra=extra, overwrite=force)
    save_figure(run_figure(result), out / "map.png")
    save_figure(curves_figure(result), out / "entropy.png")
    s = result.summary
    d95 = "-" if s["distance_to_95"] is None else f"{s['distance_to_95']:.1f} m"
    click.echo(
        f"{result.world.name}: {s['planner']} travelled {s['distance']:.1f} m, coverage "
        f"{s['coverage']:.1%} (95 % at {d95}), {s['decisions']} decisions, stopped: "
        f"{s['stop_reason']}; wrote {out}"
    )
