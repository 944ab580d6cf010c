"""The Killian Court slice: the map against the structure of the real building, the replay."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import ndimage
from tests.io.test_g2o import SLICE

from rangemi.experiments.killian import (
    find_killian,
    killian_run,
    log_map,
    log_scans,
    map_window,
    write_killian,
)
from rangemi.io.g2o import read_laser_log


@pytest.fixture(scope="module")
def log():
    return read_laser_log(SLICE)


@pytest.fixture(scope="module")
def grid(log):
    return log_map(log, resolution=0.1, max_range=30.0)


def test_the_map_covers_what_the_scans_saw(log, grid):
    # the map just covers the scans (76.6 x 101.7 m); about 150 m of corridors around
    # one block, and what the scans see beyond: a tenth of the bounding box is known
    assert grid.shape == (766, 1017)
    assert 0.07 < grid.known.mean() < 0.13
    known = grid.known.sum() * grid.resolution**2
    assert 600 < known < 950  # m²
    # the robot stood in known free space (2 of the 300 poses in a cell a later scan hit:
    # a real building, with doors and people)
    cells = grid.world_to_cell(log.poses[:, :2])
    assert (grid.known[cells[:, 0], cells[:, 1]]).all()
    assert (grid.occupancy[cells[:, 0], cells[:, 1]] < 0.1).mean() > 0.98


def test_walls_are_where_the_scans_end(log, grid):
    scans = log_scans(log, 30.0)
    ends = np.concatenate([s.endpoints[s.hits] for s in scans])
    assert len(ends) > 45_000
    cells = grid.world_to_cell(ends)
    occupied = grid.known & (grid.occupancy > 0.5)
    near = ndimage.binary_dilation(occupied)  # a wall cell or its neighbour
    assert near[cells[:, 0], cells[:, 1]].mean() > 0.93  # 0.953 when written
    assert occupied[cells[:, 0], cells[:, 1]].mean() > 0.75  # 0.835
    # and the cells half way along the beams are free
    mids = np.concatenate([0.5 * (np.asarray(s.pose[:2]) + s.endpoints[s.hits]) for s in scans])
    m = grid.world_to_cell(mids)
    assert (grid.occupancy[m[:, 0], m[:, 1]] < 0.5).mean() > 0.99  # 0.9987


def test_corridors_are_narrow_and_walled(log, grid):
    # across the robot's heading, the first wall on each side: Killian's corridors are
    # a few metres wide, so both sides meet a wall within 4 m for most poses
    occupied = grid.known & (grid.occupancy > 0.5)
    widths = []
    for x, y, yaw in log.poses[::10]:
        sides = []
        for turn in (math.pi / 2, -math.pi / 2):
            d = np.arange(0.1, 8.0, 0.05)
            pts = np.stack([x + d * math.cos(yaw + turn), y + d * math.sin(yaw + turn)], axis=1)
            c = grid.world_to_cell(pts, check=False)
            hit = np.flatnonzero(occupied[c[:, 0], c[:, 1]])
            sides.append(d[hit[0]] if hit.size else np.inf)
        widths.append(sum(sides))
    widths = np.array(widths)
    assert np.mean(widths < 4.0) > 0.7  # 0.77
    assert 1.5 < np.median(widths) < 2.5  # 1.95 m


def test_the_window_is_a_piece_of_the_map(grid):
    x, y = grid.cell_to_world([300, 400])
    part = map_window(grid, x, y, 10.0)
    assert part.shape == (100, 100)
    assert np.array_equal(part.rate, grid.rate[250:350, 350:450])
    assert part.cell_to_world([50, 50]) == pytest.approx([x, y])
    edge = map_window(grid, *grid.cell_to_world([0, 0]), 10.0)
    assert edge.shape == (50, 50) and edge.origin == pytest.approx(grid.origin)


def test_replay_scores_the_robots_moves(log, tmp_path):
    steps, final = killian_run(
        log.slice(0, 80),
        every=20,
        resolution=0.25,
        beams=72,
        orientations=4,
        mi_range=6.0,
        window=30.0,
        keep={1},
    )
    assert [s.scan for s in steps] == [1, 21, 41]  # a step needs a pose 20 scans later
    for step in steps:
        assert 0.0 <= step.percentile <= 1.0 and step.candidates > 0
        assert step.view_information >= step.next_information > 0
        assert step.cells == 120 * 120 and step.seconds > 0 and step.cpu_seconds >= 0
        assert step.distance == pytest.approx(
            math.hypot(step.view[0] - step.next_pose[0], step.view[1] - step.next_pose[1])
        )
    assert steps[1].window is not None and steps[0].window is None
    assert np.nanmax(steps[1].information) == pytest.approx(steps[1].view_information)
    assert steps[2].next_pose == pytest.approx(tuple(log.poses[60]))
    paths = write_killian(steps, final, log.slice(0, 80), tmp_path, settings={"every": 20})
    assert [p.name for p in paths] == ["killian_map.png", "killian_step21.png", "killian.json"]
    numbers = json.loads(paths[-1].read_text())
    assert numbers["next_move"]["steps"] == 3 and numbers["map"]["resolution"] == 0.25
    with pytest.raises(FileExistsError, match="--force"):
        write_killian(steps, final, log, tmp_path, settings={"every": 20})


def test_finding_the_log(tmp_path, monkeypatch):
    assert find_killian(SLICE) == SLICE
    with pytest.raises(FileNotFoundError, match="laser log not found"):
        find_killian(tmp_path / "none.g2o")
    import sys

    monkeypatch.setitem(sys.modules, "rtbdata", None)
    with pytest.raises(FileNotFoundError, match="pip install rtb-data"):
        find_killian()
