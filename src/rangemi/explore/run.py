"""The exploration loop: sense, map, compute MI, choose, travel while scanning.

:func:`explore` runs one robot in one :class:`~rangemi.explore.world.World`
and returns an :class:`ExplorationResult` with a log row per scan (world
metres, radians, nats, fractions, seconds):

``step, x, y, yaw, distance, entropy, coverage, planning_time, decision``

``planning_time`` is the time of the decision taken just before the step
(distances + MI + choice), 0 on the other steps.

Rules the loop keeps:

* the robot only travels over cells its map knows to be free, inflated by
  its radius against occupied and unknown cells (:mod:`rangemi.explore.paths`);
  it checks every position against the ground truth and raises if it ever
  stood in an occupied cell (that would be a bug);
* a path that the map later blocks (noisy sensing) is abandoned and the
  goal replanned, and so is a trip whose goal's ``stop`` rule says, after a
  scan on the way, that it is no longer worth finishing (the planner's
  choice, :class:`~rangemi.explore.planners.Goal`); a goal that is
  unreachable, or whose trip revealed nothing, is dropped (its cell and
  neighbours are never chosen again), so no goal is retried forever;
* it stops when the coverage target or the distance budget is reached, when
  no informative state is reachable, or after ``max_decisions``;
* Ctrl-C (``KeyboardInterrupt``) stops it too: the run so far (every complete
  log row, stop reason ``"interrupted"``) travels out on the
  :class:`ExplorationInterrupted` it raises, a ``KeyboardInterrupt``, so that
  callers that do not look still stop, and those that do (``rangemi
  explore``) can write it before exiting.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import ndimage

from .._validation import (
    check_cells,
    check_int,
    check_nonnegative,
    check_positive,
    check_scale,
    whole_steps,
)
from ..defaults import EXPLORE, MAX_BEAMS
from ..mi.conditional import conditional_mutual_information
from ..mi.noise import as_noise
from ..mi.plan import SurfacePlan
from ..mi.views import orientation_yaws
from ..progress import as_progress
from .mapping import InverseSensorModel, coverage, integrate_scan
from .paths import geodesic, polyline_prefix, resample_path, traversable
from .planners import PLANNERS, PlanningContext, planner_from_config
from .sensor import RangeSensor
from .world import World, reachable_free, traversable_mask

__all__ = [
    "LOG_COLUMNS",
    "ExplorationConfig",
    "ExplorationInterrupted",
    "ExplorationResult",
    "distance_to",
    "explore",
    "random_start",
]

LOG_COLUMNS = (
    "step",
    "x",
    "y",
    "yaw",
    "distance",
    "entropy",
    "coverage",
    "planning_time",
    "decision",
)


@dataclass(frozen=True)
class ExplorationConfig:
    """Every parameter of a run (all recorded in ``run.json``).

    Parameters
    ----------
    planner : str
        ``rate`` (the default: information per metre), ``nbv``, ``gbl``,
        ``conditional``, ``frontier`` or ``random``.
    eta : float
        η of ``gbl`` (per metre) and ``conditional`` (the threshold ``e^-η``).
    rate_horizon : float
        ``rate``'s horizon ℓ in sensor ranges: a goal ``d`` metres away
        counts ``e^{-d / (rate_horizon · max_range)}`` of its information per
        metre (``inf``: the plain rate; :class:`~rangemi.explore.InformationRate`).
    beams, fov, max_range, noise
        The sensor (:class:`~rangemi.explore.sensor.RangeSensor`): beams,
        field of view in **radians**, metres, and its range noise (a
        :class:`~rangemi.NoiseModel`, a spec such as ``"gaussian:0.05"`` or a
        Gaussian σ in metres; ``None`` or 0: exact ranges).
    robot_radius : float
        Metres.
    scan_spacing : float
        Metres travelled between scans.
    unknown : float
        Prior for unknown space: mean free path in metres.
    coverage_target : float
        Stop at this known fraction of the reachable free space.
    distance_budget : float
        Stop after this many metres (``inf``: no budget).
    orientations : int
        Yaws evaluated per cell for a limited field of view.
    mi_beams : int, optional
        Beams over the full circle for the MI (default: the sensor's
        angular density, ``beams * 2π / fov``); either is rounded up to a
        multiple of ``orientations`` (:attr:`mi_beam_count`).
    min_information : float, optional
        MI (nats·m) below which a state is not informative; default
        ``information_floor`` times the largest MI of the first decision.
    information_floor : float
        See ``min_information``.
    conditional_bound, max_key_states
        Options of the conditional planner.
    frontier_min_size : int, optional
        Smallest frontier region (cells, 8-connected) the frontier planner
        visits; default the robot's diameter in cells, as Yamauchi (1997)
        ignores frontier regions smaller than the robot.
    max_decisions : int
        Hard cap on planning decisions.
    seed : int
        Seeds the start (when ``start`` is None), the random planner and noise.
    start : (float, float), optional
        Start position in metres (default: a random traversable cell).
    """

    planner: str = EXPLORE["planner"]
    eta: float = EXPLORE["eta"]
    rate_horizon: float = EXPLORE["rate_horizon"]
    beams: int = EXPLORE["beams"]
    fov: float = EXPLORE["fov"]
    max_range: float = EXPLORE["max_range"]
    noise: object = EXPLORE["noise"]
    robot_radius: float = EXPLORE["robot_radius"]
    scan_spacing: float = EXPLORE["scan_spacing"]
    unknown: float = EXPLORE["unknown"]
    coverage_target: float = EXPLORE["coverage_target"]
    distance_budget: float = math.inf
    orientations: int = EXPLORE["orientations"]
    mi_beams: int | None = None
    min_information: float | None = None
    information_floor: float = 1e-3
    conditional_bound: str = "upper"
    max_key_states: int = 8
    frontier_min_size: int | None = None
    max_decisions: int = 2000
    seed: int = 0
    start: tuple[float, float] | None = None

    def __post_init__(self):
        object.__setattr__(self, "noise", as_noise(self.noise))
        if self.planner not in PLANNERS:
            raise ValueError(f"planner must be one of {', '.join(PLANNERS)}, got {self.planner!r}")
        if not 0.0 < self.coverage_target <= 1.0:
            raise ValueError(f"coverage_target must lie in (0, 1], got {self.coverage_target!r}")
        if not (self.distance_budget > 0):
            raise ValueError(f"distance_budget must be > 0 metres, got {self.distance_budget!r}")
        if not (math.isfinite(self.scan_spacing) and self.scan_spacing > 0):
            raise ValueError(f"scan_spacing must be > 0 metres, got {self.scan_spacing!r}")
        for name in ("orientations", "max_decisions", "max_key_states"):
            object.__setattr__(self, name, check_int(getattr(self, name), name, minimum=1))
        for name in ("mi_beams", "frontier_min_size"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_int(getattr(self, name), name, minimum=1))
        check_nonnegative(self.information_floor, "information_floor")
        check_nonnegative(self.robot_radius, "robot_radius (metres)")
        check_positive(self.unknown, "unknown (the prior's mean free path in metres)")
        if self.min_information is not None:
            check_nonnegative(self.min_information, "min_information (nats·m)")
        check_scale(self.rate_horizon, "rate_horizon (sensor ranges)")
        if not math.isfinite(self.eta):
            raise ValueError(f"eta must be a finite number (per metre), got {self.eta!r}")
        self._check_sensor()

    def _check_sensor(self) -> None:
        """The sensor's own checks, and an MI scan of at most MAX_BEAMS beams."""
        sensor = self.sensor
        if self.mi_beams is None and not sensor.full_circle:
            beams = self.mi_beam_count
            if beams > MAX_BEAMS:
                raise ValueError(
                    f"a field of view of {sensor.fov:g} rad ({math.degrees(sensor.fov):g}°) "
                    f"with {self.beams} beams means {beams} beams over the full circle for "
                    f"the MI, more than {MAX_BEAMS} (rangemi.defaults.MAX_BEAMS); widen the "
                    "field of view or use fewer beams"
                )

    @property
    def mi_orientations(self) -> int:
        """Yaws the MI is evaluated at per cell: 1 for a full circle, else ``orientations``."""
        return 1 if self.sensor.full_circle else self.orientations

    @property
    def mi_beam_count(self) -> int:
        """Beams over the full circle of every MI the run computes.

        The surfaces, the rate planner's views and the conditional bounds all
        use it: ``mi_beams``, or the sensor's angular density ``beams · 2π /
        fov``, rounded up to a multiple of :attr:`mi_orientations` so that
        every yaw is a beam direction.
        """
        if self.mi_beams is not None:
            beams = int(self.mi_beams)
        else:
            beams = whole_steps(self.beams * 2.0 * math.pi, self.fov)
        k = self.mi_orientations
        return -(-beams // k) * k

    @property
    def sensor(self) -> RangeSensor:
        """The simulated sensor."""
        return RangeSensor(self.beams, self.fov, self.max_range, self.noise)

    def to_dict(self) -> dict:
        """Parameters as plain JSON-ready values."""
        d = asdict(self)
        d["start"] = None if self.start is None else [float(v) for v in self.start]
        d["noise"] = None if self.noise is None else self.noise.spec
        for key in ("distance_budget", "rate_horizon"):
            if math.isinf(d[key]):
                d[key] = None
        return d


@dataclass
class ExplorationResult:
    """What a run produced.

    Attributes
    ----------
    log : dict of str -> ndarray
        One entry per column of :data:`LOG_COLUMNS`, one value per scan.
    grid : OccupancyGrid
        The final map.
    target : ndarray of bool
        The reachable free space coverage was measured on.
    goals : list of dict
        Every decision: goal cell, yaw, MI, key states, whether it was reached.
    summary : dict
        Totals: distance, coverage, entropy, decisions, stop reason, distance
        to 90 % and 95 % coverage (None when not reached), timings.
    config : ExplorationConfig
    world : World
    trajectory : ndarray, shape (n, 2)
        The polyline the robot followed (world metres): its start, every
        path vertex (cell centres) and where it stopped.
    """

    log: dict
    grid: object
    target: np.ndarray
    goals: list
    summary: dict
    config: ExplorationConfig
    world: World = field(repr=False)
    trajectory: np.ndarray = field(default_factory=lambda: np.empty((0, 2)), repr=False)


class ExplorationInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped :func:`explore`; the run so far is attached.

    A ``KeyboardInterrupt``, so that code that does not expect it stops as
    it would for any Ctrl-C.

    Attributes
    ----------
    result : ExplorationResult or None
        The run up to its last complete scan, with ``summary["stop_reason"]
        == "interrupted"``; None if the interrupt came before the first scan.
    """

    def __init__(self, result):
        super().__init__("exploration interrupted")
        self.result = result


def distance_to(log, fraction: float) -> float | None:
    """Distance travelled (metres) when coverage first reached ``fraction`` in a run's
    ``log`` (None if never)."""
    cov = np.asarray(log["coverage"])
    reached = np.flatnonzero(cov >= fraction - 1e-12)
    return None if reached.size == 0 else float(np.asarray(log["distance"])[reached[0]])


def random_start(world: World, radius: float, rng: np.random.Generator) -> tuple[float, float]:
    """A uniformly random cell centre where the robot fits, within the largest
    traversable region (so that there is something to explore)."""
    centres = traversable_mask(world.occupied, world.resolution, radius)
    labels, n = ndimage.label(centres)
    if n == 0:
        raise ValueError(f"a robot of radius {radius:g} m fits nowhere in world {world.name!r}")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    cells = np.argwhere(labels == int(np.argmax(sizes)))
    iy, ix = cells[rng.integers(len(cells))]
    x, y = world.cell_centre(iy, ix)
    return float(x), float(y)


# ---------------------------------------------------------------------- information
def information_sources(cfg: ExplorationConfig):
    """``(information(grid) -> (K, H, W), yaws, conditional(grid) -> ConditionalFn)``.

    Full-circle sensors use one orientation (yaw 0); limited fields of view
    ``cfg.orientations`` yaws (:func:`rangemi.orientation_yaws`: ``2π k / K``
    quantised to the MI's beam directions), each a sensor centred on its yaw.
    The conditional bounds take the given scans' yaws for a limited field of
    view. Every MI (surfaces, views, conditional bounds) has the sensor's
    range: a beam that reaches ``cfg.max_range`` reports no return there.
    """
    sensor = cfg.sensor
    k = cfg.mi_orientations
    beams = cfg.mi_beam_count
    extra = {"max_range": sensor.max_range}
    yaws = np.array([0.0])
    if not sensor.full_circle:
        extra.update(fov=sensor.fov, orientations=k)
        yaws = np.asarray(orientation_yaws(beams, k), dtype=np.float64)

    plans = {}  # one SurfacePlan per map shape: the run's maps share their work arrays
    bound = cfg.conditional_bound if cfg.conditional_bound in ("lower", "upper") else "both"

    def information(grid):
        plan = plans.get(grid.shape)
        if plan is None:
            plan = plans[grid.shape] = SurfacePlan(grid.shape, beams, **extra)
        mi = np.asarray(plan(grid), dtype=np.float64)
        return mi.reshape(k, *grid.shape)

    def conditional_for(grid):
        def conditional(given):
            pts = np.asarray(given, dtype=np.float64).reshape(-1, 3)
            yaws_given = None if sensor.full_circle else pts[:, 2]
            lower, upper, q = conditional_mutual_information(
                grid, pts[:, :2], beams, given_yaws=yaws_given, bound=bound, **extra
            )
            # the planner ranks by one bound (or their mean): only that is computed
            return (
                None if lower is None else np.asarray(lower).reshape(k, *grid.shape),
                None if upper is None else np.asarray(upper).reshape(k, *grid.shape),
                q,
            )

        return conditional

    return information, yaws, conditional_for


# ---------------------------------------------------------------------- the loop
#: The finest scan spacing, in cells: ten scans per cell side travelled.
SCANS_PER_CELL = 10


def check_work(cfg: ExplorationConfig, world: World) -> None:
    """Refuse settings whose work has no useful bound in ``world``: scans closer
    than a tenth of a cell (``scan_spacing=1e-9`` scanned forever), or an MI
    stack of every orientation beyond :data:`~rangemi.defaults.MAX_MAP_CELLS`."""
    finest = world.resolution / SCANS_PER_CELL
    if cfg.scan_spacing < finest:
        raise ValueError(
            f"scan_spacing {cfg.scan_spacing:g} m is finer than a tenth of a cell of "
            f"{world.name!r} ({finest:g} m); scans closer than that see nothing new"
        )
    if not cfg.sensor.full_circle:
        check_cells((cfg.orientations, *world.shape), "the MI at every orientation")


def _disc(shape, iy, ix, cells):
    yy, xx = np.ogrid[: shape[0], : shape[1]]
    return (yy - iy) ** 2 + (xx - ix) ** 2 <= cells * cells


def explore(
    world: World,
    config: ExplorationConfig | None = None,
    *,
    information=None,
    progress=None,
) -> ExplorationResult:
    """Explore ``world`` with one robot.

    Parameters
    ----------
    world : World
        Ground truth.
    config : ExplorationConfig, optional
        Parameters (defaults: :class:`ExplorationConfig`).
    information : tuple, optional
        ``(information, yaws, conditional_for)`` replacing
        :func:`information_sources` (tests pass cheap stand-ins).
    progress : callable, optional
        ``progress(coverage, coverage_target, "12.3 m")`` after every scan
        (:mod:`rangemi.progress`; the label is the distance travelled).

    Returns
    -------
    ExplorationResult

    Raises
    ------
    ExplorationInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``), carrying the run so far.
    ValueError
        A start outside the world or where the robot does not fit; settings
        that ask for unbounded work in this world (:func:`check_work`).
    """
    cfg = ExplorationConfig() if config is None else config
    check_work(cfg, world)
    progress = as_progress(progress)
    rng = np.random.default_rng(cfg.seed)
    sensor = cfg.sensor
    model = InverseSensorModel() if sensor.noise is not None else None
    planner = planner_from_config(cfg, world.resolution)
    start = random_start(world, cfg.robot_radius, rng) if cfg.start is None else cfg.start
    target = reachable_free(world, start, cfg.robot_radius)
    if planner.needs_information:
        info_fn, yaws, conditional_for = (
            information_sources(cfg) if information is None else information
        )
    else:
        info_fn, yaws, conditional_for = None, np.array([0.0]), None
    h = world.resolution
    grid = world.unknown_grid(cfg.unknown)
    log = {c: [] for c in LOG_COLUMNS}
    goals = []
    state = {"x": float(start[0]), "y": float(start[1]), "yaw": 0.0, "distance": 0.0}
    excluded = np.zeros(world.shape, dtype=bool)
    trajectory = [np.array([[float(start[0]), float(start[1])]])]
    leg = {"points": None, "travelled": 0.0}  # the path being travelled, until recorded
    t_start = time.perf_counter()
    decision = 0
    reason = None

    def sense(planning_time=0.0, decision=-1):
        nonlocal grid
        pose = (state["x"], state["y"], state["yaw"])
        if not world.is_free_at(pose[:2]):
            raise RuntimeError(f"the robot entered an occupied cell at {pose[:2]} (a bug)")
        grid = integrate_scan(grid, sensor.scan(world, pose, rng), model)
        cov = coverage(grid, target)
        row = (
            len(log["step"]),
            state["x"],
            state["y"],
            state["yaw"],
            state["distance"],
            grid.entropy(),
            cov,
            planning_time,
            decision,
        )
        for c, v in zip(LOG_COLUMNS, row, strict=True):
            log[c].append(v)
        if progress is not None:
            progress(cov, cfg.coverage_target, f"{state['distance']:.1f} m")
        return cov

    try:
        # initial look around: one scan, or a spin for a limited field of view
        turns = 1 if sensor.full_circle else whole_steps(2.0 * math.pi, sensor.fov)
        for j in range(turns):
            state["yaw"] = 2.0 * math.pi * j / turns
            cov = sense()
        min_info = cfg.min_information
        reason = "coverage target reached" if cov >= cfg.coverage_target else None
        while reason is None:
            if decision >= cfg.max_decisions:
                reason = "decision limit"
                break
            t0 = time.perf_counter()
            cell = world.cell_of((state["x"], state["y"]))
            passable = traversable(grid, cfg.robot_radius)
            passable[cell] = True  # the robot stands there (a free cell of the world)
            dist = geodesic(passable, cell, h)
            info = info_fn(grid) if info_fn is not None else None
            if info is not None and min_info is None:
                min_info = cfg.information_floor * float(info.max())
            ctx = PlanningContext(
                grid=grid,
                distances=dist,
                information=info,
                yaws=yaws,
                pose=(state["x"], state["y"], state["yaw"]),
                rng=rng,
                excluded=excluded,
                min_information=0.0 if min_info is None else min_info,
                radius=cfg.robot_radius,
                conditional=(conditional_for(grid) if cfg.planner == "conditional" else None),
            )
            goal = planner.choose(ctx)
            planning_time = time.perf_counter() - t0
            if goal is None:
                reason = "nothing informative reachable"
                break
            gy, gx = goal.cell
            known_before = int(np.count_nonzero(grid.known))
            path = dist.path(gy, gx)
            points = np.vstack([[state["x"], state["y"]], grid.cell_to_world(path)])
            positions, headings, arcs = resample_path(points, cfg.scan_spacing)
            record = {
                "decision": decision,
                "cell": [gy, gx],
                "position": [float(v) for v in grid.cell_to_world([gy, gx])],
                "yaw": goal.yaw,
                "information": goal.information,
                "key_states": [s._asdict() for s in goal.key_states],
                "path_length": float(dist.distance[gy, gx]),
                "planning_time": planning_time,
                "reached": False,
                "stopped": False,
            }
            goals.append(record)
            first = True
            blocked = stopped = False
            leg.update(points=points, travelled=0.0)  # arc length along this path
            for pos, heading, arc in zip(positions, headings, arcs, strict=True):
                ci = world.cell_of(pos)
                if model is not None and not (
                    traversable(grid, cfg.robot_radius)[ci] or ci == cell
                ):
                    blocked = True  # the map changed under the path (noise): replan
                    break
                state.update(x=float(pos[0]), y=float(pos[1]), yaw=float(heading))
                state["distance"] += arc - leg["travelled"]
                leg["travelled"] = arc
                cov = sense(planning_time if first else 0.0, decision)
                first = False
                if cov >= cfg.coverage_target:
                    reason = "coverage target reached"
                    break
                if state["distance"] >= cfg.distance_budget:
                    reason = "distance budget spent"
                    break
                if goal.stop is not None and arc < arcs[-1] and goal.stop(grid):
                    stopped = record["stopped"] = True  # the planner's reason for it is gone
                    break
            trajectory.append(polyline_prefix(points, leg["travelled"])[1:])
            leg["points"] = None
            if reason is None and not blocked and not stopped:
                record["reached"] = True
                if not sensor.full_circle or first:
                    # turn to the goal's yaw (no distance) and look
                    state["yaw"] = float(goal.yaw)
                    cov = sense(planning_time if first else 0.0, decision)
                    if cov >= cfg.coverage_target:
                        reason = "coverage target reached"
            if reason is None and not stopped and int(np.count_nonzero(grid.known)) == known_before:
                # the trip revealed nothing: never choose this place again
                excluded |= _disc(world.shape, gy, gx, max(1.0, cfg.robot_radius / h + 1.0))
            if blocked and not record["reached"]:
                excluded[gy, gx] |= not traversable(grid, cfg.robot_radius)[gy, gx]
            decision += 1
    except KeyboardInterrupt:
        reason = "interrupted"
        if not _keep_complete_rows(log):
            raise ExplorationInterrupted(None) from None
        # the run ends where its last complete scan was taken
        back = state["distance"] - log["distance"][-1]
        state["distance"] = log["distance"][-1]
        if leg["points"] is not None:
            trajectory.append(polyline_prefix(leg["points"], leg["travelled"] - back)[1:])
    summary = {
        "world": world.name,
        "planner": cfg.planner,
        "start": [float(start[0]), float(start[1])],
        "steps": len(log["step"]),
        "decisions": decision,
        "distance": float(state["distance"]),
        "coverage": log["coverage"][-1],
        "entropy_start": log["entropy"][0],
        "entropy_end": log["entropy"][-1],
        "distance_to_90": distance_to(log, 0.90),
        "distance_to_95": distance_to(log, 0.95),
        "planning_time_total": float(np.sum(log["planning_time"])),
        "planning_time_mean": float(np.mean([g["planning_time"] for g in goals]) if goals else 0.0),
        "wall_time": time.perf_counter() - t_start,
        "stop_reason": reason,
        "target_cells": int(np.count_nonzero(target)),
    }
    arrays = {
        c: np.asarray(v, dtype=np.int64 if c in ("step", "decision") else np.float64)
        for c, v in log.items()
    }
    result = ExplorationResult(
        arrays, grid, target, goals, summary, cfg, world, np.vstack(trajectory)
    )
    if reason == "interrupted":
        raise ExplorationInterrupted(result)
    return result


def _keep_complete_rows(log: dict) -> int:
    """Drop a log row that an interrupt cut short (its columns are appended one by
    one); return the number of complete rows."""
    rows = min(len(values) for values in log.values())
    for values in log.values():
        del values[rows:]
    return rows
