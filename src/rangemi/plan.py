"""Repeated MI surfaces of maps of one shape, with the work arrays kept between them.

An exploration loop recomputes the MI surface after every scan, on a map
whose shape never changes. :class:`SurfacePlan` fixes what depends only on
the shape and the sensor — the beam directions, their weights, the
field-of-view windows — and keeps the large work arrays (the map in the
sweeps' four memory layouts, the accumulators) from one map to the next,
so that each surface costs the sweeps alone: no fresh allocation of tens of
megabytes, no page faults, no memory handed back to the system and faulted
in again (on machines where that is slow, a visible share of a surface).
"""

from __future__ import annotations

import numbers

import numpy as np

from ._validation import check_positive
from .information import (
    DEFAULT_NOISE_RATE,
    _check_beams,
    _check_grid,
    _directions_and_windows,
    _sweep_all,
    _Sweeper,
)

__all__ = ["SurfacePlan"]


class SurfacePlan:
    """MI surfaces (Algorithm 1 or 2) of many maps of one shape, reusing memory.

    ``plan(grid)`` returns exactly what
    ``rangemi.mutual_information(grid, beams, fov=..., ...)`` returns for the
    same arguments; the plan only keeps the directions and the work arrays
    between calls. Results are fresh arrays owned by the caller.

    Parameters
    ----------
    shape : tuple of int
        Shape of the maps, ``(rows, cols)`` or ``(layers, rows, cols)``
        (indexed ``[y, x]`` / ``[z, y, x]``).
    beams : int, optional
        Beam directions of a full scan (default 200).
    fov, orientations, noise_rate, noise, step, volume_element
        As in :func:`rangemi.mutual_information`.

    Examples
    --------
    >>> import numpy as np, rangemi
    >>> plan = rangemi.SurfacePlan((40, 50), beams=64)
    >>> rng = np.random.default_rng(0)
    >>> for _ in range(3):  # e.g. one surface per exploration step
    ...     grid = rangemi.OccupancyGrid.from_occupancy(rng.random((40, 50)), 0.1)
    ...     mi = plan(grid)
    >>> mi.shape
    (40, 50)
    """

    def __init__(
        self,
        shape,
        beams=None,
        *,
        fov=None,
        orientations=None,
        noise_rate=DEFAULT_NOISE_RATE,
        noise=None,
        step=None,
        volume_element=True,
    ):
        shape = tuple(shape) if np.ndim(shape) == 1 else None
        if (
            shape is None
            or len(shape) not in (2, 3)
            or not all(isinstance(n, numbers.Integral) and n >= 1 for n in shape)
        ):
            raise ValueError(
                "shape must be (rows, cols) or (layers, rows, cols) of positive integers; "
                "1-D maps need no plan (call mutual_information)"
            )
        if not isinstance(volume_element, bool):
            raise ValueError(f"volume_element must be True or False, got {volume_element!r}")
        self.shape = tuple(int(n) for n in shape)
        self.beams = _check_beams(beams, len(shape))
        self.noise_rate = check_positive(noise_rate, "noise_rate")
        self.noise = noise
        self.step = step
        self.volume_element = volume_element
        self._single = fov is not None and orientations is None
        self._dirs, self._weights, self._windows = _directions_and_windows(
            len(shape), self.beams, fov, orientations
        )
        self._buffers = {}

    def __call__(self, grid, progress=None) -> np.ndarray:
        """The MI surface of ``grid`` (nats·m^(n-1)), like :func:`rangemi.mutual_information`.

        Parameters
        ----------
        grid : OccupancyGrid
            A map of the plan's shape (any resolution).
        progress : callable, optional
            Called as ``progress(done, total)`` while the directions are swept.
        """
        grid = _check_grid(grid)
        if grid.shape != self.shape:
            raise ValueError(
                f"this plan is for maps of shape {self.shape}, got {grid.shape}; "
                "make a SurfacePlan for that shape"
            )
        sweeper = _Sweeper(
            grid,
            self.noise_rate,
            self.volume_element,
            noise=self.noise,
            step=self.step,
            buffers=self._buffers,
        )
        result = _sweep_all(sweeper, self._dirs, self._weights, self._windows, progress)[0]
        return result[0] if self._single else result

    def __repr__(self) -> str:
        return f"SurfacePlan(shape={self.shape}, beams={self.beams})"
