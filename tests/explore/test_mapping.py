"""Scan-to-map updates: a slab-test twin, invariants along random walks, log-odds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi.explore.generate import generate_world
from rangemi.explore.mapping import (
    InverseSensorModel,
    MapBuilder,
    coverage,
    integrate_scan,
    scan_counts,
)
from rangemi.explore.sensor import RangeSensor, Scan
from rangemi.explore.world import World, traversable_mask
from tests.reference.raycasting import reference_marks
from tests.tolerances import CROSSING_EPS, FLOAT_RTOL


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), fx=st.floats(0.05, 0.95), fy=st.floats(0.05, 0.95))
def test_marks_match_slab_reference(seed, fx, fy):
    rng = np.random.default_rng(seed)
    occ = rng.random((8, 10)) < 0.25
    free = np.argwhere(~occ)
    if free.size == 0:
        return
    iy, ix = free[rng.integers(len(free))]
    h = 0.5
    w = World(occ, h, (0.0, 0.0))
    scan = RangeSensor(beams=11, max_range=3.0).scan(w, ((ix + fx) * h, (iy + fy) * h, 0.3))
    got_free, got_hit = scan_counts(w.unknown_grid(), scan)
    ref_free, ref_hit = reference_marks(
        occ.shape, ix + fx, iy + fy, scan.directions, scan.ranges / h, scan.hits, CROSSING_EPS
    )
    assert got_free.tolist() == ref_free.tolist()
    assert got_hit.tolist() == ref_hit.tolist()
    # exact sensing never contradicts the world
    assert not (got_free > 0)[occ].any()
    assert not (got_hit > 0)[~occ].any()


def _walk(world, steps, rng, radius=0.2):
    """Poses of a random walk over cells where the robot fits."""
    ok = np.argwhere(traversable_mask(world.occupied, world.resolution, radius))
    picks = ok[rng.integers(len(ok), size=steps)]
    return [(*world.cell_centre(iy, ix), rng.uniform(-math.pi, math.pi)) for iy, ix in picks]


@pytest.mark.parametrize("kind", ["rooms", "caves", "offices"])
def test_exact_sensing_invariants(kind):
    world = generate_world(kind, (40, 40), 0.25, seed=4)
    rng = np.random.default_rng(0)
    sensor = RangeSensor(beams=60, max_range=4.0)
    grid = world.unknown_grid()
    entropy = grid.entropy()
    for pose in _walk(world, 25, rng):
        new = integrate_scan(grid, sensor.scan(world, pose))
        # known cells never revert or change
        assert (new.known | ~grid.known).all()
        assert np.array_equal(new.rate[grid.known], grid.rate[grid.known])
        # unknown cells no beam reached keep the prior
        still = ~new.known
        assert np.array_equal(new.rate[still], grid.rate[still])
        # entropy never rises
        assert new.entropy() <= entropy * (1 + FLOAT_RTOL)
        # the map agrees with the world where it is known
        assert not (new.known & (new.rate == 0))[world.occupied].any()
        assert not (new.known & np.isinf(new.rate))[world.free].any()
        assert set(np.unique(new.rate[new.known])) <= {0.0, np.inf}
        grid, entropy = new, new.entropy()
    assert grid.known.mean() > 0.5


def test_log_odds_update_follows_the_model():
    occ = np.zeros((6, 12), bool)
    occ[:, 9] = True
    w = World(occ, 0.5, (0.0, 0.0))
    sensor = RangeSensor(beams=1, fov=0.01, max_range=20.0, noise=1e-6)
    model = InverseSensorModel(p_free=0.3, p_occupied=0.8, clamp=3.0)
    grid = w.unknown_grid(unknown=2.0)
    p0 = 1 - math.exp(-0.5 / 2.0)
    pose = (0.75, 1.25, 0.0)  # a beam along row 2 to the wall at column 9
    grid1 = integrate_scan(grid, sensor.scan(w, pose, np.random.default_rng(0)), model)
    p = grid1.occupancy[2]
    logit0 = math.log(p0 / (1 - p0))
    sig = lambda v: 1 / (1 + math.exp(-v))  # noqa: E731
    assert p[1:9] == pytest.approx(sig(logit0 + math.log(0.3 / 0.7)), rel=1e-9)
    assert p[9] == pytest.approx(sig(logit0 + math.log(0.8 / 0.2)), rel=1e-9)
    assert p[10:] == pytest.approx(p0, rel=1e-12)  # behind the wall: the prior
    assert grid1.known[2, 1:10].all() and not grid1.known[2, 10:].any()
    # many scans saturate at the clamp, never NaN, never certain
    g = grid1
    for seed in range(12):
        g = integrate_scan(g, sensor.scan(w, pose, np.random.default_rng(seed)), model)
    assert g.occupancy[2, 3] == pytest.approx(sig(-3.0), rel=1e-9)
    assert g.occupancy[2, 9] == pytest.approx(sig(3.0), rel=1e-9)
    assert np.isfinite(g.rate).all()


def test_log_odds_counts_every_beam_through_a_cell():
    """Issue 16 test gap: clipping the beam counts to 1 passed; near the sensor a cell
    is crossed by many beams of one scan and each adds its log-odds."""
    occ = np.zeros((10, 12), bool)
    occ[:, 0] = occ[:, -1] = occ[0, :] = occ[-1, :] = True
    occ[4:6, 8] = True
    w = World(occ, 0.5, (0.0, 0.0))
    # noise of 0.02 m: no reading ends within the references' corner slack of a cell edge
    sensor = RangeSensor(beams=48, max_range=20.0, noise=0.02)
    model = InverseSensorModel(p_free=0.4, p_occupied=0.6, clamp=30.0)
    grid = w.unknown_grid(unknown=2.0)
    pose = (2.6, 2.35, 0.1)
    scan = sensor.scan(w, pose, np.random.default_rng(1))
    new = integrate_scan(grid, scan, model)
    free, hit = reference_marks(
        occ.shape,
        pose[0] / 0.5,
        pose[1] / 0.5,
        scan.directions,
        scan.ranges / 0.5,
        scan.hits,
        CROSSING_EPS,
    )
    assert free.max() >= 5 and hit.max() >= 2  # several beams through one cell
    p0 = 1 - math.exp(-0.5 / 2.0)
    logit = math.log(p0 / (1 - p0)) + free * model.l_free + hit * model.l_occupied
    seen = (free > 0) | (hit > 0)
    expected = np.where(seen, 1 / (1 + np.exp(-logit)), p0)
    np.testing.assert_allclose(new.occupancy, expected, rtol=1e-9, atol=0)
    assert np.array_equal(new.known, seen)


def test_coverage_counts_known_target_cells():
    w = World(np.zeros((4, 4), bool), 1.0, (0, 0))
    g = w.unknown_grid()
    target = np.zeros((4, 4), bool)
    target[:2] = True
    known = np.zeros((4, 4), bool)
    known[0, :3] = True
    known[3, 3] = True
    g = g.with_rate(g.rate, known=known)
    assert coverage(g, target) == 3 / 8
    with pytest.raises(ValueError, match="no cells"):
        coverage(g, np.zeros((4, 4), bool))
    with pytest.raises(ValueError, match="shape"):
        coverage(g, np.zeros((3, 4), bool))


def test_model_validation():
    with pytest.raises(ValueError, match="p_free"):
        InverseSensorModel(p_free=0.6)
    with pytest.raises(ValueError, match="p_occupied"):
        InverseSensorModel(p_occupied=0.4)
    with pytest.raises(ValueError, match="clamp"):
        InverseSensorModel(clamp=math.inf)
    with pytest.raises(ValueError, match="initial_log_odds"):
        InverseSensorModel(clamp=2.0, initial_log_odds=3.0)


@pytest.mark.parametrize(
    "model", [None, InverseSensorModel(), InverseSensorModel(initial_log_odds=0.0, clamp=4.0)]
)
def test_map_builder_equals_integrate_scan(model):
    world = generate_world("rooms", (30, 30), 0.25, seed=2)
    rng = np.random.default_rng(1)
    sensor = RangeSensor(beams=40, max_range=5.0, noise=None if model is None else 0.05)
    grid = world.unknown_grid()
    builder = MapBuilder(grid, model)
    for pose in _walk(world, 8, rng):
        scan = sensor.scan(world, pose, rng)
        grid = integrate_scan(grid, scan, model)
        reached = builder.add(scan)
        assert reached == int(np.count_nonzero(sum(scan_counts(grid, scan))))
    assert builder.scans == 8
    assert builder.grid == grid  # the same rates, known cells and geometry
    assert builder.grid is not builder.grid  # a fresh grid each time, the builder goes on


def test_initial_log_odds_starts_unknown_cells_at_one_half():
    occ = np.zeros((3, 10), bool)
    occ[:, 8] = True
    world = World(occ, 0.5, (0.0, 0.0))
    model = InverseSensorModel(p_free=0.3, p_occupied=0.8, clamp=5.0, initial_log_odds=0.0)
    scan = Scan.from_ranges((0.75, 0.75, 0.0), [0.0], [3.25], 20.0)  # ends in column 7.. 8
    grid = integrate_scan(world.unknown_grid(), scan, model)
    assert grid.occupancy[1, 1:8] == pytest.approx(0.3, rel=1e-12)  # sigmoid(0 + logit 0.3)
    assert grid.occupancy[1, 8] == pytest.approx(0.8, rel=1e-12)
    # known cells go on from where they are
    again = integrate_scan(grid, scan, model)
    assert again.occupancy[1, 3] == pytest.approx(1 / (1 + (0.7 / 0.3) ** 2), rel=1e-12)


def test_scan_from_ranges_follows_rep_117():
    angles = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    ranges = np.array([1.0, np.inf, np.nan, -np.inf, 0.01, 12.0, 9.99])
    scan = Scan.from_ranges((1.0, 2.0, 0.5), angles, ranges, max_range=10.0, min_range=0.05)
    # NaN, -inf and readings below range_min are dropped; inf and >= max are "no return"
    assert scan.ranges.tolist() == [1.0, 10.0, 10.0, 9.99]
    assert scan.hits.tolist() == [True, False, False, True]
    assert np.cos(scan.angles - 0.5 - np.array([0.0, 0.5, 2.5, 3.0])) == pytest.approx(1.0)
    assert scan.endpoints[0] == pytest.approx([1 + math.cos(0.5), 2 + math.sin(0.5)])
    with pytest.raises(ValueError, match="one per beam"):
        Scan.from_ranges((0, 0, 0), [0.0, 1.0], [1.0], 5.0)
    with pytest.raises(ValueError, match="finite"):
        Scan.from_ranges((0, math.nan, 0), [0.0], [1.0], 5.0)
