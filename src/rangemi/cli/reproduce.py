"""``rangemi reproduce -o DIR``: every experiment of the thesis's chapter 5, and a report.

Runs :data:`rangemi.experiments.reproduce.EXPERIMENTS` (or those of
``--only``) and writes ``DIR/5.x/`` per experiment (figures, data, every
parameter), ``DIR/summary.json`` and ``DIR/report.md``. Only click and the
CLI's helpers are imported at the top.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import click

from .options import run_folder_options, scheduler_option

__all__ = ["command"]


def _only(ctx, param, value):
    if value is None:
        return None
    from ..experiments.reproduce import parse_only

    try:
        return parse_only(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@click.command("reproduce")
@click.option(
    "--quick",
    is_flag=True,
    help="The quick form: smaller maps, fewer beams, samples and runs (about 10 minutes "
    "on two cores) instead of the full run (hours; docs/experiments.md).",
)
@click.option("--tiny", is_flag=True, hidden=True, help="Toy sizes (the test suite).")
@click.option(
    "--only",
    callback=_only,
    default=None,
    metavar="5.1,5.4,...",
    help="Comma-separated experiments to run [default: all, 5.1 to 5.7].",
)
@click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Experiments run at once, in processes of one numba thread each; the speed "
    "experiment (5.1) always runs alone, last, with every thread.",
)
@click.option(
    "--maps",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of the example maps (../shared/maps) [default: $RANGEMI_SHARED_MAPS]; "
    "without them generated maps stand in, as the report says.",
)
@scheduler_option
@run_folder_options("the experiments' folders, summary.json and report.md")
def command(quick, tiny, only, jobs, maps, scheduler, out_dir, force, progress):
    """Run the experiments of the thesis's chapter 5 (SPEC §9) and write a report.

    Per experiment DIR/5.x/ holds its figures (PNG), its data (CSV/JSON/NPZ) and
    params.json; DIR/summary.json the key figures and DIR/report.md the
    thesis's claims beside the measurements. Experiment folders that hold
    results are refused without --force (before anything is computed);
    summary.json and report.md are rebuilt from every experiment folder in DIR.
    With --scheduler the exploration grid's runs (5.7) are tasks on a dask
    cluster (the same seeds, so the same table); the rest runs here.
    """
    if quick and tiny:
        raise click.UsageError("give --quick or --tiny, not both")
    from ..experiments.reproduce import EXPERIMENTS, reproduce
    from .progress import two_bars

    if maps is None and os.environ.get("RANGEMI_SHARED_MAPS"):
        maps = Path(os.environ["RANGEMI_SHARED_MAPS"])
    scale = "tiny" if tiny else "quick" if quick else "full"
    keys = only or list(EXPERIMENTS)
    out = Path(out_dir)
    label = f"{len(keys)} experiment(s), {scale} form"
    with contextlib.ExitStack() as stack:
        client = None
        if scheduler is not None:
            from .. import distributed

            client = stack.enter_context(distributed.session(scheduler))
        bars = stack.enter_context(
            two_bars(label, unit="experiment", enabled=None if progress else False)
        )
        over, within = bars
        summary = reproduce(
            out,
            scale=scale,
            only=keys,
            jobs=jobs,
            force=force,
            maps=maps,
            progress=over if progress else None,
            detail=within if progress else None,
            client=client,
        )
    for key, entry in summary["experiments"].items():
        if key in keys:
            click.echo(f"{key} {entry['title']}: {entry['headline']}")
    click.echo(f"wrote {out / 'report.md'} and {out / 'summary.json'}")
