"""MI surfaces out: the array alone, with its map's geometry, or as an octree's node values.

=========  ====================================================================
``.npy``   the array alone (``[y, x]`` / ``[z, y, x]``, or ``(K, ...)`` views)
``.npz``   ``mi`` (the array), ``resolution`` (metres), ``origin`` (the
           corner of cell ``[0, ..., 0]``, ``(x, y[, z])``; 2-D: ROS
           ``[x, y, yaw]``), and ``yaws`` (radians) for a stack of views
``.ot``    an OctoMap file whose node values are the MI of a 3-D map (one
           surface: a stack of views needs ``best_view`` first); needs
           ``octomap-python``
=========  ====================================================================
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._files import check_folder
from ..grid import check_grid
from .octree import save_octree_values

__all__ = ["SURFACE_SUFFIXES", "save_surface"]

SURFACE_SUFFIXES = (".npy", ".npz", ".ot")


def _check_shape(surface: np.ndarray, grid, yaws) -> None:
    if surface.shape == grid.shape and yaws is None:
        return
    if surface.shape[1:] == grid.shape and yaws is not None:
        if np.shape(yaws) != surface.shape[:1]:
            raise ValueError(
                f"yaws must have one angle per view ({surface.shape[0]}), got {np.shape(yaws)}"
            )
        return
    what = "a stack of views (K, *grid.shape) with yaws" if yaws is not None else "grid.shape"
    raise ValueError(f"the surface has shape {surface.shape}; expected {what} {grid.shape}")


def save_surface(surface, grid, path, yaws=None) -> list[Path]:
    """Write the MI ``surface`` of ``grid``; the suffix of ``path`` picks the format.

    Parameters
    ----------
    surface : array_like
        Shaped like the grid, or ``(K, *grid.shape)`` with ``yaws``.
    grid : OccupancyGrid
        The map the surface was computed on (its geometry is written).
    path : str or Path
        ``.npy``, ``.npz`` or ``.ot`` (see the module doc).
    yaws : array_like, optional
        The yaw (radians) of each view of a stack.

    Returns
    -------
    list of Path
        The file written (replaced if it exists).

    Raises
    ------
    ValueError
        Another suffix, a shape that does not match the grid, a stack of
        views for ``.ot``.
    """
    grid = check_grid(grid)
    surface = np.asarray(surface, dtype=np.float64)
    _check_shape(surface, grid, yaws)
    path = check_folder(path)
    suffix = path.suffix.lower()
    if suffix == ".bt":
        raise ValueError(
            "a .bt file keeps only one free/occupied bit per node; write the MI as node "
            "values of an .ot file"
        )
    if suffix == ".ot":
        if yaws is not None:
            raise ValueError(
                "an .ot file holds one value per voxel: write the best view "
                "(rangemi.best_view(views)[0]) or save the stack as .npz"
            )
        return save_octree_values(surface, grid, path)
    if suffix == ".npy":
        np.save(path, surface, allow_pickle=False)
        return [path]
    if suffix != ".npz":
        raise ValueError(f"an MI surface is saved as .npy, .npz or .ot, not {path.name!r}")
    origin = grid.origin
    if grid.ndim == 2:
        origin = np.array([origin[0], origin[1], grid.yaw])
    extra = {} if yaws is None else {"yaws": np.asarray(yaws, dtype=np.float64)}
    with path.open("wb") as handle:
        np.savez(handle, mi=surface, resolution=np.float64(grid.resolution), origin=origin, **extra)
    return [path]
