"""The demo: a deterministic generated floor plan, and run_demo's files."""

from __future__ import annotations

import numpy as np
import pytest

from rangemi import load_map, mutual_information
from rangemi.experiments.demo import DEMO_FILES, floor_plan, run_demo


def test_floor_plan_is_deterministic_and_seeded():
    assert floor_plan() == floor_plan()
    assert floor_plan(seed=1) != floor_plan(seed=0)


def test_floor_plan_layout():
    grid = floor_plan(resolution=0.1)
    ny, nx = grid.shape
    assert (ny, nx) == (102, 162)
    known, p = grid.known, grid.occupancy
    # walls all round the mapped part, a free corridor through the middle
    assert np.all(p[0, known[0]] == 1.0) and np.all(p[-1, known[-1]] == 1.0)
    assert np.all(p[:, 0] == 1.0)
    corridor = p[45:57, 3 : int(0.6 * nx)]
    assert np.all(corridor == 0.0)
    # part of it unknown: the far end and one room
    unknown = ~known
    assert 0.3 < unknown.mean() < 0.5
    assert unknown[:, -1].all() and not unknown[:, :40].any()
    assert unknown[75:95, 45:75].all()
    # only certain cells where known, and the prior elsewhere
    assert set(np.unique(p[known]).tolist()) == {0.0, 1.0}
    assert np.all(grid.rate[unknown] == grid.rate[unknown][0])


def test_floor_plan_other_resolution_same_building():
    coarse, fine = floor_plan(resolution=0.2), floor_plan(resolution=0.1)
    np.testing.assert_allclose(coarse.extent, fine.extent, atol=0.2)
    assert abs(coarse.known.mean() - fine.known.mean()) < 0.02


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rooms": 0}, "rooms"),
        ({"explored": 1.5}, "explored"),
        ({"door": 5.0}, "door"),
        ({"wall": 0.0}, "wall"),
        ({"resolution": -1.0}, "resolution"),
    ],
)
def test_floor_plan_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        floor_plan(**kwargs)


def test_run_demo_writes_its_files(tmp_path):
    out = tmp_path / "demo"
    paths = run_demo(out, beams=8)
    assert sorted(p.name for p in out.iterdir()) == sorted(DEMO_FILES)
    assert load_map(paths["map"]) == floor_plan()
    np.testing.assert_array_equal(
        np.load(paths["surface"]), mutual_information(floor_plan(), beams=8)
    )
    with pytest.raises(FileExistsError, match="force"):
        run_demo(out, beams=8)
    run_demo(out, beams=8, force=True)


def test_run_demo_refuses_a_file_as_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(FileExistsError, match="not a folder"):
        run_demo(tmp_path / "file", beams=4)
