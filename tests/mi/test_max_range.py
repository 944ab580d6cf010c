"""max_range through the engine: sweeps, views, conditional bounds, 1-D and 3-D maps."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rangemi
from rangemi import OccupancyGrid, mutual_information
from rangemi.geometry import beam_directions
from rangemi.mi.engine import ScanSetup, Sweeper, sweep_all
from tests.reference import serial
from tests.reference.monte_carlo import expected_entropy_reduction
from tests.tolerances import MC_CORRELATION_MIN, TWIN_RTOL

NOISE_RATE = 1e3


def _room(seed=0, shape=(23, 29), h=0.1):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 0.0, 0.0, 0.3, 1.0, np.nan], size=shape)
    p[:, 12] = np.where(np.arange(shape[0]) % 7 == 3, 0.0, 1.0)
    return OccupancyGrid.from_occupancy(p, h, unknown=1.5)


@pytest.mark.parametrize("max_range", [0.05, 0.3, 0.85, 2.0])
def test_sweep_matches_the_per_beam_twin(max_range):
    """Every line of every direction against the per-beam API on the same traced lines."""
    grid = _room()
    got = mutual_information(grid, 24, noise_rate=NOISE_RATE, max_range=max_range)
    want = serial.mutual_information_2d(grid, 24, NOISE_RATE, max_range=max_range)
    np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * want.max())


def test_sweep_without_volume_element_matches_the_twin():
    grid = _room(1)
    got = mutual_information(grid, 16, noise_rate=NOISE_RATE, max_range=0.6, volume_element=False)
    want = serial.mutual_information_2d(grid, 16, NOISE_RATE, volume_element=False, max_range=0.6)
    np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * want.max())


def test_range_beyond_the_diagonal_is_unlimited():
    grid = _room(2)
    diagonal = math.hypot(*grid.extent)
    a = mutual_information(grid, 40)
    b = mutual_information(grid, 40, max_range=1.01 * diagonal)
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=0)


def test_range_lowers_the_mi_and_grows_back():
    grid = _room(3)
    values = [mutual_information(grid, 32, max_range=r) for r in (0.2, 0.8, 3.0)]
    full = mutual_information(grid, 32)
    assert np.all(values[0] <= values[1] + 1e-9) and np.all(values[1] <= values[2] + 1e-9)
    assert np.all(values[2] <= full + 1e-9)
    assert values[0].sum() < 0.5 * full.sum()


def test_one_dimensional_maps_take_the_range():
    grid = OccupancyGrid.from_occupancy(np.array([0.0, 0.2, np.nan, 0.5, 0.0, 1.0, 0.1]), 0.2)
    got = mutual_information(grid, max_range=0.5)
    vac = np.exp(-grid.rate)
    widths = np.full(grid.size, grid.resolution)
    want = np.array(
        [
            rangemi.beam_mutual_information(vac[i:], widths[i:], dimension=1, max_range=0.5)[0]
            + rangemi.beam_mutual_information(
                vac[i::-1], widths[: i + 1], dimension=1, max_range=0.5
            )[0]
            for i in range(grid.size)
        ]
    )
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_three_dimensional_sweep_matches_the_twin():
    rng = np.random.default_rng(4)
    p = rng.choice([0.0, 0.0, 0.4, 1.0, np.nan], size=(6, 7, 8))
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=0.7)
    for volume in (True, False):
        got = mutual_information(
            grid, 30, noise_rate=NOISE_RATE, max_range=0.35, volume_element=volume
        )
        want = serial.mutual_information_3d(
            grid, 30, NOISE_RATE, volume_element=volume, max_range=0.35
        )
        np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * want.max())


def _per_direction(grid, setup):
    """The surface of every single direction (cell order), through the engine."""
    out = []
    for d in range(setup.dirs.shape[0]):
        sweeper = Sweeper(grid, setup.noise_rate, True, reach=setup.reach(grid.resolution))
        out.append(sweep_all(sweeper, setup.dirs[d : d + 1], setup.weights[d : d + 1])[0])
    return np.array(out)


def test_views_with_range_are_window_sums_of_single_directions():
    grid = _room(5)
    setup = ScanSetup(
        2,
        36,
        fov=math.pi / 2,
        orientations=6,
        noise_rate=NOISE_RATE,
        noise=None,
        step=None,
        volume_element=True,
        max_range=0.7,
    )
    views = mutual_information(
        grid, 36, fov=math.pi / 2, orientations=6, noise_rate=NOISE_RATE, max_range=0.7
    )
    single = _per_direction(grid, setup)
    w = setup.windows
    for k in range(6):
        idx = [w.order[(w.start[k] + i) % w.order.size] for i in range(w.length[k])]
        np.testing.assert_allclose(views[k], single[idx].sum(axis=0), rtol=1e-9, atol=1e-12)


def test_conditional_bounds_with_range_match_the_weighted_twin():
    # the twin makes an occupied cell a wall however thin the crossing (corner touches of
    # the 45° lines): true of the kernel only with the default, huge Λ
    grid = _room(6)
    free = np.argwhere(grid.occupancy == 0.0)
    given = [tuple(grid.cell_to_world(free[k])) for k in (len(free) // 4, 3 * len(free) // 4)]
    bounds = rangemi.conditional_mutual_information(grid, given, 24, max_range=0.93)
    for row, surface in ((0, bounds.lower), (1, bounds.upper)):
        want = serial.weighted_mutual_information_2d(
            grid, 24, rangemi.DEFAULT_NOISE_RATE, bounds.q[row], max_range=0.93
        )
        np.testing.assert_allclose(surface, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * want.max())
    # the given scans' q uses the same range: cells beyond it stay unmeasured
    q = rangemi.unmeasured_probability(grid, given[:1], 24, max_range=0.93)
    far = grid.cell_to_world(np.indices(grid.shape).reshape(2, -1).T)
    distance = np.hypot(far[:, 0] - given[0][0], far[:, 1] - given[0][1]).reshape(grid.shape)
    assert np.all(q[0][distance > 0.93 + grid.resolution] == 1.0)
    near = q[0][distance < 0.5]
    assert (near < 1.0).sum() >= 5  # within range the scan measures cells
    unlimited = rangemi.unmeasured_probability(grid, given[:1], 24)
    assert (unlimited[0] < 1.0).sum() > (q[0] < 1.0).sum()
    one = rangemi.conditional_mutual_information(grid, given, 24, max_range=0.93, bound="upper")
    np.testing.assert_allclose(one.upper, bounds.upper, rtol=1e-12)


def test_range_limited_mi_follows_monte_carlo():
    """The range-limited surface against sampled maps scanned with the same range."""
    p = np.full((26, 26), np.nan)
    p[4:16, 4:20] = 0.0
    p[3, 3:21] = p[16, 3:21] = 1.0
    p[3:17, 3] = p[3:17, 20] = 1.0
    p[16, 10:13] = 0.0
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)
    mc = expected_entropy_reduction(
        grid.occupancy, beam_directions(2, 360)[0], 48, seed=0, reach=8.0
    )
    mi = mutual_information(grid, 200, max_range=0.8)
    assert np.corrcoef(mi.ravel(), mc.ravel())[0, 1] >= MC_CORRELATION_MIN


def test_plan_keeps_the_range():
    grid = _room(7)
    plan = rangemi.SurfacePlan(grid.shape, 24, max_range=0.5)
    assert plan.max_range == 0.5
    np.testing.assert_array_equal(plan(grid), mutual_information(grid, 24, max_range=0.5))


@pytest.mark.parametrize("bad", [0, -2.0, math.nan, math.inf, "8 m", [1.0]])
def test_bad_max_range_is_refused_by_name(bad):
    grid = _room()
    for call in (
        lambda: mutual_information(grid, 8, max_range=bad),
        lambda: rangemi.SurfacePlan(grid.shape, 8, max_range=bad),
        lambda: rangemi.conditional_mutual_information(grid, [], 8, max_range=bad),
    ):
        with pytest.raises(ValueError, match="max_range") as error:
            call()
        assert "None for an unlimited range" in str(error.value)


@pytest.mark.parametrize("noise", [rangemi.GaussianNoise(0.1), rangemi.UniformNoise(0.15)])
def test_noise_with_range_through_the_public_api(noise):
    """Algorithm 2 with max_range: 4 axis beams of the public API are the per-beam sums
    along rows and columns; a range beyond the map is the unlimited surface."""
    rng = np.random.default_rng(3)
    grid = OccupancyGrid.from_occupancy(rng.choice([0.0, 0.0, 0.3, 1.0, np.nan], (6, 7)), 0.1)
    v = np.exp(-grid.rate)
    h = grid.resolution
    got = mutual_information(grid, 4, noise=noise, max_range=0.35)
    ref = np.zeros(grid.shape)
    for y, x in np.ndindex(grid.shape):
        for cells in (v[y, x:], v[y, x::-1], v[y:, x], v[y::-1, x]):
            ref[y, x] += rangemi.beam_mutual_information(
                cells, np.full(cells.size, h), noise=noise, dtheta=np.pi / 2, max_range=0.35
            )[0]
    np.testing.assert_allclose(got, ref, rtol=1e-7, atol=1e-7 * ref.max())
    far = mutual_information(grid, 12, noise=noise, max_range=10.0)
    unlimited = mutual_information(grid, 12, noise=noise)
    np.testing.assert_allclose(far, unlimited, rtol=1e-9, atol=1e-12 * unlimited.max())
    line = OccupancyGrid.from_occupancy(np.array([0.0, 0.4, np.nan, 1.0, 0.0]), 0.1)
    got = mutual_information(line, noise=noise, max_range=0.25)
    want = [
        sum(
            rangemi.beam_mutual_information(
                c, np.full(c.size, 0.1), noise=noise, dimension=1, max_range=0.25
            )[0]
            for c in (np.exp(-line.rate)[i:], np.exp(-line.rate)[i::-1])
        )
        for i in range(5)
    ]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
