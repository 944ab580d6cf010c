"""Reading and writing ROS bags: message semantics, every storage, errors, overwriting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rangemi import OccupancyGrid
from rangemi.io.bags import (
    LASER_SCAN,
    OCCUPANCY_GRID,
    BagReader,
    BagWriter,
    check_bag_output,
    grid_from_message,
    laser_scan,
    occupancy_percent,
    transforms_of,
)
from tests import bagfiles as bf  # skips this module without rosbags


@pytest.mark.parametrize("storage", bf.STORAGES)
def test_every_storage_reads_the_same_maps(tmp_path, storage):
    path = bf.write_bag(tmp_path / "in", storage, bf.map_records(2, origin=(1.0, -2.0, 0.4)))
    with BagReader(path) as bag:
        assert bag.topics == {"/map": (OCCUPANCY_GRID, 2)}
        got = [grid_from_message(m, t) for t, m in bag.messages("/map", OCCUPANCY_GRID)]
    values = bf.room_values()
    values[:, -10:] = -1
    expected = OccupancyGrid.from_ros(values, 36, 24, 0.1, [1.0, -2.0, 0.4])
    assert got[0].grid.shape == (24, 36)
    assert np.array_equal(got[0].grid.known, expected.known)
    assert np.allclose(got[0].grid.rate, expected.rate, rtol=1e-6)  # resolution is float32
    assert got[0].grid.yaw == pytest.approx(0.4, abs=1e-7)
    assert got[0].grid.origin == pytest.approx([1.0, -2.0])
    assert (got[0].stamp, got[0].time, got[0].frame) == (1_000_000_000, 1_000_000_000, "map")
    assert got[1].stamp == 2_000_000_000


def test_grid_semantics_match_from_ros():
    values = np.array([[-1, 0, 100], [50, 0, 100]], dtype=np.int8)
    message = bf.occupancy_grid(values, 0.5, (2.0, 3.0, math.pi / 2), stamp=7, frame="/world")
    read = grid_from_message(message, 11, unknown=2.0)
    assert read.grid.yaw == pytest.approx(math.pi / 2, abs=1e-15)
    assert read.grid == OccupancyGrid.from_ros(values, 3, 2, 0.5, [2.0, 3.0, read.grid.yaw], 2.0)
    assert (read.stamp, read.time, read.frame) == (7, 11, "world")
    # row 0 at the origin, turned by the yaw: cell [0, 1] lies at (2 - 0.25, 3 + 0.75)
    assert read.grid.cell_to_world([0, 1]) == pytest.approx([1.75, 3.75])
    assert np.array_equal(occupancy_percent(read.grid), values)


def test_a_malformed_grid_is_refused():
    message = bf.occupancy_grid(np.zeros((2, 3), np.int8), 0.1, (0, 0, 0))
    message.info.width = 4
    with pytest.raises(ValueError, match="width"):
        grid_from_message(message)


def test_laser_scans_keep_their_layout():
    message = bf.laser_scan([1.0, np.inf, 2.0], -0.5, 0.25, 8.0, stamp=42, frame="/laser")
    data = laser_scan(message, 43)
    assert data.angles == pytest.approx([-0.5, -0.25, 0.0])
    assert data.ranges[1] == np.inf and data.range_max == 8.0 and data.range_min == 0.05
    assert (data.stamp, data.frame, data.time) == (42, "laser", 43)
    empty = bf.laser_scan([], 0.0, 0.1, 8.0, stamp=1)
    with pytest.raises(ValueError, match="0 beams"):
        laser_scan(empty)


@pytest.mark.parametrize("storage", ["ros1", "mcap"])
def test_transforms_from_tf_and_odometry(tmp_path, storage):
    records, poses = bf.scan_records(4)
    path = bf.write_bag(tmp_path / "tf", storage, records)
    with BagReader(path) as bag:
        tree = transforms_of(bag)
        assert tree.root("laser") == "odom"
        for k, pose in enumerate(poses):
            stamp = int((0.25 + 0.5 * k) * bf.SECOND)
            assert tree.pose("laser", stamp) == pytest.approx(pose, abs=1e-9)
    records, poses = bf.scan_records(4, odom=True)
    path = bf.write_bag(tmp_path / "odom", storage, records)
    with BagReader(path) as bag:
        tree = transforms_of(bag, odometry="/odom")
        assert tree.pose("base_link", int(0.75 * bf.SECOND)) == pytest.approx(poses[1], abs=1e-9)


def test_reader_errors_are_one_sentence(tmp_path):
    with pytest.raises(FileNotFoundError, match="bag not found"):
        BagReader(tmp_path / "missing.bag")
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag at all" * 20)
    with pytest.raises(ValueError, match=r"cannot read .* as a ROS bag"), BagReader(junk):
        pass
    (tmp_path / "folder").mkdir()
    with pytest.raises(ValueError, match=r"without metadata\.yaml"), BagReader(tmp_path / "folder"):
        pass
    text = tmp_path / "map.yaml"
    text.write_text("image: x.pgm\n")
    with pytest.raises(ValueError, match="not a ROS bag"), BagReader(text):
        pass


def test_empty_bag_and_wrong_topics(tmp_path):
    with BagWriter(tmp_path / "empty"):
        pass
    with pytest.raises(ValueError, match="no messages"), BagReader(tmp_path / "empty"):
        pass
    path = bf.write_bag(tmp_path / "maps", "mcap", bf.map_records(1))
    with BagReader(path) as bag:
        with pytest.raises(ValueError, match=r"no topic '/scan'; its topics: /map \(nav_msgs"):
            list(bag.messages("/scan", LASER_SCAN))
        with pytest.raises(ValueError, match="holds nav_msgs/msg/OccupancyGrid, not sensor"):
            list(bag.messages("/map", LASER_SCAN))


def test_a_truncated_bag_is_a_clear_error(tmp_path):
    records = bf.map_records(3)
    path = bf.write_bag(tmp_path / "whole", "ros1", records)
    cut = tmp_path / "cut.bag"
    data = path.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cut\.bag"), BagReader(cut) as bag:
        list(bag.messages("/map", OCCUPANCY_GRID))


def test_writer_round_trip_and_layout(tmp_path):
    grid = OccupancyGrid.from_ros(bf.room_values(), 36, 24, 0.1, [1.0, 2.0, 0.3])
    array = np.arange(2 * 3 * 4, dtype=np.float32).reshape(2, 3, 4)
    with BagWriter(tmp_path / "out") as writer:
        writer.write_grid("/g", 5, 4, "map", grid, occupancy_percent(grid), z=0.5)
        writer.write_array("/a", 5, array, ("yaw", "height", "width"))
        writer.write_pose("/p", 5, 4, "map", 1.0, 2.0, 0.7)
    assert writer.mcap == tmp_path / "out" / "out.mcap" and writer.mcap.is_file()
    with BagReader(writer.mcap) as bag:
        ((_, g),) = bag.messages("/g", OCCUPANCY_GRID)
        ((_, a),) = bag.messages("/a", "std_msgs/msg/Float32MultiArray")
        ((_, p),) = bag.messages("/p", "geometry_msgs/msg/PoseStamped")
    back = grid_from_message(g)
    assert np.array_equal(occupancy_percent(back.grid), bf.room_values())
    assert back.z == 0.5 and back.grid.yaw == pytest.approx(0.3)
    assert [(d.label, d.size, d.stride) for d in a.layout.dim] == [
        ("yaw", 2, 24),
        ("height", 3, 12),
        ("width", 4, 4),
    ]
    assert np.array_equal(np.asarray(a.data).reshape(2, 3, 4), array)
    assert 2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w) == pytest.approx(0.7)


def test_output_checks(tmp_path):
    assert check_bag_output(tmp_path / "new", False) == tmp_path / "new"
    with pytest.raises(FileNotFoundError, match="does not exist"):
        check_bag_output(tmp_path / "no" / "bag", False)
    with BagWriter(tmp_path / "old") as writer:
        writer.write_pose("/p", 1, 1, "map", 0.0, 0.0, 0.0)
    with pytest.raises(FileExistsError, match="--force"):
        check_bag_output(tmp_path / "old", False)
    check_bag_output(tmp_path / "old", True)
    assert not (tmp_path / "old").exists()
    other = tmp_path / "photos"
    other.mkdir()
    (other / "cat.jpg").write_bytes(b"")
    with pytest.raises(ValueError, match="other files"):
        check_bag_output(other, True)
    assert (other / "cat.jpg").exists()
    with pytest.raises(ValueError, match="is a file"):
        check_bag_output(other / "cat.jpg", True)


def test_a_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError), BagWriter(tmp_path / "half") as writer:
        writer.write_pose("/p", 1, 1, "map", 0.0, 0.0, 0.0)
        raise RuntimeError("stop")
    assert not (tmp_path / "half").exists()


def test_foxglove_reads_the_mcap(tmp_path):
    """The MCAP file through Foxglove's own reader (mcap + mcap-ros2-support), not rosbags."""
    pytest.importorskip("mcap_ros2", reason="needs mcap-ros2-support (in the test extra)")
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    grid = OccupancyGrid.from_ros(bf.room_values(), 36, 24, 0.1, [1.0, 2.0, 0.3])
    array = np.linspace(0, 1, 24 * 36, dtype=np.float32).reshape(24, 36)
    with BagWriter(tmp_path / "out") as writer:
        writer.write_grid("/mi", 7, 6, "map", grid, occupancy_percent(grid))
        writer.write_array("/mi_raw", 7, array, ("height", "width"))
        writer.write_pose("/next_best_view", 7, 6, "map", 1.5, 2.5, 0.7)
    with writer.mcap.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {
            c.topic: (summary.schemas[c.schema_id].name, c.message_encoding)
            for c in summary.channels.values()
        }
        got = {ch.topic: (m.log_time, msg) for _, ch, m, msg in reader.iter_decoded_messages()}
    assert schemas == {
        "/mi": ("nav_msgs/msg/OccupancyGrid", "cdr"),
        "/mi_raw": ("std_msgs/msg/Float32MultiArray", "cdr"),
        "/next_best_view": ("geometry_msgs/msg/PoseStamped", "cdr"),
    }
    time, mi = got["/mi"]
    assert time == 7 and mi.header.frame_id == "map" and mi.header.stamp.nanosec == 6
    assert (mi.info.width, mi.info.height) == (36, 24)
    assert 2 * math.atan2(mi.info.origin.orientation.z, mi.info.origin.orientation.w) == (
        pytest.approx(0.3)
    )
    assert np.array_equal(np.array(mi.data, dtype=np.int8).reshape(24, 36), bf.room_values())
    _, raw = got["/mi_raw"]
    assert np.array_equal(np.array(raw.data, dtype=np.float32).reshape(24, 36), array)
    _, view = got["/next_best_view"]
    assert (view.pose.position.x, view.pose.position.y) == (1.5, 2.5)
