"""Every default value of rangemi, in one place (plain Python: no numpy import).

The API, the command line, :class:`rangemi.explore.ExplorationConfig` and
the demo all read their defaults from here, so that a default is changed
once and the help texts, docstrings and results agree. Units are metres,
radians and nats unless a name says otherwise.
"""

from __future__ import annotations

import math

__all__ = [
    "DEFAULT_BEAMS",
    "DEFAULT_MEAN_FREE_PATH",
    "DEFAULT_NOISE_RATE",
    "DEFAULT_STEPS_PER_HALF_WIDTH",
    "DEMO_BEAMS",
    "EXPLORE",
    "GAUSSIAN_STEPS_PER_SIGMA",
    "GAUSSIAN_TRUNCATE",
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

#: Beams of the demo's scan (``rangemi demo``).
DEMO_BEAMS = 200

#: Defaults of an exploration run (:class:`rangemi.explore.ExplorationConfig`
#: and ``rangemi explore`` / ``rangemi compare``). Angles in radians.
EXPLORE = {
    "planner": "rate",
    "eta": 0.5,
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
