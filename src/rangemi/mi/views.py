"""Sensors with a limited field of view, at every orientation (SPEC §4, Remark 3.3).

A sensor pointing at yaw φ with field of view Θ sees ``I(x, φ) = Σ_{θ ∈ φ+Θ}
I_θ(x) dθ``. Yaws are quantised to the beam directions of the full scan, so
each orientation's field of view is a window of consecutive directions (2-D:
by angle; 3-D: by azimuth, within an elevation band), and the MI of every
orientation follows from prefix sums over the directions in that order: the
window's sum is ``P_end − P_start``. All ``K`` orientations then cost one pass
over the directions plus ``O(K |M|)`` additions, not ``K`` full computations.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_angle, check_int

__all__ = ["ViewWindows", "best_view", "orientation_yaws", "view_windows", "view_yaws"]


class ViewWindows:
    """Directions in sweep order and, per orientation, a cyclic window of them.

    Attributes
    ----------
    order : ndarray of int
        Indices of the beam directions in the order they are swept.
    start, length : ndarray of int
        Orientation ``k`` sees ``order[start[k] : start[k] + length[k]]``
        (cyclic).
    yaws : ndarray
        The (quantised) yaw of each orientation, radians.
    """

    def __init__(self, order, start, length, yaws):
        self.order = np.asarray(order, dtype=np.int64)
        self.start = np.asarray(start, dtype=np.int64)
        self.length = np.asarray(length, dtype=np.int64)
        self.yaws = np.asarray(yaws, dtype=np.float64)

    def pieces(self, k):
        """The window of orientation ``k`` as one or two position intervals ``[a, e)``
        of the sweep order (two when it wraps past the end)."""
        n = self.order.size
        a = int(self.start[k])
        end = a + int(self.length[k])
        return [(a, end)] if end <= n else [(a, n), (0, end - n)]

    def events(self, lo=0, hi=None):
        """``{position: [(k, sign), ...]}``: after sweeping ``position`` directions,
        add ``sign`` times the running prefix sum to orientation ``k``.

        With ``lo``, ``hi`` the events of the sweep positions ``[lo, hi)`` only
        (the prefix sum then starts at ``lo``): the partial window sums of those
        directions, which add up over a partition of the positions to the full
        sums (:func:`rangemi.distributed.mutual_information`).
        """
        hi = self.order.size if hi is None else hi
        ev = {}
        for k in range(self.start.size):
            for a, e in self.pieces(k):
                a, e = max(a, lo), min(e, hi)
                if a >= e:
                    continue
                if a > lo:  # the prefix at lo is 0
                    ev.setdefault(a, []).append((k, -1))
                ev.setdefault(e, []).append((k, +1))
        return ev


def orientation_yaws(beams: int, orientations: int) -> np.ndarray:
    """The yaws (radians) of ``orientations`` evenly spaced sensor headings,
    quantised to the nearest of ``beams`` evenly spaced beam angles."""
    beams = check_int(beams, "beams", minimum=1)
    orientations = check_int(orientations, "orientations", minimum=1)
    centre = np.rint(np.arange(orientations) * beams / orientations).astype(np.int64) % beams
    return 2.0 * math.pi * centre / beams


def view_yaws(ndim: int, beams: int, orientations: int) -> np.ndarray:
    """The yaws (radians) of the views of ``mutual_information(..., orientations=K)``.

    2-D: quantised to the beam angles (:func:`orientation_yaws`); 3-D: exactly
    ``2πk/K`` (each view is the window of directions within ±h/2 of its yaw).

    Examples
    --------
    >>> view_yaws(3, 1000, 4).round(4).tolist()
    [0.0, 1.5708, 3.1416, 4.7124]
    """
    if ndim == 2:
        return orientation_yaws(beams, orientations)
    if ndim == 3:
        orientations = check_int(orientations, "orientations", minimum=1)
        return 2.0 * math.pi * np.arange(orientations) / orientations
    raise ValueError("views (orientations) are defined for 2-D and 3-D maps")


def view_windows(ndim, directions, fov, orientations) -> ViewWindows:
    """Windows of beam directions seen at each of ``orientations`` yaws.

    Parameters
    ----------
    ndim : {2, 3}
    directions : ndarray, shape (B, ndim)
        The full scan's directions (:func:`rangemi.geometry.beam_directions`).
    fov : float or (float, float)
        2-D: the field of view in radians, covered by the ``round(fov B / 2π)``
        beams nearest the yaw. 3-D: ``(horizontal, vertical)`` in radians, a
        frustum of azimuth within ±h/2 of the yaw and elevation within ±v/2.
    orientations : int
        Number of yaws, evenly spaced from 0.
    """
    orientations = check_int(orientations, "orientations", minimum=1)
    beams = directions.shape[0]
    if ndim == 2:
        fov = check_angle(fov, "fov", 2.0 * math.pi)
        width = int(round(fov * beams / (2.0 * math.pi)))
        if width < 1:
            raise ValueError(
                f"fov={fov:g} rad is narrower than one beam ({2 * math.pi / beams:g} rad); "
                "use more beams"
            )
        centre = np.rint(np.arange(orientations) * beams / orientations).astype(np.int64) % beams
        start = (centre - width // 2) % beams
        return ViewWindows(
            np.arange(beams), start, np.full(orientations, width), 2.0 * math.pi * centre / beams
        )
    if ndim == 3:
        if np.ndim(fov) != 1 or len(fov) != 2:
            raise ValueError("fov of a 3-D sensor is (horizontal, vertical) in radians")
        hfov = check_angle(fov[0], "horizontal fov", 2.0 * math.pi)
        vfov = check_angle(fov[1], "vertical fov", math.pi)
        az = np.arctan2(directions[:, 1], directions[:, 0]) % (2.0 * math.pi)
        el = np.arcsin(np.clip(directions[:, 2], -1.0, 1.0))
        band = np.flatnonzero(np.abs(el) <= 0.5 * vfov + 1e-12)
        if band.size == 0:
            raise ValueError(
                "no beam direction inside the vertical field of view; widen it or use more beams"
            )
        order = band[np.argsort(az[band], kind="stable")]
        saz = az[order]
        yaws = view_yaws(3, beams, orientations)
        n = order.size
        start = np.empty(orientations, np.int64)
        length = np.empty(orientations, np.int64)
        for k, yaw in enumerate(yaws):
            if hfov >= 2.0 * math.pi:
                start[k], length[k] = 0, n
                continue
            lo = (yaw - 0.5 * hfov) % (2.0 * math.pi)
            a = int(np.searchsorted(saz, lo, side="left")) % n if n else 0
            inside = ((saz - lo) % (2.0 * math.pi)) < hfov
            start[k], length[k] = a, int(inside.sum())
        return ViewWindows(order, start, length, yaws)
    raise ValueError("fields of view are defined for 2-D and 3-D maps")


def best_view(surfaces, yaws=None):
    """The best orientation at every cell (2-D) or voxel (3-D).

    Parameters
    ----------
    surfaces : ndarray, shape (K, ...)
        MI per orientation, as returned by ``mutual_information(...,
        orientations=K)``: ``(K, rows, cols)`` or ``(K, layers, rows, cols)``.
    yaws : array_like, optional
        Yaw of each orientation (radians); default ``2πk/K``, the yaws of 3-D
        views (a depth camera turned about the vertical axis) and of 2-D views
        when ``beams`` is a multiple of ``K``; otherwise pass
        :func:`view_yaws` (``orientation_yaws`` for 2-D).

    Returns
    -------
    mi : ndarray
        The largest MI over orientations, shaped like one surface.
    yaw : ndarray
        The yaw (radians) that attains it (the first of equal maxima).

    Examples
    --------
    >>> import numpy as np
    >>> views = np.zeros((4, 2, 3, 3)); views[1, 0, 1, 2] = 5.0
    >>> mi, yaw = best_view(views)
    >>> float(mi[0, 1, 2]), round(float(yaw[0, 1, 2]), 4)
    (5.0, 1.5708)
    """
    surfaces = np.asarray(surfaces, dtype=np.float64)
    if surfaces.ndim < 2:
        raise ValueError("surfaces must have shape (orientations, *grid.shape)")
    k = surfaces.shape[0]
    if yaws is None:
        yaws = 2.0 * math.pi * np.arange(k) / k
    yaws = np.asarray(yaws, dtype=np.float64)
    if yaws.shape != (k,):
        raise ValueError(f"yaws must have one angle per orientation ({k}), got {yaws.shape}")
    best = np.argmax(surfaces, axis=0)
    return np.take_along_axis(surfaces, best[None], axis=0)[0], yaws[best]
