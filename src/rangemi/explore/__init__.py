"""Exploration with range sensors: worlds, a simulated lidar, mapping, paths,
next-best-path planners and the exploration loop (SPEC §8, thesis chapter 4)."""
