"""A simulated 2-D range sensor (lidar) with exact grid ray casting.

Poses are ``(x, y, yaw)``: world metres and radians, yaw counter-clockwise
from the world x axis. A sensor has ``beams`` beams spread over its field of
view: the full circle at angles ``yaw + 2π j / B`` (the directions of
:func:`rangemi.geometry.beam_directions`), a sector of ``fov`` radians
centred on the yaw at ``yaw - fov/2 + fov (j + 1/2) / B``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_positive
from ..geometry.directions import circle_directions
from .kernels.scans import cast_beams
from .world import World

__all__ = ["RangeSensor", "Scan"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Scan:
    """One scan: where it was taken and what each beam measured.

    Attributes
    ----------
    pose : (float, float, float)
        ``(x, y, yaw)`` of the sensor, metres and radians.
    directions : ndarray, shape (B, 2)
        Unit vector ``(dx, dy)`` of every beam (the mapper retraces exactly these).
    ranges : ndarray, shape (B,)
        Measured distance in metres; the maximum range where nothing was hit.
    hits : ndarray of bool, shape (B,)
        True where the beam ended on an obstacle (or the edge of the world).
    """

    pose: tuple[float, float, float]
    directions: np.ndarray
    ranges: np.ndarray
    hits: np.ndarray

    @property
    def angles(self) -> np.ndarray:
        """World angle of every beam, radians in (-π, π]."""
        return np.arctan2(self.directions[:, 1], self.directions[:, 0])

    @property
    def endpoints(self) -> np.ndarray:
        """World positions ``(x, y)`` where the beams end, shape (B, 2)."""
        return np.asarray(self.pose[:2]) + self.ranges[:, None] * self.directions


@dataclass(frozen=True)
class RangeSensor:
    """A planar range sensor.

    Parameters
    ----------
    beams : int
        Number of beams, ``>= 1``.
    fov : float
        Field of view in radians, in ``(0, 2π]``.
    max_range : float
        Maximum range in metres; beams that hit nothing report it.
    noise : float
        Standard deviation (metres) of Gaussian noise added to the ranges of
        beams that hit; 0 for exact ranges.
    """

    beams: int = 100
    fov: float = _TWO_PI
    max_range: float = 8.0
    noise: float = 0.0

    def __post_init__(self):
        if isinstance(self.beams, bool) or not isinstance(self.beams, (int, np.integer)):
            raise ValueError(f"beams must be a positive integer, got {self.beams!r}")
        if self.beams < 1:
            raise ValueError(f"beams must be >= 1, got {self.beams}")
        fov = check_positive(self.fov, "fov")
        if fov > _TWO_PI * (1 + 1e-12):
            raise ValueError(f"fov must be at most 2π radians (a full circle), got {fov!r}")
        check_positive(self.max_range, "max_range")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"noise must be a standard deviation >= 0 in metres, got {self.noise}")
        object.__setattr__(self, "fov", min(fov, _TWO_PI))

    @property
    def full_circle(self) -> bool:
        """Whether the sensor sees all around."""
        return self.fov >= _TWO_PI * (1 - 1e-12)

    def angles(self, yaw: float) -> np.ndarray:
        """World angles (radians) of the beams for a sensor pointing at ``yaw``."""
        if self.full_circle:
            return yaw + _TWO_PI * np.arange(self.beams) / self.beams
        return yaw - 0.5 * self.fov + self.fov * (np.arange(self.beams) + 0.5) / self.beams

    def _directions(self, yaw: float) -> np.ndarray:
        if self.full_circle and yaw == 0.0:
            return circle_directions(self.beams)  # exactly symmetric set
        a = self.angles(yaw)
        return np.ascontiguousarray(np.stack([np.cos(a), np.sin(a)], axis=1))

    def scan(self, world: World, pose, rng: np.random.Generator | None = None) -> Scan:
        """Measure ``world`` from ``pose = (x, y, yaw)``.

        Parameters
        ----------
        world : World
            Ground truth; outside the world counts as occupied.
        pose : (float, float, float)
            Sensor position in metres and yaw in radians.
        rng : numpy.random.Generator, optional
            Source of the range noise; required when ``noise > 0``.

        Returns
        -------
        Scan
            Noisy ranges are kept within ``[0, max_range]``: a reading beyond
            the maximum becomes "nothing hit".
        """
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"pose must be finite (x, y, yaw), got {pose!r}")
        if self.noise > 0 and rng is None:
            raise ValueError("a noisy sensor needs rng=numpy.random.default_rng(seed)")
        h = world.resolution
        dirs = self._directions(yaw)
        ranges = np.empty(self.beams)
        hits = np.empty(self.beams, dtype=bool)
        x0, y0 = (x - world.origin[0]) / h, (y - world.origin[1]) / h
        cast_beams(world.occupied, x0, y0, dirs, self.max_range / h, ranges, hits)
        ranges *= h
        ranges[~hits] = self.max_range
        if self.noise > 0:
            noisy = ranges[hits] + self.noise * rng.standard_normal(int(hits.sum()))
            noisy = np.maximum(noisy, 0.0)
            beyond = noisy >= self.max_range
            ranges[hits] = np.where(beyond, self.max_range, noisy)
            hit_idx = np.flatnonzero(hits)
            hits[hit_idx[beyond]] = False
        return Scan((x, y, yaw), dirs, ranges, hits)
