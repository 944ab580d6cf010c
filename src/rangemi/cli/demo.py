"""``rangemi demo``: the whole job on a floor plan the project generates itself."""

from __future__ import annotations

import click

from ..defaults import DEMO_BEAMS
from .options import BEAMS, force_option


@click.command("demo")
@click.option(
    "-o",
    "--output",
    "out_dir",
    default="rangemi-demo",
    show_default=True,
    type=click.Path(file_okay=False),
    help="Folder for the demo's map, MI array and picture (created if missing).",
)
@click.option(
    "--beams",
    type=BEAMS,
    default=DEMO_BEAMS,
    show_default=True,
    help="Beams per scan.",
)
@force_option
def command(out_dir, beams, force):
    """Generate a partly explored floor plan, compute its MI surface, and draw both."""
    from ..experiments.demo import run_demo
    from .progress import run_with_progress

    paths = run_with_progress(
        run_demo,
        out_dir,
        beams=beams,
        force=force,
        label=f"mutual information, {beams} beams",
    )
    click.echo(f"picture: {paths['picture']}")
    click.echo(f"map:     {paths['map']}  (try: rangemi info {paths['map']})")
    click.echo(f"MI:      {paths['surface']}  (nats·m, indexed [y, x], row 0 at the origin)")
