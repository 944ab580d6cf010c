"""A real robot's log: the MIT Killian Court scans mapped, and the MI as the robot drove.

The log (3,873 scans of a SICK laser, 180 beams over the front half circle,
with the pose graph's poses; in ``rtb-data``, MIT licence) is read with
:func:`rangemi.io.g2o.read_laser_log`. :func:`log_map` builds the occupancy
map with rangemi's mapper (:class:`~rangemi.explore.mapping.MapBuilder`,
the log-odds model of ``rangemi bag --scan``, each cell starting from the
occupancy of the unknown prior); readings at or beyond ``max_range`` count
as no return.

:func:`killian_run` replays the log: after every ``every``-th scan it takes a
square window of the map around the robot, computes the MI of a scan with
the robot's own field of view at every cell and orientation, picks the next
best view among the known free cells the robot can reach (connected to its
cell) and compares it with where the robot actually was ``every`` scans
later: the distance, the MI there, and the share of candidate cells whose
best MI it matches or beats (its percentile). :func:`write_killian` draws a
few steps and the whole map (docs/ros.md) and writes the numbers as JSON.

Metres, radians, nats; arrays ``[y, x]`` with row 0 at the origin.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .._files import check_file, refuse_overwrite
from .._validation import check_int, check_positive
from ..defaults import BAG, KILLIAN
from ..explore.mapping import InverseSensorModel, MapBuilder
from ..explore.paths import free_space
from ..explore.sensor import Scan
from ..grid import OccupancyGrid
from ..io.g2o import LaserLog
from ..progress import as_progress

__all__ = [
    "KillianStep",
    "find_killian",
    "killian_run",
    "log_map",
    "log_scans",
    "map_window",
    "write_killian",
]

#: Where rtb-data keeps the log, inside its package.
RTB_DATA_FILE = "data/killian.g2o.zip"


def find_killian(path=None) -> Path:
    """The Killian Court log: ``path``, or the copy that ``rtb-data`` installed.

    Raises
    ------
    FileNotFoundError
        ``path`` does not exist, or none was given and rtb-data is not
        installed (the message says ``pip install rtb-data``).
    """
    if path is not None:
        return check_file(path, "laser log")
    try:
        from importlib.resources import files

        found = files("rtbdata") / RTB_DATA_FILE
    except ModuleNotFoundError:
        found = None
    if found is None or not found.is_file():
        raise FileNotFoundError(
            "the Killian Court log comes with rtb-data (MIT licence): pip install rtb-data, "
            "or give the path of killian.g2o (or killian.g2o.zip)"
        )
    return Path(str(found))


def log_scans(log: LaserLog, max_range: float) -> list[Scan]:
    """Every scan of ``log`` as a :class:`~rangemi.explore.sensor.Scan`, trusting
    readings below ``max_range`` (at most the laser's own)."""
    reach = min(check_positive(max_range, "max_range"), log.max_range)
    pairs = zip(log.poses, log.ranges, strict=True)
    return [Scan.from_ranges(p, log.angles, r, reach) for p, r in pairs]


def _model() -> InverseSensorModel:
    return InverseSensorModel(
        BAG["p_free"], BAG["p_occupied"], BAG["clamp"], initial_log_odds=BAG["initial_log_odds"]
    )


def _empty(scans, resolution: float, margin: float, unknown) -> OccupancyGrid:
    points = np.concatenate([s.endpoints for s in scans] + [[s.pose[:2] for s in scans]])
    lo = np.floor((points.min(axis=0) - margin) / resolution)
    hi = np.ceil((points.max(axis=0) + margin) / resolution)
    cols, rows = (int(v) for v in hi - lo)
    return OccupancyGrid.from_occupancy(
        np.full((rows, cols), np.nan), resolution, unknown=unknown, origin=lo * resolution
    )


def log_map(
    log: LaserLog,
    resolution: float = KILLIAN["resolution"],
    max_range: float = KILLIAN["max_range"],
    *,
    unknown=KILLIAN["unknown"],
) -> OccupancyGrid:
    """The occupancy map of every scan of ``log`` (the log-odds mapper of ``rangemi bag``).

    The map just covers every pose and beam end; cells no beam reached are
    unknown, with the prior ``unknown`` (a mean free path in metres).
    """
    scans = log_scans(log, max_range)
    resolution = check_positive(resolution, "resolution")
    builder = MapBuilder(_empty(scans, resolution, 0.0, unknown), _model())
    for scan in scans:
        builder.add(scan)
    return builder.grid


def map_window(grid: OccupancyGrid, x: float, y: float, side: float) -> OccupancyGrid:
    """The square of about ``side`` metres of ``grid`` centred on ``(x, y)`` (cells
    outside the map dropped), with its own origin."""
    h = grid.resolution
    half = int(round(0.5 * side / h))
    row, col = grid.world_to_cell([[x, y]], check=False)[0]
    r0, c0 = max(row - half, 0), max(col - half, 0)
    r1, c1 = min(row + half, grid.shape[0]), min(col + half, grid.shape[1])
    origin = grid.origin + h * np.array([c0, r0])
    return OccupancyGrid(grid.rate[r0:r1, c0:c1], h, origin=origin, known=grid.known[r0:r1, c0:c1])


@dataclass
class KillianStep:
    """One MI surface of the replay and how the robot's next move scores on it.

    Attributes
    ----------
    scan : int
        Scans mapped so far (the surface follows scan ``scan - 1``).
    pose, next_pose : (float, float, float)
        The robot's pose then, and ``every`` scans later.
    view : (float, float, float)
        The next best view ``(x, y, yaw)``: the reachable known free cell and
        yaw of largest MI in the window.
    view_information : float
        Its MI (nats·m).
    next_information : float
        The MI at the robot's next cell and its heading there (the nearest
        orientation), nats·m.
    percentile : float
        Share of candidate cells whose best MI is at most the best MI at the
        robot's next cell (1: it went to the best place).
    distance : float
        From the next best view to the robot's next position, metres.
    candidates : int
        Reachable known free cells in the window.
    known : float
        Known share of the window.
    cells : int
        Cells of the window.
    seconds, cpu_seconds : float
        Wall-clock and CPU time of the MI surface (all orientations); with
        one numba thread the CPU time is the work, whatever else the
        machine runs.
    window : OccupancyGrid or None
        The map window (kept for the steps drawn).
    information : ndarray or None
        The best-yaw MI on the candidate cells, NaN elsewhere (kept for the
        steps drawn).
    """

    scan: int
    pose: tuple
    next_pose: tuple
    view: tuple
    view_information: float
    next_information: float
    percentile: float
    distance: float
    candidates: int
    known: float
    cells: int
    seconds: float
    cpu_seconds: float
    window: OccupancyGrid | None = field(default=None, repr=False)
    information: np.ndarray | None = field(default=None, repr=False)

    def summary(self) -> dict:
        """The numbers, for JSON (4 significant digits, poses to the centimetre)."""
        out = asdict(self)
        out.pop("window"), out.pop("information")
        for key, value in out.items():
            if isinstance(value, tuple):
                out[key] = [round(v, 2) for v in value]
            elif isinstance(value, float):
                out[key] = float(f"{value:.4g}")
        return out


def _reachable(window: OccupancyGrid, x: float, y: float) -> np.ndarray:
    """Known free cells connected (4-neighbours) to the robot's cell; all known free
    cells when the robot's own cell is not free."""
    from scipy import ndimage

    free = free_space(window, BAG["free_below"])
    row, col = window.world_to_cell([[x, y]], check=False)[0]
    if not (0 <= row < window.shape[0] and 0 <= col < window.shape[1]) or not free[row, col]:
        return free
    labels, _ = ndimage.label(free)
    return labels == labels[row, col]


def _nearest(yaws: np.ndarray, yaw: float) -> int:
    return int(np.argmax(np.cos(yaws - yaw)))


def _score(window, views, yaws, pose, next_pose, seconds) -> tuple[KillianStep, np.ndarray]:
    """Rank the robot's next pose on the MI of ``views`` (K, H, W); also the best MI
    on the candidate cells (NaN elsewhere)."""
    best = views.max(axis=0)
    best_k = views.argmax(axis=0)
    candidates = _reachable(window, pose[0], pose[1])
    if not candidates.any():
        candidates = np.ones(window.shape, dtype=bool)
    flat = np.where(candidates, best, -np.inf).argmax()
    row, col = np.unravel_index(flat, window.shape)
    vx, vy = window.cell_to_world([row, col])
    nrow, ncol = window.world_to_cell([next_pose[:2]], check=False)[0]
    inside = 0 <= nrow < window.shape[0] and 0 <= ncol < window.shape[1]
    if inside:
        next_best = best[nrow, ncol]
        next_info = views[_nearest(yaws, next_pose[2]), nrow, ncol]
        percentile = float(np.mean(best[candidates] <= next_best))
    else:
        next_info, percentile = math.nan, math.nan
    step = KillianStep(
        scan=0,
        pose=tuple(float(v) for v in pose),
        next_pose=tuple(float(v) for v in next_pose),
        view=(float(vx), float(vy), math.remainder(float(yaws[best_k[row, col]]), 2 * math.pi)),
        view_information=float(best[row, col]),
        next_information=float(next_info),
        percentile=percentile,
        distance=float(math.hypot(vx - next_pose[0], vy - next_pose[1])),
        candidates=int(candidates.sum()),
        known=float(window.known.mean()),
        cells=int(window.size),
        seconds=seconds[0],
        cpu_seconds=seconds[1],
    )
    return step, np.where(candidates, best, np.nan)


def killian_run(
    log: LaserLog,
    *,
    every: int = KILLIAN["every"],
    resolution: float = KILLIAN["resolution"],
    max_range: float = KILLIAN["max_range"],
    beams: int = KILLIAN["beams"],
    fov: float = KILLIAN["fov"],
    orientations: int = KILLIAN["orientations"],
    mi_range: float = KILLIAN["mi_range"],
    window: float = KILLIAN["window"],
    unknown=KILLIAN["unknown"],
    keep=(),
    progress=None,
) -> tuple[list[KillianStep], OccupancyGrid]:
    """Replay ``log``: a map, an MI surface and a next best view every ``every`` scans.

    Parameters
    ----------
    log : LaserLog
        The scans and their poses.
    every : int
        Scans between two MI surfaces (and between a pose and the "next" one).
    resolution : float
        Cell side of the map, metres.
    max_range : float
        Readings are trusted below it (metres); beyond, no return.
    beams, fov, orientations, mi_range
        The MI's sensor: beams of a full circle, field of view (radians),
        yaws evaluated, range (metres).
    window : float
        Side (metres) of the square of map around the robot the MI is
        computed on.
    unknown : float
        Prior of unknown cells, a mean free path in metres.
    keep : collection of int
        Step numbers (0, 1, ...) whose window and MI are kept for drawing.
    progress : callable, optional
        ``progress(done, total, label)`` after each scan.

    Returns
    -------
    steps : list of KillianStep
    grid : OccupancyGrid
        The map of the whole log.
    """
    from ..mi.plan import SurfacePlan
    from ..mi.views import orientation_yaws

    every = check_int(every, "every", minimum=1)
    scans = log_scans(log, max_range)
    resolution = check_positive(resolution, "resolution")
    builder = MapBuilder(_empty(scans, resolution, window / 2, unknown), _model())
    yaws = orientation_yaws(beams, orientations)
    plans: dict = {}
    progress = as_progress(progress)
    steps = []
    for i, scan in enumerate(scans):
        builder.add(scan)
        if i % every == 0 and i + every < len(scans):
            part = map_window(builder.grid, scan.pose[0], scan.pose[1], window)
            plan = plans.get(part.shape)
            if plan is None:
                plan = plans[part.shape] = SurfacePlan(
                    part.shape, beams, fov=fov, orientations=orientations, max_range=mi_range
                )
            wall, cpu = time.perf_counter(), time.process_time()
            views = plan(part)
            seconds = (time.perf_counter() - wall, time.process_time() - cpu)
            step, shown = _score(part, views, yaws, scan.pose, scans[i + every].pose, seconds)
            step.scan = i + 1
            if len(steps) in keep:
                step.window, step.information = part, shown
            steps.append(step)
        if progress is not None:
            progress(i + 1, len(scans), "scans")
    return steps, builder.grid


def write_killian(
    steps: list[KillianStep],
    grid: OccupancyGrid,
    log: LaserLog,
    out_dir,
    *,
    settings: dict,
    force: bool = False,
) -> list[Path]:
    """Draw the kept steps and the whole map; write the numbers.

    Files: ``killian_map.png`` (the map of the whole log, the path, the steps
    drawn), ``killian_step<N>.png`` (one per kept step: the map so far, the
    MI, the next best view and where the robot went) and ``killian.json``.

    Raises
    ------
    FileExistsError
        A file exists and ``force`` is False (checked before drawing).
    """
    from .. import viz
    from ..viz.logs import log_overview_figure, log_step_figure

    out_dir = Path(out_dir)
    drawn = [s for s in steps if s.window is not None]
    names = ["killian_map.png", *(f"killian_step{s.scan}.png" for s in drawn), "killian.json"]
    paths = refuse_overwrite([out_dir / n for n in names], force)
    out_dir.mkdir(parents=True, exist_ok=True)
    viz.save_figure(log_overview_figure(grid, log.poses, drawn), paths[0], dpi=90)
    for path, step in zip(paths[1:-1], drawn, strict=True):
        upto = log.poses[: step.scan]
        ahead = log.poses[step.scan - 1 : step.scan - 1 + settings["every"] + 1]
        viz.save_figure(log_step_figure(step, upto, ahead), path, dpi=90)
    paths[-1].write_text(json.dumps(_numbers(steps, grid, settings), indent=1) + "\n")
    return paths


def _numbers(steps, grid, settings) -> dict:
    seconds = np.array([s.seconds for s in steps])
    cpu = np.array([s.cpu_seconds for s in steps])
    pct = np.array([s.percentile for s in steps])
    pct = pct[np.isfinite(pct)]
    dist = np.array([s.distance for s in steps])
    return {
        "settings": settings,
        "map": {
            "shape": list(grid.shape),
            "resolution": grid.resolution,
            "extent_m": grid.extent.tolist(),
            "known_fraction": float(grid.known.mean()),
            "known_area_m2": float(grid.known.sum() * grid.resolution**2),
            "occupied_fraction_of_known": float((grid.occupancy[grid.known] > 0.5).mean()),
        },
        "mi_seconds": {
            "cells": int(np.median([s.cells for s in steps])),
            "wall_median": float(np.median(seconds)),
            "wall_total": float(seconds.sum()),
            "cpu_median": float(np.median(cpu)),
            "cpu_min": float(cpu.min()),
            "cpu_max": float(cpu.max()),
        },
        "next_move": {
            "steps": len(steps),
            "median_percentile": float(np.median(pct)),
            "share_top_decile": float(np.mean(pct >= 0.9)),
            "median_distance_m": float(np.median(dist)),
        },
        "steps": [s.summary() for s in steps],
    }
