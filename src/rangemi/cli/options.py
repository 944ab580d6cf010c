"""Options and checks shared by the subcommands.

Only click and :mod:`rangemi.defaults` (plain Python) are imported at the top,
so that ``rangemi --help`` lists the commands without loading numpy or numba.
Defaults shown in the help come from :mod:`rangemi.defaults`.
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..defaults import DEFAULT_MEAN_FREE_PATH, EXPLORE, MAX_BEAMS

__all__ = [
    "BEAMS",
    "METRES",
    "FiniteMetres",
    "PlannerChoice",
    "UnknownPrior",
    "check_output",
    "check_run_folder",
    "exploration_config",
    "force_option",
    "fov_option",
    "load_grid",
    "load_world",
    "map_argument",
    "max_range_option",
    "parse_fov",
    "parse_numbers",
    "parse_start",
    "reading_options",
    "run_folder_options",
    "scheduler_option",
    "sensor_options",
    "unknown_option",
    "values_option",
]


#: The type of every ``--beams`` (and ``--orientations``): a whole number from 1 to
#: :data:`~rangemi.defaults.MAX_BEAMS`, so that an absurd count is a one-line usage
#: error before anything is allocated.
BEAMS = click.IntRange(min=1, max=MAX_BEAMS)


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


def max_range_option(text: str):
    """``--max-range METRES`` (None: unlimited), ``text`` saying what it does."""
    return click.option("--max-range", type=float, default=None, metavar="METRES", help=text)


def fov_option(func):
    """``--fov`` in degrees, (0, 360] (None: the full circle)."""
    return click.option(
        "--fov",
        type=click.FloatRange(min=0.0, max=360.0, min_open=True),
        default=None,
        help="Field of view of the sensor in degrees (2-D maps) [default: 360].",
    )(func)


def force_option(func):
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)


def check_output(path: Path, force: bool, suffixes=None) -> Path:
    """Refuse an output that exists (unless ``force``), an odd suffix (compared
    case-insensitively: ``out.NPY`` is an array), a missing or unwritable folder.

    The path returned is the file the command writes and reports, exactly.
    """
    from .._files import check_folder, refuse_overwrite

    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise click.BadParameter(
            f"{path.name!r} has no supported suffix; use one of {', '.join(suffixes)}",
            param_hint="'-o' / '--output'",
        )
    (path,) = refuse_overwrite([path], force)
    return check_folder(path)


def parse_numbers(text: str, option: str, count: int | None = None) -> list[float]:
    """``A,B,...`` as floats (``count`` of them if given), else a one-line error."""
    try:
        numbers = [float(v) for v in text.split(",")]
    except ValueError:
        numbers = []
    if not numbers or (count is not None and len(numbers) != count):
        many = f"{count} numbers" if count else "numbers"
        raise click.BadParameter(
            f"expected {many} separated by commas, got {text!r}", param_hint=f"'{option}'"
        )
    return numbers


def parse_fov(text: str, ndim: int):
    """A field of view in degrees as the API's radians: ``DEG`` (2-D) or ``HxV`` (3-D)."""
    parts = text.lower().split("x")
    try:
        degrees = [float(v) for v in parts]
    except ValueError:
        degrees = []
    if ndim == 3 and len(degrees) != 2:
        raise click.BadParameter(
            f"a 3-D map's sensor has a frustum: give HxV in degrees (e.g. 87x58), got {text!r}",
            param_hint="'--fov'",
        )
    if ndim != 3 and len(degrees) != 1:
        raise click.BadParameter(
            f"a {ndim}-D map's field of view is one angle in degrees (e.g. 90), got {text!r}",
            param_hint="'--fov'",
        )
    limits = (360.0, 180.0)
    for value, limit in zip(degrees, limits, strict=False):
        if not 0.0 < value <= limit:
            raise click.BadParameter(
                f"{text!r}: angles must lie in (0, 360] degrees (vertical: (0, 180])",
                param_hint="'--fov'",
            )
    radians = [math.radians(v) for v in degrees]
    return radians[0] if ndim != 3 else tuple(radians)


