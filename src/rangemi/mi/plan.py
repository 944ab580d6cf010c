"""Repeated MI surfaces of maps of one shape, with the work arrays kept between them.

An exploration loop recomputes the MI surface after every scan, on a map
whose shape never changes. :class:`SurfacePlan` fixes what depends only on
the shape and the sensor — the beam directions, their weights, the
field-of-view windows, the noise kernel tables — and keeps the large work
arrays (the map in the sweeps' four memory layouts, the accumulators) from
one map to the next, so that each surface costs the sweeps alone: no fresh
allocation of tens of megabytes, no page faults, no memory handed back to
the system and faulted in again (on machines where that is slow, a visible
share of a surface).
"""

from __future__ import annotations

import numbers

import numpy as np

from ..defaults import DEFAULT_NOISE_RATE
from ..grid import check_grid
from ..progress import as_progress
from .engine import ScanSetup, surface

__all__ = ["SurfacePlan"]


class SurfacePlan:
    """MI surfaces (Algorithm 1 or 2) of many maps of one shape, reusing memory.

    ``plan(grid)`` returns exactly what
    ``rangemi.mutual_information(grid, beams, fov=..., ...)`` returns for the
    same arguments; the plan only keeps the directions, the noise tables and
    the work arrays between calls. Results are fresh arrays owned by the
    caller.

    Parameters
    ----------
    shape : tuple of int
        Shape of the maps, ``(rows, cols)`` or ``(layers, rows, cols)``
        (indexed ``[y, x]`` / ``[z, y, x]``).
    beams : int, optional
        Beam directions of a full scan (default 200).
    fov, orientations, noise_rate, noise, step, volume_element, max_range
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
        max_range=None,
    ):
        shape = tuple(shape) if np.ndim(shape) == 1 else None
        if (
            shape is None
            or len(shape) not in (2, 3)
            or not all(
                isinstance(n, (numbers.Integral, np.integer)) and not isinstance(n, bool) and n >= 1
                for n in shape
            )
        ):
            raise ValueError(
                "shape must be (rows, cols) or (layers, rows, cols) of positive integers; "
                "1-D maps need no plan (call mutual_information)"
            )
        self.shape = tuple(int(n) for n in shape)
        self._setup = ScanSetup(
            len(shape),
            beams,
            fov=fov,
            orientations=orientations,
            noise_rate=noise_rate,
            noise=noise,
            step=step,
            volume_element=volume_element,
            max_range=max_range,
        )
        self._buffers = {}

    @property
    def max_range(self) -> float | None:
        """The sensor's range in metres (``None``: unlimited)."""
        return self._setup.max_range

    @property
    def beams(self) -> int:
        """Beam directions of a full scan."""
        return self._setup.beams

    def __call__(self, grid, progress=None) -> np.ndarray:
        """The MI surface of ``grid`` (nats·m^(n-1)), like :func:`rangemi.mutual_information`.

        Parameters
        ----------
        grid : OccupancyGrid
            A map of the plan's shape (any resolution).
        progress : callable, optional
            ``progress(done, total, label)`` while the directions are swept
            (:mod:`rangemi.progress`).
        """
        grid = check_grid(grid)
        if grid.shape != self.shape:
            raise ValueError(
                f"this plan is for maps of shape {self.shape}, got {grid.shape}; "
                "make a SurfacePlan for that shape"
            )
        return surface(grid, self._setup, as_progress(progress), self._buffers)

    def __repr__(self) -> str:
        return f"SurfacePlan(shape={self.shape}, beams={self.beams})"
