"""``rangemi mi MAP -o OUT``: the mutual-information surface of a map."""

from __future__ import annotations

import click

from ..defaults import DEFAULT_BEAMS, DEFAULT_NOISE_RATE
from .options import (
    check_output,
    force_option,
    fov_option,
    load_grid,
    map_argument,
    max_range_option,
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
    f"[default: {DEFAULT_BEAMS}; a 1-D map always has 2].",
)
@values_option
@unknown_option
@click.option(
    "--noise-rate",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Rate Λ (per metre) of the barely distorted range noise (default: the library's, "
    f"{DEFAULT_NOISE_RATE:g}).",
)
@click.option(
    "--noise",
    default=None,
    metavar="KIND:WIDTH",
    help="Symmetric range noise, lengths in metres: gaussian:SIGMA[:TRUNCATE] or "
    "uniform:HALF_WIDTH (Algorithm 2). Default: the barely distorted sensor (Algorithm 1).",
)
@max_range_option(
    "The sensor's maximum range in metres; a beam that meets nothing within it "
    "reports no return [default: unlimited]."
)
@fov_option
@click.option(
    "--orientations",
    type=click.IntRange(min=1),
    default=None,
    help="Compute the MI for this many evenly spaced yaws: .npy gets (K, rows, cols); "
    "a picture shows the best yaw's MI.",
)
@click.option(
    "--given",
    "given",
    multiple=True,
    metavar="X,Y",
    help="World position (metres) of a scan already planned; repeat for several. "
    "Writes bounds on the conditional MI: .npy gets [lower, upper] stacked, a "
    "picture shows both side by side.",
)
@click.option(
    "--bound",
    type=click.Choice(["both", "lower", "upper"]),
    default="both",
    show_default=True,
    help="With --given: which conditional bound to compute. One bound is one surface "
    "(about 1.15x one unconditional surface; both about 1.5x).",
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
def command(
    map_path,
    beams,
    values,
    unknown,
    noise_rate,
    noise,
    max_range,
    fov,
    orientations,
    given,
    bound,
    output,
    force,
):
    """Compute the mutual information of a range scan at every cell of MAP."""
    from pathlib import Path

    from .._validation import check_max_range

    check_max_range(max_range, "--max-range")  # before any work: a one-line error
    positions = [_parse_position(text) for text in given]
    if bound != "both" and not positions:
        raise ValueError("--bound chooses a conditional MI bound: it needs --given X,Y")
    if noise is not None:
        from ..mi.noise import parse_noise

        noise = parse_noise(noise)
        if noise_rate is not None:
            raise ValueError("--noise-rate is the barely distorted sensor's; drop it with --noise")

    output = check_output(Path(output), force, ARRAY_SUFFIXES + PICTURE_SUFFIXES)
    grid = load_grid(map_path, values, unknown)
    if output.suffix.lower() in PICTURE_SUFFIXES and grid.ndim != 2:
        raise ValueError(
            f"a heatmap needs a 2-D map, this one is {grid.ndim}-D; write the array with "
            "-o OUT.npy instead"
        )

    import math

    import numpy as np

    from .. import viz
    from ..mi.conditional import conditional_mutual_information
    from ..mi.information import mutual_information
    from ..mi.views import best_view
    from .progress import run_with_progress

    if beams is None:
        beams = 2 if grid.ndim == 1 else DEFAULT_BEAMS
    options = {} if noise_rate is None else {"noise_rate": noise_rate}
    if max_range is not None:
        options["max_range"] = max_range
    if noise is not None:
        options["noise"] = noise
    if fov is not None:
        if grid.ndim != 2:
            raise ValueError("--fov is in degrees for 2-D maps; use the Python API for 3-D")
        options["fov"] = math.radians(fov)
    if orientations is not None:
        options["orientations"] = orientations
    shape = " x ".join(str(n) for n in grid.shape)
    label = f"mutual information on {shape} cells, {beams} beams"
    if positions:
        grid.world_to_cell(np.array(positions))  # outside the map: fail before computing
        bounds = run_with_progress(
            conditional_mutual_information,
            grid,
            positions,
            beams=beams,
            label=f"conditional {label}, {len(positions)} given scan(s)",
            bound=bound,
            **options,
        )
        surfaces = [s for s in (bounds.lower, bounds.upper) if s is not None]
    else:
        surfaces = [
            run_with_progress(mutual_information, grid, beams=beams, label=label, **options)
        ]
    if output.suffix.lower() in ARRAY_SUFFIXES:
        np.save(
            output, surfaces[0] if len(surfaces) == 1 else np.stack(surfaces), allow_pickle=False
        )
    else:
        if orientations is not None:
            surfaces = [best_view(s)[0] for s in surfaces]
        what = f"{beams} beams" + (f", {fov:g}° field of view" if fov is not None else "")
        what += f", {max_range:g} m range" if max_range is not None else ""
        what += f", best of {orientations} yaws" if (orientations is not None) else ""
        name = Path(map_path).name
        if len(surfaces) == 1:
            title = "mutual information" if not positions else f"conditional MI, {bound} bound"
            axes = viz.plot_surface(surfaces[0], grid, title=f"{title}, {what} ({name})")
            figure = axes.figure
        else:
            figure = viz.bounds_side_by_side(
                surfaces[0],
                surfaces[1],
                grid,
                positions,
                title=f"conditional MI bounds, {what} ({name})",
            )
        viz.save_figure(figure, output)
    click.echo(f"wrote {output}")


def _parse_position(text):
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--given takes X,Y in metres (e.g. 1.5,2.0), got {text!r}") from None
    return x, y
