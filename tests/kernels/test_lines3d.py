"""The 3-D line families (kernels.lines3d, kernels.sweep3) against an exact walk of every line."""

import math

import numpy as np
import pytest

import rangemi
from rangemi import OccupancyGrid, mutual_information
from rangemi.geometry import beam_directions
from rangemi.kernels import lines3d
from rangemi.kernels.layouts import add_layout_3d, fill_layouts_3d, merge_layouts_3d
from rangemi.kernels.lines3d import (
    LANES,
    LAYOUTS_3D,
    PAD,
    frame_3d,
    group_window_3d,
    layout_index_3d,
    layout_shape_3d,
    layout_size_3d,
    line_table_3d,
    line_window_3d,
    row_blocks,
    storage_3d,
)
from rangemi.kernels.recursion import SMALL_3D, e3_series, step1, step1_lanes, step3, step3_lanes
from rangemi.mi.engine import Sweeper, sweep_all
from tests.reference import serial
from tests.tolerances import FLOAT_RTOL, TABLE_WIDTH_ATOL, TWIN_RTOL

SHAPES = [(4, 5, 6), (3, 9, 2), (1, 4, 5), (5, 1, 1), (2, 19, 3)]


def _directions():
    dirs = list(beam_directions(3, 20)[0])
    s2, s3 = math.sqrt(0.5), math.sqrt(1.0 / 3.0)
    for u in [
        (0.0, 0.0, 1.0),
        (-1.0, 0.0, 0.0),
        (0.0, -1.0, 0.0),
        (s3, -s3, s3),  # ties of all three components
        (s2, s2, 0.0),
        (0.0, -s2, -s2),
        (0.6, 0.0, -0.8),
        (1e-7, -0.6, 0.8),
    ]:
        dirs.append(np.array(u) / np.linalg.norm(u))
    return dirs


def _voxel_of(layout, shape):
    """``world[i]``: the flat [z, y, x] voxel at memory index ``i`` of ``layout`` (-1: ghost)."""
    nz, ny, nx = shape
    world = np.full(layout_size_3d(nz, ny, nx), -1)
    for z, y, x in np.ndindex(shape):
        world[layout_index_3d(layout, z, y, x, nz, ny, nx)] = (z * ny + y) * nx + x
    return world


def _kernel_lines(shape, u, layouts):
    """Every line of the table of ``u``: ``(i, j) -> (cells, widths)`` in beam order."""
    nz, ny, nx = shape
    layout, vp, vq, forward, dp, dq, dr = frame_3d(*u, layouts)
    n_p, n_q, n_r = layout_shape_3d(layout, nz, ny, nx)
    rel, width, pstart, qstart, geometry = line_table_3d(n_p, n_q, n_r, dp, dq, dr, vp, vq)
    world = _voxel_of(layout, shape)
    lines = {}
    for j in range(-geometry[4], n_q):
        for i in range(-geometry[3], n_p):
            k0, k1, off = line_window_3d(i, j, pstart, qstart, geometry)
            cells = [int(world[rel[k] + off]) for k in range(k0, k1)]
            assert min(cells, default=0) >= 0  # a window never leaves the grid
            widths = list(width[k0:k1])
            if forward:  # the table walks along -u
                cells, widths = cells[::-1], widths[::-1]
            lines[i, j] = (cells, np.array(widths))
    return lines, (layout, rel, width, pstart, qstart, geometry, dr)


def _solid(cells, widths):
    keep = widths > TABLE_WIDTH_ATOL
    return tuple(np.asarray(cells)[keep]), widths[keep]


