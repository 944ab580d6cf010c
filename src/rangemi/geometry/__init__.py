"""Where beams go, independent of map values: the directions of a scan.

The exact grid traversal of single rays is a kernel:
:mod:`rangemi.kernels.raycast`.
"""

from .directions import MAX_BEAMS, beam_directions, check_beam_count, circle_directions

__all__ = ["MAX_BEAMS", "beam_directions", "check_beam_count", "circle_directions"]
