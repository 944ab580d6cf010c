"""ROS bags written for the tests with rosbags (independent of rangemi's writer).

``write_bag(path, storage, records)`` writes ``records`` — ``(topic, time_ns,
message)`` — as a ROS 1 ``.bag`` (``storage="ros1"``) or a rosbag2 folder in
``"sqlite3"`` or ``"mcap"`` storage. The message builders take plain numbers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

rosbags = pytest.importorskip(
    "rosbags", reason='the ROS bag tests need rosbags (pip install "rangemi[ros]")'
)

from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types
STORAGES = ("ros1", "sqlite3", "mcap")


def _time(ns: int):
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def header(ns: int, frame: str):
    return T["std_msgs/msg/Header"](stamp=_time(ns), frame_id=frame)


def quaternion(yaw: float):
    return T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def pose(x: float, y: float, yaw: float, z: float = 0.0):
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z)),
        orientation=quaternion(yaw),
    )


def occupancy_grid(values, resolution, origin, stamp=0, frame="map"):
    """``values[y, x]`` int8 (-1 unknown, 0..100), origin ``(x, y, yaw)``."""
    values = np.asarray(values, dtype=np.int8)
    rows, cols = values.shape
    info = T["nav_msgs/msg/MapMetaData"](
        map_load_time=_time(stamp),
        resolution=float(resolution),
        width=cols,
        height=rows,
        origin=pose(*origin),
    )
    return T["nav_msgs/msg/OccupancyGrid"](
        header=header(stamp, frame), info=info, data=values.ravel().copy()
    )


def laser_scan(ranges, angle_min, angle_increment, range_max, stamp, frame="laser", range_min=0.05):
    ranges = np.asarray(ranges, dtype=np.float32)
    return T["sensor_msgs/msg/LaserScan"](
        header=header(stamp, frame),
        angle_min=float(angle_min),
        angle_max=float(angle_min + angle_increment * (ranges.size - 1)),
        angle_increment=float(angle_increment),
        time_increment=0.0,
        scan_time=0.0,
        range_min=float(range_min),
        range_max=float(range_max),
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def transform(parent, child, stamp, x, y, yaw):
    return T["geometry_msgs/msg/TransformStamped"](
        header=header(stamp, parent),
        child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=0.0),
            rotation=quaternion(yaw),
        ),
    )


def tf_message(*transforms):
    return T["tf2_msgs/msg/TFMessage"](transforms=list(transforms))


def odometry(parent, child, stamp, x, y, yaw):
    covariance = np.zeros(36, dtype=np.float64)
    vector = T["geometry_msgs/msg/Vector3"]
    return T["nav_msgs/msg/Odometry"](
        header=header(stamp, parent),
        child_frame_id=child,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(x, y, yaw), covariance=covariance),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](
                linear=vector(x=0.0, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=0.0)
            ),
            covariance=covariance,
        ),
    )


def write_bag(path, storage: str, records):
    """Write ``records`` (``(topic, time_ns, message)``) and return the bag's path."""
    path = path.with_suffix(".bag") if storage == "ros1" else path
    if storage == "ros1":
        writer, serialize = Writer1(path), STORE.serialize_ros1
    else:
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer, serialize = Writer(path, version=9, storage_plugin=plugin), STORE.serialize_cdr
    connections = {}
    with writer:
        for topic, time, message in records:
            kind = message.__msgtype__
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, kind, typestore=STORE)
            writer.write(connections[topic], int(time), serialize(message, kind))
    return path


# ---------------------------------------------------------------------- scenes


