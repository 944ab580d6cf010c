"""mutual_information over whole maps: properties, twins, invariances (issue 3)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rangemi import OccupancyGrid, beam_mutual_information, mutual_information
from rangemi.kernels.raycast import trace2d
from rangemi.kernels.sweep import LINE_OFFSET, line_layout_2d, y_major
from tests.reference.serial import mutual_information_2d, mutual_information_3d
from tests.tolerances import MIRROR_RTOL, RESOLUTION_RTOL, SYMMETRY_RTOL

MODERATE = 1e4  # a moderate noise rate Λ (per metre) keeps magnitudes readable


def _random_grid(seed, shape=(9, 11), h=0.1):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 1.0, 0.3, np.nan], size=shape, p=[0.5, 0.15, 0.15, 0.2])
    return OccupancyGrid.from_occupancy(p, h, unknown=1.5)


occupancy_maps = arrays(
    np.float64,
    st.tuples(st.integers(2, 9), st.integers(2, 9)),
    elements=st.sampled_from([0.0, 1.0, 0.5, 0.05, 0.9]),
)


def test_parallel_equals_serial_twin():
    grid = _random_grid(0)
    for beams in (8, 12, 30):
        got = mutual_information(grid, beams, noise_rate=MODERATE)
        ref = mutual_information_2d(grid, beams, MODERATE)
        np.testing.assert_allclose(got, ref, rtol=SYMMETRY_RTOL, atol=0)
    nv = mutual_information(grid, 12, noise_rate=MODERATE, volume_element=False)
    ref = mutual_information_2d(grid, 12, MODERATE, volume_element=False)
    np.testing.assert_allclose(nv, ref, rtol=SYMMETRY_RTOL, atol=0)


@pytest.mark.parametrize("beams", [8, 12, 200, 13])
@pytest.mark.parametrize("shape", [(7, 7), (6, 9), (10, 3)])
def test_every_cell_crossed_exactly_once_per_direction(beams, shape):
    from rangemi.geometry import beam_directions

    ny, nx = shape
    idx = np.empty(nx + ny + 4, np.int64)
    wid = np.empty(nx + ny + 4)
    for ux, uy in beam_directions(2, beams)[0]:
        t = y_major(ux, uy)
        my, mx, vx, vy = (nx, ny, uy, ux) if t else (ny, nx, ux, uy)
        off = LINE_OFFSET if abs(ux) == abs(uy) else 0.0
        off = -off if t else off
        count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, vx, vy, off)
        hits = np.zeros(ny * nx, int)
        for k in range(count):
            s = s_first + k * spacing
            m = trace2d(
                my, mx, cx - s * vy + far * vx, cy + s * vx + far * vy, -vx, -vy, np.inf, idx, wid
            )
            hits[idx[:m]] += 1
        assert np.all(hits == 1), (ux, uy)


@settings(max_examples=30, deadline=None)
@given(p=occupancy_maps, beams=st.sampled_from([4, 8, 12, 16, 20]))
def test_surface_finite_and_nonnegative(p, beams):
    grid = OccupancyGrid.from_occupancy(p, 0.25)
    mi = mutual_information(grid, beams)
    assert mi.shape == p.shape
    assert np.all(np.isfinite(mi))
    assert np.all(mi >= 0)


@settings(max_examples=20, deadline=None)
@given(p=occupancy_maps, k=st.integers(1, 3), beams=st.sampled_from([4, 8, 12, 16, 40]))
def test_rotation_by_90_degrees_rotates_the_surface(p, k, beams):
    grid = OccupancyGrid.from_occupancy(p, 0.2)
    rotated = OccupancyGrid.from_occupancy(np.rot90(p, k), 0.2)
    expected = np.rot90(mutual_information(grid, beams, noise_rate=MODERATE), k)
    np.testing.assert_allclose(
        mutual_information(rotated, beams, noise_rate=MODERATE),
        expected,
        rtol=SYMMETRY_RTOL,
        atol=SYMMETRY_RTOL * expected.max(),  # rounding relative to the surface's scale
    )


@settings(max_examples=20, deadline=None)
@given(p=occupancy_maps, axis=st.integers(0, 1), beams=st.sampled_from([4, 12, 20, 36]))
def test_mirror_symmetry(p, axis, beams):
    """Mirrors map the direction set onto itself. Sets with 45° beams (beams % 8
    == 0) are left out: at 45° the lines of the sweep run through grid vertices
    and which corner a clipped cell sees is a tie that no layout can make
    mirror-symmetric (SPEC §3, the beam starts at the cell boundary)."""
    grid = OccupancyGrid.from_occupancy(p, 0.2)
    mirrored = OccupancyGrid.from_occupancy(np.flip(p, axis), 0.2)
    np.testing.assert_allclose(
        mutual_information(mirrored, beams, noise_rate=MODERATE),
        np.flip(mutual_information(grid, beams, noise_rate=MODERATE), axis),
        rtol=MIRROR_RTOL,
        atol=1e-12,
    )


@pytest.mark.parametrize("ndim", [1, 2, 3])
@pytest.mark.parametrize("value", [0.0, 1.0])
def test_uniform_free_or_occupied_map_has_no_information(ndim, value):
    shape = (6,) * ndim
    grid = OccupancyGrid.from_occupancy(np.full(shape, value), 0.1)
    beams = {1: 2, 2: 16, 3: 40}[ndim]
    mi = mutual_information(grid, beams)
    # only the Λ^-1-sized terms of the barely distorted noise remain
    assert np.all(np.abs(mi) < 1e-90)


def test_one_dimensional_surface_equals_two_beams():
    rng = np.random.default_rng(5)
    v = rng.uniform(0, 1, 12)
    v[3] = 0.0
    v[7] = 1.0
    grid = OccupancyGrid.from_vacancy(v, 0.3)
    mi = mutual_information(grid)
    w = np.full(12, 0.3)
    right = beam_mutual_information(v, w, dimension=1)
    left = beam_mutual_information(v[::-1], w, dimension=1)[::-1]
    np.testing.assert_allclose(mi, right + left, rtol=1e-13)


def _room(n, h):
    """A 4 m x 3 m world with a wall, a door and an unknown region, rasterised at h."""
    y, x = (np.mgrid[0 : n[0], 0 : n[1]] + 0.5) * h
    p = np.zeros(n)
    p[(x > 2.0) & (x < 2.2) & ~((y > 1.2) & (y < 1.8))] = 1.0  # wall with a door
    p[x > 3.0] = np.nan  # unknown beyond
    return OccupancyGrid.from_occupancy(p, h, unknown=2.0)


def test_resolution_invariance():
    """Lengths are metres: the same world at a finer raster gives the same surface,
    up to the O(h) shift of each beam's start to its cell boundary (Remark 3.2),
    which shrinks as the cells do."""
    surfaces = [mutual_information(_room((15 * f, 20 * f), 0.2 / f), 120) for f in (2, 4, 8)]
    inner = _room((30, 40), 0.1).occupancy == 0.0
    inner[:, 18:23] = False  # the wall's neighbourhood, where one cell changes the view

    def at_coarse(mi):
        f = mi.shape[0] // 30
        return mi.reshape(30, f, 40, f).mean(axis=(1, 3))

    coarse, mid, fine = (at_coarse(m) for m in surfaces)
    err_coarse = np.median(np.abs(coarse - fine)[inner] / fine[inner])
    err_mid = np.median(np.abs(mid - fine)[inner] / fine[inner])
    assert err_mid < RESOLUTION_RTOL
    assert err_mid < 0.75 * err_coarse  # converges with the cell size
    assert np.corrcoef(mid[inner], fine[inner])[0, 1] > 0.99


@pytest.mark.parametrize("volume_element", [True, False])
def test_three_dimensional_sweep_equals_serial_twin(volume_element):
    rng = np.random.default_rng(4)
    p = rng.choice([0.0, 1.0, 0.4, np.nan], size=(4, 5, 6), p=[0.5, 0.1, 0.2, 0.2])
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=0.5)
    got = mutual_information(grid, 7, noise_rate=MODERATE, volume_element=volume_element)
    ref = mutual_information_3d(grid, 7, MODERATE, volume_element=volume_element)
    np.testing.assert_allclose(got, ref, rtol=SYMMETRY_RTOL, atol=SYMMETRY_RTOL * ref.max())
    assert np.all(np.isfinite(got)) and np.all(got >= 0)


def test_progress_callback_reports_every_direction():
    calls = []
    mutual_information(_random_grid(1), 40, progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (40, 40)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"beams": 0}, "beams"),
        ({"beams": 2.5}, "beams"),
        ({"noise_rate": 0}, "noise_rate"),
        ({"volume_element": "no"}, "volume_element"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mutual_information(_random_grid(2), **kwargs)


def test_rejects_non_grid():
    with pytest.raises(ValueError, match="OccupancyGrid"):
        mutual_information(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="2 beams"):
        mutual_information(OccupancyGrid.from_vacancy(np.ones(4), 1.0), beams=8)
