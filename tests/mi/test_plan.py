"""SurfacePlan: the same surfaces as mutual_information, memory kept between maps."""

import math

import numpy as np
import pytest

import rangemi
from rangemi import GaussianNoise, OccupancyGrid, SurfacePlan, mutual_information


def _grid(seed, shape=(13, 17), h=0.1):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 1.0, 0.3, np.nan], size=shape, p=[0.5, 0.15, 0.15, 0.2])
    return OccupancyGrid.from_occupancy(p, h, unknown=1.5)


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"beams": 24},
        {"beams": 24, "fov": math.pi / 2},
        {"beams": 24, "fov": math.pi / 2, "orientations": 8},
        {"beams": 16, "volume_element": False},
        {"beams": 16, "noise": GaussianNoise(0.05)},
    ],
)
def test_plan_equals_mutual_information_for_every_map(kwargs):
    plan = SurfacePlan((13, 17), **kwargs)
    for seed in range(3):  # several maps through one plan: nothing carries over
        grid = _grid(seed, h=0.1 + 0.05 * seed)
        np.testing.assert_array_equal(plan(grid), mutual_information(grid, **kwargs))


def test_plan_in_three_dimensions():
    rng = np.random.default_rng(4)
    p = np.where(rng.random((5, 6, 7)) < 0.7, 0.0, 0.8)
    plan = SurfacePlan((5, 6, 7), beams=40)
    for h in (0.1, 0.2):
        grid = OccupancyGrid.from_occupancy(p, h)
        np.testing.assert_array_equal(plan(grid), mutual_information(grid, 40))


def test_results_are_owned_by_the_caller():
    plan = SurfacePlan((13, 17), beams=12)
    first = plan(_grid(0))
    kept = first.copy()
    plan(_grid(1))
    np.testing.assert_array_equal(first, kept)


def test_plan_refuses_other_shapes_and_bad_arguments():
    plan = SurfacePlan((13, 17), beams=12)
    with pytest.raises(ValueError, match=r"shape \(13, 17\)"):
        plan(_grid(0, shape=(17, 13)))
    with pytest.raises(ValueError, match="OccupancyGrid"):
        plan(np.zeros((13, 17)))
    for shape in [(5,), (0, 4), (2.5, 3), "ab", 7]:
        with pytest.raises(ValueError, match="shape must be"):
            SurfacePlan(shape)
    with pytest.raises(ValueError, match="beams"):
        SurfacePlan((4, 4), beams=0)
    with pytest.raises(ValueError, match="noise_rate"):
        SurfacePlan((4, 4), noise_rate=-1.0)
    assert "SurfacePlan" in rangemi.__all__
    assert repr(plan) == "SurfacePlan(shape=(13, 17), beams=12)"


def test_noise_is_checked_once_and_its_tables_built_once_per_plan():
    """A user's noise model is validated once per call, and a plan builds its kernel
    tables once for all the maps it computes (not at every surface)."""
    from rangemi import NoiseModel

    class Counting(NoiseModel):
        checks = 0
        pdfs = 0

        def pdf(self, x):
            Counting.pdfs += 1
            x = np.abs(np.asarray(x, dtype=float))
            return np.where(x < self.half_width, 1.0 / (2 * self.half_width), 0.0)

        def check(self):
            Counting.checks += 1
            super().check()

    noise = Counting(0.2)
    grid = rangemi.OccupancyGrid.from_occupancy(np.full((6, 7), 0.3), 0.1)
    rangemi.mutual_information(grid, 8, noise=noise)
    assert Counting.checks == 1
    plan = rangemi.SurfacePlan(grid.shape, 8, noise=noise)
    plan(grid)
    pdfs = Counting.pdfs
    plan(grid)
    assert Counting.checks == 2  # once for the plan
    assert Counting.pdfs == pdfs  # the second surface reused the tables
