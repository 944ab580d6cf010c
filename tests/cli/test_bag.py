"""``rangemi bag``: bags of every storage round-trip; replay; one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

import rangemi
from rangemi import ros
from rangemi.io.bags import FLOAT_ARRAY, BagReader
from tests import bagfiles as bf  # skips this module without rosbags
from tests.cli.test_commands import assert_one_line_error, run


@pytest.mark.parametrize("storage", bf.STORAGES)
def test_maps_of_every_storage_round_trip(capsys, tmp_path, storage):
    source = bf.write_bag(tmp_path / "in", storage, bf.map_records(2, origin=(0.5, 0.5, 0.25)))
    out = tmp_path / "out"
    status, stdout, _ = run(capsys, "bag", source, "-o", out, "--beams", 24, "--max-range", 1.5)
    assert status == 0
    assert f"wrote {out} (2 MI surfaces" in stdout and "out.mcap" in stdout
    maps = ros.read_maps(source)
    with BagReader(out / "out.mcap") as bag:
        raws = [np.asarray(m.data) for _, m in bag.messages("/mi_raw", FLOAT_ARRAY)]
        assert bag.topics["/next_best_view"][1] == 2
    for grid, raw in zip([m.grid for m in maps], raws, strict=True):
        expected = rangemi.mutual_information(grid, 24, max_range=1.5)
        np.testing.assert_allclose(raw.reshape(grid.shape), expected, rtol=2e-7, atol=1e-37)
    shown = ros.read_maps(out, "/mi")
    assert [m.grid.yaw for m in shown] == pytest.approx([0.25, 0.25], abs=1e-7)


def test_field_of_view_every_and_force(capsys, tmp_path):
    source = bf.write_bag(tmp_path / "in", "mcap", bf.map_records(3))
    out = tmp_path / "out"
    args = ("bag", source, "-o", out, "--beams", 24, "--fov", 90, "--orientations", 6)
    status, _, _ = run(capsys, *args, "--every", 2)
    assert status == 0
    with BagReader(out) as bag:
        assert bag.topics["/mi_yaw"] == (FLOAT_ARRAY, 2)
        ((_, raw), _) = list(bag.messages("/mi_raw", FLOAT_ARRAY))
    assert [(d.label, d.size) for d in raw.layout.dim] == [("height", 24), ("width", 36)]
    status, _, err = run(capsys, *args)
    assert_one_line_error(status, err, contains="--force")
    status, stdout, _ = run(capsys, *args, "--force", "--no-progress", "--all-yaws")
    assert status == 0 and "3 MI surfaces" in stdout
    with BagReader(out) as bag:
        assert "/mi_yaw" not in bag.topics
        (_, raw), *_ = bag.messages("/mi_raw", FLOAT_ARRAY)
        assert [(d.label, d.size) for d in raw.layout.dim] == [
            ("yaw", 6),
            ("height", 24),
            ("width", 36),
        ]


def test_replay_on_the_command_line(capsys, tmp_path):
    records, _ = bf.scan_records(5)
    source = bf.write_bag(tmp_path / "scans", "ros1", records)
    out = tmp_path / "out"
    status, stdout, _ = run(
        capsys, "bag", source, "--scan", "/scan", "-o", out, "--every", 2, "--beams", 24,
        "--resolution", 0.1, "--mapper", "exact", "--max-range", 4,
    )  # fmt: skip
    assert status == 0, stdout
    maps = ros.read_maps(out)
    assert len(maps) == 3 and maps[-1].grid.known.mean() > 0.3
    assert len(ros.read_maps(out, "/mi")) == 3


@pytest.mark.parametrize(
    ("args", "status", "contains"),
    [
        (("--topic", "/nope"), 1, "has no topic '/nope'; its topics: /map (nav_msgs/msg/Occ"),
        (("--scan", "/map"), 1, "holds nav_msgs/msg/OccupancyGrid, not sensor_msgs/msg/LaserScan"),
        (("--topic", "/map", "--scan", "/scan"), 2, "not both"),
        (("--odom", "/odom"), 2, "--odom goes with --scan"),
        (("--orientations", "4"), 2, "--orientations needs --fov"),
        (("--all-yaws",), 2, "--all-yaws goes with --fov"),
        (("--max-range", "-1"), 1, "--max-range must be > 0"),
    ],
)
def test_bad_requests_are_one_line(capsys, tmp_path, args, status, contains):
    source = bf.write_bag(tmp_path / "in", "mcap", bf.map_records(1))
    got, _, err = run(capsys, "bag", source, "-o", tmp_path / "out", *args)
    assert_one_line_error(got, err, status, contains)
    assert not (tmp_path / "out").exists()


def test_bad_bags_are_one_line(capsys, tmp_path):
    status, _, err = run(capsys, "bag", tmp_path / "none.bag", "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="bag not found")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)
    status, _, err = run(capsys, "bag", junk, "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="cannot read")
    records = bf.map_records(3)
    whole = bf.write_bag(tmp_path / "whole", "ros1", records)
    cut = tmp_path / "cut.bag"
    cut.write_bytes(whole.read_bytes()[:-300])
    status, _, err = run(capsys, "bag", cut, "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="cut.bag")
    empty = bf.write_bag(tmp_path / "empty", "mcap", [])
    status, _, err = run(capsys, "bag", empty, "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="holds no messages")
    assert not (tmp_path / "out").exists()


def test_replay_without_poses_says_what_to_pass(capsys, tmp_path):
    records, _ = bf.scan_records(2)
    source = bf.write_bag(tmp_path / "in", "mcap", [r for r in records if r[0] == "/scan"])
    status, _, err = run(capsys, "bag", source, "--scan", "/scan", "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="pass an odometry topic (--odom)")


def test_malformed_map_message_is_one_line(capsys, tmp_path):
    message = bf.occupancy_grid(np.zeros((2, 3), np.int8), 0.1, (0.0, 0.0, 0.0))
    message.data = np.array([0, 0, 0, 0, 0, 120], dtype=np.int8)
    bad = bf.write_bag(tmp_path / "bad", "mcap", [("/map", 1, message)])
    status, _, err = run(capsys, "bag", bad, "-o", tmp_path / "out")
    assert_one_line_error(status, err, contains="map message 0 of /map")
    assert not (tmp_path / "out").exists()
