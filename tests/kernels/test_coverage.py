"""The combination of given scans' coverage into the two weights of the bounds."""

import numpy as np
import pytest

from rangemi.kernels.coverage import combine_scans


@pytest.mark.parametrize("k", [0, 1, 3])
def test_combine_scans_is_the_union_bound_and_the_minimum(k):
    rng = np.random.default_rng(k)
    measured = rng.uniform(0.0, 1.6, (k, 50)) * (rng.uniform(size=(k, 50)) < 0.7)
    visible = np.where(measured > 0, measured + rng.uniform(0, 0.5, (k, 50)), 0.0)
    q = np.empty((2, 50))
    combine_scans(measured, visible, q)
    unseen = (visible == 0.0).astype(float)
    lo = np.clip(1.0 - (1.0 - unseen).sum(axis=0), 0.0, 1.0)
    hi = (1.0 - np.minimum(measured, 1.0)).min(axis=0, initial=1.0)
    np.testing.assert_array_equal(q[0], lo)
    np.testing.assert_array_equal(q[1], hi)
