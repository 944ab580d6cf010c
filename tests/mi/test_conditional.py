"""Conditional MI bounds (issue 4 §2-3)."""

import numpy as np
import pytest

from rangemi import (
    OccupancyGrid,
    conditional_mutual_information,
    mutual_information,
    unmeasured_probability,
)
from rangemi.defaults import DEFAULT_NOISE_RATE
from rangemi.geometry import beam_directions
from rangemi.mi.engine import Sweeper as _Sweeper
from tests.reference.monte_carlo import expected_entropy_reduction
from tests.reference.serial import weighted_mutual_information_2d
from tests.tolerances import MC_RATIO_INSIDE, MC_RATIO_MARGIN, MC_TIGHT_ATOL, TWIN_RTOL


def open_room():
    """A free room open to unknown space above and below, an inner wall."""
    p = np.full((24, 30), np.nan)
    p[3:20, 3:26] = 0.0
    p[12, 3:18] = 1.0
    p[3:20, 3] = p[3:20, 25] = 1.0
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)


def two_rooms():
    """Two rooms, each with unknown corners, separated by a certain wall."""
    p = np.zeros((12, 25))
    p[:, 12] = 1.0
    p[:3, :4] = p[:3, 21:] = np.nan
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)


def test_no_given_scan_gives_the_unconditional_mi():
    grid = open_room()
    bounds = conditional_mutual_information(grid, [], 60)
    full = mutual_information(grid, 60)
    np.testing.assert_allclose(bounds.lower, full, rtol=1e-12)
    np.testing.assert_allclose(bounds.upper, full, rtol=1e-12)
    assert np.all(bounds.q == 1.0)


def test_given_scan_lowers_mi_nearby_and_not_where_it_cannot_see():
    grid = two_rooms()
    full = mutual_information(grid, 60)
    lower, upper, q = conditional_mutual_information(grid, [(0.6, 0.6)], 60)
    assert np.all(lower <= upper)
    assert np.all(upper <= full * (1 + 1e-12))
    # near the scan (left room) the MI drops
    assert upper[2, 5] < 0.5 * full[2, 5]
    # behind the certain wall nothing was measured: the right room is unchanged
    np.testing.assert_allclose(lower[:, 13:], full[:, 13:], rtol=1e-12)
    np.testing.assert_allclose(upper[:, 13:], full[:, 13:], rtol=1e-12)
    assert np.all(q[:, :, 13:] == 1.0)
    assert np.all((q >= 0.0) & (q <= 1.0))


def test_more_scans_tighten_the_bounds():
    grid = open_room()
    one = conditional_mutual_information(grid, [(1.0, 0.8)], 60)
    three = conditional_mutual_information(grid, [(1.0, 0.8), (2.0, 1.6), (0.6, 1.9)], 60)
    assert np.all(three.upper <= one.upper + 1e-9)
    assert np.all(three.lower <= one.lower + 1e-9)


def test_unmeasured_probability_of_the_scanner_cell_is_zero():
    grid = two_rooms()
    q = unmeasured_probability(grid, [(0.65, 0.65), (2.05, 0.95)], 120)
    assert q.shape == (2, *grid.shape)
    assert q[0, 6, 6] == pytest.approx(0.0, abs=0.05)
    assert q[1, 9, 20] == pytest.approx(0.0, abs=0.05)
    assert np.all(q[0, :, 13:] == 1.0)  # behind the wall


@pytest.mark.parametrize("given", [[(1.0, 0.8)], [(1.0, 0.8), (2.0, 1.6), (0.6, 1.9)]])
def test_monte_carlo_ratio_lies_between_the_bounds(given):
    grid = open_room()
    h = grid.resolution
    bounds = conditional_mutual_information(grid, given, 120)
    full = mutual_information(grid, 120)
    dirs = beam_directions(2, 180)[0]
    mc = expected_entropy_reduction(grid.occupancy, dirs, 80, seed=0)
    mc_given = expected_entropy_reduction(
        grid.occupancy, dirs, 80, seed=0, given=[(x / h, y / h) for x, y in given]
    )
    sel = mc > 1e-3 * mc.max()
    ratio = mc_given[sel] / mc[sel]
    low = bounds.lower[sel] / full[sel]
    high = bounds.upper[sel] / full[sel]
    inside = (ratio >= low - MC_RATIO_MARGIN) & (ratio <= high + MC_RATIO_MARGIN)
    assert inside.mean() >= MC_RATIO_INSIDE


