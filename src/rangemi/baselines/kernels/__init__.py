"""The numba kernels of the baselines (FSMI, CSQMI, Julian's, Monte Carlo).

* :mod:`~rangemi.baselines.kernels.fsmi`, :mod:`~rangemi.baselines.kernels.csqmi`,
  :mod:`~rangemi.baselines.kernels.julian` — per-beam terms and sums;
* :mod:`~rangemi.baselines.kernels.trace` — beams cast from cell centres;
* :mod:`~rangemi.baselines.kernels.cast` — every beam of every cell, tile by tile;
* :mod:`~rangemi.baselines.kernels.monte_carlo` — sampled maps and revealed entropy.
"""
