"""Algorithm 2 with a maximum range (issue 15): the no-return symbol, against the definition."""

import math

import numpy as np
import pytest

from rangemi.kernels.distorted import STATE, WORK_ROWS, distorted_line
from rangemi.kernels.distorted_range import (
    distorted_line_range,
    distorted_line_range_rerun,
    range_scratch,
)
from rangemi.kernels.params import CUT_STRIDE
from rangemi.mi.distorted import distorted_beam_mutual_information, distorted_line_map
from rangemi.mi.noise import GaussianNoise, UniformNoise, cut_stride, noise_tables
from tests.reference.distorted_max_range import line_mi_range
from tests.tolerances import (
    DISTORTED_EXACT_RTOL,
    DISTORTED_RTOL,
    RANGE_COARSE_RTOL,
    RANGE_TELESCOPE_RTOL,
    RANGE_WINDOW_RTOL,
    SYMMETRY_RTOL,
)

NOISES = [
    (GaussianNoise(0.15), DISTORTED_RTOL),
    (GaussianNoise(0.4), DISTORTED_RTOL),
    (UniformNoise(0.3), DISTORTED_EXACT_RTOL),
    (UniformNoise(0.8), DISTORTED_EXACT_RTOL),
]
IDS = ["gauss0.15", "gauss0.4", "uniform0.3", "uniform0.8"]

# a line of free, grey, nearly opaque and unknown cells (metres), then the map edge
RATES = np.array([0.0, 0.7, 4.0, 0.0, 0.1, 0.0, 2.0, 0.3])
WIDTHS = np.array([0.6, 0.9, 0.3, 1.2, 0.8, 0.5, 0.4, 0.9])
EDGES = np.concatenate(([0.0], np.cumsum(WIDTHS)))


def _check(rates, widths, noise, rtol, dimension, max_range):
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension, max_range=max_range
    )
    ref = line_mi_range(rates, widths, noise.pdf, noise.half_width, dimension, max_range)
    np.testing.assert_allclose(got, ref, rtol=0, atol=rtol * max(np.abs(ref).max(), 1e-300))
    assert got.min() >= 0.0
    return got, ref


@pytest.mark.parametrize(("noise", "rtol"), NOISES, ids=IDS)
@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize(
    "max_range",
    [
        0.25,  # shorter than every cell but one
        EDGES[2],  # exactly on a cell boundary
        1.9,  # inside a cell, cuts within 2Δ of the start for wide noise
        3.7,
        EDGES[-1] + 1.0,  # longer than the line: unlimited
    ],
    ids=["short", "boundary", "mid", "long", "beyond"],
)
def test_matches_the_definition(noise, rtol, dimension, max_range):
    got, _ = _check(RATES, WIDTHS, noise, rtol, dimension, max_range)
    if max_range > EDGES[-1]:
        unlimited = distorted_beam_mutual_information(
            np.exp(-RATES), WIDTHS, noise=noise, dimension=dimension
        )
        np.testing.assert_array_equal(got, unlimited)


@pytest.mark.parametrize(("noise", "rtol"), NOISES, ids=IDS)
@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize("where", ["within_delta", "at_cut", "before_cut"])
def test_cuts_near_a_wall(noise, rtol, dimension, where):
    """An occupied cell within Δ beyond the cut (its noisy return overlaps the cut),
    exactly at the cut (beyond range: ``R = r_max`` is the symbol), or just
    before it (the beam never reaches the cut: the unlimited MI)."""
    rates = np.array([0.0, 0.5, 0.0, 1.5, np.inf, 0.2])
    widths = np.array([0.5, 0.7, 0.4, 0.6, 0.5, 0.5])
    wall = 0.0
    for w in widths[:4]:  # summed as the reference does
        wall += w
    c = {
        "within_delta": wall - 0.5 * noise.half_width,
        "at_cut": wall,
        "before_cut": wall + 0.01,
    }[where]
    got, _ = _check(rates, widths, noise, rtol, dimension, c)
    unlimited = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    if where == "before_cut":
        np.testing.assert_array_equal(got, unlimited)
    else:
        assert got[0] != unlimited[0]


@pytest.mark.parametrize("noise", [GaussianNoise(0.3), UniformNoise(0.4)], ids=repr)
@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_random_lines(noise, dimension):
    """Random lines of 7 cells (rates per metre from {0, 0.1, 0.7, 4, inf}), random
    ranges: the kernel's windows, zone and two-pass composition in every
    arrangement the reference can check."""
    rtol = DISTORTED_RTOL if isinstance(noise, GaussianNoise) else DISTORTED_EXACT_RTOL
    rng = np.random.default_rng(dimension)
    for _ in range(3):
        rates = rng.choice([0.0, 0.1, 0.7, 4.0, np.inf], size=7, p=[0.3, 0.2, 0.25, 0.15, 0.1])
        widths = rng.uniform(0.2, 1.2, 7)
        _check(rates, widths, noise, rtol, dimension, rng.uniform(0.3, 5.0))


