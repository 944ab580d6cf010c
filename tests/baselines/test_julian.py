"""Julian-style beam MI: the integral over the reading converges to exact FSMI."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rangemi.baselines import fsmi_beam, julian_beam


def test_julian_integral_converges_to_exact_fsmi():
    o = np.random.default_rng(6).uniform(0, 1, 12)
    kw = {"sigma": 0.15, "delta_occ": 2.0, "delta_emp": 0.4, "cell_size": 0.1}
    exact = fsmi_beam(o, **kw)
    errors = [abs(julian_beam(o, **kw, points_per_cell=m) - exact) for m in (1, 2, 4, 8, 16, 32)]
    # the midpoint rule on a smooth density: second order in the step
    ratios = [a / b for a, b in itertools.pairwise(errors)]
    assert all(3.5 < r < 4.5 for r in ratios[1:]), ratios
    assert errors[-1] < 1e-5 * exact


def test_julian_defaults_are_close_to_fsmi():
    o = [0.2, 0.5, 0.5, 0.9, 0.1]
    got = julian_beam(o, sigma=0.5, delta_occ=1.5, delta_emp=1 / 1.5)
    assert got == pytest.approx(fsmi_beam(o, sigma=0.5), rel=1e-4)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sigma": 0.0}, "sigma"),
        ({"sigma": 1.0, "points_per_cell": 0}, "points_per_cell"),
        ({"sigma": 1.0, "delta_occ": -1.0}, "delta_occ"),
    ],
)
def test_bad_input_is_named(kwargs, match):
    args = {"delta_occ": 1.5, "delta_emp": 0.5, **kwargs}
    with pytest.raises(ValueError, match=match):
        julian_beam([0.5, 0.5], **args)
