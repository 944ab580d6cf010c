"""The speed experiment's bookkeeping (timings themselves live in benchmarks/)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rangemi.experiments.speed import SpeedRow, crossing_side, ratios, run_speed, write_speed


def test_run_speed_measures_and_extrapolates(tmp_path):
    rows = run_speed(beams=8, sides=(8, 16, 32), baseline_sides=(8, 16))
    measured = {(r.method, r.side) for r in rows if r.measured}
    assert measured == {
        ("algorithm1", 8),
        ("algorithm1", 16),
        ("algorithm1", 32),
        ("fsmi", 8),
        ("fsmi", 16),
        ("csqmi", 8),
        ("csqmi", 16),
    }
    extra = {r.method: r for r in rows if not r.measured}
    assert set(extra) == {"fsmi", "csqmi"} and all(r.side == 32 for r in extra.values())
    for name, row in extra.items():
        last = next(r for r in rows if r.method == name and r.side == 16)
        assert row.seconds == pytest.approx(last.seconds * 8.0)  # ∝ side³
    paths = write_speed(rows, tmp_path, settings={"beams": 8})
    assert [p.name for p in paths] == ["speed.csv", "speed.json"]
    table = paths[0].read_text().splitlines()
    assert table[0].startswith("method,side") and len(table) == len(rows) + 1
    summary = json.loads(paths[1].read_text())
    assert set(summary["ratios"]) == {"fsmi", "csqmi"}
    assert summary["machine"]["numba_threads"] >= 1


def test_ratios_and_crossings():
    rows = [SpeedRow("algorithm1", s, s * s, 1, 1.0, True) for s in (64, 128, 256)]
    rows += [SpeedRow("fsmi", s, s * s, 1, r, True) for s, r in ((64, 20.0), (128, 40.0))]
    rows.append(SpeedRow("fsmi", 256, 256 * 256, 1, 80.0, False))
    by = ratios(rows)
    assert by["fsmi"] == {64: 20.0, 128: 40.0, 256: 80.0}
    assert crossing_side(by["fsmi"], 40.0) == pytest.approx(128.0)
    assert crossing_side(by["fsmi"], 56.568542) == pytest.approx(181.02, rel=1e-4)
    # beyond the data: the power law ratio ∝ side continues
    assert crossing_side(by["fsmi"], 200.0) == pytest.approx(640.0, rel=1e-9)
    assert crossing_side({64: 5.0}, 10.0) is None
    assert rows[0].ns_per_cell_beam == pytest.approx(1e9 / 4096)


def test_range_speed_measures_every_range_and_map(tmp_path):
    from rangemi import OccupancyGrid
    from rangemi.experiments.speed import range_ratios, run_range_speed, write_range_speed

    real = OccupancyGrid.from_occupancy(np.linspace(0, 1, 20 * 24).reshape(20, 24), 0.1)
    rows = run_range_speed(beams=4, sides=(8, 16, 32), reaches=(None, 3), real=("real", real))
    got = {(r.map, r.method, r.side, r.reach) for r in rows}
    assert ("random", "fsmi", 32, 3) in got and ("real", "csqmi", 16, None) in got
    assert not any(r.map == "real" and r.side == 32 for r in rows)  # larger than the map
    by = range_ratios(rows)
    assert set(by) == {
        (m, reach, b) for m in ("random", "real") for reach in (None, 3) for b in ("fsmi", "csqmi")
    }
    paths = write_range_speed(rows, tmp_path, settings={"beams": 4})
    assert paths[0].read_text().count("\n") == len(rows) + 1
    assert "random/3 cells/fsmi" in json.loads(paths[1].read_text())["ratios"]
