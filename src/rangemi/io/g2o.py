"""Laser logs in g2o files: ``VERTEX_SE2`` poses with CARMEN ``ROBOTLASER1`` scans.

Pose graphs of the SLAM community (the MIT Killian Court and Intel Research
Lab logs of the Freiburg collection, the copies in ``rtb-data``) keep each
scan as a CARMEN ``ROBOTLASER1`` line right after the ``VERTEX_SE2`` line of
the pose it was taken at::

    VERTEX_SE2 id x y theta
    ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode
                n r_1 ... r_n  m e_1 ... e_m  laser_x laser_y laser_theta
                robot_x robot_y robot_theta tv rv forward_safety side_safety
                turn_axis timestamp hostname logger_timestamp

:func:`read_laser_log` reads the scans with the pose of the vertex before each
(the graph's estimate; the laser pose in the line where no vertex precedes
it). Edges and other lines are skipped. Metres, radians, seconds.
"""

from __future__ import annotations

import gzip
import io
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import check_file

__all__ = ["LaserLog", "read_laser_log"]


@dataclass(frozen=True)
class LaserLog:
    """Scans of one planar laser with their poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        ``(x, y, yaw)`` of the laser at each scan, metres and radians.
    angles : ndarray, shape (B,)
        Angle of each beam relative to the laser's yaw, radians.
    ranges : ndarray, shape (N, B)
        Readings in metres; at ``max_range`` or beyond: no return.
    max_range : float
        The laser's maximum range, metres.
    stamps : ndarray, shape (N,)
        Time of each scan, seconds.
    ids : ndarray of int, shape (N,)
        The vertex id of each scan's pose (-1 where none preceded it).
    """

    poses: np.ndarray
    angles: np.ndarray
    ranges: np.ndarray
    max_range: float
    stamps: np.ndarray
    ids: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)

    def slice(self, start: int, stop: int) -> LaserLog:
        """The scans ``start:stop``."""
        part = slice(start, stop)
        return LaserLog(
            self.poses[part],
            self.angles,
            self.ranges[part],
            self.max_range,
            self.stamps[part],
            self.ids[part],
        )


def _lines(path: Path):
    """The text lines of a .g2o, a gzipped one, or the .g2o inside a zip archive."""
    if path.suffix.lower() == ".zip":
        with zipfile.ZipFile(path) as archive:
            names = [n for n in archive.namelist() if n.endswith(".g2o") and "__MACOSX" not in n]
            if len(names) != 1:
                raise ValueError(f"{path} should hold one .g2o file, it holds {names or 'none'}")
            with archive.open(names[0]) as raw:
                yield from io.TextIOWrapper(raw, encoding="ascii")
        return
    opener = gzip.open if path.suffix.lower() == ".gz" else open
    with opener(path, "rt", encoding="ascii") as text:
        yield from text


def _laser(fields: list[str], where: str):
    """``(layout, ranges, laser pose, timestamp)`` of a ROBOTLASER1 line."""
    try:
        start, _fov, step, max_range = (float(v) for v in fields[2:6])
        n = int(fields[8])
        ranges = np.array(fields[9 : 9 + n], dtype=np.float64)
        k = 9 + n
        k += 1 + int(fields[k])  # remissions
        pose = tuple(float(v) for v in fields[k : k + 3])
        stamp = float(fields[k + 11])
    except (ValueError, IndexError) as exc:
        raise ValueError(f"{where}: a malformed ROBOTLASER1 line ({exc})") from None
    if ranges.size != n or len(pose) != 3:
        raise ValueError(f"{where}: a ROBOTLASER1 line cut short")
    return (start, step, n, max_range), ranges, pose, stamp


def read_laser_log(path) -> LaserLog:
    """The scans of a g2o file with ``ROBOTLASER1`` lines (see the module doc).

    Parameters
    ----------
    path : str or Path
        A ``.g2o`` file, gzipped (``.g2o.gz``) or in a ``.zip`` archive.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    ValueError
        No scans, a malformed line, or scans of different layouts (start
        angle, resolution, beam count or maximum range).
    """
    path = check_file(path, "laser log")
    layout, poses, ranges, stamps, ids = None, [], [], [], []
    vertex = None
    for number, line in enumerate(_lines(path), 1):
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "VERTEX_SE2" and len(fields) >= 5:
            vertex = (int(fields[1]), tuple(float(v) for v in fields[2:5]))
        elif fields[0] == "ROBOTLASER1":
            this, r, laser_pose, stamp = _laser(fields, f"{path}:{number}")
            if layout is None:
                layout = this
            elif this != layout:
                raise ValueError(
                    f"{path}:{number}: a scan of another layout {this} than the first {layout} "
                    "(start angle, resolution, beams, maximum range)"
                )
            vid, pose = vertex if vertex is not None else (-1, laser_pose)
            poses.append(pose)
            ids.append(vid)
            ranges.append(r)
            stamps.append(stamp)
            vertex = None
    if layout is None:
        raise ValueError(f"{path} holds no ROBOTLASER1 scans")
    start, step, n, max_range = layout
    return LaserLog(
        np.array(poses, dtype=np.float64),
        start + step * np.arange(n),
        np.array(ranges, dtype=np.float64),
        max_range,
        np.array(stamps, dtype=np.float64),
        np.array(ids, dtype=np.int64),
    )
