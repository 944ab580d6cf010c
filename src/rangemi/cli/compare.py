"""``rangemi compare WORLD... -o DIR``: every planner from the same starts in each world.

Overlays the entropy and coverage curves per world and tabulates the
distance to 90 % and 95 % coverage (CSV + markdown). Worlds are given as to
``rangemi explore``.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path

import click

from .options import (
    PlannerChoice,
    check_run_folder,
    exploration_config,
    load_world,
    planner_names,
    run_folder_options,
    scheduler_option,
    sensor_options,
)

__all__ = ["RUN_LOG_FILES", "command", "output_files"]

#: The files of each run under ``runs/WORLD/PLANNER/seedN/``.
RUN_LOG_FILES = ("log.csv", "run.json")


@click.command("compare")
@click.argument("worlds", nargs=-1, required=True)
@click.option(
    "--planners",
    default=planner_names,
    show_default="all",
    help="Comma-separated planners (each at most once).",
)
@click.option(
    "--seeds",
    type=click.IntRange(1),
    default=3,
    show_default=True,
    help="Starts per world (seeds 0..N-1; every planner gets the same starts).",
)
@sensor_options
@scheduler_option
@run_folder_options("the runs, curves and table")
def command(worlds, planners, seeds, out_dir, force, progress, coarsen, scheduler, **sensor):
    """Run every planner from the same starts in each WORLD; overlay the curves and
    tabulate the distance to 90 % and 95 % coverage (CSV + markdown).

    Every file it will write is checked before the first run. Ctrl-C stops it:
    the runs finished so far (and the interrupted one, stopped: interrupted)
    are kept under runs/, no table is written, and it exits with status 130.
    """
    from .. import distributed
    from ..explore.compare import summarise, write_table
    from ..explore.run import ExplorationInterrupted
    from ..viz import save_figure
    from ..viz.explore import compare_figure
    from .progress import progress_bar

    names = _planner_names(planners)
    loaded = [load_world(w, coarsen) for w in worlds]
    if len({w.name for w in loaded}) < len(loaded):
        raise click.BadParameter("two worlds share a name; give each world once")
    base = exploration_config(names[0], 0, None, **sensor)
    out = check_run_folder(out_dir, output_files(loaded, names, seeds), force)

    def save(result):  # the folders are made as the runs come in: none for a failed first run
        _save_run(result, out)

    try:
        # with --scheduler every run is a task; only this process writes files
        cluster = nullcontext() if scheduler is None else distributed.session(scheduler)
        with (
            cluster as client,
            progress_bar("exploration runs", unit="run", enabled=progress) as tick,
        ):
            runs = distributed.run_grid(
                loaded, names, seeds, base, client=client, on_result=save, progress=tick
            )
    except ExplorationInterrupted as stop:
        if stop.result is not None:
            save(stop.result)
        raise
    rows = summarise(runs)
    write_table(rows, out / "table.csv", out / "table.md")
    for w in loaded:
        curves = {
            p: [r["log"] for r in runs if r["world"] == w.name and r["planner"] == p] for p in names
        }
        for column in ("entropy", "coverage"):
            figure = compare_figure(curves, column=column, title=f"{w.name}: {column} vs distance")
            save_figure(figure, out / f"{column}_{w.name}.png")
    click.echo((out / "table.md").read_text().rstrip())
    click.echo(f"wrote {out}")


def _planner_names(text: str) -> list[str]:
    """The planners of ``--planners``: registered, each named once."""
    names = [p.strip() for p in text.split(",") if p.strip()]
    known = PlannerChoice().choices
    bad = [p for p in names if p not in known]
    if bad or not names:
        raise click.BadParameter(
            f"unknown planner(s) {bad}; choose from {', '.join(known)}", param_hint="--planners"
        )
    twice = sorted({p for p in names if names.count(p) > 1})
    if twice:
        raise click.BadParameter(
            f"{', '.join(twice)} named more than once; name each planner once "
            "(its runs would count twice)",
            param_hint="--planners",
        )
    return names


def output_files(worlds, planners, seeds: int) -> list[str]:
    """Every file ``rangemi compare`` writes, relative to its output folder."""
    names = ["table.csv", "table.md"]
    for w in worlds:
        names += [f"entropy_{w.name}.png", f"coverage_{w.name}.png"]
        for p in planners:
            for seed in range(seeds):
                names += [f"runs/{w.name}/{p}/seed{seed}/{f}" for f in RUN_LOG_FILES]
    return names


def _save_run(result, out: Path) -> None:
    """A run's log and parameters under ``runs/WORLD/PLANNER/seedN/`` (checked beforehand)."""
    from ..explore.output import write_log_csv, write_run_json

    folder = out / "runs" / result.world.name / result.config.planner / f"seed{result.config.seed}"
    folder.mkdir(parents=True, exist_ok=True)
    write_log_csv(result, folder / "log.csv", overwrite=True)
    write_run_json(result, folder / "run.json", overwrite=True)
