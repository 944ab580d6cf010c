r"""Bounds on the conditional MI of a scan given scans already planned (SPEC §6).

The thesis text we have stops before its §4.4, so this derivation is ours.

Setting
-------
Scans ``Z_1 .. Z_k`` are planned at positions ``x_1 .. x_k``. We want, at every
cell ``x``, ``I(M; Z_x | Z_1 .. Z_k)``: what a scan at ``x`` still reveals.

Assumptions
-----------
1. *Independent cells* (the occupancy-grid assumption) and independent beams
   (Theorem 3.1), as in Algorithm 1.
2. *Measured means known.* Once a beam of an earlier scan has entered a piece
   of space, that piece's state is known: it was free (the beam went on) or
   it stopped the beam. A later beam that stops in, or passes through, known
   space carries no information beyond its own range noise.
3. *Coverage is spread evenly over a cell.* A beam of angular width ``dθ``
   that reaches a cell at distance ``r`` and crosses it over a length ``w``
   sweeps an area ``r dθ w`` (2-D); the share of the cell measured by scan
   ``j`` is ``m_j(c) = min(1, Σ_beams T_b(c) r dθ w / h²)``, with
   ``T_b(c) = Π_{cells before c} e^{-λ w}`` the probability the beam gets
   there. ``q_j(c) = 1 − m_j(c)`` is the probability that a point of ``c``
   is still unmeasured after scan ``j`` (computed by
   :func:`rangemi.kernels.coverage.coverage2d`, ``O(|Θ| l)`` per scan).

The weighted recursion
----------------------
Algorithm 1's state update for a cell is the transport of the state behind it
(factor ``e^{-λw}`` and the shift by ``w``) plus the cell's own
*information-bearing* terms: the self-information of a beam stopping inside
the cell, ``λ^{-k}(γ_{k+1} − γ_k(1 + ln(λ/Λ)))``, and the surprise ``λw`` of a
beam passing through it, ``e^{-λw} λw E[Z^k]``. Where the cell is known both
vanish (assumption 2); the transport stays. Weighting each cell's
information terms by a factor ``ω(c) ∈ [0, 1]``
(:func:`rangemi.kernels.recursion.step2_pair`) replaces, in the MI of a
beam from ``x``, the probability ``P(A)`` that the beam reaches ``c`` by
``P(A) ω(c)``, where the exact conditional needs ``P(A ∧ B)``, ``B`` = "``c``
is unmeasured by every given scan". Every information term is ``>= 0``, so
the MI is increasing in every ``ω(c)``.

Upper bound
-----------
``A`` (a free path from ``x`` to ``c``) and "scan ``j`` measured ``c``" (a free
path from ``x_j`` to ``c``) are both decreasing events of the independent
cell occupancies, hence positively correlated (Harris–FKG inequality):
``P(A ∧ B_j) <= P(A) P(B_j) = P(A) q_j(c)``, and ``B ⊂ B_j`` for every ``j``.
So ``ω = q_hi = min_j q_j`` gives an **upper bound**.

Lower bound
-----------
In the worst case the given scans measured ``c`` exactly when the candidate
beam reaches it (their paths coincide, as for a candidate next to a given
scan). Only the cells that no given scan can see at all — every one of its
beams stopped by a certain wall (``λ = ∞``) or outside its field of view
before reaching them — are then guaranteed to be unmeasured. So
``ω = q_lo = 1`` on those cells and ``0`` elsewhere gives a **lower bound**;
with several scans, a cell counts when none of them sees it (the union).

With no given scan ``q_lo = q_hi = 1`` and both bounds equal the
unconditional MI. Both surfaces come from one pass over the lines carrying two
recursion states (``bound="lower"``/``"upper"`` carries one); the cost stays
``O(n² |Θ| |M|)`` plus ``O(|Θ| l)`` per given scan. On small maps the
Monte Carlo conditional gain (what a scan adds after sampling maps and
revealing what the given scans see) lies between the two (tests).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from .._validation import as_float_array, check_angle, check_choice, check_max_range
from ..defaults import DEFAULT_NOISE_RATE
from ..geometry import beam_directions
from ..grid import check_grid
from ..kernels.coverage import coverage_scans, unmeasured_weights
from ..progress import as_progress
from .engine import ScanSetup, Sweeper, check_beams, sweep_all

__all__ = [
    "BOUNDS",
    "ConditionalBounds",
    "conditional_mutual_information",
    "unmeasured_probability",
]

#: The ``bound=`` choices and the rows of ``q`` (0: lower, 1: upper) each computes.
BOUNDS = {"both": (0, 1), "lower": (0,), "upper": (1,)}


class ConditionalBounds(NamedTuple):
    """Bounds on ``I(M; Z_x | given scans)`` at every cell.

    Attributes
    ----------
    lower, upper : ndarray or None
        Lower and upper bounds, shaped like :func:`rangemi.mutual_information`'s
        result for the same arguments (nats·m in 2-D); ``None`` for the bound
        not asked for (``bound=``).
    q : ndarray, shape ``(2, *grid.shape)``
        The weights of the two bounds: ``q[0]`` is 1 where no given scan can
        see the cell and 0 elsewhere (``lower``), ``q[1]`` the probability
        that the cell is still unmeasured, ``min_j q_j`` (``upper``).
    """

    lower: np.ndarray
    upper: np.ndarray
    q: np.ndarray


def _check_map(grid):
    grid = check_grid(grid)
    if grid.ndim != 2:
        raise ValueError("conditional bounds are implemented for 2-D maps only")
    return grid


def _given_scans(grid, given, given_yaws):
    if given is None:
        raise ValueError(
            "given is None; pass the world positions (metres) of the scans already planned, "
            "e.g. [(1.0, 2.0)], or [] for none"
        )
    pts = as_float_array(given, "given") if np.size(given) else np.zeros((0, grid.ndim))
    if pts.ndim == 1 and pts.size == grid.ndim:
        pts = pts[None]
    if pts.ndim != 2 or pts.shape[1] != grid.ndim:
        raise ValueError(
            f"given must be a list of {grid.ndim}-D world positions (metres), got shape "
            f"{np.shape(given)}"
        )
    if pts.shape[0]:
        cells = grid.world_to_cell(pts)  # raises for positions outside the map
        inside = np.isinf(grid.rate[tuple(cells.T)])
        if inside.any():
            j = int(np.flatnonzero(inside)[0])
            raise ValueError(
                f"given scan {j} at ({pts[j, 0]:g}, {pts[j, 1]:g}) m lies in the occupied cell "
                f"[{cells[j, 0]}, {cells[j, 1]}] (row, column); a scan is taken from free "
                "space, move it"
            )
    if given_yaws is None:
        yaws = np.zeros(pts.shape[0])
    else:
        yaws = as_float_array(given_yaws, "given_yaws").ravel()
        if yaws.size != pts.shape[0]:
            raise ValueError(
                f"given_yaws needs one yaw per given scan ({pts.shape[0]}), got {yaws.size}"
            )
    return pts, yaws


def _scans(grid, given, beams, given_yaws, given_fov):
    """The map's rates and the given scans, in cell units: ``(lam (ny * nx,), points
    (k, 2), dirs (k, B, 2), counts (k,), dθ)``; scan ``j`` casts beams
    ``dirs[j, :counts[j]]`` (those in its field of view)."""
    pts, yaws = _given_scans(grid, given, given_yaws)
    dirs, weights = beam_directions(2, beams)
    if given_fov is not None:
        given_fov = check_angle(given_fov, "given_fov", 2.0 * math.pi)
    k = pts.shape[0]
    points = np.ascontiguousarray(grid.world_to_grid(pts) if k else np.zeros((0, 2)))
    scan_dirs = np.zeros((k, beams, 2))
    counts = np.zeros(k, dtype=np.int64)
    for j in range(k):
        if given_fov is None or given_fov >= 2.0 * math.pi:
            sel = np.arange(beams)
        else:
            rel = (np.arctan2(dirs[:, 1], dirs[:, 0]) - yaws[j] + math.pi) % (2 * math.pi)
            sel = np.flatnonzero(np.abs(rel - math.pi) <= 0.5 * given_fov + 1e-12)
        counts[j] = sel.size
        scan_dirs[j, : sel.size] = dirs[sel]
    lam = np.ascontiguousarray(grid.rate.ravel() * grid.resolution)
    return lam, points, scan_dirs, counts, float(weights[0])


def unmeasured_probability(
    grid, given, beams=None, *, given_yaws=None, given_fov=None, visible=False, max_range=None
):
    """``q_j(c)`` for every given scan: the probability cell ``c`` is not measured.

    Parameters
    ----------
    grid : OccupancyGrid
        A 2-D map.
    given : array_like, shape (k, 2)
        World positions ``(x, y)`` of the scans, metres.
    beams : int, optional
        Beams of a full scan (default 200).
    given_yaws : array_like, optional
        Yaw of each scan (radians, default 0); used with ``given_fov``.
    given_fov : float, optional
        Field of view of the given scans (radians; default the full circle).
    visible : bool
        Also return, per scan, 1 where the scan cannot see the cell at all
        (every beam stopped by a certain wall first, or out of view), else 0.
    max_range : float, optional
        The scans' range in metres (``None``: unlimited); cells beyond it
        are not measured.

    Returns
    -------
    ndarray, shape ``(k, *grid.shape)``
        (and the "cannot see" array of the same shape when ``visible``).
    """
    grid = _check_map(grid)
    beams = check_beams(beams, 2)
    max_range = check_max_range(max_range)
    reach = math.inf if max_range is None else max_range / grid.resolution
    lam, points, dirs, counts, dtheta = _scans(grid, given, beams, given_yaws, given_fov)
    measured = np.zeros((points.shape[0], grid.size))
    seen = np.zeros((points.shape[0], grid.size))
    coverage_scans(lam, *grid.shape, points, dirs, counts, dtheta, reach, measured, seen)
    shape = (measured.shape[0], *grid.shape)
    q = (1.0 - np.minimum(measured, 1.0)).reshape(shape)
    if visible:
        return q, (seen == 0.0).astype(np.float64).reshape(shape)
    return q


def conditional_mutual_information(
    grid,
    given,
    beams=None,
    *,
    fov=None,
    orientations=None,
    given_yaws=None,
    given_fov=None,
    noise_rate=DEFAULT_NOISE_RATE,
    noise=None,
    bound="both",
    max_range=None,
    progress=None,
) -> ConditionalBounds:
    """Bounds on the MI of a scan at every cell given scans at ``given`` (SPEC §6).

    Parameters
    ----------
    grid : OccupancyGrid
        A 2-D map, rates λ per metre, indexed ``[y, x]``.
    given : array_like, shape (k, 2)
        World positions ``(x, y)`` (metres) of the scans already planned;
        ``[]`` for none.
    beams, fov, orientations, noise_rate, progress
        As in :func:`rangemi.mutual_information`, for the scan at every cell.
    given_yaws : array_like, optional
        Yaw (radians) of each given scan, for sensors with a field of view.
    given_fov : float, optional
        Field of view of the given scans (radians); default ``fov`` (the
        same sensor), else the full circle.
    noise : None
        Bounds for noisy sensors (Algorithm 2) are not implemented: passing
        a noise model raises ``ValueError``.
    max_range : float, optional
        The sensor's range in metres (``None``: unlimited), for the scan at
        every cell and for the given scans alike (their ``q``).
    bound : {"both", "lower", "upper"}
        Which bounds to compute. Both come from one pass over the lines that
        carries two recursion states (about 1.4x the time of one
        unconditional surface on building_31); one bound carries one state
        (about 1.1x) and leaves the other ``None``.

    Returns
    -------
    ConditionalBounds
        ``(lower, upper, q)``; ``lower <= upper`` everywhere, both equal to
        :func:`rangemi.mutual_information` when ``given`` is empty. See the
        module documentation for the derivation and its assumptions.
    """
    grid = _check_map(grid)
    bound = check_choice(bound, "bound", tuple(BOUNDS))
    if noise is not None:
        raise ValueError(
            "conditional bounds are implemented for the barely distorted sensor "
            "(Algorithm 1) only; drop noise= or given="
        )
    setup = ScanSetup(
        2,
        beams,
        fov=fov,
        orientations=orientations,
        noise_rate=noise_rate,
        noise=None,
        step=None,
        volume_element=True,
        max_range=max_range,
    )
    if given_fov is None and fov is not None:
        given_fov = fov
    lam, points, scan_dirs, counts, dtheta = _scans(grid, given, setup.beams, given_yaws, given_fov)
    q = np.empty((2, grid.size))
    chunks = max(1, min(numba.get_num_threads(), points.shape[0]))
    reach = setup.reach(grid.resolution)
    unmeasured_weights(lam, *grid.shape, points, scan_dirs, counts, dtheta, reach, chunks, q)
    wanted = BOUNDS[bound]
    sweeper = Sweeper(grid, setup.noise_rate, True, q=tuple(q[i] for i in wanted), reach=reach)
    surfaces = sweep_all(sweeper, setup.dirs, setup.weights, setup.windows, as_progress(progress))
    if setup.single:
        surfaces = [s[0] for s in surfaces]
    found = dict(zip(wanted, surfaces, strict=True))
    lower, upper = found.get(0), found.get(1)
    if lower is not None and upper is not None:
        # the two states share every operation but the weights: rounding
        # cannot invert them, but guard the documented order exactly
        np.maximum(upper, lower, out=upper)
    return ConditionalBounds(lower, upper, q.reshape(2, *grid.shape))
