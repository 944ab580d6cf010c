"""Monte Carlo expected information gain against a serial twin and exact expectations."""

from __future__ import annotations

import numpy as np
import pytest
from tests.reference.baselines import monte_carlo_twin
from tests.tolerances import MC_SIGMAS, TWIN_RTOL

from rangemi.baselines import monte_carlo
from rangemi.grid import OccupancyGrid


def _grid(shape, seed, resolution=0.1):
    rng = np.random.default_rng(seed)
    p = rng.uniform(0, 1, shape)
    p[rng.random(shape) < 0.1] = 0.0
    return OccupancyGrid.from_occupancy(p, resolution)


@pytest.mark.parametrize(("shape", "beams"), [((5, 6), 8), ((3, 4, 3), 30), ((7,), 2)])
def test_monte_carlo_equals_serial_twin(shape, beams):
    grid = _grid(shape, 1)
    got = monte_carlo(grid, beams, 4, seed=7)
    np.testing.assert_allclose(
        got, monte_carlo_twin(grid, beams, 4, seed=7), rtol=TWIN_RTOL, atol=1e-13
    )


def _reach_entropy(o, h, start):
    """Exact expected revealed entropy of the ±x beams from ``start`` in a 1-D map."""
    total = h[start]
    for step in (1, -1):
        reach = 1.0 - o[start]
        i = start + step
        while 0 <= i < o.size:
            total += reach * h[i]
            reach *= 1.0 - o[i]
            i += step
    return total


def test_monte_carlo_mean_matches_the_exact_expectation_in_1d():
    grid = _grid((9,), 2)
    o, h = grid.occupancy, grid.cell_entropy()
    mean, err = monte_carlo(grid, 2, 3000, seed=11, return_error=True)
    exact = np.array([_reach_entropy(o, h, i) for i in range(9)])
    assert (err > 0).all()
    assert np.all(np.abs(mean - exact) < MC_SIGMAS * err + 1e-12)


def test_monte_carlo_single_beam_in_2d_and_3d():
    # one beam along +x: only the row of the cell can be revealed
    grid2 = _grid((3, 8), 3)
    grid3 = _grid((2, 2, 8), 4)
    for grid in (grid2, grid3):
        mean, err = monte_carlo(grid, 1, 2000, seed=5, return_error=True)
        o = grid.occupancy.reshape(-1, 8)
        h = grid.cell_entropy().reshape(-1, 8)
        exact = np.empty_like(o)
        for r in range(o.shape[0]):
            for x in range(8):
                total, reach = h[r, x], 1.0 - o[r, x]
                for i in range(x + 1, 8):
                    total += reach * h[r, i]
                    reach *= 1.0 - o[r, i]
                exact[r, x] = total
        assert np.all(np.abs(mean.reshape(-1, 8) - exact) < MC_SIGMAS * err.reshape(-1, 8) + 1e-12)


def test_selected_cells_see_the_same_samples():
    grid = _grid((6, 6), 5)
    full = monte_carlo(grid, 12, 5, seed=3)
    cells = np.array([[0, 0], [2, 3], [5, 5]])
    part = monte_carlo(grid, 12, 5, seed=3, cells=cells)
    np.testing.assert_allclose(part, full[tuple(cells.T)], rtol=1e-12)


def test_a_known_map_reveals_nothing():
    p = np.zeros((4, 5))
    p[:, 2] = 1.0
    grid = OccupancyGrid.from_occupancy(p, 0.1)
    mean, err = monte_carlo(grid, 8, 3, seed=0, return_error=True)
    assert np.abs(mean).max() == 0.0 and np.abs(err).max() == 0.0


def test_seed_makes_it_reproducible():
    grid = _grid((4, 4), 6)
    a = monte_carlo(grid, 8, 3, seed=42)
    np.testing.assert_array_equal(a, monte_carlo(grid, 8, 3, seed=np.random.default_rng(42)))
    assert not np.array_equal(a, monte_carlo(grid, 8, 3, seed=43))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"samples": 0}, "samples"),
        ({"beams": -1}, "beams"),
        ({"cells": np.array([[0, 9]])}, "outside"),
        ({"cells": np.array([0.5, 1.0])}, "shape"),
    ],
)
def test_bad_input_is_named(kwargs, match):
    args = {"beams": 4, "samples": 2, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=match):
        monte_carlo(_grid((3, 3), 0), **args)


@pytest.mark.parametrize("shape", [(5, 7), (9,), (3, 4, 4)])
def test_monte_carlo_with_range_equals_serial_twin(shape):
    grid = _grid(shape, 2)
    beams = 2 if len(shape) == 1 else 8
    r = 1.7 * grid.resolution
    got = monte_carlo(grid, beams, 4, seed=7, max_range=r)
    np.testing.assert_allclose(
        got, monte_carlo_twin(grid, beams, 4, seed=7, max_range=r), rtol=TWIN_RTOL, atol=1e-13
    )
    assert np.all(got <= monte_carlo(grid, beams, 4, seed=7) + 1e-12)
