"""``rangemi mi MAP -o OUT``: the mutual-information surface of a map."""

from __future__ import annotations

import click

from ..defaults import DEFAULT_BEAMS, DEFAULT_NOISE_RATE
from .options import (
    BEAMS,
    check_output,
    force_option,
    load_grid,
    map_argument,
    max_range_option,
    parse_fov,
    parse_numbers,
    reading_options,
    scheduler_option,
    unknown_option,
    values_option,
)

#: output suffixes: an array (.npz with the map's geometry, .ot as OctoMap node values), or a
#: picture.
ARRAY_SUFFIXES = (".npy", ".npz", ".ot")
PICTURE_SUFFIXES = (".png", ".pdf", ".svg")


@click.command("mi")
@map_argument
@click.option(
    "--beams",
    type=BEAMS,
    default=None,
    help="Beams of the scan, spread evenly over the full circle (sphere in 3-D) "
    f"[default: {DEFAULT_BEAMS}; a 1-D map always has 2].",
)
@values_option
@unknown_option
@reading_options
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
    "reports no return [default: unlimited]. There is no minimum range."
)
@click.option(
    "--fov",
    default=None,
    metavar="DEG|HxV",
    help="Field of view of the sensor in degrees: one angle on 2-D maps (e.g. 90), "
    "horizontal x vertical on 3-D maps (a depth camera's frustum, e.g. 87x58) "
    "[default: the full circle / sphere].",
)
@click.option(
    "--orientations",
    type=BEAMS,
    default=None,
    help="Compute the MI for this many evenly spaced yaws: .npy gets (K, *shape), .npz "
    "adds the yaws; a picture and .ot show the best yaw's MI.",
)
@click.option(
    "--slices",
    default=None,
    metavar="Z1,Z2,...",
    help="3-D pictures: the world heights (metres) of the horizontal slices drawn beside "
    "the max over height [default: three layers spread through the map].",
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
    help="Where to write: .npy (the array, indexed [y, x] / [z, y, x], row 0 at the "
    "origin, in nats·m^(n-1)), .npz (the array as 'mi' with 'resolution', 'origin' and, "
    "for views, 'yaws'), .ot (3-D: an OctoMap whose node values are the MI) or "
    ".png/.pdf/.svg (a heatmap; 3-D: slices and the max over height).",
)
@scheduler_option
@force_option
def command(
    map_path,
    beams,
    values,
    unknown,
    depth,
    resolution,
    sensor_origin,
    noise_rate,
    noise,
    max_range,
    fov,
    orientations,
    slices,
    given,
    bound,
    output,
    force,
    scheduler,
):
    """Compute the mutual information of a range scan at every cell of MAP.

    MAP is a map_server YAML, an image, .npy/.npz, an OctoMap .bt/.ot file or a
    .ply/.pcd point cloud (with --resolution).
    """
    from pathlib import Path

    from .._validation import check_max_range

    # before any work: a one-line error
    check_max_range(max_range, "--max-range", "omit --max-range")
    positions = [_parse_position(text) for text in given]
    if scheduler is not None and positions:
        raise ValueError("--given bounds are computed here: drop --scheduler (or --given)")
    if bound != "both" and not positions:
        raise ValueError("--bound chooses a conditional MI bound: it needs --given X,Y")
    if noise is not None:
        from ..mi.noise import parse_noise

        noise = parse_noise(noise)
        if noise_rate is not None:
            raise ValueError("--noise-rate is the barely distorted sensor's; drop it with --noise")
    heights = None if slices is None else parse_numbers(slices, "--slices")

    output = check_output(Path(output), force, ARRAY_SUFFIXES + PICTURE_SUFFIXES)
    grid = load_grid(map_path, values, unknown, depth, resolution, sensor_origin)
    _check_output_kind(output, grid, positions, heights)
    fov = None if fov is None else parse_fov(fov, grid.ndim)

    import numpy as np

    from .._files import check_finite
    from ..mi.conditional import conditional_mutual_information
    from .progress import run_with_progress

    if beams is None:
        beams = 2 if grid.ndim == 1 else DEFAULT_BEAMS
    options = {} if noise_rate is None else {"noise_rate": noise_rate}
    if max_range is not None:
        options["max_range"] = max_range
    if noise is not None:
        options["noise"] = noise
    if fov is not None:
        _check_fov(fov, beams, grid.ndim)
        options["fov"] = fov
    if orientations is not None:
        from .._validation import check_cells

        check_cells((orientations, *grid.shape), "the MI at every orientation (--orientations)")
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
            run_with_progress(
                _surface_function(scheduler, grid), grid, beams=beams, label=label, **options
            )
        ]
    check_finite(surfaces, "the computed MI", output)
    if output.suffix.lower() in ARRAY_SUFFIXES:
        _write_array(output, surfaces, grid, beams, orientations)
    else:
        what = _describe_scan(beams, fov, max_range, orientations)
        title = "mutual information" if not positions else f"conditional MI, {bound} bound"
        figure = _picture(surfaces, grid, positions, heights, orientations, title, what, map_path)
        from .. import viz

        viz.save_figure(figure, output)
    click.echo(f"wrote {output}")


