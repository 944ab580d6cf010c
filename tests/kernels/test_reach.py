"""The range-limited recursion (kernels.reach) against quadrature of its definition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rangemi import beam_mutual_information
from tests.reference.max_range import beam_mi_barely, entropy_scale_barely, line_mi_barely
from tests.tolerances import RANGE_RTOL

NOISE_RATE = 1e3  # moderate Λ: the quadrature resolves the walls


def _check_line(rates, widths, dimension, max_range):
    rates = np.asarray(rates, dtype=float)
    widths = np.asarray(widths, dtype=float)
    want = line_mi_barely(rates, widths, dimension, NOISE_RATE, max_range, end="wall", dps=25)
    got = beam_mutual_information(
        np.exp(-rates), widths, dimension=dimension, noise_rate=NOISE_RATE, max_range=max_range
    )
    scale = max(
        entropy_scale_barely(rates[i:], widths[i:], dimension, NOISE_RATE, max_range, dps=20)
        for i in range(len(rates))
    )
    np.testing.assert_allclose(
        got, want, rtol=RANGE_RTOL, atol=RANGE_RTOL * np.abs(want).max() + 1e-13 * scale
    )


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize(
    "max_range",
    [
        0.05,  # shorter than a cell
        0.3,  # inside the second cell
        0.7,  # exactly on a cell boundary (0.3 + 0.4)
        1.0,
        2.35,  # past the line's end: the map edge ends every beam
        1e6,
    ],
)
def test_mixed_line_against_quadrature(dimension, max_range):
    rates = [0.0, 2.0, 0.4, math.inf, 0.05, 0.0, 1.5]
    widths = [0.3, 0.4, 0.2, 0.3, 0.5, 0.25, 0.4]
    _check_line(rates, widths, dimension, max_range)


@pytest.mark.parametrize("dense", [50.0, 400.0, 700.0])
@pytest.mark.parametrize("max_range", [0.3, 1.3])
def test_cells_dense_but_not_opaque(dense, max_range):
    """Cells with e^{-λw} between e^{-708} and e^{-37}: the running product of the
    2-D kernel underflowed across them (NaN where the range ended in the next cell)."""
    rates = [dense, 0.5, dense / 2, 0.9, 0.0]
    widths = [1.0, 0.6, 1.0, 0.5, 1.0]
    for dimension in (1, 2, 3):
        _check_line(rates, widths, dimension, max_range)


_cell = st.tuples(
    st.one_of(st.just(0.0), st.just(math.inf), st.floats(1e-4, 5.0), st.floats(1e-3, 0.2)),
    st.floats(0.0, 1.2),
)


@settings(max_examples=40, deadline=None)
@given(
    cells=st.lists(_cell, min_size=1, max_size=7),
    dimension=st.sampled_from([1, 2, 3]),
    fraction=st.floats(0.01, 1.3),
)
@example(cells=[(math.inf, 0.5), (math.inf, 0.25)], dimension=2, fraction=0.5)  # was NaN
def test_random_lines_against_quadrature(cells, dimension, fraction):
    rates, widths = (list(v) for v in zip(*cells, strict=True))
    widths[0] = max(widths[0], 0.05)
    _check_line(rates, widths, dimension, fraction * sum(widths))


def test_the_wall_at_the_range_is_the_no_return_symbol_as_the_noise_vanishes():
    """The kernel's end (a rate-Λ wall at r_max) is the no-return reading: their MI
    differ by O(P/Λ) (docs/max_range.md)."""
    rates, widths = [0.0, 0.8, 0.3, 2.0], [0.5, 0.5, 0.5, 0.5]
    for noise_rate in (1e3, 1e6):
        wall = beam_mi_barely(rates, widths, 2, noise_rate, 1.2, end="wall")
        symbol = beam_mi_barely(rates, widths, 2, noise_rate, 1.2, end="symbol")
        assert abs(wall - symbol) < 20.0 / noise_rate * (1 + abs(symbol))
    got = beam_mutual_information(np.exp(-np.array(rates)), widths, max_range=1.2)[0]
    symbol = beam_mi_barely(rates, widths, 2, 9e100, 1.2, end="symbol", dps=120)
    assert got == pytest.approx(symbol, rel=1e-12)


def test_free_corridor_beyond_which_lies_unknown_space():
    """A start in known free space with unknown space beyond the range: the range-limited
    MI is ~0 while the unlimited one is large (no cancellation leaks out)."""
    rates = [0.0] * 40 + [0.5] * 200
    widths = [0.05] * 240
    got = beam_mutual_information(np.exp(-np.array(rates)), widths, max_range=1.5)
    unlimited = beam_mutual_information(np.exp(-np.array(rates)), widths)
    assert unlimited[0] > 1.0
    assert 0.0 <= got[0] <= 1e-90  # the wall carried through free cells: 1/Λ
    assert np.all(got >= 0.0)


def test_range_beyond_the_line_is_the_unlimited_mi_exactly():
    rng = np.random.default_rng(5)
    vac = rng.uniform(0, 1, 300)
    widths = rng.uniform(0, 0.1, 300)
    for dimension in (1, 2, 3):
        a = beam_mutual_information(vac, widths, dimension=dimension)
        b = beam_mutual_information(vac, widths, dimension=dimension, max_range=widths.sum())
        np.testing.assert_array_equal(a, b)


def test_information_grows_with_the_range():
    rng = np.random.default_rng(2)
    vac = rng.uniform(0.2, 1.0, 60)
    widths = np.full(60, 0.1)
    values = [
        beam_mutual_information(vac, widths, dimension=1, max_range=r) for r in (0.5, 1.5, 3.0)
    ]
    assert np.all(values[0] <= values[1] + 1e-12) and np.all(values[1] <= values[2] + 1e-12)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "8", True])
def test_bad_max_range(bad):
    with pytest.raises(ValueError, match="max_range"):
        beam_mutual_information([0.5], [1.0], max_range=bad)
