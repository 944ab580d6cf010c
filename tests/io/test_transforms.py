"""The planar tf tree: quaternions, composition, interpolation, chains, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rangemi.io.transforms import (
    TransformTree,
    compose,
    frame_name,
    quaternion_from_yaw,
    yaw_from_quaternion,
)


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi - 1e-9, 3.0])
def test_quaternion_round_trip(yaw):
    assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw, abs=1e-12)


def test_yaw_of_a_tilted_quaternion_is_its_heading():
    # a small roll about x, then yaw 0.5 about z: the heading stays 0.5
    roll, yaw = 0.1, 0.5
    qx, qy, qz, qw = (
        math.sin(roll / 2) * math.cos(yaw / 2),
        math.sin(roll / 2) * math.sin(yaw / 2),
        math.cos(roll / 2) * math.sin(yaw / 2),
        math.cos(roll / 2) * math.cos(yaw / 2),
    )
    assert yaw_from_quaternion(qx, qy, qz, qw) == pytest.approx(yaw, abs=1e-12)


def test_compose_matches_matrices():
    def matrix(p):
        c, s = math.cos(p[2]), math.sin(p[2])
        return np.array([[c, -s, p[0]], [s, c, p[1]], [0, 0, 1]])

    a, b = (1.0, -2.0, 0.7), (0.3, 0.4, -2.9)
    m = matrix(a) @ matrix(b)
    x, y, yaw = compose(a, b)
    assert [x, y] == pytest.approx([m[0, 2], m[1, 2]])
    assert yaw == pytest.approx(math.atan2(m[1, 0], m[0, 0]))


def test_frames_lose_their_leading_slash():
    assert frame_name("/base_link") == "base_link"
    tree = TransformTree()
    tree.add("/odom", "/base_link", 0, (1.0, 0.0, 0.0), static=True)
    assert tree.pose("base_link", 5) == (1.0, 0.0, 0.0)
    assert "odom" in tree and tree.frames == ["base_link", "odom"]


def test_interpolation_is_linear_and_takes_the_short_arc():
    tree = TransformTree()
    tree.add("odom", "base", 0, (0.0, 0.0, math.pi - 0.1))
    tree.add("odom", "base", 1000, (2.0, 4.0, -math.pi + 0.1))  # 0.2 rad across ±π
    x, y, yaw = tree.pose("base", 250)
    assert (x, y) == pytest.approx((0.5, 1.0))
    assert math.cos(yaw - (math.pi - 0.05)) == pytest.approx(1.0)
    assert tree.pose("base", 1000) == pytest.approx((2.0, 4.0, -math.pi + 0.1))
    # tf does not extrapolate
    assert tree.pose("base", -1) is None and tree.pose("base", 1001) is None
    assert tree.span("base") == (0, 1000)


def test_stamps_out_of_order_are_sorted():
    tree = TransformTree()
    for t in (30, 10, 20, 0):
        tree.add("map", "robot", t, (t / 10, 0.0, 0.0))
    assert tree.pose("robot", 15)[0] == pytest.approx(1.5)


def test_chains_compose_from_the_frame_up():
    tree = TransformTree()
    tree.add("map", "odom", 0, (10.0, 0.0, math.pi / 2), static=True)
    tree.add("odom", "base", 0, (1.0, 0.0, 0.0))
    tree.add("odom", "base", 100, (3.0, 0.0, 0.0))
    tree.add("base", "laser", 0, (0.5, 0.0, 0.0), static=True)
    assert tree.chain("laser") == ["laser", "base", "odom", "map"]
    assert tree.root("laser") == "map"
    # at t = 50 the base is at odom (2, 0); the laser 0.5 m ahead; odom is turned 90° in map
    assert tree.pose("laser", 50) == pytest.approx((10.0, 2.5, math.pi / 2))
    assert tree.pose("laser", 50, fixed="odom") == pytest.approx((2.5, 0.0, 0.0))
    assert tree.span("laser") == (0, 100)
    assert tree.span("odom") is None  # static all the way up


def test_errors_name_the_frames():
    tree = TransformTree()
    tree.add("odom", "base", 0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="two parents"):
        tree.add("map", "base", 0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="to itself"):
        tree.add("base", "base", 0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="not below 'map'"):
        tree.pose("base", 0, fixed="map")


def test_replace_drops_a_link_for_another_source():
    tree = TransformTree()
    tree.add("odom", "base", 0, (5.0, 0.0, 0.0))
    tree.replace("base", "odom")
    tree.add("odom", "base", 0, (1.0, 0.0, 0.0))
    assert tree.pose("base", 0) == (1.0, 0.0, 0.0)
