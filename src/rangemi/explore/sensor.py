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

from .._validation import check_int, check_nonnegative, check_positive
from ..defaults import EXPLORE
from ..geometry.directions import circle_directions
from ..mi.noise import NoiseModel, as_noise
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
        Measured distance in metres; the maximum range where nothing was hit
        (a noisy hit near the maximum may read a little beyond it).
    hits : ndarray of bool, shape (B,)
        True where the beam ended on an obstacle (or the edge of the world).
    """

    pose: tuple[float, float, float]
    directions: np.ndarray
    ranges: np.ndarray
    hits: np.ndarray

    @classmethod
    def from_ranges(cls, pose, angles, ranges, max_range, min_range=0.0) -> Scan:
        """A scan from measured ranges (a real lidar's), read by ROS's rules (REP 117).

        Parameters
        ----------
        pose : (float, float, float)
            ``(x, y, yaw)`` of the sensor in the map's frame, metres and radians.
        angles : array_like, shape (B,)
            Angle of each beam relative to the sensor's yaw, radians
            (``angle_min + i * angle_increment`` of a ``sensor_msgs/LaserScan``).
        ranges : array_like, shape (B,)
            Measured ranges in metres.
        max_range : float
            Readings at or beyond it (and ``+inf``) are "no return": the beam
            was free up to ``max_range`` and hit nothing. Pass the smaller of
            the sensor's ``range_max`` and the range you trust.
        min_range : float
            Readings below it, ``NaN`` and ``-inf`` are invalid and dropped.

        Returns
        -------
        Scan
            The valid beams only (possibly none).
        """
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"pose must be finite (x, y, yaw), got {pose!r}")
        max_range = check_positive(max_range, "max_range")
        min_range = check_nonnegative(min_range, "min_range")
        if min_range >= max_range:
            raise ValueError(
                f"min_range ({min_range:g} m) must be below max_range ({max_range:g} m): "
                "every reading would be dropped"
            )
        angles = np.asarray(angles, dtype=np.float64).ravel()
        if not np.isfinite(angles).all():
            raise ValueError("angles must be finite (radians); a NaN or infinite angle has no beam")
        r = np.asarray(ranges, dtype=np.float64).ravel()
        if angles.shape != r.shape:
            raise ValueError(f"{angles.size} angles for {r.size} ranges; give one per beam")
        with np.errstate(invalid="ignore"):
            valid = (r >= min_range) & ~np.isnan(r)
            hits = valid & (r < max_range)
        a = yaw + angles[valid]
        dirs = np.ascontiguousarray(np.stack([np.cos(a), np.sin(a)], axis=1))
        return cls((x, y, yaw), dirs, np.where(hits, r, max_range)[valid], hits[valid])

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
        Maximum range in metres; beams that hit nothing within it report it.
    noise : NoiseModel, optional
        Range noise added to the ranges of beams that hit within
        ``max_range`` (``None``: exact ranges; see :meth:`scan`). Also
        accepted, as everywhere a setting names the noise
        (:func:`rangemi.mi.noise.as_noise`): a spec such as ``"gaussian:0.05"``
        or a Gaussian σ in metres (0: exact).
    """

    beams: int = EXPLORE["beams"]
    fov: float = _TWO_PI
    max_range: float = EXPLORE["max_range"]
    noise: NoiseModel | None = None

    def __post_init__(self):
        check_int(self.beams, "beams", minimum=1)
        fov = check_positive(self.fov, "fov")
        if fov > _TWO_PI * (1 + 1e-12):
            raise ValueError(f"fov must be at most 2π radians (a full circle), got {fov!r}")
        check_positive(self.max_range, "max_range")
        object.__setattr__(self, "noise", as_noise(self.noise))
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
            Source of the range noise; required for a noisy sensor.

        Returns
        -------
        Scan
            A beam whose true range ``R`` is below ``max_range`` hits and
            reports ``max(R + N, 0)``, also where the noise carries it past
            ``max_range``; a beam with nothing within ``max_range`` reports no
            return (``hits`` False, range ``max_range``). That is the reading
            the MI's range model of Algorithm 2 scores
            (``rangemi.mutual_information(..., noise=..., max_range=...)``:
            ``R + N`` for ``R < r_max``, a distinct no-return symbol
            otherwise). (The exploration loop's planners use Algorithm 1's MI
            with the same range.) A real lidar driver censors the
            noisy value instead (:meth:`Scan.from_ranges` drops readings at or
            beyond the range); the two differ only for ``R`` within the noise's
            half-width of ``max_range``.
        """
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"pose must be finite (x, y, yaw), got {pose!r}")
        if self.noise is not None and rng is None:
            raise ValueError("a noisy sensor needs rng=numpy.random.default_rng(seed)")
        h = world.resolution
        dirs = self._directions(yaw)
        ranges = np.empty(self.beams)
        hits = np.empty(self.beams, dtype=bool)
        x0, y0 = (x - world.origin[0]) / h, (y - world.origin[1]) / h
        cast_beams(world.occupied, x0, y0, dirs, self.max_range / h, ranges, hits)
        ranges *= h
        ranges[~hits] = self.max_range
        if self.noise is not None:
            noisy = ranges[hits] + self.noise.sample(rng, int(hits.sum()))
            ranges[hits] = np.maximum(noisy, 0.0)
        return Scan((x, y, yaw), dirs, ranges, hits)
