"""The conditional Monte Carlo of §5.4 against the independent reference walker."""

from __future__ import annotations

import numpy as np
from tests.reference.monte_carlo import expected_entropy_reduction

from rangemi.experiments.conditional import (
    bounds_against_monte_carlo,
    bounds_room,
    conditional_monte_carlo,
    given_beams,
)
from rangemi.geometry import beam_directions


def test_given_beams_start_in_the_scan_cell_and_stop_at_the_edge():
    grid = bounds_room()
    traced = given_beams(grid, [(1.05, 0.85)], 8)
    assert len(traced) == 8
    start = np.ravel_multi_index((8, 10), grid.shape)
    for cells in traced:
        assert cells[0] == start
        iy, ix = np.unravel_index(cells[-1], grid.shape)
        assert iy in (0, grid.shape[0] - 1) or ix in (0, grid.shape[1] - 1)


def test_conditional_monte_carlo_agrees_with_the_reference():
    grid = bounds_room()
    h = grid.resolution
    given = [(1.05, 0.85), (2.05, 1.65)]
    ours, err = conditional_monte_carlo(grid, given, 60, 120, seed=0)
    dirs = beam_directions(2, 60)[0]
    ref = expected_entropy_reduction(
        grid.occupancy, dirs, 120, seed=5, given=[(x / h, y / h) for x, y in given]
    )
    # independent samples, and the reference also counts cells a beam touches at a corner
    assert abs(ours.mean() / ref.mean() - 1) < 0.03
    assert np.corrcoef(ours.ravel(), ref.ravel())[0, 1] > 0.97
    assert np.all(err >= 0)


def test_no_given_scan_leaves_the_gain_and_the_bounds_unconditional():
    grid = bounds_room()
    c = bounds_against_monte_carlo(grid, [], beams=24, samples=4, seed=0)
    np.testing.assert_allclose(c["lower"], 1.0)
    np.testing.assert_allclose(c["upper"], 1.0)
    assert c["monte_carlo"].shape == c["lower"].shape == (len(c["cells"]),)
    assert 0.0 <= c["inside"] <= c["inside_margin"] <= 1.0