@pytest.mark.parametrize("layouts", [LAYOUTS_3D, 3])
@pytest.mark.parametrize("shape", SHAPES)
def test_each_line_is_a_window_of_the_table(shape, layouts):
    """The table's windows are the lines of the family, walked exactly (sorted crossings)."""
    for u in _directions():
        lines, (*_, dr) = _kernel_lines(shape, u, layouts)
        want, weight = serial.family_lines_3d(shape, u)
        assert weight == pytest.approx(dr, rel=1e-15)
        got, want = _by_cells(lines.values()), _by_cells(want)
        assert got.keys() == want.keys(), (shape, u)
        for cells, widths in got.items():
            assert len(widths) == len(want[cells])
            np.testing.assert_allclose(widths, want[cells], rtol=0, atol=TABLE_WIDTH_ATOL)


def _by_cells(lines):
    """``{cells: sorted widths of the lines through them}`` (lines may share their cells)."""
    out = {}
    for cells, widths in lines:
        key, w = _solid(cells, widths)
        if key:
            out.setdefault(key, []).append(w)
    return {k: sorted(v, key=tuple) for k, v in out.items()}


@pytest.mark.parametrize("shape", SHAPES)
def test_crossings_of_every_voxel_add_up_to_one_layer(shape):
    """Lengths of all lines inside any voxel sum to 1/|u_r|: the weights are constant."""
    size = int(np.prod(shape))
    for u in _directions():
        lines, (*_, dr) = _kernel_lines(shape, u, LAYOUTS_3D)
        total = np.zeros(size)
        for cells, widths in lines.values():
            np.add.at(total, cells, widths)
        np.testing.assert_allclose(total, 1.0 / dr, rtol=FLOAT_RTOL)


@pytest.mark.parametrize("blocks", [2, 4, 6])
def test_blocks_of_one_phase_share_no_voxel(blocks):
    """Rows of lines in different blocks of one phase never cross the same voxel."""
    shape = (6, 13, 11)
    for u in _directions():
        lines, (_, _, _, _, qstart, geometry, _) = _kernel_lines(shape, u, LAYOUTS_3D)
        bounds = row_blocks(qstart, geometry, blocks)
        assert bounds[0] == -geometry[4] and bounds[-1] == geometry[1]
        assert bounds.size - 1 <= blocks and np.all(np.diff(bounds) >= 2)
        owner = {}
        for (_, j), (cells, widths) in lines.items():
            s = int(np.searchsorted(bounds, j, side="right") - 1)
            for c, w in zip(cells, widths, strict=True):
                if w > 0:
                    o = owner.setdefault((s % 2, c), s)
                    assert o == s, (u, j, c)


@pytest.mark.parametrize("layouts", [LAYOUTS_3D, 3])
def test_a_group_is_its_lanes_side_by_side(layouts):
    """Lane ln of a group is a line of the row inside its own window, a ghost outside it."""
    shape = (3, 5, 40)
    nz, ny, nx = shape
    for u in _directions():
        layout, vp, vq, _, dp, dq, dr = frame_3d(*u, layouts)
        n_p, n_q, n_r = layout_shape_3d(layout, nz, ny, nx)
        rel, _, pstart, qstart, geometry = line_table_3d(n_p, n_q, n_r, dp, dq, dr, vp, vq)
        row = n_p + 2 * PAD
        for j in range(-geometry[4], n_q):
            for i0 in range(-geometry[3], n_p, LANES):
                g0, g1, base = group_window_3d(i0, j, pstart, qstart, geometry)
                inside = False
                for ln in range(LANES):
                    i = i0 + (LANES - 1 - ln if vp else ln)
                    k0, k1, off = line_window_3d(i, j, pstart, qstart, geometry)
                    if k0 < k1:
                        inside = True
                        assert g0 <= k0 and k1 <= g1
                        assert off == base + ln
                    for k in range(g0, g1):
                        p = (rel[k] + base + ln) % row
                        assert (PAD <= p < PAD + n_p) == (k0 <= k < k1)
                assert inside == (g0 < g1)


