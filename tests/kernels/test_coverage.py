"""The combination of given scans' coverage into the two weights of the bounds."""

import numpy as np
import pytest

from rangemi.geometry import beam_directions
from rangemi.kernels.coverage import coverage2d, unmeasured_weights
from tests.reference.coverage import sampled_coverage
from tests.tolerances import COVERAGE_SAMPLING_ATOL


@pytest.mark.parametrize(("k", "chunks"), [(0, 1), (1, 1), (3, 1), (3, 2), (4, 3)])
def test_weights_are_the_union_bound_and_the_minimum_of_the_scans(k, chunks):
    rng = np.random.default_rng(k)
    ny, nx = 9, 12
    lam = rng.choice([0.0, 0.2, 1.5, np.inf], size=ny * nx, p=[0.6, 0.2, 0.1, 0.1])
    dirs, weights = beam_directions(2, 24)
    points = rng.uniform([0.5, 0.5], [nx - 0.5, ny - 0.5], (k, 2))
    counts = rng.integers(6, 25, k)  # some scans see only part of the circle
    scan_dirs = np.zeros((k, 24, 2))
    for j in range(k):
        scan_dirs[j, : counts[j]] = dirs[: counts[j]]
    q = np.empty((2, ny * nx))
    unmeasured_weights(lam, ny, nx, points, scan_dirs, counts, weights[0], np.inf, chunks, q)
    # independent combination of the per-scan coverage
    lo = np.ones(ny * nx)
    hi = np.ones(ny * nx)
    idx = np.empty(nx + ny + 4, np.int64)
    wid = np.empty(nx + ny + 4)
    for j in range(k):
        measured = np.zeros(ny * nx)
        visible = np.zeros(ny * nx)
        coverage2d(
            lam,
            ny,
            nx,
            *points[j],
            scan_dirs[j, : counts[j]],
            weights[0],
            np.inf,
            measured,
            visible,
            idx,
            wid,
        )
        lo = np.clip(lo - (visible > 0), 0.0, 1.0)
        hi = np.minimum(hi, 1.0 - np.minimum(measured, 1.0))
    np.testing.assert_array_equal(q[0], lo)
    np.testing.assert_array_equal(q[1], hi)


@pytest.mark.parametrize("seed", [0, 1])
def test_coverage_is_the_reach_weighted_area_sampled_independently(seed):
    """Issue 16 test gap: coverage2d was checked only against itself. With dense beams
    the swept areas (r + w/2) dθ w weighted by the reach become the integral over each
    cell of the reach of the ray to every point, sampled here without a grid walk."""
    rng = np.random.default_rng(seed)
    ny, nx = 6, 7
    lam = rng.choice([0.0, 0.2, 1.5, np.inf], size=ny * nx, p=[0.55, 0.2, 0.15, 0.1])
    x0, y0 = rng.uniform(1.0, 5.0), rng.uniform(1.0, 4.0)
    lam[int(y0) * nx + int(x0)] = 0.0  # the scanner stands in free space
    dirs, weights = beam_directions(2, 3600)
    measured = np.zeros(ny * nx)
    visible = np.zeros(ny * nx)
    idx = np.empty(nx + ny + 4, np.int64)
    wid = np.empty(nx + ny + 4)
    coverage2d(lam, ny, nx, x0, y0, dirs, weights[0], np.inf, measured, visible, idx, wid)
    ref_measured, ref_visible = sampled_coverage(lam, (ny, nx), x0, y0, samples=8)
    assert (ref_visible == 0.0).any()  # some cells lie in a wall's shadow
    assert ((ref_measured > 0.05) & (ref_measured < 0.95)).sum() >= 3  # partial reach
    np.testing.assert_allclose(measured, ref_measured, atol=COVERAGE_SAMPLING_ATOL, rtol=0)
    np.testing.assert_allclose(visible, ref_visible, atol=COVERAGE_SAMPLING_ATOL, rtol=0)
