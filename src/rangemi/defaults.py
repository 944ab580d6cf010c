"""Every default value of rangemi, in one place (plain Python: no numpy import).

The API, the command line, :class:`rangemi.explore.ExplorationConfig` and
the demo all read their defaults from here, so that a default is changed
once and the help texts, docstrings and results agree. Units are metres,
radians and nats unless a name says otherwise.
"""

from __future__ import annotations

import math

__all__ = [
    "BAG",
    "DEFAULT_BEAMS",
    "DEFAULT_MEAN_FREE_PATH",
    "DEFAULT_NOISE_RATE",
    "DEFAULT_STEPS_PER_HALF_WIDTH",
    "DEMO_BEAMS",
    "EXPLORE",
    "GAUSSIAN_STEPS_PER_SIGMA",
    "GAUSSIAN_TRUNCATE",
    "KILLIAN",
    "MAX_BEAMS",
    "MAX_MAP_CELLS",
    "MAX_RESOLUTION",
    "MIN_RESOLUTION",
    "UNIFORM_STEPS_PER_HALF_WIDTH",
]

#: Beam directions of a full scan unless told otherwise (2-D and 3-D).
DEFAULT_BEAMS = 200

#: Λ of the barely distorted noise ``f_N(r) = Λ e^{-Λ r}`` (per metre), the
#: thesis author's value. Results grow like ``ln Λ`` for beams that may stop
#: in partly free cells: compare surfaces computed with the same Λ.
DEFAULT_NOISE_RATE = 9e100

#: Mean free path of unknown space (metres): the rate ``1/ℓ`` per metre an
#: unknown cell gets (an indoor figure; thesis §5.5).
DEFAULT_MEAN_FREE_PATH = 3.0

#: Truncation of :class:`rangemi.GaussianNoise`, in standard deviations.
GAUSSIAN_TRUNCATE = 6.0

#: Default integration step of a Gaussian: ``σ / GAUSSIAN_STEPS_PER_SIGMA``.
GAUSSIAN_STEPS_PER_SIGMA = 4

#: Default integration step of :class:`rangemi.NoiseModel`: ``Δ / 16``.
DEFAULT_STEPS_PER_HALF_WIDTH = 16

#: Default node-grid step of :class:`rangemi.UniformNoise` (``exact=False``): ``Δ / 64``.
UNIFORM_STEPS_PER_HALF_WIDTH = 64

#: The most beams a scan may have on the command line (``--beams``): more than
#: any range sensor casts, and already hours of work on a large map.
MAX_BEAMS = 1_000_000

#: The most cells a map, an image or a world may have (8192 x 8192): about
#: 0.5 GiB per float64 array, of which loading and the MI need several.
#: Larger inputs are refused before anything is allocated.
MAX_MAP_CELLS = 2**26

#: The cell sides (metres) a map may have: a nanometre to a million
#: kilometres. Inside this range every MI, entropy and extent is a finite
#: float64 with room to spare; far outside it products such as the volume
#: element ``r^(n-1)`` overflow.
MIN_RESOLUTION, MAX_RESOLUTION = 1e-9, 1e9

#: Beams of the demo's scan (``rangemi demo``).
DEMO_BEAMS = 200

#: Defaults of an exploration run (:class:`rangemi.explore.ExplorationConfig`
#: and ``rangemi explore`` / ``rangemi compare``). Angles in radians.
EXPLORE = {
    "planner": "rate",
    "eta": 0.5,
    "rate_horizon": 3.0,
    "beams": 100,
    "fov": 2.0 * math.pi,
    "max_range": 8.0,
    "noise": None,
    "robot_radius": 0.2,
    "scan_spacing": 0.25,
    "unknown": DEFAULT_MEAN_FREE_PATH,
    "coverage_target": 0.95,
    "orientations": 36,
    "coarsen": 1,
}

#: Defaults of ``rangemi bag`` and :mod:`rangemi.ros` (ROS recordings in, MI out).
BAG = {
    # the topics read and written
    "map_topic": "/map",
    "scan_topic": "/scan",
    "mi_topic": "/mi",
    "raw_topic": "/mi_raw",
    "yaw_topic": "/mi_yaw",
    "view_topic": "/next_best_view",
    # every Nth map message (or, replaying scans, a map after every Nth scan)
    "every": 1,
    # yaws evaluated for a limited field of view, unless told
    "orientations": 36,
    # a known cell with occupancy below this may be the next best view
    "free_below": 0.5,
    # replaying LaserScans: cell side (m), the mapper, and a bound on the map's cells
    "resolution": 0.05,
    "mapper": "log-odds",
    "p_free": 0.35,
    "p_occupied": 0.9,
    "clamp": 6.0,
    # a cell first seen starts from the log-odds of its unknown prior (None), or from
    # this log-odds (0.0: the classic p = 1/2, which makes a cell seen free once 35 %
    # occupied: opaque to the MI's beams, rate -ln(0.65)/h per metre)
    "initial_log_odds": None,
    "max_cells": 50_000_000,
}

#: The Killian Court log (``rangemi bench killian``, docs/ros.md): the map's cell
#: side (m), a map and an MI surface every ``every`` scans, the trusted range (m)
#: of the SICK scanner (50 m at most), the MI's sensor (a 180° field of view at
#: ``orientations`` yaws, ``beams`` over the full circle, ``mi_range`` m), and the
#: side (m) of the square window around the robot the MI is computed on.
KILLIAN = {
    "resolution": 0.2,
    "every": 25,
    "max_range": 30.0,
    "beams": 360,
    "fov": math.pi,
    "orientations": 16,
    "mi_range": 15.0,
    "window": 60.0,
    "unknown": DEFAULT_MEAN_FREE_PATH,
}
