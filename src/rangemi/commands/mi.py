"""``rangemi mi MAP -o OUT``: the mutual-information surface of a map."""

from __future__ import annotations

import click

from ._options import (
    check_output,
    force_option,
    load_grid,
    map_argument,
    unknown_option,
    values_option,
)

#: output suffixes: an array, or a picture.
ARRAY_SUFFIXES = (".npy",)
PICTURE_SUFFIXES = (".png", ".pdf", ".svg")


@click.command("mi")
@map_argument
@click.option(
    "--beams",
    type=click.IntRange(min=1),
    default=None,
    help="Beams of the scan, spread evenly over the full circle (sphere in 3-D) "
    "[default: 200; a 1-D map always has 2].",
)
@values_option
@unknown_option
@click.option(
    "--noise-rate",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Rate Λ (per metre) of the barely distorted range noise (default: the library's, 9e100).",
)
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(dir_okay=False, path_type=None),
    help="Where to write: .npy (the array, indexed [y, x], row 0 at the origin, in "
    "nats·m^(n-1), i.e. nats·m for 2-D maps) or .png/.pdf/.svg (a heatmap).",
)
@force_option
def command(map_path, beams, values, unknown, noise_rate, output, force):
    """Compute the mutual information of a range scan at every cell of MAP."""
    from pathlib import Path

    output = check_output(Path(output), force, ARRAY_SUFFIXES + PICTURE_SUFFIXES)
    grid = load_grid(map_path, values, unknown)
    if output.suffix.lower() in PICTURE_SUFFIXES and grid.ndim != 2:
        raise ValueError(
            f"a heatmap needs a 2-D map, this one is {grid.ndim}-D; write the array with "
            "-o OUT.npy instead"
        )

    from rangemi import mutual_information

    from ._progress import run_with_progress

    if beams is None:
        beams = 2 if grid.ndim == 1 else 200
    options = {} if noise_rate is None else {"noise_rate": noise_rate}
    shape = " x ".join(str(n) for n in grid.shape)
    surface = run_with_progress(
        mutual_information,
        grid,
        beams=beams,
        label=f"mutual information on {shape} cells, {beams} beams",
        **options,
    )
    if output.suffix.lower() in ARRAY_SUFFIXES:
        import numpy as np

        np.save(output, surface, allow_pickle=False)
    else:
        from rangemi import viz

        axes = viz.plot_surface(
            surface, grid, title=f"mutual information, {beams} beams ({Path(map_path).name})"
        )
        viz.save_figure(axes.figure, output)
    click.echo(f"wrote {output}")
