"""Every numba kernel of the MI engine; kernels take only arrays and scalars.

Kernels work in **cell units** (a cell side is 1: rates are λ·h, widths in
cells) and trust their inputs: the API modules (:mod:`rangemi.mi`) validate
once and convert from metres. Compilation options live in
:mod:`rangemi._numba`; each parallel kernel has a serial pure-Python twin in
``tests/reference``.

* :mod:`~rangemi.kernels.recursion` — Algorithm 1's per-cell recursion;
* :mod:`~rangemi.kernels.lines`, :mod:`~rangemi.kernels.layouts`,
  :mod:`~rangemi.kernels.sweep` — the parallel-line sweeps (2-D);
* :mod:`~rangemi.kernels.lines3d`, :mod:`~rangemi.kernels.sweep3`,
  :mod:`~rangemi.kernels.prefetch` — the 3-D sweeps on line families
  (:mod:`~rangemi.kernels.lattice`: the former lattice sweep, kept for the
  benchmark, and Algorithm 2 on it);
* :mod:`~rangemi.kernels.distorted`, :mod:`~rangemi.kernels.box`,
  :mod:`~rangemi.kernels.distorted_sweep` — Algorithm 2
  (:mod:`~rangemi.kernels.distorted_range`, :mod:`~rangemi.kernels.box_cut`:
  with a maximum range);
* :mod:`~rangemi.kernels.coverage` — what given scans measure (conditional MI);
* :mod:`~rangemi.kernels.raycast` — exact grid traversal (baselines, simulator);
* :mod:`~rangemi.kernels.fastlog` — a branch-free logarithm.
"""
