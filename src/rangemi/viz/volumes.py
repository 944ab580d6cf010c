"""Pictures of 3-D maps and their MI: horizontal slices and a max-over-height projection.

A 3-D surface (``[z, y, x]``, row 0 at the origin) is drawn as one panel per
chosen height — the layer of voxels holding that world ``z`` — and a last
panel with, in every column, the largest MI over the voxels that are not
occupied. Each panel is a :func:`rangemi.viz.plot_surface`: occupied voxels
black, unknown ones hatched. In the projection a column is black when all
its voxels are occupied, hatched when its best voxel (the largest MI) is
unknown space. All panels share one colour scale, so heights can be compared.
"""

from __future__ import annotations

import numpy as np

from ..grid import OccupancyGrid, check_grid
from .maps import new_figure, plot_surface

__all__ = [
    "column_grid",
    "default_heights",
    "layer_at",
    "max_over_height",
    "plot_volume",
    "slice_grid",
]

#: Slices drawn when no height is chosen.
DEFAULT_SLICES = 3


def _check_3d(grid) -> OccupancyGrid:
    check_grid(grid)
    if grid.ndim != 3:
        raise ValueError(f"a volume picture needs a 3-D map, this one is {grid.ndim}-D")
    if grid.yaw != 0.0:
        raise ValueError("volume pictures are drawn for grids without yaw")
    return grid


def layer_at(grid, height: float) -> int:
    """The index of the layer of voxels that holds the world height ``height`` (metres).

    Raises
    ------
    ValueError
        The height lies outside the map (the message gives its z range).
    """
    grid = _check_3d(grid)
    z0 = grid.origin[2]
    top = z0 + grid.extent[2]
    k = int(np.floor((float(height) - z0) / grid.resolution))
    if not 0 <= k < grid.shape[0]:
        raise ValueError(
            f"height {height:g} m is outside the map, whose voxels span z = {z0:g} .. {top:g} m"
        )
    return k


def default_heights(grid, count: int = DEFAULT_SLICES) -> list[float]:
    """Up to ``count`` heights (metres): the centres of layers spread evenly through the
    map (the middle layers of ``count`` equal bands)."""
    grid = _check_3d(grid)
    nz = grid.shape[0]
    layers = sorted({int((i + 0.5) * nz / count) for i in range(count)})
    return [float(grid.origin[2] + (k + 0.5) * grid.resolution) for k in layers]


def slice_grid(grid, k: int) -> OccupancyGrid:
    """Layer ``k`` of a 3-D grid as a 2-D grid (same x, y geometry)."""
    grid = _check_3d(grid)
    return OccupancyGrid(grid.rate[k], grid.resolution, grid.origin[:2], known=grid.known[k])


def max_over_height(values, grid) -> tuple[np.ndarray, np.ndarray]:
    """The largest value in every column over its voxels that are not occupied.

    Returns
    -------
    best : ndarray, shape ``grid.shape[1:]``
        The maximum (``-inf`` where every voxel is occupied or not finite).
    layer : ndarray of int
        The layer that attains it (``-1`` there).
    """
    grid = _check_3d(grid)
    surface = np.asarray(values, dtype=np.float64)
    open_values = np.where(np.isinf(grid.rate) | ~np.isfinite(surface), -np.inf, surface)
    layer = np.argmax(open_values, axis=0)
    best = np.take_along_axis(open_values, layer[None], axis=0)[0]
    return best, np.where(np.isfinite(best), layer, -1)


def column_grid(grid, layer) -> OccupancyGrid:
    """The columns of a 3-D grid as a 2-D grid: occupied where ``layer`` is -1 (every
    voxel occupied), unknown where the voxel ``layer`` picks is unknown, else free."""
    grid = _check_3d(grid)
    layer = np.asarray(layer)
    rows, cols = np.indices(layer.shape)
    known = grid.known[np.maximum(layer, 0), rows, cols] | (layer < 0)
    return OccupancyGrid(np.where(layer < 0, np.inf, 0.0), grid.resolution, grid.origin[:2], known)


def plot_volume(
    values,
    grid,
    heights=None,
    *,
    title: str | None = None,
    label: str = "mutual information (nats·m²)",
):
    """Slices of a 3-D surface at ``heights`` and its max over height, side by side.

    Parameters
    ----------
    values : array_like, shape ``grid.shape``
        One number per voxel (e.g. the MI), indexed ``[z, y, x]``.
    grid : OccupancyGrid
        The 3-D map.
    heights : sequence of float, optional
        World heights ``z`` (metres) of the slices; default
        :func:`default_heights` (three layers spread through the map).
    title : str, optional
        The figure's title.
    label : str, optional
        The colour bars' label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    grid = _check_3d(grid)
    surface = np.asarray(values, dtype=np.float64)
    if surface.shape != grid.shape:
        raise ValueError(f"values have shape {surface.shape}, the map {grid.shape}")
    heights = default_heights(grid) if heights is None else [float(z) for z in heights]
    layers = [layer_at(grid, z) for z in heights]
    projection, layer = max_over_height(surface, grid)
    finite = projection[np.isfinite(projection)]
    top = float(finite.max()) if finite.size else 1.0
    ny, nx = grid.shape[1:]
    height = 3.6
    width = height * min(max(nx / ny, 0.6), 2.5) + 0.9
    fig, axes = new_figure(len(layers) + 1, width=width, height=height)
    for ax, z, k in zip(axes, heights, layers, strict=False):
        centre = grid.origin[2] + (k + 0.5) * grid.resolution
        name = f"z = {z:g} m (layer {k}, centre {centre:.3g} m)"
        plot_surface(surface[k], slice_grid(grid, k), ax, title=name, label=label)
    name = "max over height\n(hatched: the best voxel is unknown)"
    plot_surface(projection, column_grid(grid, layer), axes[-1], title=name, label=label)
    for ax in axes:
        for image in ax.get_images()[:1]:
            image.set_clim(0.0, top)
    if title:
        fig.suptitle(title)
    return fig
