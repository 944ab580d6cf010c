"""The simulated range sensor against hand-computed ranges and a slab-test twin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi.explore.sensor import RangeSensor
from rangemi.explore.world import World
from tests.reference.raycasting import reference_range
from tests.tolerances import CROSSING_EPS, NOISE_STD_RTOL, RANGE_ATOL


def _room():
    """10 x 10 cells of 0.5 m, origin (-1, 2); a wall column at ix = 7 (x in [2.5, 3))."""
    occ = np.zeros((10, 10), bool)
    occ[:, 7] = True
    return World(occ, 0.5, (-1.0, 2.0))


def test_hand_computed_ranges():
    w = _room()
    s = RangeSensor(beams=4, max_range=20.0)  # yaw 0: beams at 0, 90, 180, 270 degrees
    scan = s.scan(w, (0.25, 3.25, 0.0))
    # east: the wall face at x = 2.5; north: the map edge at y = 7; west: edge x = -1;
    # south: edge y = 2
    assert scan.ranges == pytest.approx([2.25, 3.75, 1.25, 1.25], abs=RANGE_ATOL)
    assert scan.hits.tolist() == [True] * 4
    # a 45-degree beam from (0.25, 3.25) meets the wall face x = 2.5 at y = 5.5
    s = RangeSensor(beams=8, max_range=20.0)
    scan = s.scan(w, (0.25, 3.25, 0.0))
    assert scan.ranges[1] == pytest.approx(2.25 * math.sqrt(2), abs=RANGE_ATOL)
    assert scan.endpoints[1] == pytest.approx([2.5, 5.5], abs=RANGE_ATOL)


def test_max_range_means_no_hit():
    w = _room()
    scan = RangeSensor(beams=4, max_range=1.0).scan(w, (0.25, 3.25, 0.0))
    assert scan.ranges.tolist() == [1.0] * 4
    assert not scan.hits.any()
    # exactly at the wall distance the beam still hits nothing inside its range
    scan = RangeSensor(beams=4, max_range=2.0).scan(w, (0.25, 3.25, 0.0))
    assert scan.ranges[0] == 2.0 and not scan.hits[0]


def test_limited_fov_angles_centre_on_yaw():
    s = RangeSensor(beams=4, fov=math.pi / 2)
    a = s.angles(1.0)
    assert a == pytest.approx(1.0 + np.array([-3, -1, 1, 3]) * math.pi / 16)
    full = RangeSensor(beams=8)
    assert full.angles(0.5) == pytest.approx(0.5 + np.arange(8) * math.pi / 4)
    w = _room()
    scan = RangeSensor(beams=1, fov=0.1).scan(w, (0.25, 3.25, math.pi))
    assert scan.ranges[0] == pytest.approx(1.25, abs=RANGE_ATOL)  # looks west


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    fx=st.floats(0.05, 0.95),
    fy=st.floats(0.05, 0.95),
    yaw=st.floats(-math.pi, math.pi),
)
def test_ranges_match_slab_reference(seed, fx, fy, yaw):
    rng = np.random.default_rng(seed)
    occ = rng.random((9, 12)) < 0.2
    free = np.argwhere(~occ)
    if free.size == 0:
        return
    iy, ix = free[rng.integers(len(free))]
    h = 0.3
    w = World(occ, h, (0.5, -1.0))
    x = 0.5 + (ix + fx) * h
    y = -1.0 + (iy + fy) * h
    sensor = RangeSensor(beams=13, fov=5.0, max_range=2.4)
    scan = sensor.scan(w, (x, y, yaw))
    px, py = (x - 0.5) / h, (y + 1.0) / h
    for d, r, hit in zip(scan.directions, scan.ranges, scan.hits, strict=True):
        ref, ref_hit = reference_range(occ, px, py, d[0], d[1], 2.4 / h, CROSSING_EPS)
        assert hit == ref_hit
        assert r == pytest.approx(ref * h, abs=RANGE_ATOL)


def test_noise_is_gaussian_and_seeded():
    occ = np.zeros((40, 40), bool)
    w = World(occ, 0.25, (0, 0))
    s = RangeSensor(beams=4000, max_range=100.0, noise=0.05)
    exact = RangeSensor(beams=4000, max_range=100.0).scan(w, (5.0, 5.0, 0.0))
    a = s.scan(w, (5.0, 5.0, 0.0), rng=np.random.default_rng(1))
    b = s.scan(w, (5.0, 5.0, 0.0), rng=np.random.default_rng(1))
    assert np.array_equal(a.ranges, b.ranges)
    err = a.ranges - exact.ranges
    assert abs(err.mean()) < 4 * 0.05 / math.sqrt(4000)
    assert err.std() == pytest.approx(0.05, rel=NOISE_STD_RTOL)
    with pytest.raises(ValueError, match="rng"):
        s.scan(w, (5.0, 5.0, 0.0))


def test_noisy_ranges_are_never_negative():
    occ = np.zeros((10, 10), bool)
    occ[:, 5] = True
    w = World(occ, 0.1, (0, 0))
    s = RangeSensor(beams=64, max_range=0.5, noise=0.3)
    scan = s.scan(w, (0.25, 0.55, 0.0), rng=np.random.default_rng(0))
    assert (scan.ranges >= 0).all()
    assert (scan.ranges[~scan.hits] == 0.5).all()


def test_a_hit_within_range_keeps_its_noise_past_the_range():
    # the MI's model of the reading: Y = R + N for R < r_max, no return for R >= r_max
    occ = np.zeros((20, 40), bool)
    occ[:, 30] = True  # wall face at x = 3.0 m
    w = World(occ, 0.1, (0, 0))
    x0 = 0.05
    yaw0 = [(x0, 1.05, 0.0)]
    near = RangeSensor(beams=1, fov=0.01, max_range=2.96, noise=0.1)  # R = 2.95 < r_max
    readings = np.array([near.scan(w, *yaw0, rng=np.random.default_rng(k)) for k in range(400)])
    hits = np.array([r.hits[0] for r in readings])
    ranges = np.array([r.ranges[0] for r in readings])
    assert hits.all()
    assert (ranges > 2.96).sum() > 50  # about half the noise lies beyond the range
    assert abs(ranges.mean() - 2.95) < 4 * 0.1 / math.sqrt(400)
    far = RangeSensor(beams=1, fov=0.01, max_range=2.9, noise=0.1)  # R = 2.95 >= r_max
    for k in range(50):
        scan = far.scan(w, *yaw0, rng=np.random.default_rng(k))
        assert not scan.hits[0] and scan.ranges[0] == 2.9


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"beams": 0}, "beams"),
        ({"beams": 2.5}, "beams"),
        ({"fov": 7.0}, "fov"),
        ({"fov": 0.0}, "fov"),
        ({"max_range": -1.0}, "max_range"),
        ({"noise": -0.1}, "noise"),
    ],
)
def test_sensor_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RangeSensor(**kwargs)


def test_pose_validation():
    with pytest.raises(ValueError, match="finite"):
        RangeSensor().scan(_room(), (math.nan, 0.0, 0.0))
