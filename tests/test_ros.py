"""rangemi.ros: MI of the maps in a bag, LaserScans replayed into maps, re-read and checked."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

import rangemi
from rangemi import ros
from rangemi.defaults import BAG
from rangemi.explore.mapping import InverseSensorModel, MapBuilder
from rangemi.io.bags import BagReader, grid_from_message
from tests import bagfiles as bf  # skips this module without rosbags

BEAMS = 32


def _messages(path, topic, kind):
    with BagReader(path) as bag:
        return list(bag.messages(topic, kind))


def _output(path):
    """Every message of the three MI topics, by topic."""
    with BagReader(path) as bag:
        return {topic: list(bag.messages(topic, kind)) for topic, (kind, _) in bag.topics.items()}


@pytest.mark.parametrize("storage", bf.STORAGES)
def test_bag_mi_writes_the_api_result(tmp_path, storage):
    yaw = 0.3
    source = bf.write_bag(tmp_path / "in", storage, bf.map_records(2, origin=(1.0, -2.0, yaw)))
    calls = []
    out = ros.bag_mi(
        source, tmp_path / "out", beams=BEAMS, max_range=2.0, progress=lambda *a: calls.append(a)
    )
    assert out.counts == {"/mi": 2, "/mi_raw": 2, "/next_best_view": 2}
    assert out.mcap == tmp_path / "out" / "out.mcap"
    assert calls == [(1, 2, "maps"), (2, 2, "maps")]
    assert len(out.seconds) == 2
    maps = ros.read_maps(source)
    got = _output(out.path)
    for k, source_map in enumerate(maps):
        grid = source_map.grid
        expected = rangemi.mutual_information(grid, BEAMS, max_range=2.0)
        time, raw = got["/mi_raw"][k]
        assert time == source_map.time
        assert [(d.label, d.size) for d in raw.layout.dim] == [("height", 24), ("width", 36)]
        values = np.asarray(raw.data).reshape(grid.shape)
        np.testing.assert_allclose(values, expected, rtol=2e-7, atol=1e-37)
        # /mi: the same geometry, stamp and frame; 0..100 of the maximum
        _, mi = got["/mi"][k]
        shown = grid_from_message(mi)
        assert (shown.stamp, shown.frame) == (source_map.stamp, "map")
        assert shown.grid.yaw == pytest.approx(yaw, abs=1e-7)
        assert shown.grid.origin == pytest.approx(grid.origin)
        assert np.array_equal(
            np.asarray(mi.data).reshape(grid.shape), np.rint(100 * expected / expected.max())
        )
        # /next_best_view: the centre of the best known free cell, in the rotated map
        _, view = got["/next_best_view"][k]
        free = grid.known & (grid.occupancy < 0.5)
        row, col = np.unravel_index(np.where(free, expected, -np.inf).argmax(), grid.shape)
        c, s = math.cos(yaw), math.sin(yaw)
        u, v = (col + 0.5) * 0.1, (row + 0.5) * 0.1
        assert (view.pose.position.x, view.pose.position.y) == pytest.approx(
            (1.0 + c * u - s * v, -2.0 + s * u + c * v), abs=1e-6
        )
        assert view.header.frame_id == "map" and view.pose.orientation.w == 1.0


def test_field_of_view_and_best_yaw(tmp_path):
    yaw = -0.5
    source = bf.write_bag(tmp_path / "in", "mcap", bf.map_records(3, origin=(0.0, 0.0, yaw)))
    sensor = {"beams": BEAMS, "fov": math.pi / 2, "orientations": 8}
    out = ros.bag_mi(source, tmp_path / "out", every=2, **sensor)
    maps = ros.read_maps(source, every=2)
    assert [m.stamp for m in maps] == [1_000_000_000, 3_000_000_000]
    got = _output(out.path)
    assert out.counts == {"/mi": 2, "/mi_raw": 2, "/mi_yaw": 2, "/next_best_view": 2}
    grid = maps[1].grid
    views = rangemi.mutual_information(grid, BEAMS, fov=math.pi / 2, orientations=8)
    best, yaws = rangemi.best_view(views, rangemi.orientation_yaws(BEAMS, 8))
    # /mi_raw: the best yaw's MI; /mi_yaw: that yaw in the map's frame (the origin's yaw added)
    _, raw = got["/mi_raw"][1]
    assert [d.label for d in raw.layout.dim] == ["height", "width"]
    # float32: 7 digits, and values below its smallest normal (1e-38) flush to 0
    values = np.asarray(raw.data).reshape(best.shape)
    np.testing.assert_allclose(values, best, rtol=2e-7, atol=1e-37)
    _, heading = got["/mi_yaw"][1]
    heading = np.asarray(heading.data).reshape(best.shape)
    assert np.cos(heading - (yaw + yaws)) == pytest.approx(1.0, abs=1e-6)
    assert (np.abs(heading) <= math.pi + 1e-6).all()
    nbv = ros.next_best_view(grid, views, rangemi.orientation_yaws(BEAMS, 8))
    assert nbv.information == best[nbv.cell]
    _, pose = got["/next_best_view"][1]
    q = pose.pose.orientation
    assert math.cos(2 * math.atan2(q.z, q.w) - (yaw + yaws[nbv.cell])) == pytest.approx(1.0)
    _, mi = got["/mi"][1]
    assert np.asarray(mi.data).max() == 100
    # every yaw on request: [yaw, y, x], no /mi_yaw
    out = ros.bag_mi(source, tmp_path / "all", every=2, all_yaws=True, **sensor)
    assert "/mi_yaw" not in out.counts
    _, raw = _output(out.path)["/mi_raw"][1]
    assert [d.label for d in raw.layout.dim] == ["yaw", "height", "width"]
    np.testing.assert_allclose(
        np.asarray(raw.data).reshape(views.shape), views, rtol=2e-7, atol=1e-37
    )


def test_next_best_view_stands_in_known_free_space():
    p = np.full((10, 10), np.nan)
    p[2:5, 2:5] = 0.0
    p[3, 3] = 0.9
    grid = rangemi.OccupancyGrid.from_occupancy(p, 0.5)
    mi = np.arange(100.0).reshape(10, 10)  # largest in the unknown corner
    view = ros.next_best_view(grid, mi)
    assert view.cell == (4, 4) and view.information == 44.0
    assert (view.x, view.y) == pytest.approx((2.25, 2.25))
    unknown = rangemi.OccupancyGrid.from_occupancy(np.full((3, 3), np.nan), 1.0)
    assert ros.next_best_view(unknown, np.arange(9.0).reshape(3, 3)).cell == (2, 2)


@pytest.mark.parametrize("odom", [False, True])
def test_read_scans_places_them_at_their_stamps(tmp_path, odom):
    records, poses = bf.scan_records(6, odom=odom)
    path = bf.write_bag(tmp_path / "scans", "mcap", records)
    log = ros.read_scans(path, odom="/odom" if odom else None, max_range=3.0)
    assert log.frame == "odom" and log.dropped == 0 and len(log.scans) == 6
    for stamped, pose in zip(log.scans, poses, strict=True):
        assert stamped.scan.pose == pytest.approx(pose, abs=1e-9)
        assert stamped.scan.ranges.max() <= 3.0
    assert log.scans[1].stamp == int(0.75 * bf.SECOND)


def test_scans_outside_the_transforms_are_dropped(tmp_path):
    records, _ = bf.scan_records(4)
    late = bf.laser_scan(np.ones(10), -1.0, 0.2, 4.0, stamp=10 * bf.SECOND)
    path = bf.write_bag(tmp_path / "late", "sqlite3", [*records, ("/scan", 10 * bf.SECOND, late)])
    log = ros.read_scans(path)
    assert (len(log.scans), log.dropped) == (4, 1)


def test_scan_errors(tmp_path):
    records, _ = bf.scan_records(2)
    no_tf = [r for r in records if r[0] == "/scan"]
    path = bf.write_bag(tmp_path / "notf", "mcap", no_tf)
    with pytest.raises(ValueError, match=r"no /tf .* pass an odometry topic \(--odom\)"):
        ros.read_scans(path)
    elsewhere = [r for r in records if r[0] != "/tf_static"]
    path = bf.write_bag(tmp_path / "nolaser", "mcap", elsewhere)
    with pytest.raises(ValueError, match="no transform reaches the scans' frame 'laser'"):
        ros.read_scans(path)


@pytest.mark.parametrize("storage", ["ros1", "mcap"])
def test_replay_builds_the_map_and_its_mi(tmp_path, storage):
    records, _ = bf.scan_records(9)
    path = bf.write_bag(tmp_path / "scans", storage, records)
    out = ros.replay(
        path, tmp_path / "out", every=4, resolution=0.1, mapper="exact", beams=BEAMS, max_range=4.0
    )
    assert out.counts == {"/map": 3, "/mi": 3, "/mi_raw": 3, "/next_best_view": 3}
    maps = ros.read_maps(out.path)
    assert [m.stamp for m in maps] == [int((0.25 + 0.5 * k) * bf.SECOND) for k in (0, 4, 8)]
    assert {m.frame for m in maps} == {"odom"}
    # the same map as the mapper fed the same scans, after scans 1, 5 and 9
    log = ros.read_scans(path, max_range=4.0)
    first = maps[0].grid
    builder = MapBuilder(ros.empty_map([s.scan for s in log.scans], 0.1), None)
    for k, stamped in enumerate(log.scans):
        builder.add(stamped.scan)
        if k % 4 == 0:
            expected = builder.grid
            got = maps[k // 4].grid
            assert np.array_equal(got.known, expected.known)
            assert np.array_equal(got.occupancy[got.known], expected.occupancy[expected.known])
    assert first.origin == pytest.approx(builder.grid.origin)
    # the map agrees with the world it saw (cells of 0.1 m on the same lattice)
    world = bf.scan_world()
    last = maps[-1].grid
    ox, oy = np.rint(last.origin / 0.1).astype(int)
    rows, cols = last.shape
    truth = np.ones((rows, cols), dtype=bool)  # outside the world: walls
    ys, xs = np.mgrid[oy : oy + rows, ox : ox + cols]
    inside = (ys >= 0) & (ys < 40) & (xs >= 0) & (xs < 60)
    truth[inside] = world.occupied[ys[inside], xs[inside]]
    occupied = last.known & (last.occupancy > 0.5)
    free = last.known & ~occupied
    assert not truth[free].any()  # nothing mapped free is a wall
    # a wall is mapped in its cell or, where a float32 range ends a hair short, the one before
    near_wall = ndimage.binary_dilation(truth)
    assert near_wall[occupied].all()
    assert truth[occupied].mean() > 0.3
    assert last.known.mean() > 0.4
    # /mi_raw is the MI of the /map written beside it
    (_, raw), *_ = _messages(out.path, "/mi_raw", "std_msgs/msg/Float32MultiArray")
    np.testing.assert_allclose(
        np.asarray(raw.data).reshape(first.shape),
        rangemi.mutual_information(first, BEAMS, max_range=4.0),
        rtol=2e-7,
        atol=1e-37,
    )


def test_replay_log_odds_and_odometry(tmp_path):
    records, poses = bf.scan_records(6, odom=True)
    path = bf.write_bag(tmp_path / "odom", "sqlite3", records)
    out = ros.replay(path, tmp_path / "out", odom="/odom", every=6, resolution=0.1, beams=BEAMS)
    (grid,) = [m.grid for m in ros.read_maps(out.path)]
    values = set(np.rint(100 * grid.occupancy[grid.known]).astype(int))
    # log-odds from the unknown prior (3 m mean free path, 0.1 m cells): a cell seen once
    # free or hit once is at these percentages; walls hit by every scan pass 50 %
    logit = math.log(math.expm1(0.1 / 3.0))
    model = InverseSensorModel(BAG["p_free"], BAG["p_occupied"], BAG["clamp"])
    once = [logit + model.l_free, logit + model.l_occupied]
    assert {round(100 / (1 + math.exp(-v))) for v in once} <= values
    assert max(values) > 50 and max(values) < 100
    x, y, _ = poses[0]
    assert grid.occupancy[tuple(grid.world_to_cell([[x, y]])[0])] < 0.05  # where it stood


def test_replay_refuses_bad_settings_before_reading(tmp_path):
    with pytest.raises(ValueError, match="mapper must be one of"):
        ros.replay(tmp_path / "missing", tmp_path / "out", mapper="magic")
    with pytest.raises(ValueError, match="every"):
        ros.bag_mi(tmp_path / "missing", tmp_path / "out", every=0)
    records, _ = bf.scan_records(2)
    path = bf.write_bag(tmp_path / "scans", "mcap", records)
    with pytest.raises(ValueError, match="coarser resolution"):
        ros.replay(path, tmp_path / "out", resolution=1e-4)
    assert not (tmp_path / "out").exists()


def test_existing_output_is_refused_before_any_work(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "metadata.yaml").write_text("x")
    with pytest.raises(FileExistsError, match="--force"):
        ros.bag_mi(tmp_path / "not-read-at-all.bag", tmp_path / "out")
    source = bf.write_bag(tmp_path / "in", "mcap", bf.map_records(1))
    ros.bag_mi(source, tmp_path / "out", beams=BEAMS, force=True)
    assert len(ros.read_maps(tmp_path / "out", "/mi")) == 1


def test_replaying_the_killian_slice_as_a_bag_gives_its_map(tmp_path):
    from rangemi.experiments.killian import log_map
    from rangemi.io.g2o import read_laser_log
    from tests.io.test_g2o import SLICE

    log = read_laser_log(SLICE).slice(0, 120)
    path = bf.write_bag(tmp_path / "killian", "ros1", bf.laser_log_records(log))
    out = ros.replay(path, tmp_path / "out", every=119, resolution=0.2, max_range=30.0, beams=BEAMS)
    *_, last = ros.read_maps(out.path)
    assert last.frame == "odom" and last.stamp == int(round(log.stamps[119] * 1e9))
    direct = log_map(log, resolution=0.2, max_range=30.0)
    # the same lattice (both origins are whole cells); the replay's map has a cell more
    # on every side
    dx, dy = np.rint((direct.origin - last.grid.origin) / 0.2).astype(int)
    rows, cols = direct.shape
    replayed = last.grid
    part = (slice(dy, dy + rows), slice(dx, dx + cols))
    assert (dx, dy) == (1, 1) and replayed.known[part].sum() == replayed.known.sum()
    known = replayed.known[part]
    assert (known == direct.known).mean() > 0.999  # float32 ranges: a few cells differ
    walls = direct.known & (direct.occupancy > 0.5)
    assert (replayed.occupancy[part][walls] > 0.5).mean() > 0.99
