"""The shared line table of a 2-D direction against an exact walk of every line."""

import itertools
import math

import numpy as np
import pytest

from rangemi.geometry import beam_directions
from rangemi.kernels.lines import (
    band_count,
    band_window,
    direction_frame,
    line_layout_2d,
    line_table,
    line_window,
)
from tests.reference.serial import trace_python
from tests.tolerances import TABLE_WIDTH_ATOL


def _directions(beams):
    dirs = list(beam_directions(2, beams)[0])
    # near-axis and near-diagonal slopes, and the exact diagonals
    for a in (1e-7, 0.3, math.pi / 4 - 1e-9, math.pi / 4, 2.0, -0.7):
        dirs.append((math.cos(a), math.sin(a)))
    return dirs


def _frame_lines(my, mx, ux, uy, off):
    """Every line of the frame walked by the reference (sorted crossings)."""
    count, s_first, spacing, cx, cy, far = line_layout_2d(my, mx, ux, uy, off)
    for k in range(count):
        s = s_first + k * spacing
        x0 = cx - s * uy + far * ux
        y0 = cy + s * ux + far * uy
        yield k, trace_python(my, mx, x0, y0, -ux, -uy)


@pytest.mark.parametrize("shape", [(7, 7), (6, 9), (10, 3), (1, 5), (4, 1), (23, 17)])
def test_each_line_is_a_window_of_the_table(shape):
    ny, nx = shape
    for ux, uy in _directions(24):
        layout, fx, fy, my, mx, off = direction_frame(ny, nx, ux, uy)
        assert fx * fy >= 0 and abs(fx) >= abs(fy)  # x-major, monotone in memory
        assert (my, mx) == ((nx, ny) if layout >= 2 else (ny, nx))
        rel, width, cols, rows, geometry = line_table(my, mx, fx, fy, off)
        covered = np.zeros(my * mx, int)
        for k, cells in _frame_lines(my, mx, fx, fy, off):
            i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
            got = [(int(rel[i] + o), width[i]) for i in range(i0, i1)]
            # the reference drops zero-length pieces; the table keeps none of them
            # except where rounding leaves a sliver
            got = [(c, w) for c, w in got if w > TABLE_WIDTH_ATOL]
            want = [(c, w) for c, w in cells if w > TABLE_WIDTH_ATOL]
            assert [c for c, _ in got] == [c for c, _ in want], (shape, ux, uy, k)
            np.testing.assert_allclose(
                [w for _, w in got], [w for _, w in want], rtol=0, atol=TABLE_WIDTH_ATOL
            )
            for i in range(i0, i1):
                covered[rel[i] + o] += 1
        assert np.all(covered == 1), (shape, ux, uy)  # every cell exactly once


@pytest.mark.parametrize("band", [1, 2, 5, 64])
def test_bands_partition_each_window_in_walk_order(band):
    ny, nx = 13, 11
    for ux, uy in _directions(16):
        _, fx, fy, my, mx, off = direction_frame(ny, nx, ux, uy)
        rel, _width, cols, rows, geometry = line_table(my, mx, fx, fy, off)
        for k in range(geometry[0]):
            i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
            if i1 <= i0:
                continue
            pieces = [
                band_window(k, b, my, band, rows, geometry, i0, i1)
                for b in range(band_count(my, band, geometry))
            ]
            pieces = [(a, b) for a, b in pieces if b > a]
            assert pieces[0][0] == i0 and pieces[-1][1] == i1
            for (_, end), (start, _) in itertools.pairwise(pieces):
                assert end == start
            for a, b in pieces:  # a piece stays inside its band of rows
                r = (rel[a:b] + o) // mx
                assert r.max() - r.min() < band


def test_frame_is_a_mirror_of_the_grid():
    """Mapped back through its layout, a frame line is a walk of the grid along
    the original direction, backwards (from where the beam leaves the map)."""
    ny, nx = 8, 11
    for ux, uy in _directions(16):
        layout, fx, fy, my, mx, off = direction_frame(ny, nx, ux, uy)
        frame = np.arange(ny * nx).reshape(ny, nx)
        frame = frame.T if layout >= 2 else frame
        frame = frame[::-1] if layout % 2 else frame
        frame = frame.ravel()
        rel, _width, cols, rows, geometry = line_table(my, mx, fx, fy, off)
        for k in range(geometry[0]):
            i0, i1, o = line_window(k, my, mx, cols, rows, geometry)
            cells = frame[rel[i0:i1] + o]
            if i1 - i0 > 1:
                y, x = np.divmod(cells, nx)
                steps = np.abs(np.diff(y)) + np.abs(np.diff(x))
                assert np.all(steps == 1)  # neighbours in the original grid
                along = (x + 0.5) * ux + (y + 0.5) * uy
                assert np.all(np.diff(along) < 0), (ux, uy)  # walked along -u


def test_opposite_directions_pair_exact_negations_but_not_diagonals():
    from rangemi.kernels.sweep import opposite_directions

    dirs, _ = beam_directions(2, 16)  # includes the four 45° diagonals
    partner = opposite_directions(dirs)
    for i, j in enumerate(partner):
        if abs(dirs[i, 0]) == abs(dirs[i, 1]):
            assert j == -1
        else:
            assert j >= 0 and partner[j] == i
            np.testing.assert_array_equal(dirs[j], -dirs[i])
    assert np.all(opposite_directions(dirs[:3]) == -1)  # no opposite in the batch
