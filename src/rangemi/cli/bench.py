"""``rangemi bench speed|accuracy|noise|killian``: the thesis's experiments (chapter 5)
and a real robot's log.

A click group called ``command`` (listed as ``"bench"`` in
:data:`rangemi.cli.COMMANDS`). Only click is imported at the top, so
``rangemi --help`` stays instant.
"""

from __future__ import annotations

from pathlib import Path

import click

from ..defaults import DEFAULT_BEAMS, KILLIAN, MAX_MAP_CELLS
from .options import (
    BEAMS,
    METRES,
    check_run_folder,
    force_option,
    map_argument,
    values_option,
)

__all__ = ["command"]

#: The largest side of a square map the benchmarks build (MAX_MAP_CELLS cells).
MAX_SIDE = int(MAX_MAP_CELLS**0.5)
#: The finest resolution of a figure (dots per inch).
MAX_DPI = 1200


def _check_outputs(out_dir: Path, names, force: bool) -> None:
    check_run_folder(out_dir, names, force)


def _sides(ctx, param, value):
    if value is None:
        return None
    try:
        sides = tuple(int(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"give comma-separated integers, got {value!r}") from None
    if any(s < 2 for s in sides):
        raise click.BadParameter("map sides must be >= 2 cells")
    if any(s > MAX_SIDE for s in sides):
        raise click.BadParameter(
            f"map sides must be at most {MAX_SIDE} cells ({MAX_SIDE} x {MAX_SIDE} = "
            f"{MAX_MAP_CELLS} cells, rangemi.defaults.MAX_MAP_CELLS), got {max(sides)}"
        )
    return sides


def _ranges(text):
    """``--ranges``: sensor ranges in whole cells, or none."""
    if text.strip().lower() in ("", "none"):
        return ()
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise click.BadParameter(
            f"give comma-separated whole numbers of cells or 'none', got {text!r}",
            param_hint="--ranges",
        ) from None
    if any(v < 1 for v in values):
        raise click.BadParameter("ranges must be >= 1 cell", param_hint="--ranges")
    return values


def _output_option(default: str, what: str):
    return click.option(
        "-o",
        "--output",
        "out_dir",
        type=click.Path(file_okay=False, path_type=Path),
        default=Path(default),
        show_default=True,
        help=f"Folder for {what}.",
    )


def _say(done, total, label: str) -> None:
    """A :class:`rangemi.progress.Progress` that prints each step's label."""
    click.echo(f"  {label}", err=True)


@click.group("bench")
def command():
    """Measure rangemi against the baselines (thesis chapter 5), and on a real log."""


@command.command("speed")
@click.option(
    "--full",
    is_flag=True,
    help="Time the baselines on every map size too "
    "(tens of minutes) instead of extrapolating beyond 256 x 256.",
)
@_output_option("bench-speed", "CSV/JSON/PNG")
@click.option("--beams", type=BEAMS, default=DEFAULT_BEAMS, show_default=True)
@click.option(
    "--sigma-cells",
    type=click.FloatRange(min=0.0, min_open=True),
    default=0.5,
    show_default=True,
    help="CSQMI range noise σ in cells.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random maps.")
@click.option(
    "--sides",
    callback=_sides,
    default=None,
    help="Comma-separated map sides to time Algorithm 1 on (overrides the default).",
)
@click.option(
    "--baseline-sides",
    callback=_sides,
    default=None,
    help="Comma-separated map sides to time the baselines on.",
)
@click.option(
    "--threads",
    type=click.IntRange(min=1),
    default=None,
    help="numba threads for every method [default: numba's, all cores].",
)
@click.option(
    "--clock",
    type=click.Choice(["wall", "cpu"]),
    default="wall",
    show_default=True,
    help="Elapsed time, or the CPU time of the process (on a busy machine, with --threads 1).",
)
@click.option(
    "--ranges",
    default="100,400",
    show_default=True,
    help="Sensor ranges in cells for the range-limited comparison, timed on the baselines' "
    "sides (all measured: up to 256 x 256, with --full 1024 x 1024); 'none' skips it.",
)
@click.option(
    "--real-map",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="A real map whose central crops join the range-limited comparison "
    "(e.g. building_31_incomplete.yaml, read with --values metre).",
)
@values_option
@force_option
def speed(
    full,
    out_dir,
    beams,
    sigma_cells,
    seed,
    sides,
    baseline_sides,
    threads,
    clock,
    ranges,
    real_map,
    values,
    force,
):
    """Time of a full-map MI vs map size: Algorithm 1, noiseless FSMI, truncated CSQMI."""
    reaches = _ranges(ranges)
    names = ("speed.csv", "speed.json", "speed.png")
    if reaches:
        names += ("speed_ranges.csv", "speed_ranges.json")
    _check_outputs(out_dir, names, force)
    real = None
    if real_map is not None:
        from .options import load_grid

        grid = load_grid(real_map, values, None)
        if grid.ndim != 2:
            raise click.BadParameter("the real map must be 2-D", param_hint="--real-map")
        real = (real_map.stem, grid)
    from ..experiments.speed import (
        THESIS_CPP_RATIOS,
        crossing_side,
        range_ratios,
        ratios,
        run_range_speed,
        run_speed,
        write_range_speed,
        write_speed,
    )
    from ..viz import save_figure
    from ..viz.bench import speed_figure

    if threads is not None:
        import numba

        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    rows = run_speed(
        full=full,
        beams=beams,
        sigma_cells=sigma_cells,
        seed=seed,
        sides=sides,
        baseline_sides=baseline_sides,
        clock=clock,
        progress=_say,
    )
    settings = {
        "full": full,
        "beams": beams,
        "sigma_cells": sigma_cells,
        "seed": seed,
        "threads": threads,
        "clock": clock,
    }
    paths = write_speed(rows, out_dir, settings=settings)
    extrapolated = any(not r.measured for r in rows)
    note = (
        "open markers: baselines extrapolated ∝ side³ from the largest timed map"
        if extrapolated
        else ""
    )
    figure = speed_figure(rows, ratios(rows), thesis_ratios=THESIS_CPP_RATIOS, note=note)
    paths.append(save_figure(figure, out_dir / "speed.png", dpi=120))
    click.echo(f"{'side':>6} {'method':>11} {'seconds':>10} {'ns/cell·beam':>13}  ratio")
    by = ratios(rows)
    for r in sorted(rows, key=lambda r: (r.side, r.method)):
        ratio = "" if r.method == "algorithm1" else f"{by[r.method].get(r.side, float('nan')):.0f}x"
        mark = "" if r.measured else " (extrapolated)"
        click.echo(
            f"{r.side:>6} {r.method:>11} {r.seconds:>10.4g} "
            f"{r.ns_per_cell_beam:>13.4g}  {ratio}{mark}"
        )
    for name, d in by.items():
        reach = {t: crossing_side(d, t) for t in (200, 1500)}
        text = ", ".join(
            f"{t}x at side ≈ {s:.0f}" if s else f"{t}x: not reached" for t, s in reach.items()
        )
        click.echo(f"{name}: {text}")
    if reaches:
        rows = run_range_speed(
            full=full,
            sides=baseline_sides,  # the baselines' sides: every timing is measured
            beams=beams,
            sigma_cells=sigma_cells,
            seed=seed,
            reaches=(None, *reaches),
            real=real,
            clock=clock,
            progress=_say,
        )
        paths += write_range_speed(rows, out_dir, settings={**settings, "ranges": reaches})
        click.echo("baseline / Algorithm 1 with a sensor range (all measured):")
        for (name, reach, method), by_side in range_ratios(rows).items():
            what = "unlimited" if reach is None else f"range {reach} cells"
            text = ", ".join(f"{side}²: {v:.0f}x" for side, v in sorted(by_side.items()))
            click.echo(f"  {name:>24} {what:>16} {method:>6}: {text}")
    click.echo("wrote " + ", ".join(str(p) for p in paths))


@command.command("accuracy")
@_output_option("bench-accuracy", "CSV/JSON/NPZ/PNG")
@click.option(
    "--samples",
    type=click.IntRange(min=1),
    default=200,
    show_default=True,
    help="Monte Carlo samples for the volume-element figure.",
)
@click.option("--beams", type=BEAMS, default=DEFAULT_BEAMS, show_default=True)
@click.option(
    "--side",
    type=click.IntRange(min=8, max=MAX_SIDE),
    default=40,
    show_default=True,
    help="Side (cells) of the generated room of the volume-element figure.",
)
@click.option("--seed", type=int, default=0, show_default=True)
@force_option
def accuracy(out_dir, samples, beams, side, seed, force):
    """Algorithm 1 vs quadrature (n = 1..3) and the volume element vs Monte Carlo."""
    names = ("accuracy_quadrature.csv", "volume_element.npz", "accuracy.json", "volume_element.png")
    _check_outputs(out_dir, names, force)
    from ..experiments.accuracy import demo_room, quadrature_table, volume_element, write_accuracy
    from ..viz import save_figure
    from ..viz.bench import volume_element_figure

    _say(0, 2, "quadrature")
    table = quadrature_table(seed=seed)
    _say(1, 2, f"volume element: Monte Carlo with {samples} samples")
    volume = volume_element(demo_room(side, seed=seed), beams=beams, samples=samples, seed=seed)
    paths = write_accuracy(table, volume, out_dir)
    figure = volume_element_figure(volume)
    paths.append(save_figure(figure, out_dir / "volume_element.png", dpi=110))
    click.echo(f"{'n':>2} {'Λ':>8} {'max abs err':>12} {'max rel err':>12} {'median rel':>11}")
    for row in table:
        click.echo(
            f"{row['dimension']:>2} {row['noise_rate']:>8.2g} {row['max_abs_error']:>12.2e} "
            f"{row['max_rel_error']:>12.2e} {row['median_rel_error']:>11.2e}"
        )
    for name, corr in volume["correlation"].items():
        click.echo(
            f"Monte Carlo vs {name}: Pearson {corr['pearson']:.4f}, Spearman {corr['spearman']:.4f}"
        )
    click.echo("wrote " + ", ".join(str(p) for p in paths))


@command.command("noise")
@map_argument
@_output_option("bench-noise", "noise_sigma.png and noise_sigma.json")
@values_option
@click.option(
    "--sigmas",
    default=None,
    help="Comma-separated σ in metres (0: Algorithm 1) [default: 0,0.05,0.25].",
)
@click.option("--beams", type=BEAMS, default=100, show_default=True)
@click.option("--dpi", type=click.IntRange(min=10, max=MAX_DPI), default=80, show_default=True)
@force_option
def noise(map_path, out_dir, values, sigmas, beams, dpi, force):
    """What range noise does to the MI surface of MAP (thesis §5.6, Algorithm 2)."""
    from ..experiments.noise import (
        DEFAULT_SIGMAS,
        NOISE_FILES,
        distortion_surfaces,
        summarise,
        write_noise,
    )
    from ..viz import save_figure, surfaces_row
    from .options import load_grid
    from .progress import progress_bar

    if sigmas is None:
        levels = list(DEFAULT_SIGMAS)
    else:
        try:
            levels = [float(v) for v in sigmas.split(",")]
        except ValueError:
            raise click.BadParameter(
                f"give comma-separated σ in metres, got {sigmas!r}", param_hint="--sigmas"
            ) from None
        if any(not (v >= 0.0) or v == float("inf") for v in levels):
            raise click.BadParameter("every σ must be a finite number >= 0", param_hint="--sigmas")
    _check_outputs(out_dir, (*NOISE_FILES, "noise_sigma.png"), force)
    grid = load_grid(map_path, values, None)
    with progress_bar(f"MI for {len(levels)} noise levels", unit="level") as progress:
        surfaces = distortion_surfaces(grid, levels, beams, progress=progress)
    rows = summarise(grid, surfaces)
    out_dir.mkdir(parents=True, exist_ok=True)
    titles = [("σ = 0 (Algorithm 1)" if s == 0 else f"σ = {s:g} m") for s in levels]
    figure = surfaces_row(grid, [surfaces[s][0] for s in levels], titles)
    paths = [save_figure(figure, out_dir / "noise_sigma.png", dpi=dpi)]
    settings = {"map": Path(map_path).name, "beams": beams, "values": values}
    paths.append(write_noise(rows, out_dir, settings=settings))

    def shown(v, digits):
        return "-" if v is None else f"{v:.{digits}f}"

    for row in rows:
        click.echo(
            f"σ = {row['sigma_m']:g} m: {row['seconds']:.2f} s, correlation with σ = 0 "
            f"{shown(row['correlation_with_sigma0'], 4)}, "
            f"frontier share {shown(row['frontier_share'], 3)}"
        )
    click.echo("wrote " + ", ".join(str(p) for p in paths))


def _scans(text):
    """``--draw``: comma-separated scan numbers, or none."""
    if text.strip().lower() in ("", "none"):
        return ()
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise click.BadParameter(
            f"give comma-separated scan numbers, got {text!r}", param_hint="--draw"
        ) from None


#: (flag, type, KILLIAN key, help) of ``bench killian``'s settings.
_KILLIAN_OPTIONS = (
    ("--every", click.IntRange(min=1), "every", "Scans between two MI surfaces (and from a pose "
     "to the 'next' one)."),
    ("--resolution", METRES, "resolution", "Cell side of the map, metres."),
    ("--max-range", METRES, "max_range", "Readings are trusted below this (metres); beyond, "
     "no return."),
    ("--mi-range", METRES, "mi_range", "Range (metres) of the MI's sensor."),
    ("--window", METRES, "window", "Side (metres) of the square of map around the robot the "
     "MI is computed on."),
    ("--beams", click.IntRange(min=1), "beams", "Beams of the MI's scan over the full circle "
     "(a 180° field of view sees half)."),
    ("--orientations", click.IntRange(min=1), "orientations", "Yaws evaluated per cell."),
)  # fmt: skip


def _killian_options(f):
    for flag, kind, key, text in reversed(_KILLIAN_OPTIONS):
        f = click.option(flag, type=kind, default=KILLIAN[key], show_default=True, help=text)(f)
    return f


@command.command("killian")
@click.argument("log_path", metavar="[LOG]", required=False, type=click.Path(path_type=Path))
@_output_option("bench-killian", "killian_map.png, killian_step<N>.png and killian.json")
@_killian_options
@click.option(
    "--scans",
    type=click.IntRange(min=2),
    default=None,
    help="Replay only the first N scans [default: all].",
)
@click.option(
    "--draw",
    default="251,276,301,326",
    show_default=True,
    help="Scan numbers of the steps to draw (1, 1 + every, 1 + 2 every, ...), or 'none'.",
)
@click.option(
    "--threads",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="numba threads (1: the CPU times measure the work on a busy machine).",
)
@force_option
def killian(
    log_path,
    out_dir,
    every,
    resolution,
    max_range,
    mi_range,
    window,
    beams,
    orientations,
    scans,
    draw,
    threads,
    force,
):
    """Map the MIT Killian Court log (or LOG) and score the robot's moves on the MI."""
    import math

    draw = _scans(draw)
    bad = [s for s in draw if s < 1 or (s - 1) % every]
    if bad:
        raise click.BadParameter(
            f"the MI surfaces follow scans 1, {1 + every}, {1 + 2 * every}, ...; "
            f"{', '.join(map(str, bad))} is not one of them",
            param_hint="--draw",
        )
    names = ["killian_map.png", *(f"killian_step{s}.png" for s in draw), "killian.json"]
    _check_outputs(out_dir, names, force)
    import numba

    from ..experiments.killian import find_killian, killian_run, write_killian
    from ..io.g2o import read_laser_log
    from .progress import progress_bar

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    path = find_killian(log_path)
    log = read_laser_log(path)
    if scans is not None:
        log = log.slice(0, scans)
    sensor = {"beams": beams, "fov": math.pi, "orientations": orientations, "mi_range": mi_range}
    settings = {
        "log": path.name,
        "scans": len(log),
        "every": every,
        "resolution": resolution,
        "max_range": max_range,
        "window": window,
        "threads": threads,
        **sensor,
    }
    late = sorted(s for s in draw if s - 1 + every >= len(log))
    if late:
        raise click.BadParameter(
            f"no MI surface after scan(s) {late}: the log has {len(log)} scans and a "
            f"surface needs the pose {every} scans later",
            param_hint="--draw",
        )
    keep = {(s - 1) // every for s in draw}
    with progress_bar(f"replaying {len(log)} scans", unit="scan") as progress:
        steps, grid = killian_run(
            log,
            every=every,
            resolution=resolution,
            max_range=max_range,
            window=window,
            keep=keep,
            progress=progress,
            **sensor,
        )
    paths = write_killian(steps, grid, log, out_dir, settings=settings, force=True)
    known = grid.known.mean()
    cpu = sorted(s.cpu_seconds for s in steps)[len(steps) // 2]
    pct = [s.percentile for s in steps if s.percentile == s.percentile]
    click.echo(
        f"map {grid.shape[0]} x {grid.shape[1]} cells of {resolution:g} m, {100 * known:.1f}% "
        f"known; {len(steps)} MI surfaces of {steps[0].cells} cells, median {cpu:.2f} s CPU "
        f"each; the robot's next pose: median percentile "
        f"{100 * sorted(pct)[len(pct) // 2]:.0f} of the reachable cells' MI"
    )
    click.echo("wrote " + ", ".join(str(p) for p in paths))
