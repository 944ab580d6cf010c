"""The exact grid traversal against an independent crossing-sort reference."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from rangemi.kernels.raycast import trace2d, trace3d
from tests.reference.raycasting import reference_walk_3d
from tests.reference.serial import trace_python


def test_hand_computed_ray():
    idx = np.empty(20, np.int64)
    w = np.empty(20)
    n = trace2d(4, 5, 2.5, 1.5, -1.0, 0.0, np.inf, idx, w)
    assert idx[:n].tolist() == [7, 6, 5]  # row 1, columns 2, 1, 0
    assert w[:n].tolist() == [0.5, 1.0, 1.0]
    n = trace2d(4, 5, -1.5, 1.5, 1.0, 0.0, 3.0, idx, w)  # starts outside, stops at length 3
    assert idx[:n].tolist() == [5, 6]
    assert np.allclose(w[:n], [1.0, 0.5])


@settings(max_examples=60, deadline=None)
@given(
    ny=st.integers(1, 9),
    nx=st.integers(1, 9),
    x0=st.floats(0.01, 0.99),
    y0=st.floats(0.01, 0.99),
    angle=st.floats(0, 2 * math.pi),
)
def test_trace2d_matches_reference(ny, nx, x0, y0, angle):
    x0, y0 = x0 * nx, y0 * ny
    assume(min(abs(v - round(v)) for v in (x0, y0)) > 1e-6)  # on an edge the cell is a convention
    dx, dy = math.cos(angle), math.sin(angle)
    idx = np.empty(nx + ny + 4, np.int64)
    w = np.empty(nx + ny + 4)
    n = trace2d(ny, nx, x0, y0, dx, dy, np.inf, idx, w)
    ref = [(c, ln) for c, ln in trace_python(ny, nx, x0, y0, dx, dy) if ln > 1e-12]
    got = [(int(c), float(ln)) for c, ln in zip(idx[:n], w[:n], strict=True) if ln > 1e-12]
    assert [c for c, _ in got] == [c for c, _ in ref]
    assert np.allclose([ln for _, ln in got], [ln for _, ln in ref], atol=1e-9)


def test_trace3d_lengths_add_up():
    rng = np.random.default_rng(3)
    idx = np.empty(64, np.int64)
    w = np.empty(64)
    for _ in range(50):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        p = rng.uniform(0.1, 0.9, 3) * [5, 6, 7]
        n = trace3d(7, 6, 5, p[0], p[1], p[2], d[0], d[1], d[2], np.inf, idx, w)
        # exit distance from the slab intersection
        t_exit = min(
            ((5, 6, 7)[a] - p[a]) / d[a] if d[a] > 0 else -p[a] / d[a]
            for a in range(3)
            if d[a] != 0
        )
        assert w[:n].sum() == pytest.approx(t_exit, rel=1e-12)
        assert len(set(idx[:n].tolist())) == n  # no cell twice
        # consecutive cells are face neighbours
        cells = np.stack(np.unravel_index(idx[:n], (7, 6, 5)), axis=1)
        assert np.all(np.abs(np.diff(cells, axis=0)).sum(axis=1) == 1)


@settings(max_examples=80, deadline=None)
@given(
    shape=st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 6)),
    start=st.tuples(*(st.floats(0.01, 0.99),) * 3),
    theta=st.floats(0.0, math.pi),
    phi=st.floats(0.0, 2 * math.pi),
    max_length=st.one_of(st.just(math.inf), st.floats(0.1, 8.0)),
)
def test_trace3d_cell_by_cell_matches_an_independent_walk(shape, start, theta, phi, max_length):
    """Issue 16 test gap: trace3d was checked only for total length and adjacency."""
    nz, ny, nx = shape
    p = [start[0] * nx, start[1] * ny, start[2] * nz]
    assume(all(abs(v - round(v)) > 1e-6 for v in p))  # on a face the voxel is a convention
    d = [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)]
    idx = np.empty(nx + ny + nz + 3, np.int64)
    w = np.empty(nx + ny + nz + 3)
    n = trace3d(nz, ny, nx, *p, *d, max_length, idx, w)
    got = [(int(c), float(ln)) for c, ln in zip(idx[:n], w[:n], strict=True) if ln > 1e-9]
    ref = [(c, ln) for c, ln in reference_walk_3d(shape, p, d, max_length) if ln > 1e-9]
    assert [c for c, _ in got] == [c for c, _ in ref]
    np.testing.assert_allclose([ln for _, ln in got], [ln for _, ln in ref], rtol=0, atol=1e-9)


def test_trace3d_from_outside_the_grid():
    idx = np.empty(16, np.int64)
    w = np.empty(16)
    p, d = [-1.5, 0.5, 0.5], [1.0, 0.0, 0.0]
    n = trace3d(2, 2, 3, *p, *d, np.inf, idx, w)
    assert list(zip(idx[:n].tolist(), w[:n].tolist(), strict=True)) == reference_walk_3d(
        (2, 2, 3), p, d
    )
