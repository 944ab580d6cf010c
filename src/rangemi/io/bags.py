"""ROS recordings in and out: ROS 1 ``.bag``, rosbag2 (sqlite3 or MCAP), no ROS install.

Reading and writing go through `rosbags <https://pypi.org/project/rosbags/>`_
(pure Python), the optional extra ``pip install "rangemi[ros]"``; without it
every function here that opens a bag raises an ``ImportError`` that says so.
The conversions between messages and arrays need numpy only.

* :class:`BagReader` opens a ROS 1 ``.bag``, a rosbag2 folder (sqlite3 or
  MCAP storage) or a single ``.mcap`` / ``.db3`` file, lists its topics and
  yields the messages of one topic, checking the topic and its type first.
  Problems are one-sentence errors: ``FileNotFoundError`` for a missing bag,
  ``ValueError`` for a file that is not a bag or is corrupt, an empty bag, a
  missing topic (the message lists the bag's topics and types), a topic of
  the wrong type.
* :func:`grid_from_message` reads a ``nav_msgs/OccupancyGrid`` exactly as
  :meth:`rangemi.OccupancyGrid.from_ros` reads its fields: int8 data, -1
  unknown, 0..100 per-cell occupancy in percent, row-major with row 0 at
  ``info.origin``; the origin's position is the outer corner of cell
  ``[0, 0]`` and its yaw (from the quaternion) rotates the grid about it.
  The origin's height and any roll or pitch are kept apart or dropped.
* :func:`laser_scan` reads a ``sensor_msgs/LaserScan``: beam angles
  ``angle_min + i angle_increment`` in the scan's frame, the ranges, and
  ``range_min`` / ``range_max``.
* :func:`transforms_of` collects ``tf2_msgs/TFMessage`` and
  ``nav_msgs/Odometry`` poses into a :class:`~rangemi.io.transforms.TransformTree`.
* :class:`BagWriter` writes a rosbag2 in MCAP storage with zstd-compressed
  chunks (what rviz2, Foxglove and ``ros2 bag play`` open): occupancy grids,
  ``std_msgs/Float32MultiArray`` with their layout, ``geometry_msgs/PoseStamped``.

Stamps are integer nanoseconds. Message types carry ROS 2 names
(``nav_msgs/msg/OccupancyGrid``); ROS 1 bags are read with the same names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import refuse_overwrite
from ..grid import DEFAULT_MEAN_FREE_PATH, OccupancyGrid
from .transforms import TransformTree, frame_name, quaternion_from_yaw, yaw_from_quaternion

__all__ = [
    "FLOAT_ARRAY",
    "INSTALL_HINT",
    "LASER_SCAN",
    "OCCUPANCY_GRID",
    "ODOMETRY",
    "POSE_STAMPED",
    "TF",
    "BagReader",
    "BagWriter",
    "GridMessage",
    "LaserScanData",
    "check_bag_output",
    "grid_from_message",
    "laser_scan",
    "occupancy_percent",
    "require_rosbags",
    "transforms_of",
]

#: What to type to get the bag support.
INSTALL_HINT = 'pip install "rangemi[ros]"'

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"
TF = "tf2_msgs/msg/TFMessage"
FLOAT_ARRAY = "std_msgs/msg/Float32MultiArray"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"

#: Files a rosbag2 folder written here holds (anything else: not ours to replace).
_BAG_FILES = ("metadata.yaml", ".mcap", ".db3")

#: What the readers accept, for error messages.
_FORMATS = (
    "a ROS 1 .bag file, a rosbag2 folder (with metadata.yaml; sqlite3 or MCAP storage), "
    "or a single .mcap or .db3 file"
)


def require_rosbags():
    """The ``rosbags`` package, or an ``ImportError`` naming the extra to install."""
    try:
        import rosbags
        from rosbags import highlevel, rosbag2, typesys  # noqa: F401
    except ImportError as exc:
        raise ImportError(
            f"ROS bags need the optional package rosbags: {INSTALL_HINT} (or pip install rosbags)"
        ) from exc
    return rosbags


def _typestore():
    require_rosbags()
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def stamp_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` (``sec``, ``nanosec``) as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


# ---------------------------------------------------------------------- reading


def _short(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text[:200] or type(exc).__name__


class BagReader:
    """One ROS bag, opened for reading (a context manager).

    Parameters
    ----------
    path : str or Path
        A ROS 1 ``.bag``, a rosbag2 folder, or a single ``.mcap`` / ``.db3``.

    Examples
    --------
    ``with BagReader("run.mcap") as bag: bag.topics`` gives ``{topic: (type,
    count)}``; ``bag.messages("/map", OCCUPANCY_GRID)`` yields ``(time_ns,
    message)`` in time order.
    """

    def __init__(self, path):
        require_rosbags()
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"bag not found: {self.path}")
        self._reader = None

    def __enter__(self) -> BagReader:
        from rosbags.highlevel import AnyReader

        path = self.path
        if path.is_dir() and not (path / "metadata.yaml").is_file():
            raise ValueError(
                f"{path} is a folder without metadata.yaml: not a rosbag2; give {_FORMATS}"
            )
        if path.is_file() and path.suffix.lower() not in (".bag", ".mcap", ".db3"):
            raise ValueError(f"{path} is not a ROS bag (suffix {path.suffix!r}); give {_FORMATS}")
        try:
            reader = AnyReader([path], default_typestore=_typestore())
            reader.open()
        except (FileNotFoundError, PermissionError):
            raise
        except Exception as exc:  # rosbags, sqlite, mcap and yaml errors alike: a bad file
            raise ValueError(
                f"cannot read {path} as a ROS bag ({_short(exc)}); is it complete? rangemi "
                f"reads {_FORMATS}"
            ) from exc
        self._reader = reader
        if not reader.connections or reader.message_count == 0:
            self.__exit__(None, None, None)
            raise ValueError(f"{path} holds no messages (an empty bag)")
        return self

    def __exit__(self, *exc_info) -> None:
        if self._reader is not None:
            try:
                self._reader.close()
            finally:
                self._reader = None

    @property
    def topics(self) -> dict[str, tuple[str, int]]:
        """``{topic: (message type, message count)}``, sorted by topic."""
        return {
            name: (info.msgtype or "mixed types", int(info.msgcount))
            for name, info in sorted(self._reader.topics.items())
        }

    def describe(self) -> str:
        """The topics as ``/a (type, N messages), ...`` for error messages."""
        return ", ".join(f"{t} ({kind}, {n} messages)" for t, (kind, n) in self.topics.items())

    def has(self, topic: str, msgtype: str) -> bool:
        """Whether the bag holds ``topic`` with messages of type ``msgtype``."""
        return self.topics.get(topic, (None,))[0] == msgtype

    def check(self, topic: str, msgtype: str, option: str = "the topic") -> int:
        """The message count of ``topic``, after checking it exists and holds ``msgtype``.

        Raises
        ------
        ValueError
            The topic is missing (the message lists the bag's topics) or holds
            another type (the message names the topics of the right type).
        """
        topics = self.topics
        if topic not in topics:
            raise ValueError(
                f"{self.path} has no topic {topic!r}; its topics: {self.describe()}. "
                f"{self._suggest(msgtype, option)}"
            )
        kind, count = topics[topic]
        if kind != msgtype:
            raise ValueError(
                f"topic {topic} in {self.path} holds {kind}, not {msgtype}. "
                f"{self._suggest(msgtype, option)}"
            )
        return count

    def _suggest(self, msgtype: str, option: str) -> str:
        right = [t for t, (kind, _) in self.topics.items() if kind == msgtype]
        if right:
            return f"Give {option} one of the {msgtype} topics: {', '.join(right)}"
        return f"The bag has no {msgtype} topic"

    def messages(self, topic: str, msgtype: str, option: str = "the topic"):
        """Yield ``(time_ns, message)`` of ``topic`` in time order (checked first).

        Raises
        ------
        ValueError
            As :meth:`check`, or a message that cannot be read (a corrupt bag).
        """
        self.check(topic, msgtype, option)
        connections = [c for c in self._reader.connections if c.topic == topic]
        stream = self._reader.messages(connections=connections)
        while True:
            try:
                connection, time, raw = next(stream)
                message = self._reader.deserialize(raw, connection.msgtype)
            except StopIteration:
                return
            except Exception as exc:  # a truncated chunk, a bad record: a corrupt bag
                raise ValueError(
                    f"{self.path}: cannot read a message of {topic} ({_short(exc)}); the bag "
                    "is corrupt or truncated"
                ) from exc
            yield int(time), message


# ---------------------------------------------------------------------- messages in


@dataclass(frozen=True)
class GridMessage:
    """A ``nav_msgs/OccupancyGrid`` read: the grid and what places it in time and space.

    Attributes
    ----------
    grid : OccupancyGrid
        The map (``[y, x]``, row 0 at the origin; origin and yaw as in the message).
    stamp : int
        ``header.stamp`` in nanoseconds.
    frame : str
        ``header.frame_id``.
    time : int
        The bag's record time of the message, nanoseconds.
    z : float
        Height of ``info.origin`` (metres), kept for messages written back.
    """

    grid: OccupancyGrid
    stamp: int
    frame: str
    time: int
    z: float = 0.0


def grid_from_message(message, time: int = 0, unknown=DEFAULT_MEAN_FREE_PATH) -> GridMessage:
    """A ``nav_msgs/OccupancyGrid`` message as a :class:`GridMessage`.

    The fields mean what :meth:`rangemi.OccupancyGrid.from_ros` says: int8
    data (-1 unknown, 0..100 percent), ``info.width`` columns, ``info.height``
    rows, ``info.resolution`` metres, the origin's ``(x, y, yaw)``.

    Raises
    ------
    ValueError
        Empty or inconsistent data (``width * height`` values expected),
        values outside -1..100, a resolution that is not > 0.
    """
    info = message.info
    pose = info.origin
    q = pose.orientation
    yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w) if (q.x, q.y, q.z, q.w) != (0, 0, 0, 0) else 0.0
    grid = OccupancyGrid.from_ros(
        np.asarray(message.data),
        int(info.width),
        int(info.height),
        float(info.resolution),
        [float(pose.position.x), float(pose.position.y), yaw],
        unknown=unknown,
    )
    header = message.header
    return GridMessage(
        grid, stamp_ns(header.stamp), frame_name(header.frame_id), int(time), float(pose.position.z)
    )


@dataclass(frozen=True)
class LaserScanData:
    """A ``sensor_msgs/LaserScan`` read.

    Attributes
    ----------
    stamp : int
        ``header.stamp`` in nanoseconds.
    frame : str
        ``header.frame_id`` (the sensor's frame).
    angles : ndarray
        Angle of each beam in the sensor's frame, radians.
    ranges : ndarray
        The readings in metres (``inf``, ``NaN`` as recorded).
    range_min, range_max : float
        The sensor's valid interval, metres.
    time : int
        The bag's record time, nanoseconds.
    """

    stamp: int
    frame: str
    angles: np.ndarray
    ranges: np.ndarray
    range_min: float
    range_max: float
    time: int = 0


def laser_scan(message, time: int = 0) -> LaserScanData:
    """A ``sensor_msgs/LaserScan`` message as :class:`LaserScanData`.

    Raises
    ------
    ValueError
        A scan without beams or with a non-finite angle layout.
    """
    ranges = np.asarray(message.ranges, dtype=np.float64).ravel()
    start, step = float(message.angle_min), float(message.angle_increment)
    if ranges.size == 0 or not (math.isfinite(start) and math.isfinite(step)):
        raise ValueError(
            f"a LaserScan at {stamp_ns(message.header.stamp)} ns has {ranges.size} beams and "
            f"angle_min {start!r}, angle_increment {step!r}; it cannot be mapped"
        )
    return LaserScanData(
        stamp_ns(message.header.stamp),
        frame_name(message.header.frame_id),
        start + step * np.arange(ranges.size),
        ranges,
        float(message.range_min),
        float(message.range_max),
        int(time),
    )


def _planar(translation, rotation) -> tuple[float, float, float]:
    q = rotation
    return float(translation.x), float(translation.y), yaw_from_quaternion(q.x, q.y, q.z, q.w)


def transforms_of(bag: BagReader, *, odometry: str | None = None) -> TransformTree:
    """The planar tf tree of a bag: ``/tf``, ``/tf_static`` and an odometry topic.

    Parameters
    ----------
    bag : BagReader
        An open bag.
    odometry : str, optional
        A ``nav_msgs/Odometry`` topic: each message links ``child_frame_id``
        to ``header.frame_id`` at its stamp, in place of what /tf says about
        that link.
    """
    tree = TransformTree()
    for topic, static in (("/tf_static", True), ("/tf", False)):
        if not bag.has(topic, TF):
            continue
        for _, message in bag.messages(topic, TF):
            for t in message.transforms:
                tree.add(
                    t.header.frame_id,
                    t.child_frame_id,
                    stamp_ns(t.header.stamp),
                    _planar(t.transform.translation, t.transform.rotation),
                    static=static,
                )
    if odometry is not None:
        first = True
        for _, message in bag.messages(odometry, ODOMETRY, "--odom"):
            parent, child = message.header.frame_id, message.child_frame_id
            if first:
                tree.replace(child, parent)
                first = False
            p = message.pose.pose
            pose = _planar(p.position, p.orientation)
            tree.add(parent, child, stamp_ns(message.header.stamp), pose)
    return tree


# ---------------------------------------------------------------------- messages out


def occupancy_percent(grid: OccupancyGrid) -> np.ndarray:
    """int8 ``[y, x]`` data of a grid for a ``nav_msgs/OccupancyGrid``: the per-cell
    occupancy in whole percent, -1 for unknown cells (the inverse of ``from_ros``)."""
    values = np.rint(100.0 * grid.occupancy).astype(np.int8)
    values[~grid.known] = -1
    return values


def check_bag_output(path, force: bool) -> Path:
    """The rosbag2 folder ``path``, checked before any work; with ``force`` an old
    one written there is removed.

    Raises
    ------
    FileExistsError
        A bag is there and ``force`` is False.
    ValueError
        Something other than a rosbag2 folder is there (never replaced).
    FileNotFoundError
        The folder that would hold it does not exist.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist; create it first")
    if path.is_file():
        raise ValueError(
            f"{path} is a file; the output is a rosbag2 folder (metadata.yaml + .mcap): "
            "give a new folder name"
        )
    if not path.is_dir():
        return path
    contents = list(path.iterdir())
    if contents and not all(p.is_file() and p.name.endswith(_BAG_FILES) for p in contents):
        raise ValueError(
            f"{path} is a folder holding other files than a rosbag2's; rangemi replaces only "
            "bags it could have written: give a new folder name"
        )
    refuse_overwrite(sorted(contents), force)
    for p in contents:
        p.unlink()
    path.rmdir()
    return path


class BagWriter:
    """A rosbag2 in MCAP storage (zstd chunks), written message by message (a context
    manager).

    Parameters
    ----------
    path : str or Path
        The bag's folder; it must not exist (see :func:`check_bag_output`).
        The MCAP file inside is ``path/<name>.mcap``.
    """

    def __init__(self, path):
        require_rosbags()
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

        self.path = Path(path)
        self._store = _typestore()
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        # MCAP's own zstd chunk compression: rviz2, Foxglove and ros2 bag read it as is
        self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._connections = {}
        self.counts: dict[str, int] = {}

    def __enter__(self) -> BagWriter:
        self._writer.open()
        return self

    def __exit__(self, exc_type, exc, traceback) -> None:
        self._writer.close()
        if exc_type is not None:  # nothing half-written is left behind
            for p in self.path.iterdir():
                p.unlink()
            self.path.rmdir()

    @property
    def mcap(self) -> Path:
        """The MCAP file of the bag."""
        return self.path / f"{self.path.name}.mcap"

    def _types(self, name: str):
        return self._store.types[name]

    def _header(self, stamp: int, frame: str):
        t = self._types
        sec, nanosec = divmod(int(stamp), 1_000_000_000)
        return t("std_msgs/msg/Header")(
            stamp=t("builtin_interfaces/msg/Time")(sec=sec, nanosec=nanosec), frame_id=frame
        )

    def _pose(self, x: float, y: float, z: float, yaw: float):
        t = self._types
        qx, qy, qz, qw = quaternion_from_yaw(yaw)
        return t("geometry_msgs/msg/Pose")(
            position=t("geometry_msgs/msg/Point")(x=float(x), y=float(y), z=float(z)),
            orientation=t("geometry_msgs/msg/Quaternion")(x=qx, y=qy, z=qz, w=qw),
        )

    def write(self, topic: str, time: int, message) -> None:
        """Write any message of the typestore on ``topic`` at record time ``time`` ns."""
        kind = message.__msgtype__
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._writer.add_connection(topic, kind, typestore=self._store)
            self._connections[topic] = connection
            self.counts[topic] = 0
        self._writer.write(connection, int(time), self._store.serialize_cdr(message, kind))
        self.counts[topic] += 1

    def write_grid(
        self, topic: str, time: int, stamp: int, frame: str, grid: OccupancyGrid, values, z=0.0
    ) -> None:
        """A ``nav_msgs/OccupancyGrid`` with ``grid``'s geometry and int8 ``values[y, x]``."""
        t = self._types
        rows, cols = grid.shape
        x, y = grid.origin
        info = t("nav_msgs/msg/MapMetaData")(
            map_load_time=self._header(stamp, frame).stamp,
            resolution=float(grid.resolution),
            width=cols,
            height=rows,
            origin=self._pose(x, y, z, grid.yaw),
        )
        data = np.ascontiguousarray(values, dtype=np.int8).ravel()
        message = t(OCCUPANCY_GRID)(header=self._header(stamp, frame), info=info, data=data)
        self.write(topic, time, message)

    def write_array(self, topic: str, time: int, array, labels) -> None:
        """A ``std_msgs/Float32MultiArray``: ``array`` row-major, one labelled dimension
        per axis (``size``, and ``stride`` = the product of the sizes from it on)."""
        t = self._types
        array = np.ascontiguousarray(array, dtype=np.float32)
        if len(labels) != array.ndim:
            raise ValueError(f"{len(labels)} labels for a {array.ndim}-D array")
        strides = np.cumprod(array.shape[::-1])[::-1]
        dims = [
            t("std_msgs/msg/MultiArrayDimension")(label=label, size=int(n), stride=int(s))
            for label, n, s in zip(labels, array.shape, strides, strict=True)
        ]
        layout = t("std_msgs/msg/MultiArrayLayout")(dim=dims, data_offset=0)
        self.write(topic, time, t(FLOAT_ARRAY)(layout=layout, data=array.ravel()))

    def write_pose(
        self, topic: str, time: int, stamp: int, frame: str, x: float, y: float, yaw: float, z=0.0
    ) -> None:
        """A ``geometry_msgs/PoseStamped`` at ``(x, y, z)`` facing ``yaw``."""
        message = self._types(POSE_STAMPED)(
            header=self._header(stamp, frame), pose=self._pose(x, y, z, yaw)
        )
        self.write(topic, time, message)
