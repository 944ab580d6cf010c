"""FSMI (rangemi.baselines.fsmi_beam) against its definitions."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.reference.baselines import (
    bernoulli_kl,
    first_hit,
    fsmi_expected_gain,
    posterior,
    prior,
)
from tests.tolerances import BASELINE_RTOL, FSMI_LIMIT_RTOL

from rangemi.baselines import fsmi_beam
from rangemi.baselines.kernels.fsmi import kl_update

probability = st.floats(0.0, 1.0)
odds_ratio = st.floats(1e-3, 1e3)


@settings(deadline=None)
@given(o=probability, delta=odds_ratio)
def test_f_is_the_kl_divergence_from_prior_to_posterior(o, delta):
    expected = bernoulli_kl(posterior(o, delta), prior(o))
    assert kl_update(o, delta) == pytest.approx(expected, rel=1e-9, abs=1e-14)


def test_f_matches_the_odds_formula():
    # f(δ, r) = ln((r+1)/(r+1/δ)) − ln(δ)/(rδ+1) of SPEC §7, for interior o
    for o in (0.05, 0.3, 0.5, 0.8, 0.97):
        for delta in (1.5, 1 / 1.5, 10.0, 0.01):
            r = o / (1 - o)
            f = math.log((r + 1) / (r + 1 / delta)) - math.log(delta) / (r * delta + 1)
            assert kl_update(o, delta) == pytest.approx(f, rel=1e-12)


def _beams(seed, count, n_max=12):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        o = rng.uniform(0, 1, rng.integers(1, n_max + 1))
        o[rng.random(o.size) < 0.15] = rng.choice([0.0, 1.0])
        out.append(o)
    return out


@pytest.mark.parametrize("o", _beams(1, 6))
def test_noiseless_fsmi_is_the_expected_gain_of_the_first_hit(o):
    edges = np.arange(o.size + 1.0)
    for d_occ, d_emp in ((1.5, 1 / 1.5), (4.0, 0.1), (0.9, 1.2)):
        expected = fsmi_expected_gain(o, edges, 0.0, d_occ, d_emp)
        got = fsmi_beam(o, delta_occ=d_occ, delta_emp=d_emp)
        assert got == pytest.approx(expected, rel=BASELINE_RTOL, abs=1e-15)


@pytest.mark.parametrize("o", _beams(2, 4, n_max=9))
def test_noisy_fsmi_is_the_expected_gain_over_hit_and_reading(o):
    rng = np.random.default_rng(o.size)
    widths = rng.uniform(0.05, 0.2, o.size)
    edges = np.concatenate(([0.0], np.cumsum(widths)))
    for sigma in (0.03, 0.2):
        expected = fsmi_expected_gain(o, edges, sigma, 1.5, 1 / 1.5)
        assert fsmi_beam(o, sigma=sigma, widths=widths) == pytest.approx(
            expected, rel=1e-9, abs=1e-15
        )
    equal = fsmi_expected_gain(o, np.arange(o.size + 1) * 0.1, 0.07, 2.0, 0.3)
    got = fsmi_beam(o, sigma=0.07, cell_size=0.1, delta_occ=2.0, delta_emp=0.3)
    assert got == pytest.approx(equal, rel=1e-9, abs=1e-15)


def test_fsmi_tends_to_the_first_hit_entropy():
    o = np.random.default_rng(3).uniform(0.05, 0.95, 30)
    prob, _ = first_hit(o)
    entropy = -float(np.sum(prob * np.log(prob)))
    got = fsmi_beam(o, sigma=0.0, delta_occ=1e12, delta_emp=1e-12)
    assert got == pytest.approx(entropy, rel=FSMI_LIMIT_RTOL)
    # and a vanishing σ gives the noiseless value
    noisy = fsmi_beam(o, sigma=1e-4, cell_size=1.0, delta_occ=1e12, delta_emp=1e-12)
    assert noisy == pytest.approx(entropy, rel=FSMI_LIMIT_RTOL)


def test_truncated_fsmi_converges_to_exact():
    o = np.random.default_rng(4).uniform(0, 1, 40)
    exact = fsmi_beam(o, sigma=1.5, cell_size=0.5)
    errors = [abs(fsmi_beam(o, sigma=1.5, cell_size=0.5, truncate=t) - exact) for t in range(31)]
    assert all(b <= a * (1 + 1e-12) + 1e-16 for a, b in itertools.pairwise(errors))
    assert errors[0] > 1e-3 * exact and errors[-1] < 1e-12 * exact
    assert fsmi_beam(o, sigma=1.5, cell_size=0.5, truncate=40) == exact
    # "auto" keeps 4σ: at least as good as that many cells
    auto = fsmi_beam(o, sigma=1.5, cell_size=0.5, truncate="auto")
    assert auto == fsmi_beam(o, sigma=1.5, cell_size=0.5, truncate=13)


def test_noiseless_ignores_truncation_and_lengths():
    o = [0.2, 0.7, 0.4]
    base = fsmi_beam(o)
    assert fsmi_beam(o, truncate=0, cell_size=3.0) == base
    assert fsmi_beam(o, widths=[0.1, 0.2, 0.3]) == base


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"occupancy": []}, "non-empty 1-D"),
        ({"occupancy": [[0.1, 0.2]]}, "non-empty 1-D"),
        ({"occupancy": [0.5, 1.2]}, r"\[0, 1\]"),
        ({"occupancy": [0.5, np.nan]}, "NaN"),
        ({"occupancy": [0.5], "sigma": -1.0}, "sigma"),
        ({"occupancy": [0.5], "delta_occ": 0.0}, "delta_occ"),
        ({"occupancy": [0.5], "delta_emp": -2.0}, "delta_emp"),
        ({"occupancy": [0.5], "cell_size": 0.0}, "cell_size"),
        ({"occupancy": [0.5, 0.5], "widths": [0.1]}, "one length per cell"),
        ({"occupancy": [0.5], "widths": [0.0]}, "widths must be > 0"),
        ({"occupancy": [0.5], "sigma": 1.0, "truncate": -1}, "truncate"),
        ({"occupancy": [0.5], "sigma": 1.0, "truncate": "wide"}, "truncate"),
    ],
)
def test_bad_input_is_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fsmi_beam(**kwargs)


@settings(max_examples=30, deadline=None)
@given(st.lists(probability, min_size=1, max_size=20))
def test_noiseless_fsmi_is_between_zero_and_the_first_hit_entropy_bound(o):
    # every KL term is >= 0, and with δ_occ = 1.5 the gain of a hit never exceeds
    # that of the limiting sensor (the first-hit entropy, which bounds all δ)
    got = fsmi_beam(o)
    assert got >= 0.0
    prob, _ = first_hit(o)
    entropy = -float(np.sum(prob[prob > 0] * np.log(prob[prob > 0])))
    assert got <= entropy + 1e-12