def test_limited_field_of_view_given_and_candidate():
    grid = open_room()
    b = conditional_mutual_information(
        grid, [(1.0, 0.8)], 48, fov=np.pi / 2, orientations=4, given_yaws=[0.0]
    )
    assert b.lower.shape == b.upper.shape == (4, *grid.shape)
    assert np.all(b.lower <= b.upper)
    full = mutual_information(grid, 48, fov=np.pi / 2, orientations=4)
    assert np.all(b.upper <= full * (1 + 1e-12) + 1e-12)


@pytest.mark.parametrize(
    ("given", "kwargs", "message"),
    [
        ([(100.0, 0.0)], {}, "outside"),
        ([(1.0, 2.0, 3.0)], {}, "2-D world positions"),
        ([(1.0, 1.0)], {"given_yaws": [0.0, 1.0]}, "one yaw per given scan"),
        ([(1.0, 1.0)], {"given_fov": -1.0}, "given_fov"),
        (None, {}, r"given is None; .* or \[\] for none"),
        (
            [(0.35, 0.35)],
            {},
            r"given scan 0 at \(0\.35, 0\.35\) m lies in the occupied cell \[3, 3\]",
        ),
        ([(1.0, 0.8), (2.55, 0.5)], {}, r"given scan 1 .* occupied cell \[5, 25\]"),
    ],
)
def test_bad_given_scans(given, kwargs, message):
    with pytest.raises(ValueError, match=message):
        conditional_mutual_information(open_room(), given, 24, **kwargs)


def test_three_dimensional_maps_are_refused_clearly():
    grid = OccupancyGrid.from_occupancy(np.zeros((3, 3, 3)), 0.1)
    with pytest.raises(ValueError, match="2-D maps only"):
        conditional_mutual_information(grid, [(0.1, 0.1, 0.1)])


def test_weighted_twin_with_unit_weights_is_algorithm_1():
    """The Python twin of the weighted recursion, checked against Algorithm 1 itself."""
    grid = two_rooms()
    ref = weighted_mutual_information_2d(grid, 12, DEFAULT_NOISE_RATE, np.ones(grid.shape))
    np.testing.assert_allclose(mutual_information(grid, 12), ref, rtol=TWIN_RTOL)


@pytest.mark.parametrize("beams", [12, 13])  # opposite directions paired / none paired
def test_weighted_sweep_matches_the_python_twin(beams):
    rng = np.random.default_rng(3)
    p = rng.choice([0.0, 0.3, 0.9, 1.0, np.nan], size=(9, 11), p=[0.4, 0.15, 0.15, 0.1, 0.2])
    grid = OccupancyGrid.from_occupancy(p, 0.25, unknown=1.0)
    q_lo = (rng.uniform(size=grid.shape) < 0.6).astype(float)
    q_hi = rng.uniform(size=grid.shape)
    dirs, weights = beam_directions(2, beams)
    sweeper = _Sweeper(grid, DEFAULT_NOISE_RATE, True, q=(q_lo.ravel(), q_hi.ravel()))
    sweeper.run(dirs, weights)
    lower, upper = (sweeper.total(i).reshape(grid.shape) for i in range(2))
    for got, q in ((lower, q_lo), (upper, q_hi)):
        ref = weighted_mutual_information_2d(grid, beams, DEFAULT_NOISE_RATE, q)
        np.testing.assert_allclose(got, ref, rtol=TWIN_RTOL, atol=0)


@pytest.mark.parametrize("bound", ["lower", "upper"])
def test_one_bound_is_that_of_both(bound):
    grid = open_room()
    given = [(1.0, 0.8), (2.1, 1.5)]
    both = conditional_mutual_information(grid, given, 60)
    one = conditional_mutual_information(grid, given, 60, bound=bound)
    np.testing.assert_allclose(getattr(one, bound), getattr(both, bound), rtol=1e-12, atol=0)
    assert getattr(one, "upper" if bound == "lower" else "lower") is None
    np.testing.assert_array_equal(one.q, both.q)


def test_one_weighted_state_matches_the_python_twin():
    rng = np.random.default_rng(5)
    p = rng.choice([0.0, 0.3, 0.9, 1.0, np.nan], size=(8, 10), p=[0.4, 0.15, 0.15, 0.1, 0.2])
    grid = OccupancyGrid.from_occupancy(p, 0.25, unknown=1.0)
    q = rng.uniform(size=grid.shape)
    dirs, weights = beam_directions(2, 12)
    sweeper = _Sweeper(grid, DEFAULT_NOISE_RATE, True, q=(q.ravel(),))
    sweeper.run(dirs, weights)
    ref = weighted_mutual_information_2d(grid, 12, DEFAULT_NOISE_RATE, q)
    np.testing.assert_allclose(sweeper.total(0).reshape(grid.shape), ref, rtol=TWIN_RTOL, atol=0)


