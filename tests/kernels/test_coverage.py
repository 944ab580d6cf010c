"""The combination of given scans' coverage into the two weights of the bounds."""

import numpy as np
import pytest

from rangemi.geometry import beam_directions
from rangemi.kernels.coverage import coverage2d, unmeasured_weights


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
