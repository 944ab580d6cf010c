"""Fields of view at every orientation (issue 4 §1)."""

import math

import numpy as np
import pytest

from rangemi import OccupancyGrid, best_view, mutual_information, orientation_yaws
from rangemi.geometry import beam_directions
from tests.reference.serial import mutual_information_2d, mutual_information_3d
from tests.tolerances import SYMMETRY_RTOL

MODERATE = 1e4


def room():
    p = np.full((14, 17), np.nan)
    p[2:11, 2:12] = 0.0
    p[6, 2:8] = 1.0
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)


def test_full_field_of_view_reproduces_the_full_scan():
    grid = room()
    full = mutual_information(grid, 48)
    every = mutual_information(grid, 48, fov=2 * math.pi, orientations=6)
    assert every.shape == (6, *grid.shape)
    np.testing.assert_allclose(every, np.broadcast_to(full, every.shape), rtol=1e-12)


def test_quarter_windows_add_up_to_the_full_scan():
    grid = room()
    quarters = mutual_information(grid, 48, fov=math.pi / 2, orientations=4)
    np.testing.assert_allclose(quarters.sum(axis=0), mutual_information(grid, 48), rtol=1e-12)


@pytest.mark.parametrize(("beams", "fov", "k"), [(24, math.pi / 2, 8), (30, 1.5 * math.pi, 7)])
def test_each_orientation_equals_its_window_summed_directly(beams, fov, k):
    """The sliding window against the serial twin over the window's own beams."""
    grid = room()
    got = mutual_information(grid, beams, fov=fov, orientations=k, noise_rate=MODERATE)
    width = round(fov * beams / (2 * math.pi))
    for o in range(k):
        centre = round(o * beams / k) % beams
        beams_in_view = [(centre - width // 2 + i) % beams for i in range(width)]
        ref = mutual_information_2d(grid, beams, MODERATE, only=beams_in_view)
        np.testing.assert_allclose(got[o], ref, rtol=SYMMETRY_RTOL, atol=1e-9 * ref.max())


def test_view_towards_unknown_space_is_more_informative():
    p = np.zeros((11, 21))
    p[:, 15:] = np.nan  # unknown to the east
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)
    mi = mutual_information(grid, 40, fov=math.pi / 2, orientations=4)  # E, N, W, S
    assert np.all(mi[0, :, 5:12] > mi[2, :, 5:12])
    value, yaw = best_view(mi)
    assert np.all(yaw[:, 5:12] == 0.0)
    np.testing.assert_array_equal(value, mi.max(axis=0))


def test_orientation_yaws_quantised_to_beams():
    yaws = orientation_yaws(200, 36)
    assert yaws.shape == (36,)
    assert np.all(np.abs(yaws - 2 * math.pi * np.arange(36) / 36) <= math.pi / 200 + 1e-12)
    steps = yaws * 200 / (2 * math.pi)
    assert np.allclose(steps, np.rint(steps), atol=1e-9)


def test_depth_camera_frustum_windows():
    rng = np.random.default_rng(1)
    p = np.where(rng.random((5, 6, 7)) < 0.5, 0.0, np.nan)
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=0.5)
    full = mutual_information(grid, 80)
    quarters = mutual_information(grid, 80, fov=(math.pi / 2, math.pi), orientations=4)
    np.testing.assert_allclose(quarters.sum(axis=0), full, rtol=1e-10)
    narrow = mutual_information(grid, 80, fov=(math.pi / 2, math.pi / 4), orientations=4)
    assert np.all(narrow <= quarters + 1e-12)


def _in_frustum(directions, yaw, hfov, vfov):
    """Directions (x, y, z) with azimuth in [yaw - h/2, yaw + h/2) and |elevation| <= v/2,
    and the smallest angular distance of any direction to either boundary."""
    az = np.arctan2(directions[:, 1], directions[:, 0])
    el = np.arcsin(np.clip(directions[:, 2], -1.0, 1.0))
    rel = (az - yaw + math.pi) % (2 * math.pi) - math.pi
    inside = (np.abs(el) <= 0.5 * vfov) & (rel >= -0.5 * hfov) & (rel < 0.5 * hfov)
    margin = min(np.abs(np.abs(rel) - 0.5 * hfov).min(), np.abs(np.abs(el) - 0.5 * vfov).min())
    return np.flatnonzero(inside), margin


def test_each_frustum_equals_its_directions_summed_directly():
    """Issue 16 test gap: 3-D views were checked only by "quarters add up"; here each
    orientation against the serial twin over the directions inside its frustum."""
    rng = np.random.default_rng(1)
    p = np.where(rng.random((3, 4, 5)) < 0.5, 0.0, np.nan)
    p[1, 2, 2] = 0.4
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=0.5)
    beams = 30
    directions = beam_directions(3, beams)[0]
    per_direction = [mutual_information_3d(grid, beams, MODERATE, only=[i]) for i in range(beams)]
    for hfov, vfov, k in ((math.pi / 2, math.pi / 2, 4), (2.0, 2.2, 5)):
        got = mutual_information(grid, beams, fov=(hfov, vfov), orientations=k, noise_rate=MODERATE)
        assert got.shape == (k, *grid.shape)
        for o in range(k):
            inside, margin = _in_frustum(directions, 2 * math.pi * o / k, hfov, vfov)
            assert margin > 1e-3 and 0 < inside.size < beams  # no direction on a boundary
            ref = sum((per_direction[i] for i in inside), np.zeros(grid.shape))
            np.testing.assert_allclose(got[o], ref, rtol=SYMMETRY_RTOL, atol=1e-12 * ref.max())


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fov": 0.0, "orientations": 4}, "fov"),
        ({"fov": 7.0, "orientations": 4}, "fov"),
        ({"fov": 0.01, "orientations": 4}, "narrower than one beam"),
        ({"fov": math.pi, "orientations": 0}, "orientations"),
        ({"fov": "wide"}, "fov"),
    ],
)
def test_bad_view_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mutual_information(room(), 48, **kwargs)


def test_best_view_validates():
    with pytest.raises(ValueError):
        best_view(np.zeros(4))
    with pytest.raises(ValueError):
        best_view(np.zeros((3, 2, 2)), yaws=[0.0, 1.0])
