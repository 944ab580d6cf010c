"""Voxel lattices of 3-D maps read from octrees and point clouds.

OctoMap and the point-cloud mapper both put voxels of side ``h`` on the
lattice of multiples of ``h`` in world metres: voxel ``i`` along an axis
spans ``[i h, (i + 1) h)``. The grid built from them covers an index range
``[lo, hi)`` per axis, its origin the corner ``lo h`` of voxel ``[0, 0, 0]``.
These helpers turn boxes in metres into such ranges, with the same rule
everywhere: a coordinate within :data:`SNAP` (relative) of a voxel boundary
*is* on that boundary, so that ``bbox=((0, 0, 0), (0.3, 0.3, 0.3))`` at 0.1 m
gives 3 voxels a side despite ``0.3 / 0.1 = 2.9999999999999996``.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import as_float_array

__all__ = ["MAX_VOXELS", "SNAP", "box_range", "check_bbox", "check_voxel_count", "floor_index"]

#: A 3-D map read from a file may hold at most this many voxels (8 bytes of rate each,
#: and a 3-D sweep costs ~100 ns per voxel and direction): more is refused with the fix.
MAX_VOXELS = 10**8

#: Relative slack within which a coordinate lies on a voxel boundary.
SNAP = 1e-9


def _snapped(value: float) -> float:
    nearest = round(value)
    return float(nearest) if abs(value - nearest) <= SNAP * max(1.0, abs(value)) else value


def floor_index(value: float) -> int:
    """``floor(value)``, a value within :data:`SNAP` of an integer taken as that integer."""
    return math.floor(_snapped(value))


def _ceil_index(value: float) -> int:
    return math.ceil(_snapped(value))


def check_bbox(bbox, name: str = "bbox") -> tuple[np.ndarray, np.ndarray]:
    """``bbox`` as ``(lo, hi)``, each ``(x, y, z)`` in metres with ``lo < hi``.

    Raises
    ------
    ValueError
        Not two points of three finite coordinates, or an empty box.
    """
    box = as_float_array(bbox, name)
    if box.shape != (2, 3):
        raise ValueError(
            f"{name} is ((x_min, y_min, z_min), (x_max, y_max, z_max)) in metres, got an "
            f"array of shape {box.shape}"
        )
    if not np.all(box[0] < box[1]):
        raise ValueError(f"{name} must have min < max on every axis (x, y, z), got {box.tolist()}")
    return box[0].copy(), box[1].copy()


def box_range(lo, hi, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Voxel index ranges ``[first, stop)`` (x, y, z) of the voxels of side ``step``
    that overlap the box ``[lo, hi]`` in metres (a voxel that only touches ``hi``
    is left out)."""
    first = np.array([floor_index(v / step) for v in lo], dtype=np.int64)
    stop = np.array([_ceil_index(v / step) for v in hi], dtype=np.int64)
    return first, np.maximum(stop, first + 1)


def check_voxel_count(shape, hint: str) -> tuple[int, int, int]:
    """``shape`` (``[z, y, x]``) as ints if it holds at most :data:`MAX_VOXELS` voxels.

    Raises
    ------
    ValueError
        Too many voxels; the message gives the count and ``hint`` (the fix).
    """
    shape = tuple(int(n) for n in shape)
    count = math.prod(shape)
    if count > MAX_VOXELS:
        raise ValueError(
            f"the map would have {count:,} voxels ({' x '.join(map(str, shape))}, z x y x x), "
            f"more than {MAX_VOXELS:,}; {hint}"
        )
    return shape