@pytest.mark.parametrize("layouts", [LAYOUTS_3D, 3])
def test_layouts_round_trip(layouts):
    shape = (3, 4, 5)
    flat = np.arange(60, dtype=float) + 1.0
    stored = np.empty((layouts, layout_size_3d(*shape)))
    fill_layouts_3d(flat, *shape, stored, -7.0)
    for s in range(layouts):
        layout = s * (LAYOUTS_3D // layouts)
        assert storage_3d(layout, layouts) == s
        index = [layout_index_3d(layout, z, y, x, *shape) for z, y, x in np.ndindex(shape)]
        np.testing.assert_array_equal(stored[s, index], flat)
        ghosts = np.setdiff1d(np.arange(stored.shape[1]), index)
        assert np.all(stored[s, ghosts] == -7.0)
    stored[:, :] = np.where(stored == -7.0, 0.0, stored)
    total = np.empty(60)
    merge_layouts_3d(stored, *shape, total)
    np.testing.assert_array_equal(total, layouts * flat)
    add_layout_3d(stored, 0, *shape, total)
    np.testing.assert_array_equal(total, (layouts + 1) * flat)
    assert not stored[0].any()


def test_e3_series_is_the_function():
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 40
    for x in [0.0, 1e-12, 1e-6, 0.01, 0.1, 0.2, SMALL_3D * (1 - 1e-16)]:
        xm = mpmath.mpf(x)
        want = mpmath.nsum(lambda m, xm=xm: xm**m / mpmath.factorial(m + 3), [0, mpmath.inf])
        assert e3_series(x) == pytest.approx(float(want), rel=2e-16)


def test_lane_steps_are_the_steps():
    """The branch-free steps of the SIMD lanes against the recursion's own, where they apply."""
    rng = np.random.default_rng(0)
    lam_max = 1e3
    for x in [0.0, 1e-14, 1e-8, 1e-3, 0.05, 0.1, 0.2, 0.2499, 709.0, 1e5, 9e99]:
        for w in (0.01, 0.5, 1.7):
            lam = x / w
            logr = 0.0 if lam in (0.0, lam_max) else math.log(lam / lam_max)
            state = rng.uniform(0.0, 1.0, 5) * np.array([1.0, 1e-3, 1e-6, 1e-3, 1e-6])
            got = step3_lanes(*state, lam, w, logr)
            want = step3(*state, lam, w, logr)
            np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-300)
            assert step1_lanes(state[0], lam, w, logr) == pytest.approx(
                step1(state[0], lam, w, logr), rel=1e-14, abs=1e-300
            )


def _grid(seed, shape, occupied=1.0):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, occupied, 0.3, np.nan], size=shape, p=[0.45, 0.1, 0.25, 0.2])
    return OccupancyGrid.from_occupancy(p, 0.1, unknown=0.5)


def _sweep(grid, dirs, weights, noise_rate, volume=True, chunks=None, reach=math.inf):
    sweeper = Sweeper(grid, noise_rate, volume, reach=reach)
    if chunks is not None:
        sweeper.chunks = chunks
    return sweep_all(sweeper, dirs, weights)[0]


@pytest.mark.parametrize(("layouts", "chunks"), [(LAYOUTS_3D, 1), (LAYOUTS_3D, 3), (3, 2)])
@pytest.mark.parametrize("occupied", [1.0, 0.97])
def test_sweep_matches_the_twin(monkeypatch, layouts, chunks, occupied):
    """Several groups of lanes per row, ghosts, parallel blocks, both layout counts; voxels
    of 0.97 (λw ~ 3.5: the full step) and certain ones (opaque)."""
    if layouts != LAYOUTS_3D:
        monkeypatch.setattr(lines3d, "MIRROR_BYTES", 0)
    grid = _grid(1, (4, 6, 37), occupied)
    dirs, weights = beam_directions(3, 10)
    got = _sweep(grid, dirs, weights, 1e3, chunks=chunks)
    want = serial.mutual_information_3d(grid, 10, 1e3)
    np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * want.max())