def _harsh_line(seed, n=150):
    """Free, grey, dark, near-opaque (rate 1e3 per unit) and occupied cells."""
    rng = np.random.default_rng(seed)
    rates = rng.choice(
        [0.0, 0.1, 0.7, 4.0, 1e3, np.inf], size=n, p=[0.35, 0.2, 0.2, 0.15, 0.05, 0.05]
    )
    return rates, rng.uniform(0.2, 1.4, n)


def _fast_and_rerun(rates, widths, t, params, reach, dimension):
    n = rates.size
    out = []
    for kernel in (distorted_line_range, distorted_line_range_rerun):
        st, work = range_scratch(t.cols, n, params, reach)
        got = np.empty(n)
        kernel(rates, widths, n, dimension, 1.0, t.kern, t.wallv, params, st, work, reach, got)
        out.append(got)
    return out


@pytest.mark.parametrize(
    ("noise", "rtol"),
    [(GaussianNoise(0.25), RANGE_COARSE_RTOL), (UniformNoise(0.5), RANGE_WINDOW_RTOL)],
    ids=repr,
)
@pytest.mark.parametrize("reach", [0.4, 1.5, 3.0, 7.3, 20.0])
def test_windows_at_the_cut_agree_with_the_zone_rerun(noise, rtol, reach):
    """Long lines (the reference's are 7 cells): the window at the cut (from the
    final densities, or for box noise the exact window) against the zone re-run
    with Algorithm 2's own step, with walls, opaque stretches (rate 1e3 per unit)
    and ranges from under a cell to many cells."""
    t = noise_tables(noise, unit=1.0)
    for seed in (11, 2):
        rates, widths = _harsh_line(seed)
        for dimension in (1, 2, 3):
            fast, plain = _fast_and_rerun(rates, widths, t, t.params, reach, dimension)
            assert np.isfinite(fast).all() and fast.min() >= 0.0
            np.testing.assert_allclose(fast, plain, rtol=0, atol=rtol * np.abs(plain).max())


@pytest.mark.parametrize("sigma", [0.25, 0.6])
@pytest.mark.parametrize("reach", [0.4, 3.0, 7.3])
def test_the_window_on_every_node_is_the_rerun_telescoped(sigma, reach):
    """With the window summed on every node (``CUT_STRIDE`` 1) the kernel's
    ``T − S`` is the zone re-run's node sums telescoped: equal to rounding. A
    slip in any term (the final densities, the density behind the cut cell, the
    cut cell's part beyond the cut, the state beyond it) shows here undiluted."""
    t = noise_tables(GaussianNoise(sigma), unit=1.0)
    params = t.params.copy()
    params[CUT_STRIDE] = 1.0
    for seed in (11, 2, 5):
        rates, widths = _harsh_line(seed)
        for dimension in (1, 2, 3):
            fast, plain = _fast_and_rerun(rates, widths, t, params, reach, dimension)
            tol = RANGE_TELESCOPE_RTOL * np.abs(plain).max()
            np.testing.assert_allclose(fast, plain, rtol=0, atol=tol)


def test_cut_stride_follows_the_noise():
    """Every second node for a 6σ Gaussian at its default step σ/4 (the node sum of
    its smoothed densities is exact there), more for finer steps, every node where
    the noise makes no smoothness claim (a 4σ Gaussian jumps by 3e-4; uniform)."""
    assert cut_stride(GaussianNoise(0.1), 0.1 / 4) == 2.0
    assert cut_stride(GaussianNoise(0.1), 0.1 / 8) == 4.0
    assert cut_stride(GaussianNoise(0.1), 0.1 / 2) == 1.0
    assert cut_stride(GaussianNoise(0.1, truncate=4.0), 0.1 / 4) == 1.0
    assert cut_stride(UniformNoise(0.1), 0.1 / 64) == 1.0
    assert noise_tables(GaussianNoise(0.1), unit=0.05).params[CUT_STRIDE] == 2.0


def test_unlimited_reach_is_the_unlimited_kernel():
    """``reach = inf`` is :func:`distorted_line` itself; a reach beyond the line
    runs the range kernel's own passes and gives the same numbers."""
    rng = np.random.default_rng(7)
    n = 40
    rates = rng.choice([0.0, 0.3, 2.0, np.inf], size=n, p=[0.4, 0.3, 0.2, 0.1])
    widths = rng.uniform(0.2, 1.4, n)
    for noise in (GaussianNoise(0.25), UniformNoise(0.5)):
        t = noise_tables(noise, unit=1.0)
        for dimension in (1, 2, 3):
            want = np.empty(n)
            distorted_line(
                rates,
                widths,
                n,
                dimension,
                0.3,
                t.kern,
                t.wallv,
                t.params,
                np.zeros(STATE),
                np.zeros((WORK_ROWS, t.cols + 4 * n)),
                want,
            )
            for reach in (np.inf, widths.sum() + 1.0):
                st, work = range_scratch(t.cols + 4 * n, n, t.params, reach)
                got = np.empty(n)
                distorted_line_range(
                    rates,
                    widths,
                    n,
                    dimension,
                    0.3,
                    t.kern,
                    t.wallv,
                    t.params,
                    st,
                    work,
                    reach,
                    got,
                )
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)


