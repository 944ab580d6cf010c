"""Geodesic distances against scipy's Dijkstra; paths, inflation, resampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rangemi.explore.paths import geodesic, polyline_prefix, resample_path, traversable
from rangemi.explore.world import World
from tests.reference.graphs import reference_distances
from tests.tolerances import DISTANCE_ATOL


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), density=st.floats(0.0, 0.45))
def test_distances_match_scipy(seed, density):
    rng = np.random.default_rng(seed)
    passable = rng.random((13, 17)) >= density
    cells = np.argwhere(passable)
    if cells.size == 0:
        return
    src = tuple(int(v) for v in cells[rng.integers(len(cells))])
    field = geodesic(passable, src, 0.1)
    ref = reference_distances(passable, src) * 0.1
    assert np.array_equal(np.isinf(field.distance), np.isinf(ref))
    fin = np.isfinite(ref)
    assert field.distance[fin] == pytest.approx(ref[fin], abs=DISTANCE_ATOL)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_paths_are_valid_and_shortest(seed):
    rng = np.random.default_rng(seed)
    passable = rng.random((12, 12)) >= 0.3
    cells = np.argwhere(passable)
    if len(cells) < 2:
        return
    src = tuple(int(v) for v in cells[0])
    field = geodesic(passable, src, 1.0)
    for iy, ix in np.argwhere(field.reachable):
        path = field.path(int(iy), int(ix))
        assert tuple(path[0]) == src and tuple(path[-1]) == (iy, ix)
        assert passable[path[:, 0], path[:, 1]].all()
        steps = np.diff(path, axis=0)
        assert (np.abs(steps) <= 1).all() and (np.abs(steps).sum(axis=1) >= 1).all()
        diag = np.abs(steps).sum(axis=1) == 2
        for (y, x), (dy, dx) in zip(path[:-1][diag], steps[diag], strict=True):
            assert passable[y, x + dx] and passable[y + dy, x]  # no corner cutting
        length = np.where(diag, math.sqrt(2), 1.0).sum()
        assert length == pytest.approx(field.distance[iy, ix], abs=DISTANCE_ATOL)


def test_unreachable_and_blocked_source():
    passable = np.ones((5, 5), bool)
    passable[:, 2] = False
    field = geodesic(passable, (0, 0), 1.0)
    assert not field.reachable[:, 3:].any()
    with pytest.raises(ValueError, match="not reachable"):
        field.path(0, 4)
    assert not geodesic(passable, (0, 2), 1.0).reachable.any()
    with pytest.raises(ValueError, match="outside"):
        geodesic(passable, (9, 0), 1.0)


def test_traversable_avoids_unknown_and_inflates():
    w = World(np.zeros((9, 9), bool), 0.1, (0, 0))
    grid = w.unknown_grid()
    known = np.zeros((9, 9), bool)
    known[2:7, 2:7] = True
    rate = np.where(known, 0.0, grid.rate)
    grid = grid.with_rate(rate, known=known)
    assert traversable(grid, 0.0).tolist() == known.tolist()
    t = traversable(grid, 0.1)  # one cell of clearance from unknown space
    inner = np.zeros((9, 9), bool)
    inner[3:6, 3:6] = True
    assert t.tolist() == inner.tolist()


def test_resample_path():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]])
    pos, head, arc = resample_path(pts, 0.4)
    assert pos == pytest.approx(np.array([[0.4, 0], [0.8, 0], [1.0, 0.2], [1.0, 0.5]]))
    assert head == pytest.approx([0, 0, math.pi / 2, math.pi / 2])
    assert arc == pytest.approx([0.4, 0.8, 1.2, 1.5])
    assert polyline_prefix(pts, 1.2) == pytest.approx(np.array([[0, 0], [1, 0], [1, 0.2]]))
    assert polyline_prefix(pts, 0.3) == pytest.approx(np.array([[0, 0], [0.3, 0]]))
    assert polyline_prefix(pts, 1.5) == pytest.approx(pts)
    empty, _, _ = resample_path(np.array([[1.0, 1.0], [1.0, 1.0]]), 0.3)
    assert empty.shape == (0, 2)
    with pytest.raises(ValueError, match="spacing"):
        resample_path(pts, 0.0)