def _surface_function(scheduler, grid):
    """``mutual_information`` here, or on the dask cluster ``--scheduler`` names."""
    from ..mi.information import mutual_information

    if scheduler is None:
        return mutual_information
    if grid.ndim == 1:
        raise ValueError("--scheduler is for 2-D and 3-D maps (a 1-D map has two beams)")
    from .. import distributed

    def on_cluster(grid, **options):
        with distributed.session(scheduler) as client:
            return distributed.mutual_information(grid, client=client, **options)

    return on_cluster


def _check_output_kind(output, grid, positions, heights) -> None:
    """Refuse, before computing, an output that cannot hold this map's result."""
    suffix = output.suffix.lower()
    if suffix in PICTURE_SUFFIXES and grid.ndim == 1:
        raise ValueError(
            "a heatmap needs a 2-D or 3-D map, this one is 1-D; write the array with "
            "-o OUT.npy instead"
        )
    if suffix == ".ot" and grid.ndim != 3:
        raise ValueError(
            f".ot (OctoMap) holds the MI of 3-D maps, this one is {grid.ndim}-D; write .npz"
        )
    if positions and suffix in (".npz", ".ot"):
        raise ValueError("--given bounds are written as .npy ([lower, upper]) or a picture")
    if heights is not None:
        if not (suffix in PICTURE_SUFFIXES and grid.ndim == 3):
            raise ValueError(
                "--slices chooses the heights drawn in a 3-D map's picture (-o OUT.png)"
            )
        from ..viz.volumes import layer_at

        for z in heights:
            layer_at(grid, z)  # outside the map: fail before computing


def _check_fov(fov, beams: int, ndim: int) -> None:
    """A 2-D ``--fov`` (radians here, degrees on the command line) must cover at least
    one of the beams."""
    import math

    if ndim != 2:
        return
    spacing = 360.0 / beams
    if round(math.degrees(fov) / spacing) < 1:
        raise ValueError(
            f"--fov {math.degrees(fov):g}° is narrower than one beam ({spacing:g}° apart with "
            f"--beams {beams}); give a field of view wider than {0.5 * spacing:g}° or more beams"
        )


def _write_array(output, surfaces, grid, beams, orientations) -> None:
    import numpy as np

    from ..io import save_surface
    from ..mi.views import best_view, view_yaws

    suffix = output.suffix.lower()
    if suffix == ".npy":
        array = surfaces[0] if len(surfaces) == 1 else np.stack(surfaces)
        with output.open("wb") as handle:  # this very name: np.save(path) appends .npy to .NPY
            np.save(handle, array, allow_pickle=False)
    elif orientations is None:
        save_surface(surfaces[0], grid, output)
    elif suffix == ".npz":
        save_surface(surfaces[0], grid, output, yaws=view_yaws(grid.ndim, beams, orientations))
    else:  # .ot: one value per voxel, the best view's
        save_surface(best_view(surfaces[0])[0], grid, output)


def _describe_scan(beams, fov, max_range, orientations) -> str:
    import math

    what = f"{beams} beams"
    if isinstance(fov, tuple):
        what += f", {math.degrees(fov[0]):g}x{math.degrees(fov[1]):g}° frustum"
    elif fov is not None:
        what += f", {math.degrees(fov):g}° field of view"
    what += f", {max_range:g} m range" if max_range is not None else ""
    what += f", best of {orientations} yaws" if (orientations is not None) else ""
    return what


def _picture(surfaces, grid, positions, heights, orientations, title, what, map_path):
    """The figure of the computed surfaces (the best view's when there are orientations)."""
    from pathlib import Path

    from .. import viz
    from ..mi.views import best_view

    if orientations is not None:
        surfaces = [best_view(s)[0] for s in surfaces]
    name = Path(map_path).name
    if grid.ndim == 3:
        return viz.plot_volume(surfaces[0], grid, heights, title=f"{title}, {what} ({name})")
    if len(surfaces) == 1:
        return viz.plot_surface(surfaces[0], grid, title=f"{title}, {what} ({name})").figure
    return viz.bounds_side_by_side(
        surfaces[0],
        surfaces[1],
        grid,
        positions,
        title=f"conditional MI bounds, {what} ({name})",
    )


def _parse_position(text):
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--given takes X,Y in metres (e.g. 1.5,2.0), got {text!r}") from None
    return x, y