def test_opposite_directions_share_their_lines():
    """A direction set with its own opposites: pairs walk one table both ways."""
    grid = _grid(2, (5, 6, 7))
    half, w = beam_directions(3, 6)
    dirs = np.concatenate([half, -half])
    weights = np.concatenate([w, w])
    paired = _sweep(grid, dirs, weights, 1e3)
    alone = sum(_sweep(grid, dirs[d : d + 1], weights[d : d + 1], 1e3) for d in range(12))
    np.testing.assert_allclose(paired, alone, rtol=1e-12, atol=1e-12 * alone.max())
    limited = _sweep(grid, dirs, weights, 1e3, reach=3.0)
    alone = sum(
        _sweep(grid, dirs[d : d + 1], weights[d : d + 1], 1e3, reach=3.0) for d in range(12)
    )
    np.testing.assert_allclose(limited, alone, rtol=1e-12, atol=1e-12 * alone.max())


def test_algorithm_2_matches_the_twin():
    from rangemi.mi.information import distorted_mutual_information

    grid = _grid(3, (3, 4, 5))
    noise = rangemi.GaussianNoise(0.05)
    for volume in (True, False):
        got = distorted_mutual_information(grid, 6, noise=noise, volume_element=volume)
        want = serial.mutual_information_3d(grid, 6, None, volume_element=volume, noise=noise)
        np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * np.abs(want).max())


def test_algorithm_2_with_a_range_matches_the_twin():
    """Each line's voxels in walk order through the range-limited Algorithm 2."""
    grid = _grid(3, (3, 4, 5))
    noise = rangemi.GaussianNoise(0.05)
    got = mutual_information(grid, 6, noise=noise, max_range=0.25)
    want = serial.mutual_information_3d(grid, 6, None, noise=noise, max_range=0.25)
    np.testing.assert_allclose(got, want, rtol=TWIN_RTOL, atol=TWIN_RTOL * np.abs(want).max())
    unlimited = mutual_information(grid, 6, noise=noise)
    assert np.abs(got - unlimited).max() > 1e-3 * unlimited.max()  # the range matters here


def test_the_former_lattice_kernel_matches_its_twin():
    """Kept for the benchmark (benchmarks/bench_3d.py): still the lattice sweep it was."""
    from rangemi.kernels.lattice import sweep3d
    from rangemi.mi.engine import cell_terms

    grid = _grid(4, (3, 4, 5))
    h = grid.resolution
    dirs, weights = beam_directions(3, 5)
    lam, logr = cell_terms(grid.rate.ravel() * h, 1e3 * h)
    out = np.zeros(grid.size)
    sweep3d(lam, logr, *grid.shape, dirs, weights, 1e3 * h, h * h, 2, out, True, np.inf)
    want = serial.mutual_information_3d_lattice(grid, 5, 1e3)
    np.testing.assert_allclose(out.reshape(grid.shape), want, rtol=TWIN_RTOL, atol=1e-15)


def test_the_engine_sweeps_every_voxel():
    grid = _grid(5, (3, 3, 3))
    mi = mutual_information(grid, 40)
    assert np.all(np.isfinite(mi)) and np.all(mi >= 0) and np.all(mi[grid.occupancy < 1.0] > 0)


def test_workers_take_whole_directions_or_share_rows():
    """A batch is shared by layout where that is even (no barriers), else by rows of
    lines; both give the sum of the directions swept one by one."""
    from rangemi.kernels.sweep3 import _owners

    grid = _grid(6, (4, 7, 9))
    dirs, weights = beam_directions(3, 40)
    partner = np.full(40, -1)
    owner = _owners(dirs, partner, 2, LAYOUTS_3D)
    assert owner.size == 40 and set(owner) == {0, 1}
    assert _owners(dirs[:1], partner[:1], 2, LAYOUTS_3D).size == 0
    whole = _sweep(grid, dirs, weights, 1e3, chunks=2)
    alone = sum(_sweep(grid, dirs[d : d + 1], weights[d : d + 1], 1e3, chunks=2) for d in range(40))
    np.testing.assert_allclose(whole, alone, rtol=1e-12, atol=1e-12 * alone.max())
