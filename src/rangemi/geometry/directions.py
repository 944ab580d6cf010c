"""Beam directions and their angular weights dθ.

2-D: ``beams`` angles evenly spaced over the full circle, ``θ_j = 2π j / B``,
each with weight ``dθ = 2π / B`` radians. When ``B`` is a multiple of 4 the
cosines and sines are built from one quadrant so that the direction set is
*exactly* symmetric under 90° rotations and mirror images (the surfaces then
rotate and mirror with the map to rounding precision).

3-D: ``beams`` directions spread evenly over the sphere by a Fibonacci
lattice, each carrying the same solid angle ``4π / B`` steradians.

Directions are returned in world axis order ``(x, y[, z])``.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_int
from ..defaults import MAX_BEAMS


def check_beam_count(beams) -> int:
    """A number of beam directions: a whole number from 1 to :data:`MAX_BEAMS`."""
    beams = check_int(beams, "beams", minimum=1)
    if beams > MAX_BEAMS:
        raise ValueError(
            f"beams = {beams}: at most {MAX_BEAMS} (the directions alone would take "
            f"{beams * 24 / 2**30:.3g} GiB); a scan needs a few hundred to a few thousand"
        )
    return beams


__all__ = ["beam_directions", "circle_directions", "sphere_directions"]


def circle_directions(beams: int) -> np.ndarray:
    """Unit vectors ``(cos θ_j, sin θ_j)`` for ``θ_j = 2π j / beams``; shape ``(beams, 2)``."""
    j = np.arange(beams)
    if beams % 4 == 0:
        q = beams // 4
        c = np.cos(2.0 * math.pi * np.arange(q + 1) / beams)  # cos over one quadrant
        c[q] = 0.0
        first = np.stack([c[:q], c[q - np.arange(q)]], axis=1)  # (cos, sin) exactly
        out = np.empty((beams, 2))
        for m in range(4):
            out[m * q : (m + 1) * q] = first
            first = np.stack([-first[:, 1], first[:, 0]], axis=1)  # rotate by +90°
        return out
    theta = 2.0 * math.pi * j / beams
    return np.stack([np.cos(theta), np.sin(theta)], axis=1)


def sphere_directions(beams: int) -> np.ndarray:
    """A Fibonacci lattice of ``beams`` unit vectors ``(x, y, z)`` on the sphere."""
    i = np.arange(beams) + 0.5
    z = 1.0 - 2.0 * i / beams
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    golden = math.pi * (3.0 - math.sqrt(5.0))
    phi = golden * np.arange(beams)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def beam_directions(ndim: int, beams: int) -> tuple[np.ndarray, np.ndarray]:
    """Directions of a full scan and the angular weight of each.

    Parameters
    ----------
    ndim : {1, 2, 3}
        Dimension of the map.
    beams : int
        Number of directions. In 1-D a full scan has exactly 2 (±x).

    Returns
    -------
    directions : ndarray, shape ``(beams, ndim)``
        Unit vectors in world axis order ``(x, y[, z])``.
    weights : ndarray, shape ``(beams,)``
        ``dθ`` of each direction: 1 in 1-D, radians in 2-D (``2π/B``),
        steradians in 3-D (``4π/B``).
    """
    beams = check_beam_count(beams)
    if ndim == 1:
        if beams != 2:
            raise ValueError("a 1-D scan has exactly 2 beams (towards -x and +x); pass beams=2")
        return np.array([[1.0], [-1.0]]), np.ones(2)
    if ndim == 2:
        return circle_directions(beams), np.full(beams, 2.0 * math.pi / beams)
    if ndim == 3:
        return sphere_directions(beams), np.full(beams, 4.0 * math.pi / beams)
    raise ValueError(f"ndim must be 1, 2 or 3, got {ndim!r}")
