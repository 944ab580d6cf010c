"""``rangemi compare WORLD... -o DIR``: every planner from the same starts in each world.

Overlays the entropy and coverage curves per world and tabulates the
distance to 90 % and 95 % coverage (CSV + markdown). Worlds are given as to
``rangemi explore``.
"""

from __future__ import annotations

from pathlib import Path

import click

from .options import (
    PlannerChoice,
    exploration_config,
    load_world,
    planner_names,
    run_folder_options,
    sensor_options,
)

__all__ = ["command"]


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
@run_folder_options("the runs, curves and table")
def command(worlds, planners, seeds, out_dir, force, progress, coarsen, **sensor):
    """Run every planner from the same starts in each WORLD; overlay the curves and
    tabulate the distance to 90 % and 95 % coverage (CSV + markdown)."""
    from .._files import refuse_overwrite
    from ..explore.compare import run_grid, summarise, write_table
    from ..explore.output import write_log_csv, write_run_json
    from ..viz import save_figure
    from ..viz.explore import compare_figure
    from .progress import progress_bar

    names = [p.strip() for p in planners.split(",") if p.strip()]
    known = PlannerChoice().choices
    bad = [p for p in names if p not in known]
    if bad or not names:
        raise click.BadParameter(
            f"unknown planner(s) {bad}; choose from {', '.join(known)}", param_hint="--planners"
        )
    out = Path(out_dir)
    refuse_overwrite([out / "table.csv", out / "table.md"], force)
    loaded = [load_world(w, coarsen) for w in worlds]
    if len({w.name for w in loaded}) < len(loaded):
        raise click.BadParameter("two worlds share a name; give each world once")
    base = exploration_config(names[0], 0, None, **sensor)
    out.mkdir(parents=True, exist_ok=True)

    def save(result):
        d = out / "runs" / result.world.name / result.config.planner / f"seed{result.config.seed}"
        d.mkdir(parents=True, exist_ok=True)
        write_log_csv(result, d / "log.csv", overwrite=True)
        write_run_json(result, d / "run.json", overwrite=True)

    with progress_bar("exploration runs", unit="run", enabled=progress) as tick:
        runs = run_grid(loaded, names, seeds, base, on_result=save, progress=tick)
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
