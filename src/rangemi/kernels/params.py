"""The ``params`` array that Algorithm 2's kernels read (built by
:func:`rangemi.mi.noise.noise_tables`), slot by slot.

``params[STEP]`` is the integration step ``dr`` and ``params[STEPS]`` the
whole number ``K = Δ/dr``; ``params[ENTROPY]``, ``params[VARIANCE]`` and
``params[VARIANCE_INFO]`` are the noise's ``E[I(N)]``, ``E[N²]`` and
``E[N² I(N)]``; ``params[INV_STEP]`` is ``1/dr``; ``params[MODE]`` selects the
quadrature: :data:`GRID` (the node grid, any noise) or :data:`EXACT_BOX`
(uniform noise integrated exactly, :mod:`.box`); ``params[CUT_STRIDE]`` is the
number of node steps (a power of two) between the nodes on which the range
kernel sums the window at a cut (:mod:`.distorted_range`): 1, or more for noise
whose density is smooth enough for a coarser node sum to be exact to rounding
(:attr:`rangemi.mi.noise.NoiseModel.smooth_step`). All in the caller's length
unit (cells for the map sweeps).
"""

from __future__ import annotations

__all__ = [
    "CUT_STRIDE",
    "ENTROPY",
    "EXACT_BOX",
    "GRID",
    "INV_STEP",
    "MODE",
    "PARAMS",
    "STEP",
    "STEPS",
    "VARIANCE",
    "VARIANCE_INFO",
]

STEP, STEPS, ENTROPY, VARIANCE, VARIANCE_INFO, INV_STEP, MODE, CUT_STRIDE = range(8)
#: Length of the ``params`` array.
PARAMS = 8

#: ``params[MODE]`` of the node-grid quadrature (any noise).
GRID = 0.0
#: ``params[MODE]`` of the exact quadrature for uniform noise (:mod:`.box`).
EXACT_BOX = 1.0
