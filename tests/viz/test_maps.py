"""Pictures: occupied and unknown cells visibly distinct, files written, no import side effects."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from PIL import Image

from rangemi import OccupancyGrid, viz


@pytest.fixture
def grid():
    """12 x 12 cells of 1 m: an occupied block, an unknown block, the rest free."""
    p = np.zeros((12, 12))
    p[1:5, 1:5] = 1.0
    p[7:11, 7:11] = np.nan
    return OccupancyGrid.from_occupancy(p, 1.0)


def rendered(ax):
    """The figure as an RGB float array, and a function from world (x, y) to its pixel."""
    fig = ax.figure
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    height = rgb.shape[0]

    def pixel(x, y):
        px, py = ax.transData.transform((x, y))
        return rgb[int(height - py), int(px)]

    def block(x0, x1, y0, y1):
        a = ax.transData.transform((x0, y0))
        b = ax.transData.transform((x1, y1))
        rows = slice(int(height - b[1]) + 2, int(height - a[1]) - 2)
        cols = slice(int(a[0]) + 2, int(b[0]) - 2)
        return rgb[rows, cols].reshape(-1, 3)

    return pixel, block


def test_surface_marks_occupied_black_and_unknown_hatched(grid):
    values = np.full(grid.shape, 1.0)
    values[0, 0] = 0.0  # a colour scale from 0 to 1
    ax = viz.plot_surface(values, grid, title="MI")
    pixel, block = rendered(ax)
    np.testing.assert_allclose(pixel(3.0, 3.0), to_rgb(viz.OCCUPIED_COLOUR), atol=0.02)
    known = block(1, 5, 7, 11)  # free cells with value 1
    unknown = block(7, 11, 7, 11)  # unknown cells with the same value 1
    # same value, different look: a grey wash plus hatching
    assert np.abs(known.mean(axis=0) - unknown.mean(axis=0)).max() > 0.1
    assert unknown.std(axis=0).max() > 0.05  # the hatch lines
    assert known.std(axis=0).max() < 0.01  # plain colour
    # neither is confused with occupied
    assert np.linalg.norm(unknown.mean(axis=0)) > 0.3
    assert ax.get_title() == "MI" and len(ax.figure.axes) == 2  # with a colour bar


def test_map_colours(grid):
    ax = viz.plot_map(grid)
    pixel, _ = rendered(ax)
    np.testing.assert_allclose(pixel(3.0, 3.0), (0, 0, 0), atol=0.02)
    np.testing.assert_allclose(pixel(9.0, 9.0), to_rgb(viz.UNKNOWN_COLOUR), atol=0.02)
    np.testing.assert_allclose(pixel(9.0, 3.0), (1, 1, 1), atol=0.02)


def test_axes_are_metres_from_the_origin():
    grid = OccupancyGrid.from_occupancy(np.zeros((4, 8)), 0.5, origin=[-2.0, 1.0, 0.0])
    ax = viz.plot_map(grid)
    assert ax.get_xlim() == (-2.0, 2.0) and ax.get_ylim() == (1.0, 3.0)
    assert ax.get_xlabel() == "x (m)"


def test_draws_into_given_axes_and_saves(tmp_path, grid):
    fig, (left, right) = viz.new_figure(2)
    assert viz.plot_map(grid, left) is left
    assert viz.plot_surface(np.ones(grid.shape), grid, right, colorbar=False) is right
    path = viz.save_figure(fig, tmp_path / "both.png", dpi=50)
    with Image.open(path) as image:
        assert image.format == "PNG"
    fig = viz.map_and_surface(grid, np.ones(grid.shape))
    assert len(fig.axes) == 3
    viz.save_figure(fig, tmp_path / "pair.svg")
    assert (tmp_path / "pair.svg").read_text().lstrip().startswith("<?xml")


def test_nan_values_are_blank_not_an_error(grid):
    """A NaN cell shows the axes' background; its neighbours and the colour scale are
    those of the finite values (issue 16: this test used to assert nothing)."""
    import matplotlib

    values = np.ones(grid.shape)
    values[0, 0] = 0.0
    values[6, 0] = np.nan
    ax = viz.plot_surface(values, grid)
    pixel, _ = rendered(ax)
    np.testing.assert_allclose(pixel(0.5, 6.5), to_rgb(ax.get_facecolor()), atol=0.02)
    top = matplotlib.colormaps["viridis"](1.0)[:3]
    np.testing.assert_allclose(pixel(0.5, 5.5), top, atol=0.02)
    np.testing.assert_allclose(pixel(0.5, 7.5), top, atol=0.02)
    assert np.abs(pixel(0.5, 6.5) - np.asarray(top)).max() > 0.3
    norm = ax.images[0].norm
    assert (norm.vmin, norm.vmax) == (0.0, 1.0)


def test_bad_input(tmp_path, grid):
    with pytest.raises(ValueError, match="shape"):
        viz.plot_surface(np.ones((3, 3)), grid)
    cube = OccupancyGrid.from_vacancy(np.ones((2, 2, 2)), 1.0)
    with pytest.raises(ValueError, match="2-D"):
        viz.plot_map(cube)
    with pytest.raises(ValueError, match="OccupancyGrid"):
        viz.plot_map(np.zeros((2, 2)))
    fig, _ = viz.new_figure()
    with pytest.raises(ValueError, match="cannot write a figure"):
        viz.save_figure(fig, tmp_path / "x.docx")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        viz.save_figure(fig, tmp_path / "no" / "x.png")


def test_importing_rangemi_and_viz_loads_no_matplotlib(run_python):
    code = (
        "import sys, rangemi, rangemi.viz\n"
        "print('MPL', 'matplotlib' in sys.modules)\n"
        "rangemi.OccupancyGrid\n"
        "print('PYPLOT', 'matplotlib.pyplot' in sys.modules)\n"
    )
    result = run_python("-c", code)
    assert result.returncode == 0, result.stderr
    assert "MPL False" in result.stdout and "PYPLOT False" in result.stdout
