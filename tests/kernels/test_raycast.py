"""The exact grid traversal against an independent crossing-sort reference."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi.kernels.raycast import trace2d, trace3d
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