def room_values(rows: int = 24, cols: int = 36) -> np.ndarray:
    """An OccupancyGrid's int8 ``[y, x]``: a walled room, a half wall, unknown beyond."""
    values = np.full((rows, cols), -1, dtype=np.int8)
    values[2:-2, 2:-10] = 0
    values[2, 2:-10] = values[-3, 2:-10] = 100
    values[2:-2, 2] = values[2:-2, -11] = 100
    values[2 : rows // 2, cols // 2] = 100
    values[5, 5] = 60  # a cell of uncertain occupancy
    return values


def map_records(count: int = 3, origin=(1.0, -2.0, 0.0), resolution=0.1, frame="map"):
    """``count`` maps on ``/map``, one a second from t = 1 s, growing a room."""
    records = []
    for i in range(count):
        values = room_values()
        values[:, values.shape[1] - 10 + 3 * i :] = -1  # the known part grows
        stamp = (i + 1) * 1_000_000_000
        records.append(("/map", stamp, occupancy_grid(values, resolution, origin, stamp, frame)))
    return records


def scan_world():
    """The ground truth the scans see: a 4 x 6 m room of 0.1 m cells with a wall and door."""
    from rangemi.explore.world import World

    occupied = np.zeros((40, 60), dtype=bool)
    occupied[[0, -1], :] = True
    occupied[:, [0, -1]] = True
    occupied[:25, 35] = True  # a wall with a 1.4 m door above it
    return World(occupied, 0.1, (0.0, 0.0))


#: Where the scanner sits on the robot (x, y, yaw in base_link).
LASER_OFFSET = (0.1, 0.05, 0.0)
SECOND = 1_000_000_000


def base_pose(t: float):
    """The robot's (x, y, yaw) in odom at time ``t`` seconds: linear in t."""
    return 1.0 + 0.4 * t, 2.0 + 0.05 * t, 0.1 * t


def scan_records(count: int = 10, *, fov=1.5 * math.pi, beams=120, max_range=4.0, odom=False):
    """LaserScans of :func:`scan_world` from a robot driving right, with /tf or odometry.

    Returns the records and the true scanner poses. Transforms every 0.5 s from
    t = 0: odom -> base_link on /tf and a static base_link -> laser, or (with
    ``odom``) only odometry on /odom, the scanner then at the robot's centre;
    scans at t = 0.25 + 0.5 k (between two transforms).
    """
    from rangemi.explore.sensor import RangeSensor
    from rangemi.io.transforms import compose

    world = scan_world()
    sensor = RangeSensor(beams=beams, fov=fov, max_range=max_range)
    records = []
    if not odom:
        static = tf_message(transform("base_link", "laser", 0, *LASER_OFFSET))
        records.append(("/tf_static", 0, static))
    for k in range(count + 1):
        t = 0.5 * k
        stamp = int(t * SECOND)
        if odom:
            records.append(("/odom", stamp, odometry("odom", "base_link", stamp, *base_pose(t))))
        else:
            records.append(
                ("/tf", stamp, tf_message(transform("odom", "base_link", stamp, *base_pose(t))))
            )
    poses = []
    for k in range(count):
        t = 0.25 + 0.5 * k
        pose = compose(base_pose(t), LASER_OFFSET if not odom else (0.0, 0.0, 0.0))
        scan = sensor.scan(world, pose)
        ranges = np.where(scan.hits, scan.ranges, np.inf)
        start = -fov / 2 + fov / (2 * beams)
        stamp = int(t * SECOND)
        records.append(("/scan", stamp, laser_scan(ranges, start, fov / beams, max_range, stamp)))
        poses.append(pose)
    records.sort(key=lambda r: r[1])
    return records, poses


def laser_log_records(log, *, frame="laser", base="base_link", odom="odom"):
    """A :class:`rangemi.io.g2o.LaserLog` as bag records: a LaserScan per scan and, at
    the same stamp, the pose on /tf (``odom -> base_link``; the laser at the base)."""
    records = [("/tf_static", 0, tf_message(transform(base, frame, 0, 0.0, 0.0, 0.0)))]
    step = float(log.angles[1] - log.angles[0])
    for pose, ranges, seconds in zip(log.poses, log.ranges, log.stamps, strict=True):
        stamp = int(round(seconds * 1e9))
        records.append(("/tf", stamp, tf_message(transform(odom, base, stamp, *pose))))
        scan = laser_scan(ranges, log.angles[0], step, log.max_range, stamp, frame, 0.0)
        records.append(("/scan", stamp, scan))
    return records
