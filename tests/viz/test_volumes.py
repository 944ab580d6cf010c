"""Pictures of 3-D maps: slices at chosen heights and the max over height."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from rangemi import OccupancyGrid, viz
from rangemi.viz.volumes import column_grid, default_heights, layer_at, max_over_height


@pytest.fixture
def grid():
    """4 layers of 6 x 8 voxels of 0.5 m from z = 1 m: a floor, a wall column, unknown voxels."""
    p = np.zeros((4, 6, 8))
    p[0] = 1.0  # the floor
    p[:, 2, 3] = 1.0  # a column occupied from floor to top
    p[1:3, 4:6, 6:8] = np.nan  # unknown space in the middle layers
    return OccupancyGrid.from_occupancy(p, 0.5, origin=(-1.0, 0.0, 1.0))


def test_layer_at_reads_world_heights(grid):
    assert [layer_at(grid, z) for z in (1.0, 1.49, 1.5, 2.99)] == [0, 0, 1, 3]
    with pytest.raises(ValueError, match=r"outside the map, whose voxels span z = 1 \.\. 3 m"):
        layer_at(grid, 3.0)
    assert default_heights(grid) == [1.25, 2.25, 2.75]
    with pytest.raises(ValueError, match="3-D map"):
        layer_at(OccupancyGrid.from_occupancy(np.zeros((2, 2)), 1.0), 0.0)


def test_max_over_height_skips_occupied_voxels(grid):
    values = np.arange(grid.size, dtype=float).reshape(grid.shape)
    values[3, 1, 1] = -5.0
    best, layer = max_over_height(values, grid)
    assert best[1, 1] == values[2, 1, 1] and layer[1, 1] == 2  # layer 3 is lower there
    assert best[2, 3] == -np.inf and layer[2, 3] == -1  # an occupied column
    assert best[0, 0] == values[3, 0, 0]  # not the occupied floor
    columns = column_grid(grid, layer)
    assert np.isinf(columns.rate[2, 3]) and columns.rate[1, 1] == 0.0
    # the best voxel of the unknown columns lies in layers 1..2 only if layer 3 is worse
    values[3, 4:6, 6:8] = -1.0
    _, layer = max_over_height(values, grid)
    assert not column_grid(grid, layer).known[4:6, 6:8].any()


def test_plot_volume_draws_slices_and_the_projection(grid, tmp_path):
    values = np.random.default_rng(0).random(grid.shape)
    fig = viz.plot_volume(values, grid, [1.2, 2.6], title="test")
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[0].startswith("z = 1.2 m (layer 0") and titles[1].startswith("z = 2.6 m")
    assert titles[2].startswith("max over height")
    # one colour scale for every panel
    limits = {ax.get_images()[0].get_clim() for ax in fig.axes if ax.get_images()}
    assert len(limits) == 1
    # the occupied column is black in the slices and in the projection
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    height = rgb.shape[0]
    for ax in [a for a in fig.axes if a.get_title()]:
        px, py = ax.transData.transform((-1.0 + 3.5 * 0.5, 2.5 * 0.5))
        np.testing.assert_allclose(rgb[int(height - py), int(px)], to_rgb("black"), atol=0.05)
    viz.save_figure(fig, tmp_path / "volume.png")
    assert (tmp_path / "volume.png").stat().st_size > 1000


def test_plot_volume_refuses_bad_input(grid):
    with pytest.raises(ValueError, match="shape"):
        viz.plot_volume(np.zeros((2, 2, 2)), grid)
    with pytest.raises(ValueError, match="outside the map"):
        viz.plot_volume(np.zeros(grid.shape), grid, [0.5])
