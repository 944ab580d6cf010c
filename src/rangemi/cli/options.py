"""Options and checks shared by the subcommands.

Only click and :mod:`rangemi.defaults` (plain Python) are imported at the top,
so that ``rangemi --help`` lists the commands without loading numpy or numba.
Defaults shown in the help come from :mod:`rangemi.defaults`.
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..defaults import DEFAULT_MEAN_FREE_PATH, EXPLORE

__all__ = [
    "PlannerChoice",
    "UnknownPrior",
    "check_output",
    "exploration_config",
    "force_option",
    "load_grid",
    "load_world",
    "map_argument",
    "parse_start",
    "run_folder_options",
    "sensor_options",
    "unknown_option",
    "values_option",
]


class UnknownPrior(click.ParamType):
    """A mean free path in metres (``inf`` allowed) or ``half``."""

    name = "METRES|half"

    def get_metavar(self, param, ctx=None):
        return "METRES|half"

    def convert(self, value, param, ctx):
        if not isinstance(value, str):
            return value
        if value.strip().lower() == "half":
            return "half"
        try:
            number = float(value)
        except ValueError:
            self.fail(f"{value!r} is neither a mean free path in metres nor 'half'", param, ctx)
        if math.isnan(number) or number <= 0:
            self.fail(f"the mean free path must be > 0 metres, got {value!r}", param, ctx)
        return number


def map_argument(func):
    return click.argument("map_path", metavar="MAP", type=click.Path(path_type=Path))(func)


def values_option(func):
    return click.option(
        "--values",
        type=click.Choice(["cell", "metre"]),
        default="cell",
        show_default=True,
        help="How to read the map's levels: 'cell' = per-cell occupancy (ROS), 'metre' = "
        "grey level is the vacancy per metre (the thesis author's maps).",
    )(func)


def unknown_option(func):
    return click.option(
        "--unknown",
        type=UnknownPrior(),
        default=None,
        help=f"Prior for unknown cells: mean free path in metres (default "
        f"{DEFAULT_MEAN_FREE_PATH:g}), or 'half' for p = 1/2 per cell.",
    )(func)


def force_option(func):
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)


def check_output(path: Path, force: bool, suffixes=None) -> Path:
    """Refuse an output that exists (unless ``force``), an odd suffix or a missing folder."""
    from .._files import check_folder, refuse_overwrite

    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise click.BadParameter(
            f"{path.name!r} has no supported suffix; use one of {', '.join(suffixes)}",
            param_hint="'-o' / '--output'",
        )
    (path,) = refuse_overwrite([path], force)
    return check_folder(path)


def load_grid(map_path, values: str, unknown):
    """Load a map with the CLI's prior handling (None = the library default)."""
    from ..io import load_map

    return load_map(
        map_path, unknown=DEFAULT_MEAN_FREE_PATH if unknown is None else unknown, values=values
    )


# ---------------------------------------------------------------------- exploration
class PlannerChoice(click.Choice):
    """The names of :data:`rangemi.explore.planners.PLANNERS`, read when first needed
    (so that listing the commands does not import the simulator)."""

    def __init__(self):
        super().__init__((), case_sensitive=True)

    @property
    def choices(self):
        from ..explore.planners import PLANNERS

        return tuple(PLANNERS)

    @choices.setter
    def choices(self, value):  # click's __init__ assigns it; the registry decides
        pass


def planner_names() -> str:
    """Every registered planner, comma-separated (the default of ``--planners``)."""
    return ",".join(PlannerChoice().choices)


_POSITIVE = click.FloatRange(0, min_open=True)

#: (flag, type, default, help) of the options explore and compare share.
_SENSOR_OPTIONS = (
    (
        "--eta",
        float,
        EXPLORE["eta"],
        "Distance penalty of gbl (per metre) / threshold e^-eta of conditional.",
    ),
    ("--beams", click.IntRange(1), EXPLORE["beams"], "Beams of the sensor over its field of view."),
    (
        "--fov",
        click.FloatRange(0, 360, min_open=True),
        math.degrees(EXPLORE["fov"]),
        "Field of view in degrees.",
    ),
    (
        "--max-range",
        _POSITIVE,
        EXPLORE["max_range"],
        "Maximum range in metres, of the sensor and of every MI the planners use (a beam "
        "that reaches it reports no return).",
    ),
    (
        "--noise",
        str,
        EXPLORE["noise"],
        "Range noise of the simulated sensor, as for 'rangemi mi --noise': "
        "gaussian:SIGMA[:TRUNCATE] or uniform:HALF_WIDTH in metres (a bare number is a "
        "Gaussian sigma) [default: exact ranges].",
    ),
    ("--radius", click.FloatRange(0), EXPLORE["robot_radius"], "Robot radius in metres."),
    ("--spacing", _POSITIVE, EXPLORE["scan_spacing"], "Metres travelled between scans."),
    (
        "--coverage",
        click.FloatRange(0, 1, min_open=True),
        EXPLORE["coverage_target"],
        "Stop at this known fraction of reachable space.",
    ),
    ("--budget", _POSITIVE, None, "Distance budget in metres (default: none)."),
    (
        "--orientations",
        click.IntRange(1),
        EXPLORE["orientations"],
        "Yaws evaluated per cell for a limited fov.",
    ),
    ("--unknown", _POSITIVE, EXPLORE["unknown"], "Prior of unknown space: mean free path (m)."),
    (
        "--coarsen",
        click.IntRange(1),
        EXPLORE["coarsen"],
        "Merge NxN cells of the world (a cell with any wall is a wall).",
    ),
)


def sensor_options(f):
    """The sensor, robot and stopping options of ``explore`` and ``compare``."""
    for flag, kind, default, text in reversed(_SENSOR_OPTIONS):
        f = click.option(
            flag, type=kind, default=default, show_default=default is not None, help=text
        )(f)
    return f


def run_folder_options(what: str):
    """``-o/--output`` (a folder, required), ``--force`` and ``--progress/--no-progress``
    of the commands that write a folder of results; ``what`` says what goes in it."""

    def decorate(f):
        f = click.option("--progress/--no-progress", default=True, show_default=True)(f)
        f = force_option(f)
        return click.option(
            "-o",
            "--output",
            "out_dir",
            type=click.Path(file_okay=False),
            required=True,
            help=f"Folder for {what}.",
        )(f)

    return decorate


def load_world(spec: str, coarsen: int):
    """A world from a map file (YAML or image) or a generated-world spec."""
    from ..explore.generate import world_from_spec
    from ..explore.world import load_world as load

    path = Path(spec)
    files = (".yaml", ".yml", ".png", ".pgm", ".jpg", ".jpeg", ".bmp")
    is_file = path.suffix.lower() in files or path.exists()
    world = load(path) if is_file else world_from_spec(spec)
    return world.coarsened(coarsen) if coarsen > 1 else world


def parse_start(text):
    """``X,Y`` in metres, or None."""
    if text is None:
        return None
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise click.BadParameter(f"expected X,Y in metres, got {text!r}") from exc
    return (x, y)


def exploration_config(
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
    """The :class:`~rangemi.explore.ExplorationConfig` of the shared options (fov in degrees)."""
    from ..explore.run import ExplorationConfig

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
