"""Options and checks shared by the subcommands (click only at import time)."""

from __future__ import annotations

import math
from pathlib import Path

import click

__all__ = [
    "UnknownPrior",
    "check_output",
    "force_option",
    "map_argument",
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
        help="Prior for unknown cells: mean free path in metres (default 3), or 'half' for "
        "p = 1/2 per cell.",
    )(func)


def force_option(func):
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)


def check_output(path: Path, force: bool, suffixes=None) -> Path:
    """Refuse an output that exists (unless ``force``), an odd suffix or a missing folder."""
    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise click.BadParameter(
            f"{path.name!r} has no supported suffix; use one of {', '.join(suffixes)}",
            param_hint="'-o' / '--output'",
        )
    if path.exists() and not force:
        raise FileExistsError(f"{path} exists; pass --force to overwrite it")
    if path.exists() and path.is_dir():
        raise IsADirectoryError(f"{path} is a folder; give a file name")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"output folder {path.parent} does not exist; create it first")
    return path


def load_grid(map_path, values: str, unknown):
    """Load a map with the CLI's prior handling (None = the library default)."""
    from rangemi.grid import DEFAULT_MEAN_FREE_PATH
    from rangemi.io import load_map

    return load_map(
        map_path, unknown=DEFAULT_MEAN_FREE_PATH if unknown is None else unknown, values=values
    )
