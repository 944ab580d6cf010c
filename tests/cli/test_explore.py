"""`rangemi explore` / `rangemi compare` end to end on tiny generated worlds."""

from __future__ import annotations

import csv
import json

import pytest
from click.testing import CliRunner

from rangemi.cli import cli
from rangemi.explore.generate import world_from_spec
from rangemi.explore.output import read_log_csv
from rangemi.explore.run import LOG_COLUMNS


def _run(args):
    return CliRunner().invoke(cli, args, catch_exceptions=True)


def test_explore_writes_the_run(tmp_path):
    out = tmp_path / "run"
    res = _run(
        [
            "explore",
            "rooms:30x30:0.25:2",
            "--planner",
            "frontier",
            "--beams",
            "40",
            "--seed",
            "1",
            "-o",
            str(out),
            "--no-progress",
        ]
    )
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.iterdir()) == [
        "entropy.png",
        "log.csv",
        "map.png",
        "run.json",
    ]
    with (out / "log.csv").open() as f:
        header = next(csv.reader(f))
    assert tuple(header) == LOG_COLUMNS
    log = read_log_csv(out / "log.csv")
    doc = json.loads((out / "run.json").read_text())
    assert doc["parameters"]["planner"] == "frontier"
    assert doc["parameters"]["beams"] == 40
    assert doc["parameters"]["fov"] == pytest.approx(6.283185307179586)
    assert doc["summary"]["distance"] == pytest.approx(log["distance"][-1])
    assert doc["summary"]["coverage"] >= 0.95
    # no silent overwrite
    again = _run(
        ["explore", "rooms:30x30:0.25:2", "--planner", "frontier", "-o", str(out), "--no-progress"]
    )
    assert again.exit_code != 0
    assert "exists" in str(again.exception)
    forced = _run(
        [
            "explore",
            "rooms:30x30:0.25:2",
            "--planner",
            "frontier",
            "--beams",
            "40",
            "-o",
            str(out),
            "--force",
            "--no-progress",
        ]
    )
    assert forced.exit_code == 0, forced.output


def test_explore_shared_world(tmp_path, worlds_dir):
    out = tmp_path / "tb3"
    res = _run(
        [
            "explore",
            str(worlds_dir / "turtlebot3_world.yaml"),
            "--planner",
            "frontier",
            "--beams",
            "40",
            "--coarsen",
            "2",
            "-o",
            str(out),
            "--no-progress",
        ]
    )
    assert res.exit_code == 0, res.output
    assert json.loads((out / "run.json").read_text())["summary"]["coverage"] >= 0.95


def test_compare_writes_table_and_curves(tmp_path):
    out = tmp_path / "cmp"
    res = _run(
        [
            "compare",
            "rooms:30x30:0.25:1",
            "offices:30x30:0.25:1",
            "--planners",
            "gbl,frontier",
            "--seeds",
            "2",
            "--beams",
            "40",
            "-o",
            str(out),
            "--no-progress",
        ]
    )
    assert res.exit_code == 0, res.output
    names = {p.name for p in out.iterdir()}
    assert {"table.csv", "table.md", "runs"} <= names
    assert {"entropy_rooms_30x30_0.25_1.png", "coverage_offices_30x30_0.25_1.png"} <= names
    with (out / "table.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(r["world"], r["planner"]) for r in rows] == [
        ("offices_30x30_0.25_1", "gbl"),
        ("offices_30x30_0.25_1", "frontier"),
        ("rooms_30x30_0.25_1", "gbl"),
        ("rooms_30x30_0.25_1", "frontier"),
    ]
    assert all(int(r["reached_95"]) == 2 for r in rows)
    assert all(float(r["distance_to_90_mean"]) <= float(r["distance_to_95_mean"]) for r in rows)
    assert (out / "runs" / "rooms_30x30_0.25_1" / "gbl" / "seed1" / "log.csv").is_file()
    assert "| rooms_30x30_0.25_1 | frontier | 2 |" in (out / "table.md").read_text()


def test_bad_inputs_are_named(tmp_path):
    res = _run(["explore", "castle:10x10", "-o", str(tmp_path / "x"), "--no-progress"])
    assert res.exit_code != 0 and "generated world" in str(res.exception)
    res = _run(["compare", "rooms:30x30", "--planners", "gbl,astar", "-o", str(tmp_path / "y")])
    assert res.exit_code != 0 and "astar" in res.output
    res = _run(["explore", "rooms:30x30", "--start", "1;2", "-o", str(tmp_path / "z")])
    assert res.exit_code != 0 and "X,Y" in res.output
    res = _run(["explore", str(tmp_path / "missing.yaml"), "-o", str(tmp_path / "w")])
    assert isinstance(res.exception, FileNotFoundError)
    assert "missing.yaml" in str(res.exception)


def test_world_spec_defaults():
    w = world_from_spec("caves")
    assert w.shape == (80, 80) and w.resolution == 0.1
    w = world_from_spec("offices:24x36:0.2:4")
    assert w.shape == (24, 36) and w.resolution == 0.2
