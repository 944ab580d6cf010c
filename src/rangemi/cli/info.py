"""``rangemi info MAP``: what a map holds (size, geometry, known share, entropy)."""

from __future__ import annotations

import click

from ..defaults import DEFAULT_MEAN_FREE_PATH
from .options import load_grid, map_argument, reading_options, unknown_option, values_option


def describe(grid, prior) -> list[str]:
    """The lines that ``rangemi info`` prints for ``grid``."""
    import numpy as np

    cells = grid.size
    known = grid.known
    occupied = np.isinf(grid.rate) & known
    free = (grid.rate == 0.0) & known
    partial = known & ~occupied & ~free
    unknown = ~known
    shape = " x ".join(str(n) for n in grid.shape)
    axes = {1: "cells", 2: "cells (rows x columns)", 3: "cells (layers x rows x columns)"}
    extent = " x ".join(f"{v:g}" for v in grid.extent)
    origin = ", ".join(f"{v:g}" for v in grid.origin)

    def share(mask) -> str:
        count = int(np.count_nonzero(mask))
        return f"{count / cells:7.2%}  ({count} cells)"

    prior_text = "p = 1/2 per cell" if prior == "half" else f"mean free path {prior:g} m"
    return [
        f"shape       {shape} {axes[grid.ndim]}",
        f"resolution  {grid.resolution:g} m",
        f"origin      ({origin}) m, yaw {grid.yaw:g} rad",
        f"extent      {extent} m (x, y[, z])",
        f"known       {share(known)}",
        f"unknown     {share(unknown)}  prior: {prior_text}",
        f"occupied    {share(occupied)}  (known, p = 1)",
        f"free        {share(free)}  (known, p = 0)",
        f"partial     {share(partial)}  (known, 0 < p < 1)",
        f"entropy     {grid.entropy():.6g} nats",
    ]


@click.command("info")
@map_argument
@values_option
@unknown_option
@reading_options
def command(map_path, values, unknown, depth, resolution, sensor_origin):
    """Describe MAP: shape, resolution, origin, known/unknown and occupied/free shares, entropy.

    MAP is a map_server YAML, an image, .npy/.npz, an OctoMap .bt/.ot file or a
    .ply/.pcd point cloud (with --resolution).
    """
    grid = load_grid(map_path, values, unknown, depth, resolution, sensor_origin)
    click.echo(f"map         {map_path}")
    for line in describe(grid, DEFAULT_MEAN_FREE_PATH if unknown is None else unknown):
        click.echo(line)
