"""``rangemi explore`` and ``rangemi compare``: exploration from the command line.

Two click commands, :data:`explore_command` and :data:`compare_command`, for
the lazily loading ``rangemi`` group; only click is imported at the top so
that listing commands stays fast. ``python -m rangemi.cli_explore`` runs them
on their own.

A WORLD is a ROS map_server YAML (or an image, read at 1 m per pixel) or a
generated world ``KIND[:NYxNX[:RESOLUTION[:SEED]]]`` with KIND one of
``rooms``, ``caves``, ``offices`` (e.g. ``rooms:80x80:0.1:3``).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

__all__ = ["cli", "compare_command", "explore_command"]

_PLANNERS = ("nbv", "gbl", "conditional", "frontier", "random")
_OUTPUTS = ("log.csv", "run.json", "map.png", "entropy.png")


def _load(spec: str, coarsen: int):
    from .explore.generate import world_from_spec
    from .explore.world import load_world

    path = Path(spec)
    files = (".yaml", ".yml", ".png", ".pgm", ".jpg", ".jpeg", ".bmp")
    if path.suffix.lower() in files or path.exists():
        world = load_world(path)
    else:
        world = world_from_spec(spec)
    return world.coarsened(coarsen) if coarsen > 1 else world


def _start(text):
    if text is None:
        return None
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise click.BadParameter(f"expected X,Y in metres, got {text!r}") from exc
    return (x, y)


_POSITIVE = click.FloatRange(0, min_open=True)

#: (flag, type, default, help) of the options explore and compare share.
_SHARED_OPTIONS = (
    ("--eta", float, 0.5, "Distance penalty of gbl (per metre) / threshold e^-eta of conditional."),
    ("--beams", click.IntRange(1), 100, "Beams of the sensor over its field of view."),
    ("--fov", click.FloatRange(0, 360, min_open=True), 360.0, "Field of view in degrees."),
    (
        "--max-range",
        _POSITIVE,
        8.0,
        "Maximum range in metres. The MI has no range limit: in open worlds a range that "
        "covers the world keeps the MI planners from chasing space the sensor cannot reach.",
    ),
    ("--noise", click.FloatRange(0), 0.0, "Range noise sigma in metres (0: exact)."),
    ("--radius", click.FloatRange(0), 0.2, "Robot radius in metres."),
    ("--spacing", _POSITIVE, 0.25, "Metres travelled between scans."),
    (
        "--coverage",
        click.FloatRange(0, 1, min_open=True),
        0.95,
        "Stop at this known fraction of reachable space.",
    ),
    ("--budget", _POSITIVE, None, "Distance budget in metres (default: none)."),
    ("--orientations", click.IntRange(1), 36, "Yaws evaluated per cell for a limited fov."),
    ("--unknown", _POSITIVE, 3.0, "Prior of unknown space: mean free path (m)."),
    (
        "--coarsen",
        click.IntRange(1),
        1,
        "Merge NxN cells of the world (a cell with any wall is a wall).",
    ),
)


def _sensor_options(f):
    for flag, kind, default, text in reversed(_SHARED_OPTIONS):
        f = click.option(
            flag, type=kind, default=default, show_default=default is not None, help=text
        )(f)
    return f


def _config(
    planner,
    seed,
    start,
    eta,
    beams,
    fov,
    max_range,
    noise,
    radius,
    spacing,
    coverage,
    budget,
    orientations,
    unknown,
):
    from .explore.run import ExplorationConfig

    return ExplorationConfig(
        planner=planner,
        eta=eta,
        beams=beams,
        fov=math.radians(fov),
        max_range=max_range,
        noise=noise,
        robot_radius=radius,
        scan_spacing=spacing,
        coverage_target=coverage,
        distance_budget=math.inf if budget is None else budget,
        orientations=orientations,
        unknown=unknown,
        seed=seed,
        start=start,
    )


@click.command("explore")
@click.argument("world")
@click.option("--planner", type=click.Choice(_PLANNERS), default="gbl", show_default=True)
@_sensor_options
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Seeds the start, the random planner and the noise.",
)
@click.option("--start", default=None, help="Start X,Y in metres (default: random, seeded).")
@click.option(
    "-o",
    "--output",
    "run_dir",
    type=click.Path(file_okay=False),
    required=True,
    help="Run folder for log.csv, run.json, map.png, entropy.png.",
)
@click.option("--force", is_flag=True, help="Overwrite the files of an earlier run.")
@click.option("--progress/--no-progress", default=True, show_default=True)
def explore_command(world, planner, seed, start, run_dir, force, progress, coarsen, **sensor):
    """Explore WORLD with one robot and write the log, the map and the curves.

    WORLD is a map_server YAML or a generated world KIND[:NYxNX[:RES[:SEED]]].
    """
    from tqdm import tqdm

    from . import viz_explore
    from .explore.output import check_writable, write_log_csv, write_run_json
    from .explore.run import explore

    out = Path(run_dir)
    check_writable([out / name for name in _OUTPUTS], force)
    w = _load(world, coarsen)
    cfg = _config(planner, seed, _start(start), **sensor)
    out.mkdir(parents=True, exist_ok=True)
    bar = tqdm(
        total=100,
        unit="%",
        desc=f"{w.name}/{planner}",
        disable=not progress,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f}% [{elapsed}{postfix}]",
    )

    def tick(cov, dist):
        bar.set_postfix_str(f"{dist:.1f} m", refresh=False)
        bar.update(min(100.0, 100 * cov / cfg.coverage_target) - bar.n)

    try:
        result = explore(w, cfg, progress=tick)
    finally:
        bar.close()
    write_log_csv(result, out / "log.csv", overwrite=force)
    write_run_json(
        result, out / "run.json", extra={"source": world, "coarsen": coarsen}, overwrite=force
    )
    viz_explore.plot_run(result, out / "map.png")
    viz_explore.plot_curves(result, out / "entropy.png")
    s = result.summary
    d95 = "-" if s["distance_to_95"] is None else f"{s['distance_to_95']:.1f} m"
    click.echo(
        f"{w.name}: {planner} travelled {s['distance']:.1f} m, coverage {s['coverage']:.1%} "
        f"(95 % at {d95}), {s['decisions']} decisions, stopped: {s['stop_reason']}; "
        f"wrote {out}"
    )


@click.command("compare")
@click.argument("worlds", nargs=-1, required=True)
@click.option(
    "--planners", default=",".join(_PLANNERS), show_default=True, help="Comma-separated planners."
)
@click.option(
    "--seeds",
    type=click.IntRange(1),
    default=3,
    show_default=True,
    help="Starts per world (seeds 0..N-1; every planner gets the same starts).",
)
@_sensor_options
@click.option(
    "-o",
    "--output",
    "out_dir",
    type=click.Path(file_okay=False),
    required=True,
    help="Folder for the runs, curves and table.",
)
@click.option("--force", is_flag=True, help="Overwrite an earlier comparison's files.")
@click.option("--progress/--no-progress", default=True, show_default=True)
def compare_command(worlds, planners, seeds, out_dir, force, progress, coarsen, **sensor):
    """Run every planner from the same starts in each WORLD; overlay the curves and
    tabulate the distance to 90 % and 95 % coverage (CSV + markdown)."""
    from tqdm import tqdm

    from . import viz_explore
    from .explore.compare import run_grid, summarise, write_table
    from .explore.output import check_writable, write_log_csv, write_run_json

    names = [p.strip() for p in planners.split(",") if p.strip()]
    bad = [p for p in names if p not in _PLANNERS]
    if bad or not names:
        raise click.BadParameter(
            f"unknown planner(s) {bad}; choose from {', '.join(_PLANNERS)}", param_hint="--planners"
        )
    out = Path(out_dir)
    check_writable([out / "table.csv", out / "table.md"], force)
    loaded = [_load(w, coarsen) for w in worlds]
    if len({w.name for w in loaded}) < len(loaded):
        raise click.BadParameter("two worlds share a name; give each world once")
    base = _config(names[0], 0, None, **sensor)
    out.mkdir(parents=True, exist_ok=True)

    def save(result):
        d = out / "runs" / result.world.name / result.config.planner / f"seed{result.config.seed}"
        d.mkdir(parents=True, exist_ok=True)
        write_log_csv(result, d / "log.csv", overwrite=True)
        write_run_json(result, d / "run.json", overwrite=True)

    bar = tqdm(total=len(loaded) * len(names) * seeds, unit="run", disable=not progress)

    def tick(done, total, label):
        bar.update(1)
        bar.set_postfix_str(label)

    try:
        runs = run_grid(loaded, names, seeds, base, on_result=save, progress=tick)
    finally:
        bar.close()
    rows = summarise(runs)
    write_table(rows, out / "table.csv", out / "table.md")
    for w in loaded:
        curves = {
            p: [r["log"] for r in runs if r["world"] == w.name and r["planner"] == p] for p in names
        }
        viz_explore.plot_compare(
            curves,
            out / f"entropy_{w.name}.png",
            column="entropy",
            title=f"{w.name}: entropy vs distance",
        )
        viz_explore.plot_compare(
            curves,
            out / f"coverage_{w.name}.png",
            column="coverage",
            title=f"{w.name}: coverage vs distance",
        )
    click.echo((out / "table.md").read_text().rstrip())
    click.echo(f"wrote {out}")


@click.group()
def cli():
    """Exploration commands of rangemi (also reachable as `rangemi explore|compare`)."""


cli.add_command(explore_command)
cli.add_command(compare_command)

if __name__ == "__main__":  # pragma: no cover
    cli()