def test_bound_must_be_named():
    with pytest.raises(ValueError, match="bound must be"):
        conditional_mutual_information(open_room(), [], 12, bound="mean")


# ---------------------------------------------------------------- issue 16: tightness


def corner_map():
    """1 m cells, walls everywhere but: a corridor (row 4) from a given scan at its west
    end, past two partly occupied cells (p = 0.3), to a junction (p = 0.5) with a dead
    end south of it (the candidates), and a pocket (column 9) no scan in the corridor
    sees. From the dead end the junction is the only uncertain cell in view, and the
    given scan reaches it through other cells than the candidates do (independent
    events: the Harris-FKG bound is an equality up to the spread of coverage)."""
    p = np.ones((9, 11))
    p[4, 1:8] = 0.0
    p[4, 3:5] = 0.3
    p[4, 7] = 0.5
    p[1:4, 7] = 0.0
    p[1:8, 9] = 0.0
    p[3, 9] = 0.5
    return OccupancyGrid.from_occupancy(p, 1.0)


CORNER_GIVEN = [(1.5, 4.5)]


def test_upper_bound_is_the_unconditional_mi_where_no_given_scan_reaches():
    grid = corner_map()
    bounds = conditional_mutual_information(grid, CORNER_GIVEN, 360)
    full = mutual_information(grid, 360)
    pocket = (slice(1, 8), 9)
    assert np.all(full[pocket] > 0)
    np.testing.assert_allclose(bounds.upper[pocket], full[pocket], rtol=1e-12, atol=0)
    np.testing.assert_allclose(bounds.lower[pocket], full[pocket], rtol=1e-12, atol=0)


def test_upper_bound_is_close_to_monte_carlo_where_one_scan_covers_a_cell():
    """Issue 16 test gap: weighting by sqrt(q) (a looser but still valid upper bound)
    passed every test; here it would give 0.72 where Monte Carlo gives 0.5."""
    grid = corner_map()
    bounds = conditional_mutual_information(grid, CORNER_GIVEN, 360)
    full = mutual_information(grid, 360)
    dirs = beam_directions(2, 90)[0]
    mc = expected_entropy_reduction(grid.occupancy, dirs, 400, seed=0)
    mc_given = expected_entropy_reduction(grid.occupancy, dirs, 400, seed=0, given=CORNER_GIVEN)
    dead_end = (slice(1, 4), 7)
    ratio = mc_given[dead_end] / mc[dead_end]  # P(junction unmeasured) = 1 - 0.7^2 = 0.51
    upper = bounds.upper[dead_end] / full[dead_end]
    np.testing.assert_allclose(upper, ratio, atol=MC_TIGHT_ATOL, rtol=0)
    assert bounds.q[1, 4, 7] == pytest.approx(0.51, abs=MC_TIGHT_ATOL)


def test_upper_bound_weights_are_the_given_scans_own_unmeasured_share():
    """The weights the bound uses are min_j q_j from each scan's own coverage
    (another kernel), not a transform of it."""
    grid = open_room()
    given = [(1.0, 0.8), (2.0, 1.6)]
    q = unmeasured_probability(grid, given, 48).min(axis=0)
    bounds = conditional_mutual_information(grid, given, 48, bound="upper")
    ref = weighted_mutual_information_2d(grid, 48, DEFAULT_NOISE_RATE, q)
    np.testing.assert_allclose(bounds.upper, ref, rtol=TWIN_RTOL, atol=0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounds_are_ordered_before_any_clamp(seed):
    """lower <= upper straight from the kernel's two recursion states (the API's
    np.maximum guard is shown not to act, so it cannot be what makes this hold)."""
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 0.3, 0.9, 1.0, np.nan], size=(10, 12), p=[0.5, 0.15, 0.1, 0.1, 0.15])
    grid = OccupancyGrid.from_occupancy(p, 0.25, unknown=1.0)
    free = np.argwhere(~np.isinf(grid.rate))
    picks = free[rng.choice(len(free), size=3, replace=False)]
    given = grid.cell_to_world(picks)
    beams = 24 + seed
    bounds = conditional_mutual_information(grid, given, beams)
    dirs, weights = beam_directions(2, beams)
    sweeper = _Sweeper(grid, DEFAULT_NOISE_RATE, True, q=(bounds.q[0].ravel(), bounds.q[1].ravel()))
    sweeper.run(dirs, weights)
    lower, upper = (sweeper.total(i).reshape(grid.shape) for i in range(2))
    assert np.all(lower <= upper)
    assert np.any(lower < upper)  # the bounds differ: the order is not trivial
    np.testing.assert_array_equal(bounds.lower, lower)
    np.testing.assert_array_equal(bounds.upper, upper)  # the clamp did not act
