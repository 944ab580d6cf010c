"""Exploration with range sensors (SPEC §8, thesis chapter 4).

A simulated robot with a 2-D range sensor explores a ground-truth world:
sense -> map -> mutual information -> choose a goal -> travel along the
path, scanning every ``scan_spacing`` metres -> repeat.

Modules: :mod:`~rangemi.explore.world` (ground truth, loaders, reachability),
:mod:`~rangemi.explore.generate` (seeded rooms / caves / offices),
:mod:`~rangemi.explore.sensor` (ray-cast lidar),
:mod:`~rangemi.explore.mapping` (scan -> occupancy grid, coverage),
:mod:`~rangemi.explore.paths` (inflation, geodesic distances),
:mod:`~rangemi.explore.planners` (nbv, gbl, conditional, frontier, random),
:mod:`~rangemi.explore.run` (the loop and its log),
:mod:`~rangemi.explore.compare` (grids of runs, tables),
:mod:`~rangemi.explore.output` (log.csv, run.json).
Units: metres, radians, nats; arrays ``[y, x]`` with row 0 at the origin.
"""

from __future__ import annotations

from .compare import run_grid, summarise
from .generate import generate_world, world_from_spec
from .mapping import InverseSensorModel, coverage, integrate_scan
from .paths import geodesic, traversable
from .planners import PlanningContext, make_planner
from .run import ExplorationConfig, ExplorationResult, explore
from .sensor import RangeSensor, Scan
from .world import World, load_world, reachable_free, world_from_image

__all__ = [
    "ExplorationConfig",
    "ExplorationResult",
    "InverseSensorModel",
    "PlanningContext",
    "RangeSensor",
    "Scan",
    "World",
    "coverage",
    "explore",
    "generate_world",
    "geodesic",
    "integrate_scan",
    "load_world",
    "make_planner",
    "reachable_free",
    "run_grid",
    "summarise",
    "traversable",
    "world_from_image",
    "world_from_spec",
]
