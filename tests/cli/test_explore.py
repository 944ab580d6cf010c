"""`rangemi explore` / `rangemi compare` end to end on tiny generated worlds."""

from __future__ import annotations

import csv
import json

import pytest
from click.testing import CliRunner

from rangemi.cli import cli, main
from rangemi.explore.generate import world_from_spec
from rangemi.explore.output import read_log_csv
from rangemi.explore.run import LOG_COLUMNS
from tests.cli.helpers import assert_one_line_error
from tests.subprocesses import sigint_default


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


# ---------------------------------------------------------------- issue 16

TINY = ["--beams", "24", "--no-progress"]  # rooms:20x20:0.25 with 24 beams: about a second


def _compare(out, *extra):
    args = ["compare", "rooms:20x20:0.25", "--planners", "frontier", "--seeds", "1", *TINY]
    return main([*args, "-o", str(out), *extra])


def test_compare_refuses_every_file_it_would_replace(tmp_path, capsys):
    """Issue 16 §8: a re-run without --force replaced runs/*/log.csv (only tables were checked)."""
    out = tmp_path / "cmp"
    assert _compare(out) == 0
    log = out / "runs" / "rooms_20x20_0.25" / "frontier" / "seed0" / "log.csv"
    for name in ("table.csv", "table.md", "entropy_rooms_20x20_0.25.png"):
        (out / name).unlink()
    (out / "coverage_rooms_20x20_0.25.png").unlink()  # only the run's own files are left
    log.write_text("keep me")
    capsys.readouterr()
    status, _, err = main_with_output(capsys, _compare, out)
    assert_one_line_error(status, err, 1, f"{log} exists; pass --force")
    assert log.read_text() == "keep me"
    assert not (out / "table.csv").exists()  # refused before running anything
    assert _compare(out, "--force") == 0 and log.read_text() != "keep me"


def main_with_output(capsys, call, *args):
    status = call(*args)
    _, err = capsys.readouterr()
    return status, None, err


def test_compare_refuses_a_planner_named_twice(tmp_path, capsys):
    """Issue 16 §8: frontier,frontier counted the same runs twice ("2 runs ± 0.0")."""
    args = ["compare", "rooms:20x20:0.25", "--planners", "frontier,gbl,frontier"]
    status = main([*args, "-o", str(tmp_path / "cmp")])
    _, err = capsys.readouterr()
    assert_one_line_error(status, err, 2, "frontier named more than once")


@pytest.mark.parametrize(
    "args",
    [
        ["explore", "rooms:20x20:0.25", "--start", "100,100"],
        ["explore", "rooms:20x20:0.25", "--radius", "5"],
        ["explore", "rooms:20x20:0.25", "--noise", "cauchy:1"],
        ["explore", "rooms:40x40:1e-9"],
        ["explore", "rooms:20x20:0.25", "--spacing", "1e-9"],  # scanned forever
        ["explore", "rooms:20x20:0.25", "--fov", "90", "--orientations", "1000000"],
        ["explore", "rooms:20x20:0.25", "--coarsen", "1000000"],  # padded to 10^12 cells
        ["explore", "rooms:20x20:0.25", "--start", "nan,nan"],
        ["compare", "rooms:20x20:0.25", "--radius", "5", "--planners", "frontier"],
        ["compare", "rooms:20x20:0.25", "--noise", "cauchy:1"],
        ["explore", "rooms:20x20:0.25", "--max-range", "inf"],
        ["compare", "rooms:20x20:0.25", "--max-range", "nan", "--planners", "frontier"],
        ["explore", "rooms:20x20:0.25", "--horizon", "nan"],
        ["explore", "rooms:20x20:0.25", "--horizon", "0"],
        ["compare", "rooms:20x20:0.25", "--horizon", "-3", "--planners", "rate"],
        ["explore", "rooms:20x20:0.25", "--horizon", "far"],
    ],
)
def test_a_refused_run_leaves_no_folder(tmp_path, capsys, args):
    """Issue 16 §9: options are checked first, the folder is created last."""
    status = main([*args, "-o", str(tmp_path / "run"), "--no-progress"])
    _, err = capsys.readouterr()
    usage = {"nan,nan", "--max-range", "--horizon"} & set(args)  # 2: a usage error
    assert_one_line_error(status, err, 2 if usage else 1)
    if "--max-range" in args:
        assert "finite length > 0 in metres" in err
    if "--horizon" in args:
        assert "--horizon" in err
    assert not (tmp_path / "run").exists()


