"""CSQMI (rangemi.baselines.csqmi_beam) against enumeration of all maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.reference.baselines import csqmi_enumerated
from tests.tolerances import BASELINE_RTOL, CSQMI_ENUM_RTOL

from rangemi.baselines import csqmi_beam


@pytest.mark.parametrize("n", range(1, 11))
def test_csqmi_equals_enumeration_over_all_maps(n):
    rng = np.random.default_rng(100 + n)
    o = rng.uniform(0, 1, n)
    if n >= 3:
        o[1] = 0.0  # certain cells take part too
        o[-1] = 1.0
    for sigma, cell in ((0.5, 1.0), (0.04, 0.1)):
        edges = np.arange(n + 1) * cell
        expected = csqmi_enumerated(o, edges, sigma)
        got = csqmi_beam(o, sigma=sigma, cell_size=cell)
        assert got == pytest.approx(expected, rel=CSQMI_ENUM_RTOL, abs=1e-12)


@settings(max_examples=20, deadline=None)
@given(
    o=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=6),
    widths=st.lists(st.floats(0.05, 1.0), min_size=6, max_size=6),
    sigma=st.floats(0.05, 1.0),
)
def test_csqmi_with_unequal_cells_equals_enumeration(o, widths, sigma):
    w = np.array(widths[: len(o)])
    edges = np.concatenate(([0.0], np.cumsum(w)))
    expected = csqmi_enumerated(o, edges, sigma)
    got = csqmi_beam(o, sigma=sigma, widths=w)
    assert got == pytest.approx(expected, rel=CSQMI_ENUM_RTOL, abs=1e-12)


def test_csqmi_of_a_certain_beam_is_zero():
    # nothing uncertain: the scan tells nothing
    for o in ([0.0, 0.0, 0.0], [0.0, 1.0, 0.3], [1.0]):
        assert csqmi_beam(o, sigma=0.3) == pytest.approx(0.0, abs=1e-14)


def test_csqmi_is_a_long_beam_without_underflow():
    # Π q_l over 5000 cells is ~1e-1500: the closed form must not underflow
    o = np.full(5000, 0.5)
    value = csqmi_beam(o, sigma=0.5, truncate="auto")
    assert math.isfinite(value) and value > 0.0
    short = csqmi_beam(o[:60], sigma=0.5, truncate="auto")
    # the beam is blocked long before cell 60: extending it changes nothing visible
    assert value == pytest.approx(short, rel=1e-12)


def test_truncated_csqmi_converges_to_exact():
    o = np.random.default_rng(5).uniform(0, 0.3, 60)
    exact = csqmi_beam(o, sigma=1.0, cell_size=0.5)
    errors = [abs(csqmi_beam(o, sigma=1.0, cell_size=0.5, truncate=t) - exact) for t in range(30)]
    assert errors[0] > 1e-3 * exact
    assert errors[-1] < 1e-12 * exact
    assert max(errors[12:]) <= errors[10] <= errors[5] <= errors[1]
    assert csqmi_beam(o, sigma=1.0, cell_size=0.5, truncate=60) == exact
    # Charrow's B = ⌊4√2 σ/h⌋ + 1 = 12 cells here
    auto = csqmi_beam(o, sigma=1.0, cell_size=0.5, truncate="auto")
    assert auto == csqmi_beam(o, sigma=1.0, cell_size=0.5, truncate=12)
    assert auto == pytest.approx(exact, rel=1e-5)


def test_equal_widths_equal_cell_size():
    o = [0.1, 0.6, 0.3, 0.9]
    a = csqmi_beam(o, sigma=0.2, cell_size=0.25)
    b = csqmi_beam(o, sigma=0.2, widths=[0.25] * 4)
    assert a == pytest.approx(b, rel=BASELINE_RTOL)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"occupancy": [0.5], "sigma": 0.0}, "sigma"),
        ({"occupancy": [0.5], "sigma": float("nan")}, "sigma"),
        ({"occupancy": [-0.1], "sigma": 1.0}, r"\[0, 1\]"),
        ({"occupancy": [0.5], "sigma": 1.0, "truncate": 1.5}, "truncate"),
        ({"occupancy": [0.5], "sigma": 1.0, "widths": [-1.0]}, "widths"),
    ],
)
def test_bad_input_is_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        csqmi_beam(**kwargs)
