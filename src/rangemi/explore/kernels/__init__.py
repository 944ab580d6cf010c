"""The numba kernels of the exploration simulator (arrays and scalars only).

* :mod:`~rangemi.explore.kernels.scans` — simulated lidar beams and the
  log-odds marks of a scan;
* :mod:`~rangemi.explore.kernels.paths` — grid Dijkstra (8-connected);
* :mod:`~rangemi.explore.kernels.planners` — per-cell reductions of the planners.
"""
