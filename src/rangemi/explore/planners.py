"""Next-best-path heuristics (SPEC §8, thesis chapter 4).

Each planner looks at a :class:`PlanningContext` — the map, where the robot
may stand, geodesic distances from it, and the mutual information of a scan
at every orientation and cell, ``information[k, y, x]`` — and returns a
:class:`Goal` (a cell and a yaw) or ``None`` when nothing informative is
reachable. Planners never compute MI themselves (the loop does, or a test
passes any array), so each is testable on its own.

Candidates are cells the robot can reach over known free space (finite
distance) that the loop has not dropped (``ctx.excluded``). A cell is
*informative* when the MI of its best view (the largest over the
orientations) is at least ``ctx.min_information``; planners that weigh
distance take each cell's best view, since the distance does not depend on
the yaw.

* :class:`GonzalezBanosLatombe`: ``argmax exp(-η d) I`` (η per metre).
* :class:`NextBestView`: the same with η = 0, ``argmax I``.
* :class:`ConditionalPlanner`: the thesis's heuristic (§4.3). Key states
  chosen greedily, the next one maximising the MI *conditioned* on scans at
  the ones already chosen (bounds from ``ctx.conditional``), until the best
  falls below ``e^-η`` times the first one's MI; then go to the nearest key
  state.
* :class:`InformationRate` (the default of ``rangemi explore``): information
  per metre travelled, ``argmax I e^{-d/ℓ} / (d + c)`` (``ℓ`` a few sensor
  ranges); with a limited field of view
  the views from the robot's own cell (a turn, no distance) come first.
* :class:`NearestFrontier`: Yamauchi (1997): the nearest place next to a
  frontier (a known free cell with an unknown 4-neighbour).
* :class:`RandomGoal`: a uniformly random informative candidate (seeded).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
from scipy import ndimage

from .._validation import (
    check_angle,
    check_bool,
    check_int,
    check_max_range,
    check_positive,
    check_real,
    check_scale,
    whole_steps,
)
from ..defaults import DEFAULT_NOISE_RATE
from ..geometry.directions import circle_directions
from ..grid import OccupancyGrid
from .kernels.planners import best_over_orientations, pose_beams
from .paths import DistanceField, free_space

__all__ = [
    "PLANNERS",
    "ConditionalPlanner",
    "Goal",
    "GonzalezBanosLatombe",
    "InformationRate",
    "KeyState",
    "NearestFrontier",
    "NextBestView",
    "Planner",
    "PlanningContext",
    "RandomGoal",
    "ViewInformation",
    "best_view_per_cell",
    "make_planner",
    "planner_from_config",
]

#: ``conditional(given) -> (lower, upper, q)``: conditional MI bounds, each
#: ``(K, H, W)`` (or ``(H, W)`` for one orientation), of a scan at every state
#: given scans at the states ``given`` (rows ``(x, y, yaw)``, metres, radians).
#: A bound the planner does not rank by may be ``None``.
ConditionalFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class PlanningContext:
    """What a planner may look at.

    Attributes
    ----------
    grid : OccupancyGrid
        The robot's map.
    distances : DistanceField
        Geodesic distances (metres) from the robot's cell over traversable cells.
    information : ndarray, shape (K, H, W), or None
        MI (nats·m) of a scan at each orientation and cell; ``None`` for
        planners that do not need it.
    yaws : ndarray, shape (K,)
        Yaw (radians) of each orientation; ``[0.0]`` for a full-circle sensor.
    pose : (float, float, float)
        The robot's ``(x, y, yaw)``.
    rng : numpy.random.Generator
        Randomness (seeded by the caller).
    excluded : ndarray of bool, shape (H, W)
        Cells the loop dropped as goals.
    min_information : float
        MI below which a state is not worth visiting (nats·m).
    radius : float
        Robot radius in metres.
    conditional : callable, optional
        Conditional MI bounds, see :data:`ConditionalFn`.
    """

    grid: OccupancyGrid
    distances: DistanceField
    information: np.ndarray | None
    yaws: np.ndarray
    pose: tuple[float, float, float]
    rng: np.random.Generator
    excluded: np.ndarray
    min_information: float = 0.0
    radius: float = 0.0
    conditional: ConditionalFn | None = None

    _best: tuple | None = field(default=None, init=False, repr=False)

    def __post_init__(self):
        if self.information is not None:
            info = np.asarray(self.information, dtype=np.float64)
            if info.ndim == 2:
                info = info[None]
            if info.shape[1:] != self.grid.shape or info.shape[0] != len(self.yaws):
                raise ValueError(
                    f"information has shape {info.shape}; expected ({len(self.yaws)}, "
                    f"{self.grid.shape[0]}, {self.grid.shape[1]}) (orientations, y, x)"
                )
            if np.isnan(info).any():
                raise ValueError("information holds NaN")
            self.information = info

    @property
    def candidates(self) -> np.ndarray:
        """Cells the robot may go to: reachable and not dropped, shape (H, W)."""
        return self.distances.reachable & ~self.excluded

    def best_view(self) -> tuple[np.ndarray, np.ndarray]:
        """Per cell: the largest MI over the orientations and its orientation index."""
        if self._best is None:
            self._best = best_view_per_cell(self.information)
        return self._best

    def informative(self) -> np.ndarray:
        """Candidate cells whose best view has MI >= ``min_information`` (and > 0), (H, W)."""
        best, _ = self.best_view()
        return (best >= self.min_information) & (best > 0.0) & self.candidates


class KeyState(NamedTuple):
    """A state the conditional planner chose: cell ``(iy, ix)`` and orientation ``k``."""

    iy: int
    ix: int
    k: int


@dataclass(frozen=True)
class Goal:
    """Where to go: cell ``(iy, ix)``, the yaw to scan at, and why.

    ``key_states`` (conditional planner) lists the chosen key states as
    :class:`KeyState` rows ``(iy, ix, k)``; ``information`` is the MI of the
    goal state. ``stop``, if given, is ``stop(grid) -> bool``: the loop asks
    it after every scan on the way and, once it says True, stops there and
    plans again (the goal's purpose was met before reaching it).
    """

    cell: tuple[int, int]
    yaw: float
    information: float = float("nan")
    score: float = float("nan")
    key_states: tuple = field(default=())
    stop: Callable[[OccupancyGrid], bool] | None = field(default=None, compare=False, repr=False)


def best_view_per_cell(info: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(max_k info[k], argmax_k info[k])`` per cell (first orientation on ties) of
    an ``(K, ny, nx)`` stack of MI per orientation (inner API of the planners)."""
    if info.shape[0] == 1:
        return info[0], np.zeros(info.shape[1:], dtype=np.int64)
    best = np.empty(info.shape[1:])
    k = np.empty(info.shape[1:], dtype=np.int64)
    best_over_orientations(np.ascontiguousarray(info, dtype=np.float64), best, k)
    return best, k


def _argmax_cell(score: np.ndarray, valid: np.ndarray) -> tuple[int, int] | None:
    """The valid cell of largest score (ties: first in row-major order)."""
    if not valid.any():
        return None
    iy, ix = np.unravel_index(int(np.argmax(np.where(valid, score, -np.inf))), score.shape)
    return int(iy), int(ix)


class GonzalezBanosLatombe:
    """``argmax exp(-η d(x)) I(x, yaw)`` over reachable states (thesis eq. 4.1).

    Parameters
    ----------
    eta : float
        Distance penalty η per metre, ``>= 0``.
    """

    name = "gbl"
    needs_information = True

    def __init__(self, eta: float = 0.5):
        if not (math.isfinite(eta) and eta >= 0):
            raise ValueError(f"eta must be a finite rate >= 0 per metre, got {eta!r}")
        self.eta = float(eta)

    def choose(self, ctx: PlanningContext) -> Goal | None:
        # exp(-η d) is the same for every yaw of a cell: take each cell's best view
        valid = ctx.informative()
        best, kbest = ctx.best_view()
        d = np.where(ctx.candidates, ctx.distances.distance, 0.0)  # others are not valid
        # log-score avoids exp underflow at large η d
        with np.errstate(divide="ignore"):
            score = np.log(np.maximum(best, 0.0)) - self.eta * d
        cell = _argmax_cell(score, valid)
        if cell is None:
            return None
        iy, ix = cell
        k = int(kbest[iy, ix])
        info = float(best[iy, ix])
        return Goal((iy, ix), float(ctx.yaws[k]), info, float(np.exp(score[iy, ix])))


class NextBestView(GonzalezBanosLatombe):
    """The most informative reachable state, whatever the distance (η = 0)."""

    name = "nbv"

    def __init__(self):
        super().__init__(eta=0.0)


class ConditionalPlanner:
    """The thesis's conditional heuristic (§4.3).

    Key states: the next best view ``s_1``, then ``s_j = argmax I(x | s_1..s_{j-1})``
    with the conditional MI taken from ``ctx.conditional`` (bound ``bound``),
    stopping when that maximum falls below ``e^-η I(s_1)`` or after
    ``max_key_states``. The goal is the key state nearest to the robot.

    Parameters
    ----------
    eta : float
        The threshold ``e^-η`` on the conditional MI, ``>= 0``.
    bound : {"upper", "lower", "mean"}
        Which conditional MI bound ranks the states. The default, the upper
        bound of :func:`rangemi.conditional_mutual_information`, weights each
        cell by the chance that no given scan measured it as if the scans
        were independent; its lower bound only keeps the cells no given scan
        can see at all, which is too pessimistic to rank states by.
    max_key_states : int
        Cap on the key states per decision (each costs one MI surface).
    """

    name = "conditional"
    needs_information = True

    def __init__(self, eta: float = 0.5, bound: str = "upper", max_key_states: int = 8):
        if not (math.isfinite(eta) and eta >= 0):
            raise ValueError(f"eta must be a finite number >= 0, got {eta!r}")
        if bound not in ("lower", "upper", "mean"):
            raise ValueError(f"bound must be 'lower', 'upper' or 'mean', got {bound!r}")
        if max_key_states < 1:
            raise ValueError(f"max_key_states must be >= 1, got {max_key_states!r}")
        self.eta = float(eta)
        self.bound = bound
        self.max_key_states = int(max_key_states)

    def _pick(self, lower, upper):
        if self.bound == "lower":
            return np.asarray(lower)
        if self.bound == "upper":
            return np.asarray(upper)
        return 0.5 * (np.asarray(lower) + np.asarray(upper))

    def key_states(self, ctx: PlanningContext) -> list[KeyState]:
        """The key states :class:`KeyState` ``(iy, ix, k)`` in the order they were chosen."""
        if ctx.conditional is None:
            raise ValueError("the conditional planner needs ctx.conditional (MI bounds)")
        valid = ctx.informative()
        best, kbest = ctx.best_view()
        cell = _argmax_cell(best, valid)
        if cell is None:
            return []
        keys = [KeyState(*cell, int(kbest[cell]))]
        threshold = math.exp(-self.eta) * float(best[cell])
        while len(keys) < self.max_key_states:
            given = np.array(
                [(*ctx.grid.cell_to_world([iy, ix]), float(ctx.yaws[k])) for iy, ix, k in keys]
            )
            lower, upper, _ = ctx.conditional(given)
            cond = np.array(self._pick(lower, upper), dtype=np.float64)
            if cond.ndim == 2:
                cond = cond[None]
            for iy, ix, k in keys:  # a key state is never chosen twice
                cond[k, iy, ix] = -np.inf
            cbest, ck = best_view_per_cell(cond)
            cell = _argmax_cell(cbest, valid)
            if cell is None or not cbest[cell] >= threshold:
                break
            keys.append(KeyState(*cell, int(ck[cell])))
        return keys

    def choose(self, ctx: PlanningContext) -> Goal | None:
        keys = self.key_states(ctx)
        if not keys:
            return None
        d = ctx.distances.distance
        iy, ix, k = min(keys, key=lambda s: (d[s.iy, s.ix], s.k, s.iy, s.ix))
        return Goal(
            (iy, ix),
            float(ctx.yaws[k]),
            float(ctx.information[k, iy, ix]),
            float(ctx.information[k, iy, ix]),
            key_states=tuple(keys),
        )


class ViewInformation:
    """The range-limited MI of one scan from one pose, by tracing its beams.

    A planner's check of a few states between decisions (far cheaper than a
    surface): the beams are ``beams`` directions over the circle
    (:func:`rangemi.geometry.directions.circle_directions`), a limited field
    of view keeps the ``round(fov beams / 2π)`` of them nearest the yaw, and
    each beam runs from the pose to ``max_range`` (metres; ``None``:
    unlimited), where it meets the no-return wall of
    ``rangemi.mutual_information(..., max_range=...)``. The value is in
    nats·m, like the surfaces (a beam starts at the pose rather than where
    its line enters the cell, so the two differ by a fraction of a cell).
    """

    def __init__(self, beams: int = 100, max_range: float | None = None, fov: float = 2 * math.pi):
        self.beams = check_int(beams, "beams", minimum=1)
        self.max_range = check_max_range(max_range)
        fov = check_angle(fov, "fov", 2 * math.pi)
        self.dirs = np.ascontiguousarray(circle_directions(self.beams), dtype=np.float64)
        self.width = min(self.beams, max(1, round(fov * self.beams / (2 * math.pi))))

    def __call__(self, grid: OccupancyGrid, cell, yaw: float = 0.0) -> float:
        """MI (nats·m) of a scan from the centre of ``cell = (iy, ix)`` at ``yaw``."""
        h = grid.resolution
        ny, nx = grid.shape
        x, y = grid.cell_to_world([cell])[0]
        x0, y0 = (x - grid.origin[0]) / h, (y - grid.origin[1]) / h
        r = math.inf if self.max_range is None else self.max_range / h
        out = np.empty(self.beams)
        rate = np.ascontiguousarray(grid.rate, dtype=np.float64).ravel()
        pose_beams(rate, h, ny, nx, x0, y0, self.dirs, r, DEFAULT_NOISE_RATE * h, out)
        if self.width < self.beams:
            centre = round(yaw * self.beams / (2 * math.pi))
            out = out[(centre - (self.width - 1) // 2 + np.arange(self.width)) % self.beams]
        return float(out.sum() * (2 * math.pi / self.beams) * h)


class InformationRate:
    """Information per metre travelled: ``argmax I(x) e^{-d(x)/ℓ} / (d(x) + c)``.

    ``I`` is the MI of the cell's best view (computed with the sensor's
    range), ``d`` the geodesic distance to it and ``c`` a fixed cost per goal
    in metres, which keeps the robot from hopping to the nearest cell that
    sees anything at all. ``ℓ`` (``horizon``, metres) discounts trips much
    longer than it: what a far goal would see is the less certain to be
    there on arrival, and a long trip leaves the more behind that the robot
    must come back for (``inf``: the plain rate). With a limited field of view turning costs no
    distance: while a view from the robot's own cell is informative, the
    planner takes the best of them before it moves (``look_first``). With a
    ``view`` (:class:`ViewInformation`), the goal carries a stop rule: the
    robot replans on the way once the goal's own view has lost ``replan`` of
    the information it had when chosen (the scans on the way saw it), so it
    does not finish a trip whose purpose is gone.

    Parameters
    ----------
    cost : float
        ``c``, metres, ``> 0``.
    look_first : bool
        With a limited field of view, take the robot's own informative views
        (turns in place) before travelling.
    view : ViewInformation, optional
        The MI of one state on a new map; ``None``: no replanning on the way.
    replan : float
        In ``(0, 1)``: replan once the goal's MI fell below this share of its
        MI at the decision.
    horizon : float
        ``ℓ``, metres, ``> 0`` (``inf``: no discount).
        :func:`planner_from_config` uses ``rate_horizon`` sensor ranges.
    """

    name = "rate"
    needs_information = True

    def __init__(
        self,
        cost: float = 1.0,
        look_first: bool = True,
        view: ViewInformation | None = None,
        replan: float = 0.5,
        horizon: float = math.inf,
    ):
        self.cost = check_positive(cost, "cost (metres)")
        self.horizon = check_scale(horizon, "horizon (metres)")
        self.replan = check_real(replan, "replan")
        if not 0.0 < self.replan < 1.0:
            raise ValueError(f"replan must lie in (0, 1), got {replan!r}")
        self.look_first = check_bool(look_first, "look_first")
        self.view = view

    def choose(self, ctx: PlanningContext) -> Goal | None:
        valid = ctx.informative()
        best, kbest = ctx.best_view()
        src = ctx.distances.source
        turn = self.look_first and len(ctx.yaws) > 1 and bool(valid[src])
        if turn:  # a view from where the robot stands: information at no distance
            cell = (int(src[0]), int(src[1]))
        else:
            d = np.where(ctx.candidates, ctx.distances.distance, 0.0)  # others are not valid
            with np.errstate(divide="ignore"):
                score = np.log(np.maximum(best, 0.0)) - np.log(d + self.cost) - d / self.horizon
            cell = _argmax_cell(score, valid)
            if cell is None:
                return None
        iy, ix = cell
        yaw = float(ctx.yaws[int(kbest[iy, ix])])
        info = float(best[iy, ix])
        d = float(ctx.distances.distance[iy, ix])
        rate = info * math.exp(-d / self.horizon) / (d + self.cost)
        stop = None
        if self.view is not None and not turn:
            stop = self._stop_rule(ctx.grid, cell, yaw)
        return Goal(cell, yaw, info, rate, stop=stop)

    def _stop_rule(self, grid, cell, yaw):
        floor = self.replan * self.view(grid, cell, yaw)

        def stop(new_grid) -> bool:
            return self.view(new_grid, cell, yaw) < floor

        return stop


def frontier_cells(grid: OccupancyGrid, threshold: float = 0.5) -> np.ndarray:
    """Known free cells with at least one unknown 4-neighbour (the frontier)."""
    free = free_space(grid, threshold)
    unknown = ~grid.known
    near = np.zeros_like(unknown)
    near[1:] |= unknown[:-1]
    near[:-1] |= unknown[1:]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    return free & near


class NearestFrontier:
    """Go to the nearest reachable place next to the frontier (Yamauchi 1997).

    The robot's centre cannot stand on a frontier cell (it is inflated
    against the unknown space beside it), so a goal is a reachable cell
    within ``radius + 1.5`` cells of a frontier cell; frontier regions of
    fewer than ``min_size`` cells (8-connected) are ignored. The yaw faces
    the nearest frontier cell.

    Parameters
    ----------
    min_size : int
        Smallest frontier region worth visiting, in cells.
    """

    name = "frontier"
    needs_information = False

    def __init__(self, min_size: int = 1):
        if min_size < 1:
            raise ValueError(f"min_size must be >= 1 cell, got {min_size!r}")
        self.min_size = int(min_size)

    def choose(self, ctx: PlanningContext) -> Goal | None:
        front = frontier_cells(ctx.grid)
        if self.min_size > 1 and front.any():
            labels, n = ndimage.label(front, structure=np.ones((3, 3)))
            sizes = np.bincount(labels.ravel(), minlength=n + 1)
            front = front & (sizes[labels] >= self.min_size)
        if not front.any():
            return None
        h = ctx.grid.resolution
        dist, (ny_idx, nx_idx) = ndimage.distance_transform_edt(~front, return_indices=True)
        near = dist <= ctx.radius / h + 1.5
        valid = ctx.candidates & near
        if not valid.any():
            return None
        d = np.where(valid, ctx.distances.distance, np.inf)
        iy, ix = np.unravel_index(int(np.argmin(d)), d.shape)
        fy, fx = ny_idx[iy, ix], nx_idx[iy, ix]
        yaw = math.atan2(fy - iy, fx - ix) if (fy, fx) != (iy, ix) else ctx.pose[2]
        return Goal((int(iy), int(ix)), float(yaw), score=float(d[iy, ix]))


class RandomGoal:
    """A uniformly random informative reachable cell, at its best yaw (a baseline)."""

    name = "random"
    needs_information = True

    def choose(self, ctx: PlanningContext) -> Goal | None:
        cells = np.argwhere(ctx.informative())
        if cells.size == 0:
            return None
        iy, ix = (int(v) for v in cells[ctx.rng.integers(len(cells))])
        best, kbest = ctx.best_view()
        info = float(best[iy, ix])
        return Goal((iy, ix), float(ctx.yaws[kbest[iy, ix]]), info, info)


class Planner(Protocol):
    """What the exploration loop needs of a planner (:data:`PLANNERS` holds the classes).

    ``name`` is its registry name; ``needs_information`` says whether the
    loop must compute the MI surfaces for it; :meth:`choose` picks the next
    goal (``None``: nothing informative is reachable).
    """

    name: str
    needs_information: bool

    def choose(self, ctx: PlanningContext) -> Goal | None: ...


#: The planners by name, in the order the thesis's comparison lists them.
PLANNERS = {
    cls.name: cls
    for cls in (
        InformationRate,
        NextBestView,
        GonzalezBanosLatombe,
        ConditionalPlanner,
        NearestFrontier,
        RandomGoal,
    )
}


def make_planner(name: str, eta: float = 0.5, **options):
    """A planner by name (a key of :data:`PLANNERS`).

    ``eta`` applies to ``gbl`` and ``conditional``; ``options`` go to the
    planner's constructor (``bound``, ``max_key_states`` for conditional,
    ``min_size`` for frontier).
    """
    cls = PLANNERS.get(name)
    if cls is None:
        raise ValueError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}")
    if cls in (GonzalezBanosLatombe, ConditionalPlanner):
        options = {"eta": eta, **options}
    return cls(**options)


def planner_from_config(config, resolution: float) -> Planner:
    """The planner an :class:`~rangemi.explore.ExplorationConfig` names, with its
    options, for a map of cells of side ``resolution`` metres."""
    options = {}
    if config.planner == "rate":
        # the goal's view, for replanning on the way: the loop's MI beams and range
        view = ViewInformation(config.mi_beam_count, config.max_range, config.fov)
        options = {"view": view, "horizon": config.rate_horizon * config.max_range}
    elif config.planner == "conditional":
        options = {"bound": config.conditional_bound, "max_key_states": config.max_key_states}
    elif config.planner == "frontier":
        size = config.frontier_min_size
        # Yamauchi (1997) ignores frontier regions smaller than the robot
        auto = max(1, whole_steps(2.0 * config.robot_radius, resolution))
        options = {"min_size": auto if size is None else int(size)}
    return make_planner(config.planner, eta=config.eta, **options)
