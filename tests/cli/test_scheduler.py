"""--scheduler on the command line: the serial results from a dask LocalCluster."""

from __future__ import annotations

import numpy as np
import pytest

from rangemi import load_map, mutual_information
from rangemi.cli import main

pytest.importorskip("distributed", reason='dask is the optional extra "rangemi[dask]"')


def test_compare_and_mi_on_a_local_cluster_give_the_serial_results(tmp_path, capsys):
    common = ["rooms:24x24:0.25:3", "--planners", "frontier,gbl", "--seeds", "2", "--beams", "24"]
    assert main(["compare", *common, "-o", str(tmp_path / "serial"), "--no-progress"]) == 0
    status = main(
        [
            "compare",
            *common,
            "-o",
            str(tmp_path / "dask"),
            "--no-progress",
            "--scheduler",
            "local:2",
        ]
    )
    assert status == 0, capsys.readouterr().err
    serial = _table(tmp_path / "serial" / "table.csv")
    assert _table(tmp_path / "dask" / "table.csv") == serial
    # a map through rangemi mi: the same array
    mp = tmp_path / "map.npy"
    rng = np.random.default_rng(0)
    np.save(mp, rng.choice([0.0, 0.3, 1.0], size=(20, 25)))
    out = tmp_path / "mi.npy"
    assert main(["mi", str(mp), "--beams", "16", "-o", str(out), "--scheduler", "local:2"]) == 0
    want = mutual_information(load_map(mp), 16)
    np.testing.assert_allclose(np.load(out), want, rtol=1e-12, atol=1e-12 * want.max())


def test_reproduce_runs_the_exploration_grid_on_a_local_cluster(tmp_path, capsys):
    common = ["reproduce", "--tiny", "--only", "5.7", "--no-progress"]
    assert main([*common, "-o", str(tmp_path / "serial")]) == 0
    status = main([*common, "-o", str(tmp_path / "dask"), "--scheduler", "local:2"])
    assert status == 0, capsys.readouterr().err
    serial = _table(tmp_path / "serial" / "5.7" / "table.csv")
    assert len(serial) >= 2
    assert _table(tmp_path / "dask" / "5.7" / "table.csv") == serial


def _table(path):
    """The table's rows without the planning times (timings differ run to run)."""
    import csv

    with path.open() as f:
        return [
            {k: v for k, v in row.items() if k != "planning_time_mean"} for row in csv.DictReader(f)
        ]


def test_a_scheduler_spec_that_is_neither_is_a_one_line_error(tmp_path, capsys):
    mp = tmp_path / "map.npy"
    np.save(mp, np.zeros((5, 5)))
    status = main(["mi", str(mp), "-o", str(tmp_path / "x.npy"), "--scheduler", "nowhere"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 1 and len(err) == 1 and "local:N" in err[0]