def reading_options(func):
    """``--depth`` (OctoMap), ``--resolution`` and ``--sensor-origin`` (point clouds)."""
    func = click.option(
        "--sensor-origin",
        default=None,
        metavar="X,Y,Z",
        help="Point clouds: where the sensor was, metres (PLY needs it; PCD: its VIEWPOINT).",
    )(func)
    func = click.option(
        "--resolution",
        type=click.FloatRange(min=0.0, min_open=True),
        default=None,
        metavar="METRES",
        help="Point clouds (.ply, .pcd): the voxel side of the map built from the scan.",
    )(func)
    return click.option(
        "--depth",
        type=click.IntRange(1, 16),
        default=None,
        help="OctoMap files (.bt, .ot): the tree level to read, 16 = leaves; each level "
        "less doubles the voxel side [default: 16].",
    )(func)


def check_run_folder(out_dir, names, force: bool) -> Path:
    """The output folder of a command that writes several files: every file it
    will write (``names``, relative to the folder) is refused if it exists
    (unless ``force``), and the folder must be creatable and writable. Runs
    before any computing; creates nothing."""
    from .._files import check_writable, refuse_overwrite

    out = Path(out_dir)
    refuse_overwrite([out / name for name in names], force)
    return check_writable(out)


def load_grid(map_path, values: str, unknown, depth=None, resolution=None, sensor_origin=None):
    """Load a map with the CLI's prior handling (None = the library default) and the
    options of :func:`reading_options` (those not given are not passed on)."""
    from ..io import load_map

    if sensor_origin is not None:
        sensor_origin = parse_numbers(sensor_origin, "--sensor-origin", 3)
    return load_map(
        map_path,
        unknown=DEFAULT_MEAN_FREE_PATH if unknown is None else unknown,
        values=values,
        depth=depth,
        resolution=resolution,
        sensor_origin=sensor_origin,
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


class FiniteMetres(click.ParamType):
    """A finite length > 0 in metres (``inf`` and ``nan`` refused in the CLI's words);
    :data:`METRES` is one."""

    name = "metres"

    def convert(self, value, param, ctx):
        try:
            metres = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number of metres", param, ctx)
        if not (math.isfinite(metres) and metres > 0):
            self.fail(f"{value!r} must be a finite length > 0 in metres", param, ctx)
        return metres


#: The type of the options that take a finite length > 0 in metres (explore / compare
#: ``--max-range``, ``bench killian``'s lengths).
METRES = FiniteMetres()


class Scale(click.ParamType):
    """A number > 0, ``inf`` allowed (no scale), ``nan`` refused, as
    :func:`rangemi._validation.check_scale` says; :data:`SCALE` is one."""

    name = "float"

    def convert(self, value, param, ctx):
        from .._validation import check_scale  # numpy: not at the CLI's start

        try:
            scale = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        try:
            return check_scale(scale, "the value")
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


#: The type of ``--horizon`` (explore / compare): in sensor ranges, ``inf`` allowed.
SCALE = Scale()


#: (flag, type, default, help) of the options explore and compare share.
_SENSOR_OPTIONS = (
    (
        "--eta",
        float,
        EXPLORE["eta"],
        "Distance penalty of gbl (per metre) / threshold e^-eta of conditional.",
    ),
    (
        "--horizon",
        SCALE,
        EXPLORE["rate_horizon"],
        "rate: a goal d metres away counts exp(-d / (HORIZON x max range)) of its "
        "information per metre ('inf': no discount).",
    ),
    ("--beams", BEAMS, EXPLORE["beams"], "Beams of the sensor over its field of view."),
    (
        "--fov",
        click.FloatRange(0, 360, min_open=True),
        math.degrees(EXPLORE["fov"]),
        "Field of view in degrees.",
    ),
    (
        "--max-range",
        METRES,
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
        BEAMS,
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


def scheduler_option(func):
    """``--scheduler local:N | tcp://HOST:PORT``: run on a dask cluster (rangemi[dask])."""
    return click.option(
        "--scheduler",
        default=None,
        metavar="local:N|tcp://HOST:PORT",
        help="Run on a dask cluster: N local worker processes, or a scheduler's address "
        '(pip install "rangemi[dask]"; docs/distributed.md).',
    )(func)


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
    if not (math.isfinite(x) and math.isfinite(y)):
        raise click.BadParameter(f"expected X,Y in metres (finite numbers), got {text!r}")
    return (x, y)


def exploration_config(
    planner,
    seed,
    start,
    eta,
    horizon,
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
        rate_horizon=horizon,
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
