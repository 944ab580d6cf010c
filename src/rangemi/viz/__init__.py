"""Pictures: every function returns a matplotlib Figure (or draws into ``ax=``).

Figures are made on their own Agg canvas by :func:`new_figure` — no pyplot,
no global backend switch — so nothing here has import-time side effects or
needs a display; :func:`save_figure` writes one. No algorithm draws: the
modules here only draw what the API computed.

* :mod:`~rangemi.viz.maps` — maps and MI surfaces (re-exported here);
* :mod:`~rangemi.viz.volumes` — 3-D maps: slices at chosen heights and the
  max over height (:func:`plot_volume`, re-exported here);
* :mod:`~rangemi.viz.bench` — the speed and volume-element experiments;
* :mod:`~rangemi.viz.explore` — exploration runs and planner comparisons;
* :mod:`~rangemi.viz.logs` — a real robot's log replayed (the Killian Court figures).
"""

from .maps import (
    OCCUPIED_COLOUR,
    UNKNOWN_COLOUR,
    bounds_side_by_side,
    map_and_surface,
    new_figure,
    palette_png,
    plot_map,
    plot_surface,
    save_figure,
    surfaces_row,
)
from .volumes import plot_volume

__all__ = [
    "OCCUPIED_COLOUR",
    "UNKNOWN_COLOUR",
    "bounds_side_by_side",
    "map_and_surface",
    "new_figure",
    "palette_png",
    "plot_map",
    "plot_surface",
    "plot_volume",
    "save_figure",
    "surfaces_row",
]
