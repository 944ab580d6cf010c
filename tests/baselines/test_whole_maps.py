"""Whole-map FSMI, CSQMI and the no-volume-element sum against serial Python twins."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.reference.baselines import per_cell_twin
from tests.tolerances import TWIN_RTOL

from rangemi.baselines import csqmi, csqmi_beam, fsmi, fsmi_beam, no_volume_element
from rangemi.grid import OccupancyGrid
from rangemi.mi.information import mutual_information


def _grid(shape, seed, resolution=0.1):
    rng = np.random.default_rng(seed)
    p = rng.uniform(0, 1, shape)
    p[rng.random(shape) < 0.1] = 1.0
    p[rng.random(shape) < 0.1] = 0.0
    return OccupancyGrid.from_occupancy(p, resolution)


@pytest.mark.parametrize("shape", [(6, 9), (11,), (3, 4, 5)])
def test_fsmi_map_equals_per_beam_twin(shape):
    grid = _grid(shape, 1)
    beams = 2 if len(shape) == 1 else 12
    occ = grid.occupancy.ravel()

    def noiseless(idx, w, spacing, dt):
        return fsmi_beam(occ[idx]) if idx.size else 0.0

    np.testing.assert_allclose(
        fsmi(grid, beams), per_cell_twin(grid, beams, noiseless), rtol=TWIN_RTOL, atol=1e-14
    )

    def noisy(idx, w, spacing, dt):
        if not idx.size:
            return 0.0
        return fsmi_beam(
            occ[idx], sigma=0.07, cell_size=spacing, delta_occ=2.0, delta_emp=0.3, truncate="auto"
        )

    got = fsmi(grid, beams, sigma=0.07, delta_occ=2.0, delta_emp=0.3, truncate="auto")
    np.testing.assert_allclose(got, per_cell_twin(grid, beams, noisy), rtol=TWIN_RTOL, atol=1e-14)


@pytest.mark.parametrize("shape", [(7, 5), (9,), (4, 3, 5)])
@pytest.mark.parametrize("truncate", ["auto", None, 2])
def test_csqmi_map_equals_per_beam_twin(shape, truncate):
    grid = _grid(shape, 2)
    beams = 2 if len(shape) == 1 else 8
    occ = grid.occupancy.ravel()

    def value(idx, w, spacing, dt):
        return csqmi_beam(occ[idx], sigma=0.12, cell_size=spacing, truncate=truncate)

    got = csqmi(grid, beams, sigma=0.12, truncate=truncate)
    np.testing.assert_allclose(got, per_cell_twin(grid, beams, value), rtol=TWIN_RTOL, atol=1e-13)


def test_maps_rotate_with_the_map():
    # 2-D direction sets with B % 4 == 0 are exactly symmetric under 90° turns
    grid = _grid((8, 8), 3)
    turned = grid.with_rate(np.rot90(grid.rate).copy())
    for f in (lambda g: fsmi(g, 16), lambda g: csqmi(g, 16, sigma=0.1)):
        np.testing.assert_allclose(f(turned), np.rot90(f(grid)), rtol=1e-9, atol=1e-12)


def test_no_volume_element_is_algorithm_1_without_it():
    for grid in (_grid((6, 7), 4), _grid((3, 4, 3), 5)):
        np.testing.assert_array_equal(
            no_volume_element(grid, 12), mutual_information(grid, 12, volume_element=False)
        )


def test_no_volume_element_in_1d_is_algorithm_1():
    grid = _grid((12,), 6)
    np.testing.assert_array_equal(no_volume_element(grid, 2), mutual_information(grid, 2))


def test_no_volume_element_lacks_exactly_the_volume_element():
    # one open direction in a map free up to a far wall: with n = 1 a beam's MI does
    # not depend on where it starts; Algorithm 1 (n = 2) weights far readings by r
    rate = np.zeros((1, 40))
    rate[0, -1] = 0.5 / 0.1
    grid = OccupancyGrid.from_rate(rate, 0.1)
    nve = no_volume_element(grid, 4)[0]
    assert np.ptp(nve[:-1]) < 1e-9 * abs(nve[0])
    alg1 = mutual_information(grid, 4)[0]
    assert alg1[0] > 2 * alg1[-5] > 0


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: fsmi(np.zeros((3, 3))), "OccupancyGrid"),
        (lambda: fsmi(_grid((3, 3), 0), 0), "beams"),
        (lambda: fsmi(_grid((3, 3), 0), 4, sigma=-0.1), "sigma"),
        (lambda: csqmi(_grid((3, 3), 0), 4, sigma=0.0), "sigma"),
        (lambda: csqmi(_grid((3, 3), 0), 4, sigma=0.1, truncate="x"), "truncate"),
        (lambda: no_volume_element(_grid((3, 3), 0), 4, noise_rate=0.0), "noise_rate"),
        (lambda: fsmi(_grid((5,), 0), 3), "2 beams"),
    ],
)
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_fsmi_map_is_finite_on_extreme_maps():
    p = np.zeros((5, 5))
    p[2, :] = 1.0
    grid = OccupancyGrid.from_occupancy(p, 0.05)
    for values in (fsmi(grid, 8), csqmi(grid, 8, sigma=0.05), no_volume_element(grid, 8)):
        assert np.isfinite(values).all()
    # a certain map: nothing to learn
    assert np.abs(fsmi(grid, 8)).max() == 0.0
    assert np.abs(csqmi(grid, 8, sigma=0.05)).max() < 1e-12
    assert math.isfinite(float(no_volume_element(grid, 8).sum()))


def test_long_beams_stop_only_where_nothing_is_left():
    # beams through 500 cells of occupancy 0.9: reaching cell 150 has probability 1e-150,
    # where the whole-map kernels stop; the exact per-beam functions go on to the end
    p = np.full((1, 500), 0.9)
    p[0, :3] = [0.2, 0.5, 0.7]
    grid = OccupancyGrid.from_occupancy(p, 0.1)
    occ = grid.occupancy[0]
    got_f = fsmi(grid, 4, sigma=0.1)[0, 0]
    got_c = csqmi(grid, 4, sigma=0.1, truncate=None)[0, 0]
    spacing = 0.1
    # only the +x beam crosses more than the sensor's own cell
    own = [0.2]
    exp_f = fsmi_beam(occ, sigma=0.1, cell_size=spacing) + 3 * fsmi_beam(
        own, sigma=0.1, cell_size=spacing
    )
    exp_c = csqmi_beam(occ, sigma=0.1, cell_size=spacing) + 3 * csqmi_beam(
        own, sigma=0.1, cell_size=spacing
    )
    assert got_f == pytest.approx(exp_f, rel=1e-12)
    assert got_c == pytest.approx(exp_c, rel=1e-12)


@pytest.mark.parametrize("shape", [(6, 9), (11,), (3, 4, 5)])
def test_baselines_stop_at_the_range(shape):
    """FSMI and CSQMI with max_range against the per-cell twin whose beams stop there."""
    grid = _grid(shape, 3)
    beams = 2 if len(shape) == 1 else 10
    occ = grid.occupancy.ravel()
    r = 2.5 * grid.resolution

    def noiseless(idx, w, spacing, dt):
        return fsmi_beam(occ[idx]) if idx.size else 0.0

    def value(idx, w, spacing, dt):
        return csqmi_beam(occ[idx], sigma=0.12, cell_size=spacing, truncate=None)

    np.testing.assert_allclose(
        fsmi(grid, beams, max_range=r),
        per_cell_twin(grid, beams, noiseless, max_range=r),
        rtol=TWIN_RTOL,
        atol=1e-14,
    )
    np.testing.assert_allclose(
        csqmi(grid, beams, sigma=0.12, truncate=None, max_range=r),
        per_cell_twin(grid, beams, value, max_range=r),
        rtol=TWIN_RTOL,
        atol=1e-13,
    )
    assert np.all(fsmi(grid, beams, max_range=r) <= fsmi(grid, beams) + 1e-12)


def test_per_beam_baselines_cut_at_the_range():
    o = np.array([0.1, 0.5, 0.2, 0.9, 0.3])
    assert fsmi_beam(o, cell_size=0.5, max_range=1.2) == fsmi_beam(o[:3], widths=[0.5, 0.5, 0.2])
    assert csqmi_beam(o, sigma=0.1, cell_size=0.5, max_range=1.0) == csqmi_beam(
        o[:2], sigma=0.1, cell_size=0.5
    )
    assert fsmi_beam(o, cell_size=0.5, max_range=10.0) == fsmi_beam(o, cell_size=0.5)
    with pytest.raises(ValueError, match="max_range"):
        fsmi_beam(o, max_range=0.0)
