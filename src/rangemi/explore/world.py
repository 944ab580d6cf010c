"""Ground-truth worlds for exploration: binary grids of occupied cells.

A :class:`World` is what the simulated robot explores: a 2-D boolean array
``occupied[y, x]`` (row 0 at the origin, ROS convention), the cell side in
metres and the world position of the outer corner of cell ``[0, 0]``. Space
outside the array counts as occupied.

Worlds come from ROS map_server maps (:func:`load_world`), from images
(:func:`world_from_image`, read by the same rules as :func:`rangemi.load_map`)
or from the seeded generators of :mod:`rangemi.explore.generate`. Unknown
space in a map counts as wall in its world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy import ndimage

from .._validation import as_float_array, check_resolution
from ..grid import DEFAULT_MEAN_FREE_PATH, OccupancyGrid, unknown_rate
from ..io.images import read_pixels
from ..io.ros import (
    UNKNOWN_LEVEL,
    MapMetadata,
    image_file,
    occupancy_from_pixels,
    read_map_yaml,
)

__all__ = [
    "World",
    "load_world",
    "reachable_free",
    "traversable_mask",
    "world_from_image",
    "world_from_pixels",
]


@dataclass(frozen=True, eq=False)
class World:
    """A binary ground-truth world.

    Parameters
    ----------
    occupied : ndarray of bool, shape ``[y, x]``
        True where a cell is an obstacle. Row 0 is at the origin (the bottom
        of the picture), column 0 at the origin's x.
    resolution : float
        Cell side in metres.
    origin : array_like of 2 floats
        World position ``(x, y)`` in metres of the outer corner of cell
        ``[0, 0]``.
    name : str
        A label for logs and plots.
    """

    occupied: np.ndarray
    resolution: float
    origin: np.ndarray
    name: str = "world"

    def __post_init__(self):
        occ = np.array(self.occupied, copy=True)
        if occ.dtype != bool:
            raise ValueError(f"occupied must be a boolean array, got dtype {occ.dtype}")
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"occupied must be a non-empty 2-D array [y, x], got {occ.shape}")
        occ.flags.writeable = False
        origin = as_float_array(self.origin, "origin").ravel()
        if origin.size != 2:
            raise ValueError(f"origin must be (x, y) in metres, got {origin.size} values")
        origin.flags.writeable = False
        object.__setattr__(self, "occupied", occ)
        object.__setattr__(self, "resolution", check_resolution(self.resolution))
        object.__setattr__(self, "origin", origin)

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self) -> tuple[int, int]:
        """Cells ``(rows, columns)`` = ``(ny, nx)``."""
        return self.occupied.shape

    @property
    def free(self) -> np.ndarray:
        """True where a cell is free."""
        return ~self.occupied

    @property
    def extent(self) -> np.ndarray:
        """Size ``(x, y)`` in metres."""
        return np.array(self.shape[::-1], dtype=np.float64) * self.resolution

    def to_cell(self, points) -> np.ndarray:
        """Continuous cell coordinates ``(x, y)`` (cell units) of world points (metres)."""
        return (np.asarray(points, dtype=np.float64) - self.origin) / self.resolution

    def cell_of(self, point) -> tuple[int, int]:
        """Array index ``(iy, ix)`` of the cell holding world point ``(x, y)``.

        Raises
        ------
        ValueError
            If the point lies outside the world.
        """
        cx, cy = self.to_cell(point)
        ix, iy = math.floor(cx), math.floor(cy)
        ny, nx = self.shape
        if not (0 <= ix < nx and 0 <= iy < ny):
            raise ValueError(
                f"point {tuple(float(v) for v in point)} lies outside the world "
                f"(x from {self.origin[0]:g} to {self.origin[0] + self.extent[0]:g} m, "
                f"y from {self.origin[1]:g} to {self.origin[1] + self.extent[1]:g} m)"
            )
        return iy, ix

    def cell_centre(self, iy, ix) -> np.ndarray:
        """World position ``(x, y)`` in metres of the centre of cell ``[iy, ix]``."""
        return self.origin + (np.array([ix, iy], dtype=np.float64) + 0.5) * self.resolution

    def is_free_at(self, point) -> bool:
        """Whether the world point ``(x, y)`` lies in a free cell (outside = occupied)."""
        try:
            iy, ix = self.cell_of(point)
        except ValueError:
            return False
        return not self.occupied[iy, ix]

    # ------------------------------------------------------------------ conversions
    def to_grid(self) -> OccupancyGrid:
        """The world as a fully known :class:`~rangemi.OccupancyGrid` (λ = 0 or ∞)."""
        rate = np.where(self.occupied, np.inf, 0.0)
        return OccupancyGrid(rate, self.resolution, origin=self.origin)

    def unknown_grid(self, unknown=DEFAULT_MEAN_FREE_PATH) -> OccupancyGrid:
        """An all-unknown map of the world's geometry with the prior ``unknown``.

        Parameters
        ----------
        unknown : float or "half"
            Mean free path of unknown space in metres (or ``"half"``), see
            :func:`rangemi.grid.unknown_rate`.
        """
        rate = np.full(self.shape, unknown_rate(unknown, self.resolution))
        return OccupancyGrid(
            rate, self.resolution, origin=self.origin, known=np.zeros(self.shape, dtype=bool)
        )

    def coarsened(self, factor: int) -> World:
        """The world on cells ``factor`` times larger; a coarse cell is occupied
        if any of its fine cells is (walls never open up)."""
        if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
            raise ValueError(f"factor must be a positive integer, got {factor!r}")
        if factor == 1:
            return self
        ny, nx = self.shape
        rows = np.logical_or.reduceat(self.occupied, np.arange(0, ny, factor), axis=0)
        occ = np.logical_or.reduceat(rows, np.arange(0, nx, factor), axis=1)
        if ny % factor:  # coarse cells reaching past the picture hold wall
            occ[-1, :] = True
        if nx % factor:
            occ[:, -1] = True
        return World(occ, self.resolution * factor, self.origin, name=self.name)


# ---------------------------------------------------------------------- reachability
def traversable_mask(blocked: np.ndarray, resolution: float, radius: float) -> np.ndarray:
    """Cells where a disc robot of ``radius`` metres fits, centred on the cell centre.

    A cell is traversable when it is not blocked and the distance from its
    centre to the nearest blocked cell centre is at least ``radius + h/2``
    (``h`` the resolution): the disc then stays clear of every blocked
    cell's edge along the axes. Outside the array counts as blocked.

    Parameters
    ----------
    blocked : ndarray of bool, shape ``[y, x]``
        Obstacles (and, for planning, unknown cells).
    resolution : float
        Cell side in metres.
    radius : float
        Robot radius in metres, ``>= 0``.
    """
    if radius < 0 or not math.isfinite(radius):
        raise ValueError(f"radius must be a finite length >= 0 in metres, got {radius!r}")
    padded = np.pad(~blocked, 1, constant_values=False)
    clearance = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
    return clearance * resolution >= radius + 0.5 * resolution - 1e-9 * resolution


def _component(mask: np.ndarray, iy: int, ix: int) -> np.ndarray:
    """The 4-connected component of ``mask`` holding cell ``[iy, ix]``."""
    labels, _ = ndimage.label(mask)
    if not mask[iy, ix]:
        return np.zeros_like(mask)
    return labels == labels[iy, ix]


def reachable_free(world: World, start, radius: float = 0.0) -> np.ndarray:
    """The free space a robot of ``radius`` starting at ``start`` can cover.

    The robot's centre can reach the 4-connected component of traversable
    cells (:func:`traversable_mask` on the ground truth) that holds the start;
    the covered space is every free cell within ``radius`` of such a centre
    (the robot's footprint). With ``radius = 0`` it is the 4-connected free
    component of the start. Exploration coverage is the known fraction of
    this set: every cell in it is visible from a reachable position.

    Parameters
    ----------
    world : World
    start : array_like
        ``(x, y)`` in metres.
    radius : float
        Robot radius in metres.

    Raises
    ------
    ValueError
        If the robot does not fit at the start.
    """
    iy, ix = world.cell_of(start)
    centres = traversable_mask(world.occupied, world.resolution, radius)
    if not centres[iy, ix]:
        raise ValueError(
            f"a robot of radius {radius:g} m does not fit at the start "
            f"({float(start[0]):g}, {float(start[1]):g}) m: "
            "choose a start in open free space or a smaller radius"
        )
    reach = _component(centres, iy, ix)
    if radius > 0:
        reach = footprint(reach, world.resolution, radius) & world.free
    return reach


def footprint(centres: np.ndarray, resolution: float, radius: float) -> np.ndarray:
    """Cells within ``radius + h/2`` of a cell in ``centres`` (centre to centre)."""
    dist = ndimage.distance_transform_edt(~centres)
    return dist * resolution <= radius + 0.5 * resolution + 1e-9 * resolution


# ---------------------------------------------------------------------- loaders
def world_from_pixels(pixels, meta: MapMetadata, name: str) -> World:
    """The world of an image read as map_server reads it (``meta``), unknown as wall.

    A cell is free only when map_server calls it certainly free (``p = 0``
    after thresholding); unknown cells count as **occupied** (the robot may
    not go there), and so does map_saver's unknown level 205 in ``trinary``
    mode whatever the thresholds say (the ``nav2_depot`` map's
    ``free_thresh`` of 0.25 would otherwise turn its outside into floor).
    """
    free = occupancy_from_pixels(pixels, meta) == 0.0  # NaN (unknown) compares False
    if meta.mode == "trinary" and pixels.levels == 255:
        free &= pixels.mean_colour()[::-1] != UNKNOWN_LEVEL
    return World(~free, meta.resolution, meta.origin[:2], name=name)


def _check_world_file(path: Path) -> Path:
    if path.is_dir():
        raise ValueError(
            f"{path} is a folder, not a world; give a map_server YAML (or its image) inside "
            "it, or a generated world KIND[:NYxNX[:RES[:SEED]]]"
        )
    if not path.is_file():
        raise FileNotFoundError(f"world file {path} does not exist")
    return path


def load_world(path, name: str | None = None) -> World:
    """Read a ground-truth world from a ROS map_server YAML (or an image).

    Cells are read as map_server reads them (:mod:`rangemi.io.ros`): with
    ``p = (255 - v) / 255`` (``v / 255`` when ``negate``), ``p >
    occupied_thresh`` is occupied, ``p < free_thresh`` free, the rest
    unknown; unknown counts as a wall (:func:`world_from_pixels`).

    Parameters
    ----------
    path : str or Path
        A ``.yaml``/``.yml`` map_server file, or an image (read by
        :func:`world_from_image` with a resolution of 1 m).
    name : str, optional
        Label (default: the file stem).

    Raises
    ------
    FileNotFoundError
        The YAML or the image it names does not exist.
    ValueError
        A folder instead of a file, malformed YAML, an unknown mode, a rotated
        origin.
    """
    path = _check_world_file(Path(path))
    name = path.stem if name is None else name
    if path.suffix.lower() not in (".yaml", ".yml"):
        return world_from_image(path, resolution=1.0, name=name)
    meta = read_map_yaml(path)
    if meta.origin[2] != 0.0:
        raise ValueError(
            f"{path}: the origin is rotated (yaw {meta.origin[2]:g} rad); rotated worlds are not "
            "supported, rotate the image instead"
        )
    return world_from_pixels(read_pixels(image_file(meta, path)), meta, name)


def world_from_image(
    path, resolution: float = 1.0, origin=(0.0, 0.0), name: str | None = None
) -> World:
    """A world from a bare image, read by the rules of :func:`rangemi.load_map`.

    The image is read as map_server reads a map with ROS's default settings
    (``trinary``, ``occupied_thresh`` 0.65, ``free_thresh`` 0.196, no
    ``negate``; :mod:`rangemi.io.ros`): dark pixels are occupied, light ones
    free, the levels between them (map_saver's unknown 205 among them) and
    transparent pixels unknown, and unknown counts as a wall
    (:func:`world_from_pixels`).

    Parameters
    ----------
    path : str or Path
        Any image :func:`rangemi.io.images.read_pixels` reads (grey, RGB,
        RGBA). The top row of the picture is the far side from the origin
        (as ROS draws maps).
    resolution : float
        Metres per pixel.
    origin : (float, float)
        World position of the bottom-left corner, metres.
    name : str, optional
        Label (default: the file stem).
    """
    path = _check_world_file(Path(path))
    corner = as_float_array(origin, "origin").ravel()
    if corner.size != 2:
        raise ValueError(f"origin must be (x, y) in metres, got {corner.size} values")
    meta = replace(
        MapMetadata.for_image(path),
        resolution=check_resolution(resolution),
        origin=(float(corner[0]), float(corner[1]), 0.0),
    )
    return world_from_pixels(read_pixels(path), meta, path.stem if name is None else name)
