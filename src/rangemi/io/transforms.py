"""Planar transforms between frames over time: the part of ROS's tf that mapping needs.

A :class:`TransformTree` holds, for every child frame, its parent and the
child's pose in the parent at a series of stamps (``tf2_msgs/TFMessage``
transforms, ``nav_msgs/Odometry`` poses), or one pose for all time (static
transforms). :meth:`TransformTree.pose` chains them from a frame up to a
fixed frame at any stamp, interpolating each link linearly in position and
along the shorter arc in yaw (what tf's ``lookupTransform`` does for planar
motion). Outside a moving link's stamps there is no pose (tf would refuse to
extrapolate too).

Poses are planar ``(x, y, yaw)``: metres and radians, yaw counter-clockwise
about z. Heights, roll and pitch are dropped (a robot on a floor). Stamps are
integer nanoseconds. Frame names lose a leading ``/`` (ROS 1's ``/base_link``
is ``base_link``). Plain numpy: no ROS, no rosbags needed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "TransformTree",
    "compose",
    "frame_name",
    "quaternion_from_yaw",
    "yaw_from_quaternion",
]


def frame_name(name: str) -> str:
    """A frame id without a leading ``/`` (ROS 1 and ROS 2 spell frames differently)."""
    return str(name).lstrip("/")


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rotation about z, radians in [-π, π]) of a unit quaternion.

    >>> round(yaw_from_quaternion(0.0, 0.0, math.sin(0.3), math.cos(0.3)), 12)
    0.6
    """
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """The unit quaternion ``(x, y, z, w)`` of a rotation by ``yaw`` radians about z."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def compose(a, b) -> tuple[float, float, float]:
    """The planar pose ``a ∘ b``: ``b`` given in the frame whose pose is ``a``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    yaw = math.remainder(a[2] + b[2], 2.0 * math.pi)
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], yaw


@dataclass
class _Link:
    """One child frame's pose in its parent: a series of stamped poses, or static."""

    parent: str
    static: bool
    stamps: list = field(default_factory=list)
    poses: list = field(default_factory=list)
    _arrays: tuple | None = None

    def add(self, stamp: int, pose) -> None:
        self.stamps.append(int(stamp))
        self.poses.append(tuple(float(v) for v in pose))
        self._arrays = None

    def arrays(self):
        if self._arrays is None:
            t = np.asarray(self.stamps, dtype=np.int64)
            order = np.argsort(t, kind="stable")
            p = np.asarray(self.poses, dtype=np.float64).reshape(-1, 3)[order]
            p[:, 2] = np.unwrap(p[:, 2])  # interpolate yaw along the shorter arc
            self._arrays = (t[order], p)
        return self._arrays

    def at(self, stamp: int):
        """The child's pose in the parent at ``stamp``, or None outside the stamps."""
        if self.static:
            return self.poses[-1]
        t, p = self.arrays()
        if stamp < t[0] or stamp > t[-1]:
            return None
        j = int(np.searchsorted(t, stamp, side="right"))
        if j >= t.size:  # exactly the last stamp
            return tuple(p[-1])
        i = j - 1
        if t[j] == t[i]:
            return tuple(p[j])
        f = (stamp - t[i]) / (t[j] - t[i])
        x, y, yaw = p[i] + f * (p[j] - p[i])
        return float(x), float(y), math.remainder(float(yaw), 2.0 * math.pi)

    def span(self) -> tuple[int, int] | None:
        if self.static:
            return None
        t, _ = self.arrays()
        return int(t[0]), int(t[-1])


class TransformTree:
    """Frames linked child -> parent, with planar poses over time (see the module doc).

    Examples
    --------
    >>> tree = TransformTree()
    >>> tree.add("odom", "base_link", 0, (0.0, 0.0, 0.0))
    >>> tree.add("odom", "base_link", 10, (1.0, 0.0, math.pi / 2))
    >>> tree.add("base_link", "laser", 0, (0.2, 0.0, 0.0), static=True)
    >>> [round(v, 6) for v in tree.pose("laser", 5)]
    [0.641421, 0.141421, 0.785398]
    >>> tree.root("laser")
    'odom'
    """

    def __init__(self):
        self._links: dict[str, _Link] = {}

    def add(self, parent: str, child: str, stamp: int, pose, static: bool = False) -> None:
        """Add the pose ``(x, y, yaw)`` of frame ``child`` in frame ``parent`` at ``stamp`` (ns).

        Raises
        ------
        ValueError
            ``child`` already has another parent (a tf tree has one parent per
            frame), or is its own parent.
        """
        parent, child = frame_name(parent), frame_name(child)
        if parent == child:
            raise ValueError(f"a transform from frame {child!r} to itself; check the frame ids")
        link = self._links.get(child)
        if link is None:
            link = self._links[child] = _Link(parent, bool(static))
        elif link.parent != parent:
            raise ValueError(
                f"frame {child!r} has two parents, {link.parent!r} and {parent!r}; a tf tree "
                "gives every frame one parent (drop one source, e.g. leave out --odom)"
            )
        link.static = link.static and bool(static)
        link.add(stamp, pose)

    def replace(self, child: str, parent: str) -> None:
        """Drop the link of ``child`` if its parent is ``parent`` (to let another source
        provide it, e.g. odometry instead of /tf)."""
        child = frame_name(child)
        link = self._links.get(child)
        if link is not None and link.parent == frame_name(parent):
            del self._links[child]

    @property
    def frames(self) -> list[str]:
        """Every frame named, sorted."""
        names = set(self._links) | {link.parent for link in self._links.values()}
        return sorted(names)

    def __contains__(self, frame) -> bool:
        return frame_name(frame) in self.frames

    def __len__(self) -> int:
        return len(self._links)

    def chain(self, frame: str) -> list[str]:
        """``frame`` and its ancestors up to the root, in that order."""
        frame = frame_name(frame)
        out = [frame]
        while out[-1] in self._links:
            out.append(self._links[out[-1]].parent)
            if out[-1] in out[:-1]:
                raise ValueError(f"the frames {' -> '.join(out)} form a loop; tf needs a tree")
        return out

    def root(self, frame: str) -> str:
        """The fixed frame above ``frame`` (the root of its tree)."""
        return self.chain(frame)[-1]

    def span(self, frame: str, fixed: str | None = None) -> tuple[int, int] | None:
        """First and last stamp (ns) at which :meth:`pose` has an answer (None: always)."""
        lo, hi = None, None
        for child in self._path(frame, fixed):
            s = self._links[child].span()
            if s is not None:
                lo = s[0] if lo is None else max(lo, s[0])
                hi = s[1] if hi is None else min(hi, s[1])
        return None if lo is None else (lo, hi)

    def _path(self, frame: str, fixed: str | None) -> list[str]:
        chain = self.chain(frame)
        fixed = chain[-1] if fixed is None else frame_name(fixed)
        if fixed not in chain:
            raise ValueError(
                f"frame {frame_name(frame)!r} is not below {fixed!r} (its chain is "
                f"{' -> '.join(chain)}); frames known: {', '.join(self.frames)}"
            )
        return chain[: chain.index(fixed)]

    def pose(self, frame: str, stamp: int, fixed: str | None = None):
        """The pose ``(x, y, yaw)`` of ``frame`` in ``fixed`` (default: the root) at
        ``stamp`` ns, or None when a moving link has no stamp on both sides of it."""
        pose = (0.0, 0.0, 0.0)
        for child in self._path(frame, fixed):
            link = self._links[child].at(int(stamp))
            if link is None:
                return None
            pose = compose(link, pose)
        return pose
