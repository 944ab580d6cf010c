"""Algorithm 1 per beam against direct quadrature (issue 3 §3)."""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi import beam_mutual_information
from rangemi.kernels.recursion import g_series, gamma_terms
from tests.reference.quadrature import beam_mi_quadrature, entropy_scale
from tests.tolerances import GAMMA_RTOL, QUADRATURE_ATOL_OF_ENTROPY, QUADRATURE_RTOL

LAMBDAS = (9e100, 50.0)


def _g_ref(k, x):
    with mp.workdps(50):
        return float(mp.gammainc(k + 1, 0, mp.mpf(x)) / mp.mpf(x) ** k)


@pytest.mark.parametrize(
    "x",
    [1e-300, 1e-12, 3e-8, 1e-4, 0.0099, 0.05, 0.0999, 0.1, 0.5, 1.0, 3.0, 30.0, 745.0, 1e6, 1e100],
)
def test_gamma_terms_match_mpmath(x):
    p, g0, g1, g2 = gamma_terms(x)
    assert p == pytest.approx(math.exp(-x), rel=GAMMA_RTOL, abs=1e-300)  # 0 past WALL_X
    for k, got in enumerate((g0, g1, g2)):
        assert got == pytest.approx(_g_ref(k, x), rel=GAMMA_RTOL, abs=1e-300)


@pytest.mark.parametrize("x", [1e-9, 1e-3, 0.01])
def test_g_series_matches_mpmath(x):
    for k in (1, 2):
        assert g_series(k, x, 12) == pytest.approx(_g_ref(k, x), rel=GAMMA_RTOL)


def _check_line(rates, widths, dimension, noise_rate):
    vac = np.exp(-np.asarray(rates, dtype=float))
    got = beam_mutual_information(vac, widths, dimension=dimension, noise_rate=noise_rate)
    with np.errstate(divide="ignore"):
        rates = -np.log(vac)
    for i in range(len(rates)):
        ref = float(beam_mi_quadrature(list(rates[i:]), list(widths[i:]), dimension, noise_rate))
        scale = float(entropy_scale(list(rates[i:]), list(widths[i:]), dimension, noise_rate))
        tol = QUADRATURE_RTOL * abs(ref) + QUADRATURE_ATOL_OF_ENTROPY * scale
        assert abs(got[i] - ref) <= tol, (i, rates[i:], widths[i:], got[i], ref)


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize("noise_rate", LAMBDAS)
@pytest.mark.parametrize("lam_w", [1e-12, 3e-8, 3e-6, 1e-3, 0.05, 0.3, 1.0, 7.0, 1e3])
def test_single_cell_matches_quadrature(dimension, noise_rate, lam_w):
    """One cell then the wall: where the textbook recurrence fails for small λw."""
    w = 0.37
    _check_line([lam_w / w], [w], dimension, noise_rate)


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize("noise_rate", LAMBDAS)
def test_free_and_occupied_cells(dimension, noise_rate):
    _check_line([0.0, 2.0, np.inf, 0.0, 1e-9], [0.2, 0.5, 0.1, 1.3, 0.4], dimension, noise_rate)


@settings(max_examples=25, deadline=None)
@given(
    dimension=st.sampled_from([1, 2, 3]),
    noise_rate=st.sampled_from(LAMBDAS),
    cells=st.lists(
        st.tuples(
            st.one_of(st.just(0.0), st.just(math.inf), st.floats(-12, 3)),
            st.floats(0.02, 1.5),
        ),
        min_size=1,
        max_size=4,
    ),
)
def test_random_lines_match_quadrature(dimension, noise_rate, cells):
    widths = [w for _, w in cells]
    rates = [(10.0**c) / w if c not in (0.0, math.inf) else c for c, w in cells]
    _check_line(rates, widths, dimension, noise_rate)


def test_dtheta_scales_linearly():
    v, w = [0.9, 0.4, 0.99], [0.1, 0.2, 0.3]
    one = beam_mutual_information(v, w, dimension=2, dtheta=1.0)
    assert np.allclose(beam_mutual_information(v, w, dimension=2, dtheta=0.25), 0.25 * one)


def test_empty_beam():
    assert beam_mutual_information([], [], dimension=2).shape == (0,)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"vacancy": [0.5, 1.2], "widths": [1, 1]}, "in \\[0, 1\\]"),
        ({"vacancy": [0.5, np.nan], "widths": [1, 1]}, "NaN"),
        ({"vacancy": [0.5], "widths": [1, 1]}, "one length"),
        ({"vacancy": [0.5], "widths": [-1]}, ">= 0"),
        ({"vacancy": [0.5], "widths": [1], "dimension": 4}, "dimension"),
        ({"vacancy": [0.5], "widths": [1], "dtheta": 0}, "dtheta"),
        ({"vacancy": [0.5], "widths": [1], "noise_rate": -3}, "noise_rate"),
    ],
)
def test_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        beam_mutual_information(**kwargs)


@pytest.mark.parametrize(
    "x",
    [
        1e-300,
        1e-9,
        0.01,
        0.0499,
        0.0999,
        0.1,
        0.1004,
        0.134,
        0.2499,
        0.25,
        0.7,
        2.0,
        50.0,
        708.5,
        800.0,
    ],
)
def test_cell_terms2_match_mpmath(x):
    """The 2-D fast path: e^{-x} - 1, e^{-x} and g_1 in every tier of x."""
    from rangemi.kernels.recursion import cell_terms2

    e, p, g1 = cell_terms2(x)
    with mp.workdps(50):
        assert e == pytest.approx(float(mp.expm1(-mp.mpf(x))), rel=GAMMA_RTOL)
        assert p == pytest.approx(float(mp.exp(-mp.mpf(x))), rel=GAMMA_RTOL, abs=1e-300)
    assert g1 == pytest.approx(_g_ref(1, x), rel=GAMMA_RTOL)


def test_inlined_exponential_against_mpmath():
    """exp_neg over its whole range, including the ends of each reduction interval."""
    from rangemi.kernels.recursion import WALL_X, exp_neg

    xs = np.concatenate(
        [
            np.linspace(0.0, 3.0, 301),
            np.geomspace(0.2, WALL_X, 400),
            np.arange(1, 1000) * math.log(2) / 2,
        ]
    )
    for x in xs[xs <= WALL_X]:
        with mp.workdps(30):
            ref = float(mp.exp(-mp.mpf(float(x))))
        assert exp_neg(float(x)) == pytest.approx(ref, rel=2e-16 * 4, abs=1e-307)
