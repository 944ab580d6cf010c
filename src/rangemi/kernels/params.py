"""The ``params`` array that Algorithm 2's kernels read (built by
:func:`rangemi.mi.noise.noise_tables`), slot by slot.

``params[STEP]`` is the integration step ``dr`` and ``params[STEPS]`` the
whole number ``K = Δ/dr``; ``params[ENTROPY]``, ``params[VARIANCE]`` and
``params[VARIANCE_INFO]`` are the noise's ``E[I(N)]``, ``E[N²]`` and
``E[N² I(N)]``; ``params[INV_STEP]`` is ``1/dr``; ``params[MODE]`` selects the
quadrature: :data:`GRID` (the node grid, any noise) or :data:`EXACT_BOX`
(uniform noise integrated exactly, :mod:`.box`). All in the caller's length
unit (cells for the map sweeps).
"""

from __future__ import annotations

__all__ = [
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

STEP, STEPS, ENTROPY, VARIANCE, VARIANCE_INFO, INV_STEP, MODE = range(7)
#: Length of the ``params`` array.
PARAMS = 7

#: ``params[MODE]`` of the node-grid quadrature (any noise).
GRID = 0.0
#: ``params[MODE]`` of the exact quadrature for uniform noise (:mod:`.box`).
EXACT_BOX = 1.0
