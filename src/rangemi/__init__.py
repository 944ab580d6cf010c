"""rangemi: mutual information between occupancy maps and range scans.

Computes, at every cell of an occupancy grid, how much a range sensor
(lidar, sonar, depth camera) would learn about the map from there — the
mutual information I(M; Z_x) of Henderson's 2019 thesis — and uses it to
explore. Units are metres and nats; arrays are indexed ``[y, x]`` /
``[z, y, x]`` with row 0 at the map origin (ROS convention).

The public names below are imported lazily, on first use, so that
``import rangemi`` and ``rangemi --help`` stay fast.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS = {
    "OccupancyGrid": "grid",
    "DEFAULT_MEAN_FREE_PATH": "defaults",
    "DEFAULT_BEAMS": "defaults",
    "DEFAULT_NOISE_RATE": "defaults",
    "load_map": "io",
    "save_map": "io",
    "beam_directions": "geometry",
    "mutual_information": "mi.information",
    "beam_mutual_information": "mi.information",
    "SurfacePlan": "mi.plan",
    "best_view": "mi.views",
    "orientation_yaws": "mi.views",
    "view_yaws": "mi.views",
    "points_to_grid": "io",
    "conditional_mutual_information": "mi.conditional",
    "ConditionalBounds": "mi.conditional",
    "unmeasured_probability": "mi.conditional",
    "GaussianNoise": "mi.noise",
    "UniformNoise": "mi.noise",
    "NoiseModel": "mi.noise",
}

__all__ = sorted([*_EXPORTS, "__version__"])


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'rangemi' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
