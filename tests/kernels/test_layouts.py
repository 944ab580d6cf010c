"""The four memory layouts of a 2-D grid against numpy's reversals and transposes."""

import numpy as np
import pytest

from rangemi.kernels.layouts import (
    TILE,
    add_layout,
    add_rows,
    cell_layouts,
    fill_layouts,
    merge_layouts,
)
from rangemi.mi.engine import cell_terms as _cell_terms

SHAPES = [(1, 1), (3, 5), (TILE, TILE + 1), (2 * TILE + 3, 7), (5, 3 * TILE - 1)]


def _numpy_layouts(a):
    return [a.ravel(), a[::-1].ravel(), a.T.ravel(), a.T[::-1].ravel()]


@pytest.mark.parametrize("shape", SHAPES)
def test_fill_and_merge_match_numpy(shape):
    rng = np.random.default_rng(1)
    a = rng.random(shape)
    out = np.empty((4, a.size))
    fill_layouts(a.ravel(), *shape, out)
    for got, want in zip(out, _numpy_layouts(a), strict=True):
        np.testing.assert_array_equal(got, want)
    parts = rng.random((4, a.size))
    total = np.empty(a.size)
    merge_layouts(parts, *shape, total)
    ny, nx = shape
    want = (
        parts[0].reshape(ny, nx)
        + parts[1].reshape(ny, nx)[::-1]
        + parts[2].reshape(nx, ny).T
        + parts[3].reshape(nx, ny)[::-1].T
    )
    np.testing.assert_array_equal(total, want.ravel())


@pytest.mark.parametrize("shape", SHAPES)
def test_cell_terms_in_every_layout(shape):
    rng = np.random.default_rng(2)
    rate = rng.choice([0.0, np.inf, 1e-300, 0.3, 7.0, 2e5], size=shape)
    h, lam_max = 0.05, 1e4
    lam = np.empty((4, rate.size))
    logr = np.empty((4, rate.size))
    cell_layouts(rate.ravel(), h, *shape, lam_max, lam, logr)
    want_lam, want_logr = _cell_terms(rate.ravel() * h, lam_max)
    for k in range(4):
        np.testing.assert_array_equal(lam[k], _numpy_layouts(want_lam.reshape(shape))[k])
        np.testing.assert_allclose(
            logr[k], _numpy_layouts(want_logr.reshape(shape))[k], rtol=1e-15, atol=0
        )


@pytest.mark.parametrize("shape", SHAPES)
def test_add_layout_folds_one_layout_and_empties_it(shape):
    ny, nx = shape
    rng = np.random.default_rng(3)
    for layout in range(4):
        src = rng.random((4, ny * nx))
        kept = src.copy()
        total = rng.random(ny * nx)
        want = total.copy()
        inverse = [
            lambda a: a.reshape(ny, nx),
            lambda a: a.reshape(ny, nx)[::-1],
            lambda a: a.reshape(nx, ny).T,
            lambda a: a.reshape(nx, ny)[::-1].T,
        ][layout]
        want += inverse(src[layout]).ravel()
        add_layout(src, layout, ny, nx, total)
        np.testing.assert_array_equal(total, want)
        assert np.all(src[layout] == 0.0)
        others = [k for k in range(4) if k != layout]
        np.testing.assert_array_equal(src[others], kept[others])


def test_add_rows_against_numpy():
    rng = np.random.default_rng(4)
    results = rng.random((5, 10_000))
    prefix = rng.random(10_000)
    rows = np.array([3, 0, 3, 1])
    signs = np.array([1.0, -1.0, -1.0, 1.0])
    first = np.array([False, False, False, True])  # row 1: assigned, not added
    want = results.copy()
    want[1] = 0.0
    for r, s in zip(rows, signs, strict=True):
        want[r] += s * prefix
    add_rows(results, rows, signs, first, prefix)
    np.testing.assert_allclose(results, want, rtol=1e-15, atol=1e-15)
