"""The occupancy-grid model of rangemi (SPEC §1).

A map is a 1-, 2- or 3-D grid of cells of side ``resolution`` metres. Each
cell holds a rate ``λ`` per metre (``λ >= 0``, ``inf`` for certainly occupied
cells): a segment of length ``s`` inside the cell is free with probability
``exp(-λ s)``. The *vacancy per metre* is ``v = exp(-λ)``, the per-cell
occupancy probability ``p = 1 - exp(-λ h)``.

Arrays are indexed ``[x]`` (1-D), ``[y, x]`` (2-D) and ``[z, y, x]`` (3-D),
row 0 at the map origin (ROS convention: the origin is the world position of
the outer corner of cell ``[0, ..., 0]``). World coordinates are given in
``(x, y[, z])`` order, in metres.

Unknown space gets a prior expressed as a **mean free path** ``ℓ`` in metres
(``λ = 1/ℓ``), not the arbitrary "p = 1/2 per cell" (which makes a beam travel
only ``h / ln 2`` into unknown space on average). ``unknown="half"`` gives the
p = 1/2 convention for comparison (thesis §5.5).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._validation import (
    as_float_array,
    check_dimensions,
    check_instance,
    check_int,
    check_resolution,
    check_unit_interval,
)
from .defaults import DEFAULT_MEAN_FREE_PATH

__all__ = ["DEFAULT_MEAN_FREE_PATH", "OccupancyGrid", "check_grid", "unknown_rate"]


def unknown_rate(unknown, resolution: float) -> float:
    """The rate λ (per metre) that the unknown prior ``unknown`` stands for.

    Parameters
    ----------
    unknown : float or "half"
        Mean free path in metres (``λ = 1/unknown``), ``float('inf')`` for
        "unknown space is free", or ``"half"`` for an occupancy probability of
        1/2 per cell (``λ = ln 2 / resolution``).
    resolution : float
        Cell side in metres.
    """
    if isinstance(unknown, str):
        if unknown == "half":
            return math.log(2.0) / resolution
        raise ValueError(f"unknown must be a mean free path in metres or 'half', got {unknown!r}")
    if isinstance(unknown, bool) or not isinstance(unknown, (numbers.Real, np.floating)):
        raise ValueError(f"unknown must be a mean free path in metres or 'half', got {unknown!r}")
    unknown = float(unknown)
    if math.isnan(unknown) or unknown <= 0.0:
        raise ValueError(f"unknown (a mean free path in metres) must be > 0, got {unknown!r}")
    return 0.0 if math.isinf(unknown) else 1.0 / unknown


def _as_origin(origin, ndim: int) -> tuple[np.ndarray, float]:
    """Origin as (corner position in world metres, yaw in radians)."""
    if origin is None:
        return np.zeros(ndim), 0.0
    values = as_float_array(origin, "origin").ravel()
    if ndim == 2 and values.size == 3:  # ROS [x, y, yaw]
        return values[:2].copy(), float(values[2])
    if ndim == 3 and values.size == 4:  # [x, y, z, yaw]
        return values[:3].copy(), float(values[3])
    if values.size != ndim:
        raise ValueError(
            f"origin must have {ndim} coordinates (x, y[, z]) for a {ndim}-D grid"
            + (" or ROS [x, y, yaw]" if ndim == 2 else "")
            + f", got {values.size}"
        )
    return values.copy(), 0.0


class OccupancyGrid:
    """An occupancy map: a rate λ per metre in every cell (SPEC §1).

    Build one with :meth:`from_vacancy`, :meth:`from_occupancy`,
    :meth:`from_rate`, :meth:`from_ros` or :func:`rangemi.load_map`; the constructor takes
    rates directly.

    Parameters
    ----------
    rate : array_like, shape ``[x]``, ``[y, x]`` or ``[z, y, x]``
        λ per metre, ``>= 0``; ``inf`` for certainly occupied cells.
    resolution : float
        Cell side in metres.
    origin : array_like, optional
        World position (metres, ``(x, y[, z])``) of the outer corner of cell
        ``[0, ..., 0]``; for 2-D maps the ROS form ``[x, y, yaw]`` is accepted.
    known : array_like of bool, optional
        Which cells are known (default: all).

    Notes
    -----
    The grid is immutable: methods that change it return a new grid.
    """

    __slots__ = ("_known", "_origin", "_rate", "_resolution", "_yaw")

    def __init__(self, rate, resolution, origin=None, known=None):
        rate = np.array(rate, dtype=np.float64, order="C", copy=True)
        check_dimensions(rate, "rate")
        if np.isnan(rate).any():
            raise ValueError("rate holds NaN; every cell needs a rate λ >= 0 (inf = occupied)")
        if (rate < 0).any():
            raise ValueError(f"rate must be >= 0 (per metre), got a minimum of {rate.min():g}")
        self._resolution = check_resolution(resolution)
        self._origin, self._yaw = _as_origin(origin, rate.ndim)
        if known is None:
            known = np.ones(rate.shape, dtype=bool)
        else:
            known = np.array(known, copy=True)
            if known.dtype != bool:
                raise ValueError(f"known must be a boolean mask, got dtype {known.dtype}")
            if known.shape != rate.shape:
                raise ValueError(f"known has shape {known.shape}, the map {rate.shape}")
        rate.flags.writeable = False
        known.flags.writeable = False
        self._rate = rate
        self._known = known

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_rate(cls, rate, resolution, origin=None, known=None) -> OccupancyGrid:
        """A grid from rates λ per metre (``inf`` = occupied). See the class doc."""
        return cls(rate, resolution, origin=origin, known=known)

    @classmethod
    def from_vacancy(cls, vacancy, resolution, origin=None) -> OccupancyGrid:
        """A grid from the vacancy per metre ``v = exp(-λ)`` of every cell.

        Parameters
        ----------
        vacancy : array_like, values in [0, 1]
            Probability that one metre of the cell is free; 0 = occupied.
            Indexed ``[x]``, ``[y, x]`` or ``[z, y, x]``, row 0 at the origin.
        resolution : float
            Cell side in metres.
        origin : array_like, optional
            See :class:`OccupancyGrid`.

        Raises
        ------
        ValueError
            NaN (use :meth:`from_occupancy` or :meth:`with_unknown` for
            unknown cells), values outside [0, 1], bad dimensions or resolution.
        """
        v = as_float_array(vacancy, "vacancy")
        check_dimensions(v, "vacancy")
        check_unit_interval(v, "vacancy")
        with np.errstate(divide="ignore"):
            rate = -np.log(v)
        rate[v == 0.0] = np.inf
        rate[v == 1.0] = 0.0
        return cls(rate, resolution, origin=origin)

    @classmethod
    def from_occupancy(
        cls, occupancy, resolution, unknown=DEFAULT_MEAN_FREE_PATH, origin=None, mask=None
    ) -> OccupancyGrid:
        """A grid from per-cell occupancy probabilities ``p`` (ROS meaning).

        Parameters
        ----------
        occupancy : array_like, values in [0, 1] or NaN
            Probability that the cell is occupied; NaN marks unknown cells.
        resolution : float
            Cell side in metres; ``λ = -ln(1 - p) / resolution``.
        unknown : float or "half", optional
            Prior for unknown cells as a mean free path in metres
            (default :data:`DEFAULT_MEAN_FREE_PATH`), or ``"half"``.
        origin : array_like, optional
            See :class:`OccupancyGrid`.
        mask : array_like of bool, optional
            True where a cell is unknown (in addition to NaN cells).
        """
        p = as_float_array(occupancy, "occupancy", allow_nan=True)
        check_dimensions(p, "occupancy")
        check_unit_interval(p, "occupancy")
        resolution = check_resolution(resolution)
        unknown_cells = np.isnan(p)
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != bool or mask.shape != p.shape:
                raise ValueError(
                    f"mask must be a boolean array of shape {p.shape}, got "
                    f"{mask.dtype} {mask.shape}"
                )
            unknown_cells |= mask
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = -np.log1p(-p) / resolution
        rate[p == 1.0] = np.inf
        rate[unknown_cells] = unknown_rate(unknown, resolution)
        return cls(rate, resolution, origin=origin, known=~unknown_cells)

    @classmethod
    def from_ros(
        cls, data, width, height, resolution, origin, unknown=DEFAULT_MEAN_FREE_PATH
    ) -> OccupancyGrid:
        """A grid from the fields of a ``nav_msgs/OccupancyGrid`` message.

        Parameters
        ----------
        data : array_like of int
            Row-major int8 data, ``width * height`` values: -1 unknown, 0..100
            occupancy in percent. Row 0 is at the origin.
        width, height : int
            Columns and rows.
        resolution : float
            Cell side in metres.
        origin : array_like
            ``[x, y]`` or ``[x, y, yaw]`` of the map's origin cell corner.
        unknown : float or "half", optional
            Prior for the cells marked -1.
        """
        width = check_int(width, "width", minimum=1)
        height = check_int(height, "height", minimum=1)
        values = np.asarray(data)
        if values.dtype.kind not in "iu":
            raise ValueError(f"data must be integers (int8 -1..100), got dtype {values.dtype}")
        values = values.astype(np.int64).ravel()
        if values.size != width * height:
            raise ValueError(
                f"data has {values.size} values but width*height = {width}*{height} = "
                f"{width * height}"
            )
        bad = (values < -1) | (values > 100)
        if bad.any():
            raise ValueError(f"data values must be -1 (unknown) or 0..100, found {values[bad][0]}")
        p = values.reshape(height, width).astype(np.float64) / 100.0
        p[values.reshape(height, width) == -1] = np.nan
        return cls.from_occupancy(p, resolution, unknown=unknown, origin=origin)

    # ------------------------------------------------------------------ properties
    @property
    def rate(self) -> np.ndarray:
        """λ per metre of every cell (read-only; ``inf`` = occupied)."""
        return self._rate

    @property
    def shape(self) -> tuple[int, ...]:
        """Cells along each axis, in array order (``[z,] [y,] x``)."""
        return self._rate.shape

    @property
    def ndim(self) -> int:
        """Number of dimensions, 1 to 3."""
        return self._rate.ndim

    @property
    def size(self) -> int:
        """Number of cells."""
        return self._rate.size

    @property
    def resolution(self) -> float:
        """Cell side in metres."""
        return self._resolution

    @property
    def origin(self) -> np.ndarray:
        """World position (metres, ``(x, y[, z])``) of the outer corner of cell 0."""
        return self._origin.copy()

    @property
    def yaw(self) -> float:
        """Rotation of the grid in the world frame (radians, ROS origin yaw)."""
        return self._yaw

    @property
    def known(self) -> np.ndarray:
        """Boolean mask of known cells (read-only)."""
        return self._known

    @property
    def vacancy(self) -> np.ndarray:
        """Vacancy per metre ``exp(-λ)`` of every cell, in [0, 1]."""
        return np.exp(-self._rate)

    @property
    def occupancy(self) -> np.ndarray:
        """Per-cell occupancy probability ``1 - exp(-λ h)``, in [0, 1]."""
        return -np.expm1(-self._rate * self._resolution)

    @property
    def extent(self) -> np.ndarray:
        """Size of the map in metres along ``(x, y[, z])``."""
        return np.array(self.shape[::-1], dtype=np.float64) * self._resolution

    # ------------------------------------------------------------------ information
    def cell_entropy(self) -> np.ndarray:
        """Binary entropy (nats) of every cell's occupancy ``1 - exp(-λ h)``."""
        x = self._rate * self._resolution
        p = -np.expm1(-x)  # occupied
        q = np.exp(-x)  # free
        with np.errstate(divide="ignore", invalid="ignore"):
            # -q ln q = q x ; -p ln p computed from log1p for p near 0 or 1.
            h = np.where(np.isfinite(x), q * x, 0.0) - np.where(p > 0, p * np.log(p), 0.0)
        return np.where(np.isfinite(h), h, 0.0)

    def entropy(self) -> float:
        """Map entropy ``H(M) = Σ H_b(p)`` in nats (SPEC §1)."""
        return float(self.cell_entropy().sum())

    # ------------------------------------------------------------------ coordinates
    def world_to_grid(self, points) -> np.ndarray:
        """Continuous grid coordinates ``(x, y[, z])`` in cells of world points.

        Cell ``[..., i]`` spans ``[i, i + 1)`` along its axis; coordinates are
        in world axis order (not array order), relative to the origin corner
        and rotated by the map's yaw. This is what the kernels take as ray
        starts.

        Parameters
        ----------
        points : array_like, shape ``(..., ndim)``
            World coordinates ``(x, y[, z])`` in metres.
        """
        pts = as_float_array(points, "points")
        if pts.shape[-1:] != (self.ndim,):
            raise ValueError(
                f"points must have {self.ndim} world coordinates (x, y[, z]) in their last "
                f"axis, got shape {pts.shape}"
            )
        rel = pts - self._origin
        if self._yaw != 0.0:
            c, s = math.cos(self._yaw), math.sin(self._yaw)
            x, y = rel[..., 0].copy(), rel[..., 1].copy()
            rel[..., 0] = c * x + s * y
            rel[..., 1] = -s * x + c * y
        return rel / self._resolution

    def world_to_cell(self, points, *, check: bool = True) -> np.ndarray:
        """Array indices ``[.., (z,) y, x]`` of the cells holding world points.

        Parameters
        ----------
        points : array_like, shape ``(..., ndim)``
            World coordinates ``(x, y[, z])`` in metres.
        check : bool
            Raise ``ValueError`` for points outside the map (default).

        Returns
        -------
        numpy.ndarray of int64, shape ``(..., ndim)``
            Indices in array order, usable as ``grid.rate[tuple(idx.T)]``.
        """
        cells = np.floor(self.world_to_grid(points)).astype(np.int64)[..., ::-1]
        if check:
            inside = np.all((cells >= 0) & (cells < np.array(self.shape)), axis=-1)
            if not np.all(inside):
                raise ValueError(
                    f"{int(np.size(inside) - np.count_nonzero(inside))} point(s) lie outside "
                    f"the map (extent {self.extent.tolist()} m from origin "
                    f"{self._origin.tolist()})"
                )
        return cells

    def cell_to_world(self, cells) -> np.ndarray:
        """World coordinates ``(x, y[, z])`` (metres) of cell centres.

        Parameters
        ----------
        cells : array_like, shape ``(..., ndim)``
            Indices in array order (``[(z,) y, x]``); fractional values are
            allowed (cell ``i`` spans ``[i, i+1)``, its centre is ``i + 0.5``).
        """
        idx = as_float_array(cells, "cells")
        if idx.shape[-1:] != (self.ndim,):
            raise ValueError(f"cells must have {self.ndim} indices in their last axis")
        local = (idx[..., ::-1] + 0.5) * self._resolution
        if self._yaw != 0.0:
            c, s = math.cos(self._yaw), math.sin(self._yaw)
            x, y = local[..., 0].copy(), local[..., 1].copy()
            local[..., 0] = c * x - s * y
            local[..., 1] = s * x + c * y
        return local + self._origin

    # ------------------------------------------------------------------ derived grids
    def with_rate(self, rate, known=None) -> OccupancyGrid:
        """A grid with the same geometry and new rates (and known mask)."""
        grid = OccupancyGrid(
            rate, self._resolution, self._origin, self._known if known is None else known
        )
        grid._yaw = self._yaw
        return grid

    def with_unknown(self, mask, unknown=DEFAULT_MEAN_FREE_PATH) -> OccupancyGrid:
        """Mark the cells of ``mask`` unknown and give them the prior ``unknown``.

        For maps whose unknown space is a grey level (the thesis author's
        maps), e.g. ``g.with_unknown(np.isclose(g.vacancy, 127 / 255), 2.0)``.
        """
        mask = np.asarray(mask)
        if mask.dtype != bool or mask.shape != self.shape:
            raise ValueError(f"mask must be a boolean array of shape {self.shape}")
        rate = self._rate.copy()
        rate[mask] = unknown_rate(unknown, self._resolution)
        return self.with_rate(rate, known=self._known & ~mask)

    # ------------------------------------------------------------------ dunder
    def __repr__(self) -> str:
        shape = " x ".join(str(s) for s in self.shape)
        known = self._known.mean() if self.size else 1.0
        return (
            f"OccupancyGrid({shape} cells, resolution={self._resolution:g} m, "
            f"origin={self._origin.tolist()}, known={known:.1%})"
        )

    def __eq__(self, other) -> bool:
        if not isinstance(other, OccupancyGrid):
            return NotImplemented
        return (
            self.shape == other.shape
            and self._resolution == other._resolution
            and np.array_equal(self._origin, other._origin)
            and self._yaw == other._yaw
            and np.array_equal(self._rate, other._rate)
            and np.array_equal(self._known, other._known)
        )

    __hash__ = None  # mutable-looking arrays inside: not hashable


def check_grid(grid) -> OccupancyGrid:
    """``grid`` itself if it is an :class:`OccupancyGrid`, else a ValueError saying how
    to build one (the map argument of every whole-map function)."""
    return check_instance(
        grid,
        OccupancyGrid,
        "grid",
        "build one with OccupancyGrid.from_occupancy / from_vacancy / from_rate, or "
        "rangemi.load_map(path)",
    )