def test_a_folder_given_as_the_world(tmp_path, capsys):
    """Issue 16 §11: a folder was reported as a missing world file."""
    status = main(["explore", str(tmp_path), "-o", str(tmp_path / "run")])
    _, err = capsys.readouterr()
    assert_one_line_error(status, err, 1, f"{tmp_path} is a folder, not a world")


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("rooms:40x40:1e-9", "too small for its passages of 0.8 m"),
        ("rooms:40x40:abc", "the resolution 'abc' must be metres per cell"),
        ("rooms:40x40:0.1:z", "the seed 'z' must be a whole number"),
        ("rooms:4Ox40", "the shape '4Ox40' must be NYxNX"),
        ("rooms:40x40:0.1:1:2", "1 field(s) too many"),
        ("rooms:100000x100000", "10000000000 cells, more than rangemi's limit"),
    ],
)
def test_world_specs_say_what_is_wrong(spec, message, capsys, tmp_path):
    """Issue 16 §11 and §6: rooms:40x40:1e-9 got only the generic "not a world spec"."""
    status = main(["explore", spec, "-o", str(tmp_path / "run")])
    _, err = capsys.readouterr()
    assert_one_line_error(status, err, 1, message)
    assert "neither a map file" not in err


def test_world_specs_take_exponent_numbers():
    assert world_from_spec("rooms:40x40:5e-2:3").resolution == 0.05


def test_an_interrupted_explore_writes_the_run_so_far(tmp_path, capsys, monkeypatch):
    """Issue 16 §10: Ctrl-C wrote no log at all, and exited 1 as "aborted"."""
    import rangemi.explore.run as run_module

    calls = []
    real = run_module.coverage

    def interrupted_at_the_third_scan(grid, target):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(grid, target)

    monkeypatch.setattr(run_module, "coverage", interrupted_at_the_third_scan)
    out = tmp_path / "run"
    status = main(["explore", "rooms:20x20:0.25", "--planner", "frontier", *TINY, "-o", str(out)])
    stdout, err = capsys.readouterr()
    assert_one_line_error(status, err, 130, "Error: interrupted")
    assert "stopped: interrupted" in stdout
    doc = json.loads((out / "run.json").read_text())
    assert doc["summary"]["stop_reason"] == "interrupted"
    log = read_log_csv(out / "log.csv")
    assert len(log["step"]) == doc["summary"]["steps"] == 2
    assert doc["summary"]["distance"] == pytest.approx(log["distance"][-1])
    assert {p.name for p in out.iterdir()} == {"log.csv", "run.json", "map.png", "entropy.png"}


def test_ctrl_c_stops_a_long_explore_within_seconds(tmp_path):
    """Issue 16 §10 with a real SIGINT: status 130, "interrupted", the run so far written."""
    import os
    import select
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    out = tmp_path / "run"
    src = Path(__file__).parents[2] / "src"
    env = {**os.environ, "PYTHONPATH": str(src)}
    # a world large enough that no loaded machine finishes it before the signal lands
    args = ["-m", "rangemi", "explore", "rooms:400x400:0.1", "--progress", "-o", str(out)]
    proc = subprocess.Popen(
        [sys.executable, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        preexec_fn=sigint_default,
    )
    try:
        seen = b""
        deadline = time.monotonic() + 120
        while b" m]" not in seen:  # the bar shows the distance once a scan is logged
            assert proc.poll() is None, seen.decode(errors="replace")
            assert time.monotonic() < deadline, "no scan within two minutes"
            ready, _, _ = select.select([proc.stderr], [], [], 1.0)
            if ready:
                seen += os.read(proc.stderr.fileno(), 4096)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        stdout, stderr = proc.communicate(timeout=60)
        elapsed = time.monotonic() - sent
    finally:  # never leave the process (and its pipes) behind
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr.decode(errors="replace")[-2000:]
    assert stderr.decode().rstrip().endswith("Error: interrupted")
    assert "aborted" not in stderr.decode() and "Traceback" not in stderr.decode()
    assert elapsed < 15, f"{elapsed:.1f} s from SIGINT to exit"
    doc = json.loads((out / "run.json").read_text())
    assert doc["summary"]["stop_reason"] == "interrupted"
    assert len(read_log_csv(out / "log.csv")["step"]) == doc["summary"]["steps"] >= 1
    assert b"stopped: interrupted" in stdout


def test_an_interrupted_compare_keeps_the_runs_so_far(tmp_path, capsys, monkeypatch):
    import rangemi.explore.compare as compare_module

    runs_started = []
    real = compare_module.explore

    def second_run_interrupted(world, cfg, **kwargs):
        runs_started.append(cfg.seed)

        def progress(done, total, label):
            if len(runs_started) == 2 and done > 0:
                raise KeyboardInterrupt

        return real(world, cfg, progress=progress)

    monkeypatch.setattr(compare_module, "explore", second_run_interrupted)
    out = tmp_path / "cmp"
    args = ["compare", "rooms:20x20:0.25", "--planners", "frontier", "--seeds", "3", *TINY]
    status = main([*args, "-o", str(out)])
    _, err = capsys.readouterr()
    assert_one_line_error(status, err, 130, "Error: interrupted")
    runs = out / "runs" / "rooms_20x20_0.25" / "frontier"
    assert sorted(p.name for p in runs.iterdir()) == ["seed0", "seed1"]  # seed2 never ran
    reasons = [
        json.loads((runs / seed / "run.json").read_text())["summary"]["stop_reason"]
        for seed in ("seed0", "seed1")
    ]
    assert reasons == ["coverage target reached", "interrupted"]
    assert not (out / "table.csv").exists()
