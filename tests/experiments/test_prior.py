"""§5.5: priors of unknown space and the resolution dependence of p = 1/2."""

from __future__ import annotations

import numpy as np
import pytest

from rangemi import OccupancyGrid
from rangemi.experiments.prior import (
    grey_unknown,
    prior_surfaces,
    refined,
    resolution_dependence,
)
from rangemi.experiments.surfaces import best_view, compare_surfaces, view_cells


def test_refined_map_is_the_same_world():
    p = np.array([[0.0, 1.0], [np.nan, 0.5]])
    grid = OccupancyGrid.from_occupancy(p, 0.2, unknown=2.0)
    fine = refined(grid, 2)
    assert fine.shape == (4, 4) and fine.resolution == pytest.approx(0.1)
    np.testing.assert_array_equal(fine.rate[::2, ::2], grid.rate)
    np.testing.assert_array_equal(fine.known[1::2, 1::2], grid.known)


def test_a_mean_free_path_does_not_depend_on_the_resolution_but_half_does():
    rows = {r["label"]: r for r in resolution_dependence(priors=(3.0, "half"), beams=48)}
    same, half = rows["ℓ = 3 m"], rows["p = 1/2"]
    assert same["unknown_mean_free_path_m"] == pytest.approx([3.0, 3.0])
    assert half["unknown_mean_free_path_m"] == pytest.approx([0.1 / np.log(2), 0.05 / np.log(2)])
    assert abs(same["mean_ratio_fine_over_coarse"] - 1) < 0.02
    assert abs(half["mean_ratio_fine_over_coarse"] - 1) > 2 * abs(
        same["mean_ratio_fine_over_coarse"] - 1
    )


def test_prior_surfaces_and_their_comparison():
    p = np.zeros((20, 30))
    p[:, 0] = p[:, -1] = p[0] = p[-1] = 1.0
    p[1:-1, 20:-1] = np.nan
    base = OccupancyGrid.from_occupancy(p, 0.1)
    unknown = ~base.known
    surfaces = prior_surfaces(base, unknown, (1.0, "half"), beams=24)
    assert set(surfaces) == {1.0, "half"}
    (g1, s1), (gh, sh) = surfaces[1.0], surfaces["half"]
    assert g1.rate[5, 25] == pytest.approx(1.0) and gh.rate[5, 25] == pytest.approx(np.log(2) / 0.1)
    cells = view_cells(g1)
    d = compare_surfaces(s1, sh, cells, 0.1)
    assert -1 <= d["spearman"] <= 1 and 0 <= d["top_overlap"] <= 1
    assert d["best_reference_yx"] == list(best_view(s1, cells))
    assert compare_surfaces(s1, s1, cells, 0.1)["best_view_shift_m"] == 0.0


def test_grey_unknown_reads_the_grey_level():
    vac = np.array([[127 / 255, 1.0], [0.0, 128 / 255]])
    grid = OccupancyGrid.from_vacancy(vac, 1.0)
    np.testing.assert_array_equal(grey_unknown(grid), [[True, False], [False, False]])
