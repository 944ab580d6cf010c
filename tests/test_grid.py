"""OccupancyGrid: conversions, the unknown prior, entropy, coordinates, bad input."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi import DEFAULT_MEAN_FREE_PATH, OccupancyGrid
from rangemi.grid import unknown_rate
from tests.tolerances import COORD_ATOL, FLOAT_RTOL

# ---------------------------------------------------------------- conversions


def test_vacancy_occupancy_and_rate_agree():
    v = np.array([[0.0, 0.25, 0.5], [0.9, 0.999, 1.0]])
    h = 0.2
    grid = OccupancyGrid.from_vacancy(v, h)
    assert np.array_equal(grid.rate[0, 0], np.inf)
    assert grid.rate[1, 2] == 0.0
    np.testing.assert_allclose(grid.vacancy, v, rtol=FLOAT_RTOL)
    # a cell of side h is free with probability v ** h
    np.testing.assert_allclose(1.0 - grid.occupancy, v**h, rtol=FLOAT_RTOL)


def test_from_occupancy_is_per_cell():
    p = np.array([0.0, 0.5, 0.75, 1.0])
    grid = OccupancyGrid.from_occupancy(p, resolution=0.5)
    np.testing.assert_allclose(grid.occupancy, p, rtol=FLOAT_RTOL)
    np.testing.assert_allclose(grid.rate[1:3], -np.log(1 - p[1:3]) / 0.5, rtol=FLOAT_RTOL)
    assert grid.rate[3] == np.inf and grid.rate[0] == 0.0
    assert grid.known.all()


@pytest.mark.parametrize("shape", [(5,), (3, 4), (2, 3, 4)])
def test_dimensions_one_to_three(shape):
    grid = OccupancyGrid.from_vacancy(np.full(shape, 0.5), 0.1)
    assert grid.shape == shape and grid.ndim == len(shape) and grid.size == math.prod(shape)
    assert grid.origin.shape == (len(shape),)
    np.testing.assert_allclose(grid.extent, np.array(shape[::-1]) * 0.1)


def test_grid_is_immutable():
    grid = OccupancyGrid.from_vacancy(np.full((2, 2), 0.5), 1.0)
    with pytest.raises(ValueError):
        grid.rate[0, 0] = 1.0
    with pytest.raises(ValueError):
        grid.known[0, 0] = False


def test_inputs_are_copied():
    rate = np.zeros((2, 2))
    grid = OccupancyGrid(rate, 1.0)
    rate[0, 0] = 5.0
    assert grid.rate[0, 0] == 0.0


# ---------------------------------------------------------------- unknown prior


def test_unknown_prior_is_a_mean_free_path():
    p = np.array([[0.0, np.nan], [1.0, np.nan]])
    grid = OccupancyGrid.from_occupancy(p, resolution=0.05, unknown=2.0)
    assert grid.known.tolist() == [[True, False], [True, False]]
    np.testing.assert_allclose(grid.rate[~grid.known], 0.5, rtol=FLOAT_RTOL)
    np.testing.assert_allclose(grid.vacancy[~grid.known], math.exp(-0.5), rtol=FLOAT_RTOL)
    # the prior is physical: the same in metres whatever the cell size
    coarse = OccupancyGrid.from_occupancy(p, resolution=0.5, unknown=2.0)
    np.testing.assert_array_equal(coarse.rate[~coarse.known], grid.rate[~grid.known])


def test_default_prior():
    grid = OccupancyGrid.from_occupancy([np.nan], resolution=0.1)
    assert grid.rate[0] == pytest.approx(1.0 / DEFAULT_MEAN_FREE_PATH, rel=FLOAT_RTOL)


@pytest.mark.parametrize("h", [0.01, 0.1, 1.0])
def test_unknown_half_is_probability_one_half_per_cell(h):
    grid = OccupancyGrid.from_occupancy([np.nan, 0.2], resolution=h, unknown="half")
    assert grid.occupancy[0] == pytest.approx(0.5, rel=FLOAT_RTOL)
    assert grid.cell_entropy()[0] == pytest.approx(math.log(2), rel=FLOAT_RTOL)


def test_unknown_infinite_mean_free_path_is_free():
    assert unknown_rate(math.inf, 0.1) == 0.0


def test_mask_marks_unknown_cells():
    grid = OccupancyGrid.from_occupancy(
        [0.0, 1.0, 0.3], 1.0, unknown=4.0, mask=[False, True, False]
    )
    assert grid.known.tolist() == [True, False, True]
    assert grid.rate[1] == 0.25


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, "quarter", True, None, [1.0]])
def test_bad_unknown_prior(bad):
    with pytest.raises(ValueError, match="unknown"):
        OccupancyGrid.from_occupancy([np.nan], 1.0, unknown=bad)


def test_with_unknown():
    grid = OccupancyGrid.from_vacancy(np.array([[0.5, 127 / 255], [1.0, 127 / 255]]), 0.05)
    marked = grid.with_unknown(np.isclose(grid.vacancy, 127 / 255), 2.0)
    assert marked.known.tolist() == [[True, False], [True, False]]
    assert np.all(marked.rate[~marked.known] == 0.5)
    assert marked.rate[0, 0] == grid.rate[0, 0]
    with pytest.raises(ValueError, match="mask"):
        grid.with_unknown(np.ones((3, 3), dtype=bool))


def test_with_rate_keeps_geometry():
    grid = OccupancyGrid(np.zeros((2, 3)), 0.5, origin=[1.0, 2.0, 0.3])
    other = grid.with_rate(np.ones((2, 3)))
    assert other.yaw == 0.3 and other.resolution == 0.5
    np.testing.assert_array_equal(other.origin, [1.0, 2.0])
    assert other != grid and grid.with_rate(grid.rate) == grid


# ---------------------------------------------------------------- entropy


def _binary_entropy(p: float) -> float:
    """Direct formula in 50-digit arithmetic, in nats."""
    if p in (0.0, 1.0):
        return 0.0
    with mpmath.workdps(50):
        q = mpmath.mpf(p)
        return float(-q * mpmath.log(q) - (1 - q) * mpmath.log1p(-q))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1e-300, 1 - 1e-16])),
        min_size=1,
        max_size=40,
    ),
    st.floats(0.01, 5.0),
)
def test_entropy_matches_direct_formula(ps, h):
    grid = OccupancyGrid.from_occupancy(np.array(ps), resolution=h)
    expected = [_binary_entropy(p) for p in grid.occupancy.tolist()]
    np.testing.assert_allclose(grid.cell_entropy(), expected, rtol=1e-9, atol=0)
    assert grid.entropy() == pytest.approx(math.fsum(expected), rel=1e-9, abs=0)


def test_entropy_of_certain_map_is_zero():
    grid = OccupancyGrid.from_occupancy(np.array([[0.0, 1.0], [1.0, 0.0]]), 0.1)
    assert grid.entropy() == 0.0


# ---------------------------------------------------------------- coordinates


def test_world_to_cell_ros_convention():
    grid = OccupancyGrid(np.zeros((4, 6)), 0.1, origin=[-19.0, -19.0, 0.0])
    # the origin is the outer corner of cell [0, 0]; x picks the column, y the row
    cells = grid.world_to_cell([[-18.95, -18.95], [-18.41, -18.71], [-18.45, -18.65]])
    assert cells.tolist() == [[0, 0], [2, 5], [3, 5]]
    np.testing.assert_allclose(grid.cell_to_world([0, 0]), [-18.95, -18.95], atol=COORD_ATOL)
    np.testing.assert_allclose(grid.cell_to_world([3, 5]), [-18.45, -18.65], atol=COORD_ATOL)
    with pytest.raises(ValueError, match="outside"):
        grid.world_to_cell([0.0, 0.0])
    assert grid.world_to_cell([0.0, 0.0], check=False).tolist() == [190, 190]


def test_yaw_rotates_about_the_origin():
    grid = OccupancyGrid(np.zeros((3, 3)), 1.0, origin=[1.0, 1.0, math.pi / 2])
    # with a 90° yaw the grid's x axis points along world +y
    np.testing.assert_allclose(grid.cell_to_world([0, 0]), [0.5, 1.5], atol=COORD_ATOL)
    np.testing.assert_allclose(grid.cell_to_world([0, 2]), [0.5, 3.5], atol=COORD_ATOL)
    assert grid.world_to_cell([0.5, 3.5]).tolist() == [0, 2]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 3),
    st.floats(0.01, 2.0),
    st.lists(st.floats(-50, 50), min_size=3, max_size=3),
    st.floats(-math.pi, math.pi),
    st.data(),
)
def test_world_cell_round_trip(ndim, h, origin, yaw, data):
    shape = tuple(data.draw(st.lists(st.integers(1, 7), min_size=ndim, max_size=ndim)))
    if ndim == 1:
        yaw = 0.0
    grid = OccupancyGrid(np.zeros(shape), h, origin=[*origin[:ndim], yaw][: ndim + (ndim > 1)])
    cells = np.array([data.draw(st.integers(0, n - 1)) for n in shape])
    world = grid.cell_to_world(cells)
    assert grid.world_to_cell(world).tolist() == cells.tolist()
    # and any point inside a cell maps back to that cell
    frac = np.array([data.draw(st.floats(-0.45, 0.45)) for _ in shape])
    inside = grid.cell_to_world(cells + frac)
    assert grid.world_to_cell(inside).tolist() == cells.tolist()
    np.testing.assert_allclose(
        grid.cell_to_world(grid.world_to_cell(world)), world, atol=COORD_ATOL
    )


def test_points_with_wrong_width():
    grid = OccupancyGrid(np.zeros((3, 3)), 1.0)
    with pytest.raises(ValueError, match="2 world coordinates"):
        grid.world_to_cell([1.0, 1.0, 1.0])


# ---------------------------------------------------------------- from_ros


def test_from_ros_row_major_row_zero_at_origin():
    data = np.array([0, 100, -1, 50, 0, 0], dtype=np.int8)
    grid = OccupancyGrid.from_ros(data, width=3, height=2, resolution=0.5, origin=[1, 2, 0])
    assert grid.shape == (2, 3)
    assert grid.known.tolist() == [[True, True, False], [True, True, True]]
    np.testing.assert_allclose(grid.occupancy[0, :2], [0.0, 1.0])
    assert grid.occupancy[1, 0] == pytest.approx(0.5, rel=FLOAT_RTOL)
    np.testing.assert_array_equal(grid.origin, [1.0, 2.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"data": [0, 0, 0]}, "width\\*height"),
        ({"data": [0, 0, 0, 101]}, "-1.*0..100"),
        ({"data": [0, 0, 0, -2]}, "-1.*0..100"),
        ({"data": [0.0, 0, 0, 0]}, "integers"),
        ({"width": 0}, "width"),
        ({"height": 2.0}, "height"),
        ({"resolution": 0.0}, "resolution"),
    ],
)
def test_from_ros_bad_input(kwargs, match):
    args = {"data": [0, 0, 0, 0], "width": 2, "height": 2, "resolution": 1.0, "origin": [0, 0, 0]}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        OccupancyGrid.from_ros(**args)


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("values", "match"),
    [
        (np.array([0.5, np.nan]), "NaN"),
        (np.array([0.5, 1.5]), r"\[0, 1\]"),
        (np.array([-0.1, 0.5]), r"\[0, 1\]"),
        (np.zeros((1, 1, 1, 1)), "1-, 2- or 3-D"),
        (np.float64(0.5), "1-, 2- or 3-D"),
        (np.zeros((0, 3)), "empty"),
        (np.array([0.5, np.inf]), "infinite"),
        (["a", "b"], "numeric"),
    ],
)
def test_from_vacancy_rejects(values, match):
    with pytest.raises(ValueError, match=match):
        OccupancyGrid.from_vacancy(values, 1.0)


def test_from_occupancy_rejects_out_of_range():
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        OccupancyGrid.from_occupancy([0.2, 1.01], 1.0)


@pytest.mark.parametrize("resolution", [0.0, -0.1, math.nan, math.inf, "0.1", True, None])
def test_bad_resolution(resolution):
    with pytest.raises(ValueError, match="resolution"):
        OccupancyGrid.from_vacancy([0.5], resolution)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rate": [-1.0, 0.0]}, ">= 0"),
        ({"rate": [np.nan, 0.0]}, "NaN"),
        ({"rate": [0.0, 0.0], "known": [1, 0]}, "boolean"),
        ({"rate": [0.0, 0.0], "known": [True]}, "shape"),
        ({"rate": [[0.0]], "origin": [0, 0, 0, 0]}, "origin"),
        ({"rate": [[0.0]], "origin": [0, np.nan]}, "NaN"),
    ],
)
def test_constructor_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OccupancyGrid(resolution=1.0, **kwargs)


@pytest.mark.parametrize("resolution", [1e300, 1e10, 1e-10, 5e-324])
def test_resolution_outside_the_finite_range_is_refused_with_the_range(resolution):
    """Issue 16 §7: a resolution of 1e300 made every MI NaN; 1e-300 every 3-D MI."""
    for build in (OccupancyGrid.from_vacancy, OccupancyGrid.from_occupancy, OccupancyGrid):
        with pytest.raises(ValueError, match=r"from 1e-09 to 1e\+09 metres per cell"):
            build([0.5], resolution)


@pytest.mark.parametrize("resolution", [1e-9, 1e9])
@pytest.mark.parametrize("shape", [(9,), (5, 6), (3, 4, 5)])
def test_every_resolution_of_the_range_gives_a_finite_mi(resolution, shape):
    from rangemi import mutual_information

    rng = np.random.default_rng(len(shape))
    p = rng.choice([0.0, 0.3, 1.0, np.nan], size=shape)
    for unknown in (3.0, "half"):
        grid = OccupancyGrid.from_occupancy(p, resolution, unknown=unknown)
        mi = mutual_information(grid, 2 if len(shape) == 1 else 16)
        assert np.isfinite(mi).all() and np.isfinite(grid.entropy())
        assert np.isfinite(grid.extent).all()


def test_repr_names_shape_and_resolution():
    text = repr(OccupancyGrid.from_occupancy([[0.0, np.nan]], 0.05))
    assert "1 x 2" in text and "0.05 m" in text and "50.0%" in text
