"""The box kernels' bisection bookkeeping (`rangemi.kernels.box`)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import roots_legendre

from rangemi.kernels.box import (
    BISECTION_COLUMNS,
    GAUSS_WEIGHTS,
    KRONROD_NODES,
    KRONROD_WEIGHTS,
    MAX_SEEDS,
    MAX_SPLITS,
    MIN_PART,
    kronrod_point,
    seed_parts,
    split_part,
)

TODO = 0


@pytest.mark.parametrize("rate_span", [0.0, 1.0, 17.0, 1e3, 1e12, 1e300])
def test_seeds_cover_the_piece_and_stay_within_the_stack(rate_span):
    work = np.zeros((1, BISECTION_COLUMNS))
    top = seed_parts(work, TODO, rate_span, 1.0, True, True)
    assert 1 <= top <= MAX_SEEDS
    parts = work[TODO, : 3 * top].reshape(top, 3)
    np.testing.assert_array_equal(parts[1:, 0], parts[:-1, 1])  # contiguous
    assert parts[0, 0] == 0.0 and parts[-1, 1] == 1.0
    assert parts[0, 2] == 1.0 and parts[-1, 2] == 1.0  # the ends are mapped


def test_the_deepest_bisection_fits_the_stack():
    # always split the newest (narrowest) part, as a part that never converges would be;
    # twice the columns, so that an overflow is measured here instead of written past the end
    work = np.zeros((1, 2 * BISECTION_COLUMNS))
    top = seed_parts(work, TODO, 1e300, 1.0, True, True)
    height = top
    splits = 0
    while True:
        ta, tb = work[TODO, 3 * (top - 1)], work[TODO, 3 * (top - 1) + 1]
        if not tb - ta > MIN_PART:
            break
        top = split_part(work, TODO, top - 1, True, True)
        splits += 1
        height = max(height, top)
    assert splits <= MAX_SPLITS
    assert 3 * height <= BISECTION_COLUMNS


def test_kronrod_points_are_the_15_point_rule_and_its_gauss_part():
    g_nodes, g_weights = roots_legendre(7)
    z = np.empty(15)
    jac = np.empty(15)
    wk = np.empty(15)
    wd = np.empty(15)
    for i in range(15):
        z[i], jac[i], wk[i], wd[i] = kronrod_point(i, 2.0, 3.0, False)
    # Kronrod weights sum to 2 and integrate x^m exactly up to degree 22 (on [0, 1] here)
    t = (z - 2.0) / 3.0
    for m in (0, 5, 22):
        assert 0.5 * np.sum(wk * t**m) == pytest.approx(1.0 / (m + 1), rel=1e-13)
    np.testing.assert_array_equal(jac, 3.0)
    # the Gauss part: the 7 Legendre nodes with their weights, the other 8 with weight 0
    gauss = wk - wd
    on = np.abs(gauss) > 0
    assert on.sum() == 7
    np.testing.assert_allclose(np.sort(2 * t[on] - 1), np.sort(g_nodes), atol=1e-15)
    np.testing.assert_allclose(np.sort(gauss[on]), np.sort(g_weights), rtol=1e-13)
    assert KRONROD_NODES.shape == (8,) and KRONROD_WEIGHTS.shape == GAUSS_WEIGHTS.shape == (8,)


def test_mapped_kronrod_points_integrate_an_end_singularity():
    # ∫_0^1 s ln s ds = -1/4; the map t³(10 − 15t + 6t²) makes it smooth at both ends
    total = 0.0
    for i in range(15):
        s, jac, wk, _ = kronrod_point(i, 0.0, 1.0, True)
        total += 0.5 * wk * jac * (s * math.log(s) if s > 0 else 0.0)
    assert total == pytest.approx(-0.25, rel=1e-6)
