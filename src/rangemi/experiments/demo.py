"""The demo: a generated floor plan, its MI surface and a picture of both.

:func:`floor_plan` builds a deterministic office floor — rooms on both sides
of a corridor, doors, furniture — of which a robot has mapped only part:
the far end of the building and one room it has not entered are unknown. It needs no
file. :func:`run_demo` computes the mutual information of a scan at every
cell and writes the map and a picture of map and surface side by side.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._files import check_finite, check_writable, refuse_overwrite
from .._validation import check_int
from ..defaults import DEFAULT_MEAN_FREE_PATH, DEMO_BEAMS
from ..grid import OccupancyGrid
from ..io import save_map
from ..mi.information import mutual_information
from ..progress import as_progress
from ..viz import map_and_surface, save_figure

__all__ = ["DEMO_FILES", "floor_plan", "run_demo"]

#: The files :func:`run_demo` writes into its folder.
DEMO_FILES = ("rangemi_demo.png", "floor_plan.yaml", "floor_plan.pgm", "mutual_information.npy")


def _box(p: np.ndarray, h: float, x0: float, x1: float, y0: float, y1: float, value) -> None:
    """Set the cells whose centres lie in [x0, x1) x [y0, y1) (metres) to ``value``."""
    ny, nx = p.shape
    xs = (np.arange(nx) + 0.5) * h
    ys = (np.arange(ny) + 0.5) * h
    cols = (xs >= x0) & (xs < x1)
    rows = (ys >= y0) & (ys < y1)
    p[np.ix_(rows, cols)] = value


def floor_plan(
    resolution: float = 0.1,
    *,
    rooms: int = 4,
    room_width: float = 4.0,
    room_depth: float = 4.0,
    corridor: float = 2.0,
    wall: float = 0.2,
    door: float = 1.0,
    explored: float = 0.65,
    seed: int = 0,
    unknown=DEFAULT_MEAN_FREE_PATH,
) -> OccupancyGrid:
    """A partly explored office floor: ``rooms`` rooms each side of a corridor.

    The building is ``rooms * room_width`` metres long and ``2 * room_depth +
    corridor`` deep, surrounded by walls; each room has a door onto the
    corridor and a few desks placed by a seeded generator (same arguments,
    same map). Everything beyond the first ``explored`` share of the length,
    and the inside of one room the robot has looked into only through its
    door, is unknown.

    Parameters
    ----------
    resolution : float, optional
        Cell side in metres.
    rooms : int, optional
        Rooms on each side of the corridor.
    room_width, room_depth, corridor, wall, door : float, optional
        Dimensions in metres.
    explored : float, optional
        Share of the building's length (from x = 0) that is mapped, in [0, 1].
    seed : int, optional
        Seed of the furniture layout.
    unknown : float or "half", optional
        Prior for the unknown cells (mean free path in metres).

    Returns
    -------
    OccupancyGrid
        Indexed ``[y, x]``, origin at the building's lower-left outer corner.
    """
    rooms = check_int(rooms, "rooms", minimum=1)
    if not 0.0 <= explored <= 1.0:
        raise ValueError(f"explored must lie in [0, 1], got {explored!r}")
    for name, value in (
        ("room_width", room_width),
        ("room_depth", room_depth),
        ("corridor", corridor),
        ("wall", wall),
        ("door", door),
    ):
        if not value > 0:
            raise ValueError(f"{name} must be > 0 metres, got {value!r}")
    if door >= room_width - 2 * wall:
        raise ValueError(f"door ({door} m) must be narrower than a room ({room_width} m)")
    h = float(resolution)
    if not h > 0:
        raise ValueError(f"resolution must be > 0, got {resolution!r}")
    rng = np.random.default_rng(seed)
    length = rooms * room_width + wall
    depth = 2 * room_depth + corridor + wall
    nx, ny = round(length / h), round(depth / h)
    p = np.zeros((ny, nx))

    # outer walls
    _box(p, h, 0, length, 0, wall, 1.0)
    _box(p, h, 0, length, depth - wall, depth, 1.0)
    _box(p, h, 0, wall, 0, depth, 1.0)
    _box(p, h, length - wall, length, 0, depth, 1.0)
    # corridor walls, with a door per room
    low, high = room_depth, room_depth + corridor
    _box(p, h, 0, length, low, low + wall, 1.0)
    _box(p, h, 0, length, high, high + wall, 1.0)
    unentered = (min(1, rooms - 1), 1)  # (column, side) of the room the robot has not entered
    for i in range(rooms):
        x = i * room_width
        _box(p, h, x, x + wall, 0, low + wall, 1.0)  # partition walls
        _box(p, h, x, x + wall, high, depth, 1.0)
        for side, (y0, y1) in enumerate(((low, low + wall), (high, high + wall))):
            offset = rng.uniform(0.5, room_width - door - 0.5)
            _box(p, h, x + offset, x + offset + door, y0, y1, 0.0)
            # desks: a few rectangles inside the room
            room_y0 = wall if side == 0 else high + wall
            room_y1 = low if side == 0 else depth - wall
            for _ in range(int(rng.integers(1, 4))):
                w, d = rng.uniform(0.6, 1.6), rng.uniform(0.5, 0.9)
                dx = rng.uniform(x + wall + 0.3, x + room_width - w - 0.3)
                near_wall = side == 0
                dy = (
                    rng.uniform(room_y0 + 0.3, room_y1 - d - 1.2)
                    if near_wall
                    else rng.uniform(room_y0 + 1.2, room_y1 - d - 0.3)
                )
                _box(p, h, dx, dx + w, dy, dy + d, 1.0)

    mask = np.zeros(p.shape, dtype=bool)
    _box(mask, h, explored * length, length + h, 0, depth + h, True)
    col, side = unentered
    x = col * room_width
    y0, y1 = (wall, low) if side == 0 else (high + wall, depth - wall)
    _box(mask, h, x + wall, x + room_width, y0, y1, True)
    return OccupancyGrid.from_occupancy(p, h, unknown=unknown, mask=mask)


def run_demo(
    out_dir, *, beams: int = DEMO_BEAMS, force: bool = False, progress=None
) -> dict[str, Path]:
    """Compute the MI surface of :func:`floor_plan` and write map, surface and picture.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the files of :data:`DEMO_FILES` (created if missing).
    beams : int, optional
        Beams of the simulated scan.
    force : bool, optional
        Replace existing files; without it an existing file is an error.
    progress : callable, optional
        ``progress(done, total, label)`` while the MI is computed
        (:mod:`rangemi.progress`).

    Returns
    -------
    dict
        ``{"picture": ..., "map": ..., "surface": ...}`` paths.

    Raises
    ------
    FileExistsError
        A file exists and ``force`` is False.
    ValueError
        The folder cannot be created or written (found before computing).
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"{out} exists and is not a folder")
    refuse_overwrite([out / name for name in DEMO_FILES], force)
    check_writable(out)
    grid = floor_plan()
    surface = mutual_information(grid, beams=beams, progress=as_progress(progress))
    check_finite(surface, "the demo's MI", out / "mutual_information.npy")
    out.mkdir(parents=True, exist_ok=True)
    map_path, _ = save_map(grid, out / "floor_plan.yaml")
    surface_path = out / "mutual_information.npy"
    np.save(surface_path, surface, allow_pickle=False)
    fig = map_and_surface(
        grid,
        surface,
        map_title="generated floor plan (unknown: tinted)",
        surface_title=f"mutual information of a {beams}-beam scan at every cell",
    )
    picture = save_figure(fig, out / "rangemi_demo.png", dpi=110)
    return {"picture": picture, "map": map_path, "surface": surface_path}
