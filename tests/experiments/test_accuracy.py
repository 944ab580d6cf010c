"""The accuracy experiment: its quadrature against the mpmath reference, its outputs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.reference.quadrature import beam_mi_quadrature
from tests.tolerances import MC_CORRELATION_GAP

from rangemi.experiments.accuracy import (
    beam_quadrature,
    demo_room,
    quadrature_table,
    volume_element,
    write_accuracy,
)


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_scipy_quadrature_agrees_with_mpmath_reference(dimension):
    rates = [0.0, 0.4, 12.0, np.inf, 2.0]
    widths = [0.1, 0.07, 0.12, 0.05, 0.1]
    for noise_rate in (1e3, 9e100):
        ref = float(beam_mi_quadrature(rates[:3], widths[:3], dimension, noise_rate))
        got = beam_quadrature(rates[:3], widths[:3], dimension, noise_rate)
        assert got == pytest.approx(ref, rel=1e-10)
        ref = float(beam_mi_quadrature(rates, widths, dimension, noise_rate))
        assert beam_quadrature(rates, widths, dimension, noise_rate) == pytest.approx(
            ref, rel=1e-10, abs=1e-12
        )


def test_quadrature_table_has_every_dimension():
    rows = quadrature_table(beams=3, cells=6, noise_rates=(1e3,))
    assert [r["dimension"] for r in rows] == [1, 2, 3]
    assert all(r["max_rel_error"] < 1e-9 for r in rows)


def test_volume_element_outputs(tmp_path):
    grid = demo_room(12, seed=1)
    assert grid.shape == (12, 12) and (~grid.known).any() and np.isinf(grid.rate).any()
    volume = volume_element(grid, beams=32, samples=30, seed=2)
    for name in ("monte_carlo", "algorithm1", "no_volume_element"):
        values = volume[name]
        assert values.shape == grid.shape
        assert np.isnan(values[np.isinf(grid.rate)]).all()
        assert np.isfinite(values[~np.isinf(grid.rate)]).all()
    corr = volume["correlation"]
    assert set(corr) == {"algorithm1", "no_volume_element"}
    # the values, not only their range (issue 16): Algorithm 1 follows Monte Carlo,
    # and clearly better than the same sum without the volume element
    # (measured on this room: Pearson 0.992 against 0.951)
    with_element = corr["algorithm1"]["pearson"]
    assert with_element >= 0.95
    assert with_element >= corr["no_volume_element"]["pearson"] + MC_CORRELATION_GAP
    assert np.isfinite(volume["monte_carlo_error"][np.isfinite(volume["monte_carlo"])]).all()
    paths = write_accuracy(quadrature_table(beams=2, cells=4, noise_rates=(1e3,)), volume, tmp_path)
    assert {p.name for p in paths} == {
        "accuracy_quadrature.csv",
        "volume_element.npz",
        "accuracy.json",
    }
    saved = np.load(paths[1])
    np.testing.assert_array_equal(saved["algorithm1"], volume["algorithm1"])
    assert "correlation" in json.loads(paths[2].read_text())["volume_element"]


@pytest.mark.parametrize("depth", [1e-12, 1e-6, 1.0, 1e3])
@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_quadrature_keeps_its_digits_for_nearly_free_and_opaque_cells(depth, dimension):
    """The MI of nearly free cells is a tiny difference of two entropy terms of order
    ln Λ: the quadrature integrates it as one integrand and must still agree."""
    rng = np.random.default_rng(1)
    base = max(0.01, depth / 500)
    widths = rng.uniform(base, 14 * base, 6)
    rates = depth / widths
    ref = float(beam_mi_quadrature(rates, widths, dimension, 9e100))
    assert beam_quadrature(rates, widths, dimension, 9e100) == pytest.approx(ref, rel=1e-13)


def test_optical_depth_sweep_rows():
    from rangemi.experiments.accuracy import optical_depth_sweep

    rows = optical_depth_sweep(depths=(1e-9, 1.0), beams=2, cells=4, noise_rates=(9e100, 1e3))
    assert len(rows) == 2 * 2 * 3
    assert {r["lambda_w"] for r in rows} == {1e-9, 1.0}
    for r in rows:
        assert r["max_error_of_entropy"] < 1e-14
        assert r["max_rel_error"] < (1e-6 if r["lambda_w"] < 1e-6 else 1e-13)
