"""Where beams go, independent of map values: directions, ray traversal, sweeps."""

from .directions import beam_directions

__all__ = ["beam_directions"]
