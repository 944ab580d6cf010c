"""Where beams go, independent of map values: the directions of a scan.

The exact grid traversal of single rays is a kernel:
:mod:`rangemi.kernels.raycast`.
"""

from .directions import beam_directions, circle_directions

__all__ = ["beam_directions", "circle_directions"]
