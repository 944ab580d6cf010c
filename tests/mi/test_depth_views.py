"""Depth-camera views on 3-D maps: frustum windows, their sums, best_view's yaw."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rangemi
from rangemi import OccupancyGrid, best_view, mutual_information, view_yaws
from rangemi.mi.engine import ScanSetup, Sweeper, sweep_all

NOISE_RATE = 1e3
BEAMS = 60
#: A RealSense D435's depth field of view, 87 x 58 degrees, in radians.
D435 = (math.radians(87.0), math.radians(58.0))


def _room(seed=0, shape=(6, 8, 9), h=0.1):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 0.0, 0.0, 0.3, 1.0, np.nan], size=shape)
    p[:, :, 0] = 1.0
    return OccupancyGrid.from_occupancy(p, h, unknown=1.5)


def _setup(orientations, max_range):
    return ScanSetup(
        3,
        BEAMS,
        fov=D435,
        orientations=orientations,
        noise_rate=NOISE_RATE,
        noise=None,
        step=None,
        volume_element=True,
        max_range=max_range,
    )


def _per_direction(grid, setup):
    """The surface of every single direction (direction order), through the engine."""
    out = []
    for d in range(setup.dirs.shape[0]):
        sweeper = Sweeper(grid, setup.noise_rate, True, reach=setup.reach(grid.resolution))
        out.append(sweep_all(sweeper, setup.dirs[d : d + 1], setup.weights[d : d + 1])[0])
    return np.array(out)


def _window(windows, k):
    return [
        windows.order[(windows.start[k] + i) % windows.order.size] for i in range(windows.length[k])
    ]


@pytest.mark.parametrize("max_range", [None, 0.35])
def test_frustum_views_are_window_sums_of_single_directions(max_range):
    grid = _room()
    views = mutual_information(
        grid, BEAMS, fov=D435, orientations=6, noise_rate=NOISE_RATE, max_range=max_range
    )
    assert views.shape == (6, *grid.shape)
    setup = _setup(6, max_range)
    single = _per_direction(grid, setup)
    for k in range(6):
        want = single[_window(setup.windows, k)].sum(axis=0)
        np.testing.assert_allclose(views[k], want, rtol=1e-9, atol=1e-12 * want.max())


def test_frustum_windows_hold_the_directions_inside_the_frustum():
    setup = _setup(8, None)
    d = setup.dirs
    azimuth = np.arctan2(d[:, 1], d[:, 0])
    elevation = np.arcsin(d[:, 2])
    for k, yaw in enumerate(view_yaws(3, BEAMS, 8)):
        off = (azimuth - yaw + math.pi) % (2 * math.pi) - math.pi  # in [-pi, pi)
        inside = (np.abs(off) <= D435[0] / 2 + 1e-12) & (np.abs(elevation) <= D435[1] / 2 + 1e-12)
        assert sorted(_window(setup.windows, k)) == sorted(np.flatnonzero(inside).tolist())
        assert inside.sum() >= 3  # the frustum holds beams: 60 beams cover it sparsely


def test_best_view_in_3d_returns_the_yaw():
    grid = _room(1)
    views = mutual_information(grid, BEAMS, fov=D435, orientations=8, max_range=0.5)
    best, yaw = best_view(views)
    yaws = view_yaws(3, BEAMS, 8)
    np.testing.assert_allclose(yaws, 2 * math.pi * np.arange(8) / 8)
    assert best.shape == yaw.shape == grid.shape
    k = np.argmax(views, axis=0)
    np.testing.assert_array_equal(yaw, yaws[k])
    np.testing.assert_array_equal(best, views.max(axis=0))
    np.testing.assert_array_equal(best_view(views, yaws)[1], yaw)


def test_a_depth_camera_turns_towards_unknown_space():
    # a corridor along x: walls at both ends, the half beyond x = 0.6 m unknown
    p = np.zeros((6, 6, 12))
    p[:, :, 6:] = np.nan
    p[0], p[-1], p[:, 0], p[:, -1], p[:, :, 0], p[:, :, -1] = (1.0,) * 6
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)
    views = mutual_information(grid, BEAMS, fov=D435, orientations=4, max_range=6.0)
    _, yaw = best_view(views)
    free = (grid.rate == 0.0) & grid.known
    # every free voxel looks towards +x (yaw 0), where the unknown half lies
    assert np.all(yaw[free] == 0.0)


def test_the_fov_is_in_radians():
    with pytest.raises(ValueError, match="radians"):
        mutual_information(_room(), BEAMS, fov=(87.0, 58.0), orientations=2)


def test_view_yaws():
    np.testing.assert_array_equal(view_yaws(2, 200, 36), rangemi.orientation_yaws(200, 36))
    with pytest.raises(ValueError, match="2-D and 3-D"):
        view_yaws(1, 2, 3)