def test_the_symbol_says_more_than_a_noisy_wall():
    """In 1-D a noisy wall at r_max (a no-return read as r_max + N) is a garbling of
    the symbol (replace the symbol by r_max + N'), so it carries less. The MI
    need not grow with r_max, though: the symbol is noise-free, and a cell that
    ends just beyond r_max is told apart better by it than by a noisy return
    (this line's last cell: 0.61 nats at r_max = 0.8 m, 0.35 unlimited)."""
    noise = GaussianNoise(0.2)
    v = np.exp(-RATES)
    mi = {}
    for c in (0.3, 0.8, 2.2):
        mi[c] = distorted_beam_mutual_information(v, WIDTHS, noise=noise, dimension=1, max_range=c)
        wall = line_mi_range(RATES, WIDTHS, noise.pdf, noise.half_width, 1, c, end="wall")
        assert np.all(mi[c] >= wall - DISTORTED_RTOL * np.abs(mi[c]).max())
    unlimited = distorted_beam_mutual_information(v, WIDTHS, noise=noise, dimension=1)
    assert mi[0.8][-1] > 1.5 * unlimited[-1]


def test_a_free_stretch_within_range_says_nothing():
    """Only free cells within range (from the first two cells): the reading is the
    symbol for sure, MI 0."""
    v = np.array([1.0, 1.0, 1.0, 0.5, 0.5])
    mi = distorted_beam_mutual_information(
        v, np.full(5, 0.5), noise=GaussianNoise(0.05), dimension=2, max_range=0.6
    )
    assert mi[0] == mi[1] == 0.0 and mi[2] > 0.0


@pytest.mark.parametrize("bad", [0.0, -1.0, np.inf, np.nan, "far"])
def test_bad_max_range_is_refused(bad):
    with pytest.raises(ValueError, match="max_range"):
        distorted_beam_mutual_information(
            [1.0, 0.5], [0.1, 0.1], noise=GaussianNoise(0.05), max_range=bad
        )


# ---------------------------------------------------------------- sweeps


def _grid(seed, shape, h=0.5):
    from rangemi import OccupancyGrid

    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 1.0, 0.3, 0.97, np.nan], size=shape, p=[0.45, 0.1, 0.2, 0.1, 0.15])
    return OccupancyGrid.from_occupancy(p, h, unknown=2.0)


@pytest.mark.parametrize(
    ("noise", "rtol"), [(GaussianNoise(0.4), SYMMETRY_RTOL), (UniformNoise(0.6), 3e-8)]
)
@pytest.mark.parametrize("max_range", [0.3, 1.0, 2.2])
def test_2d_sweep_equals_per_beam_sums_on_axis_beams(noise, rtol, max_range):
    """With the 4 axis beams every line is a row or column: each cell's value is the
    sum of the per-beam API along its row/column (the exact uniform quadrature
    bisects to a tolerance that depends on the length unit: equal to its accuracy)."""
    from rangemi.defaults import DEFAULT_NOISE_RATE
    from rangemi.mi.engine import Sweeper, sweep_all

    grid = _grid(1, (5, 7))
    h = grid.resolution
    ny, nx = grid.shape
    tables = noise_tables(noise, unit=h)
    sweeper = Sweeper(grid, DEFAULT_NOISE_RATE, True, tables=tables, reach=max_range / h)
    dirs = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    got = sweep_all(sweeper, dirs, np.full(4, np.pi / 2))[0]
    v = np.exp(-grid.rate)
    ref = np.zeros(grid.shape)
    for y in range(ny):
        for x in range(nx):
            for cells in (v[y, x:], v[y, x::-1], v[y:, x], v[y::-1, x]):
                ref[y, x] += distorted_beam_mutual_information(
                    cells,
                    np.full(cells.size, h),
                    noise=noise,
                    dtheta=np.pi / 2,
                    max_range=max_range,
                )[0]
    np.testing.assert_allclose(got, ref, rtol=rtol, atol=rtol * np.abs(ref).max())


def test_1d_map_with_a_range():
    from rangemi import OccupancyGrid

    grid = OccupancyGrid.from_occupancy(np.array([0.0, 0.3, np.nan, 0.9, 0.1, 0.0, 0.5]), 0.2)
    noise = GaussianNoise(0.05)
    t = noise_tables(noise, unit=0.2)
    for max_range in (0.15, 0.4, 0.9):
        got = distorted_line_map(grid, t, max_range / 0.2)
        v = np.exp(-grid.rate)
        w = np.full(7, 0.2)
        ref = [
            distorted_beam_mutual_information(
                v[i:], w[i:], noise=noise, dimension=1, max_range=max_range
            )[0]
            + distorted_beam_mutual_information(
                v[i::-1], w[: i + 1], noise=noise, dimension=1, max_range=max_range
            )[0]
            for i in range(7)
        ]
        np.testing.assert_allclose(got, ref, rtol=SYMMETRY_RTOL)
    unlimited = distorted_line_map(grid, t)
    np.testing.assert_array_equal(unlimited, distorted_line_map(grid, t, math.inf))
