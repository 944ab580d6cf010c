"""The volume element, shown against Monte Carlo (issue 3 §4, thesis §5.3)."""

import numpy as np
import pytest

from rangemi import OccupancyGrid, mutual_information
from rangemi.geometry import beam_directions
from tests.reference.monte_carlo import expected_entropy_reduction
from tests.tolerances import MC_CORRELATION_GAP, MC_CORRELATION_MIN


def room_2d():
    """A known room with walls and a door, inside unknown space (prior ℓ = 1 m)."""
    p = np.full((28, 28), np.nan)
    p[4:16, 4:20] = 0.0
    p[3, 3:21] = p[16, 3:21] = 1.0
    p[3:17, 3] = p[3:17, 20] = 1.0
    p[16, 10:13] = 0.0
    p[8:10, 8:10] = 1.0
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)


def box_3d():
    p = np.full((12, 12, 12), np.nan)
    p[2:9, 2:10, 2:9] = 0.0
    p[2:9, 2:10, 1] = p[2:9, 2:10, 9] = 1.0
    p[4:6, 4:6, 9] = 0.0
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=0.5)


def _corr(a, b):
    return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])


def test_volume_element_2d_matches_monte_carlo():
    grid = room_2d()
    mc = expected_entropy_reduction(grid.occupancy, beam_directions(2, 360)[0], 48, seed=0)
    with_ve = _corr(mutual_information(grid, 200), mc)
    without = _corr(mutual_information(grid, 200, volume_element=False), mc)
    assert with_ve >= MC_CORRELATION_MIN
    assert without <= with_ve - MC_CORRELATION_GAP


@pytest.mark.slow
def test_volume_element_3d_matches_monte_carlo():
    grid = box_3d()
    mc = expected_entropy_reduction(grid.occupancy, beam_directions(3, 2000)[0], 32, seed=1)
    with_ve = _corr(mutual_information(grid, 500), mc)
    without = _corr(mutual_information(grid, 500, volume_element=False), mc)
    assert with_ve >= MC_CORRELATION_MIN
    assert without <= with_ve - MC_CORRELATION_GAP
