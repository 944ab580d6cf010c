"""The baselines that Algorithm 1 is measured against (SPEC §7).

Per beam (cells along one beam, from the sensor outward): :func:`fsmi_beam`
(Zhang et al.), :func:`csqmi_beam` (Charrow et al.), :func:`julian_beam`
(Julian et al.'s numerical integral over the reading). Whole maps (every cell
casts its own beams from its centre, the O(l)-per-beam cost Algorithm 1
avoids): :func:`fsmi`, :func:`csqmi`, :func:`no_volume_element` (the per-beam
1-D sum of thesis Remark 3.1) and :func:`monte_carlo` (expected entropy
reduction of sampled maps). All in nats; lengths in metres; arrays indexed
``[y, x]`` / ``[z, y, x]``.
"""

from __future__ import annotations

from .csqmi import csqmi, csqmi_beam
from .fsmi import fsmi, fsmi_beam
from .julian import julian_beam
from .monte_carlo import monte_carlo
from .volume import no_volume_element

__all__ = [
    "csqmi",
    "csqmi_beam",
    "fsmi",
    "fsmi_beam",
    "julian_beam",
    "monte_carlo",
    "no_volume_element",
]
