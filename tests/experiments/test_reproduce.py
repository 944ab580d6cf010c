"""``rangemi reproduce``: the whole pipeline at its tiny form (issue 17 §4)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from rangemi.cli import main
from rangemi.cli.reproduce import command
from rangemi.experiments.reproduce import EXPERIMENTS, Context, parse_only, reproduce


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """Every experiment at the tiny form, without the example maps (the fresh-clone case)."""
    out = tmp_path_factory.mktemp("reproduce") / "run"
    summary = reproduce(out, scale="tiny", maps=None)
    return out, summary


def test_every_experiment_writes_its_folder_summary_and_report(run):
    out, summary = run
    assert list(summary["experiments"]) == list(EXPERIMENTS)
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    report = (out / "report.md").read_text()
    assert "tiny form" in report
    for key, exp in EXPERIMENTS.items():
        entry = summary["experiments"][key]
        assert entry["status"] == "done", entry.get("error")
        assert entry["values"] and entry["headline"]
        folder = out / key
        result = json.loads((folder / "result.json").read_text())
        assert result["claims"] and result["figures"]
        params = json.loads((folder / "params.json").read_text())
        assert params["scale"] == "tiny" and params["params"]
        for fig in result["figures"]:
            assert (folder / fig["file"]).stat().st_size > 1000
            assert f"({key}/{fig['file']})" in report.replace("./", "")
        assert f"## {key} {exp.title}" in report
    # the maps are absent: the report says what stood in for them
    assert "generated map stands in" in report


def test_a_summary_value_is_what_the_data_give(run):
    out, summary = run
    values = summary["experiments"]["5.3"]["values"]
    data = np.load(out / "5.3" / "volume_element.npz")
    mc, alg1 = data["monte_carlo"], data["algorithm1"]
    ok = np.isfinite(mc)
    x, y = mc[ok] - mc[ok].mean(), alg1[ok] - alg1[ok].mean()
    pearson = float((x * y).sum() / math.sqrt((x * x).sum() * (y * y).sum()))
    assert values["monte_carlo_pearson_algorithm1"] == pytest.approx(pearson, rel=1e-9)
    with (out / "5.4" / "given_1.csv").open() as f:
        rows = list(csv.DictReader(f))
    inside = [
        float(r["lower_ratio"]) <= float(r["monte_carlo_ratio"]) <= float(r["upper_ratio"])
        for r in rows
    ]
    given_1 = summary["experiments"]["5.4"]["values"]["given_1"]
    assert given_1["cells"] == len(rows)
    assert given_1["inside"] == pytest.approx(sum(inside) / len(rows), abs=1e-12)


def test_only_force_and_the_same_numbers_twice(run, tmp_path, capsys):
    _out, summary = run
    args = ["--tiny", "--only", "5.4,5.2", "--no-progress", "-o", str(tmp_path)]
    result = CliRunner().invoke(command, args)
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "5.2",
        "5.4",
        "report.md",
        "summary.json",
    ]
    again = json.loads((tmp_path / "summary.json").read_text())["experiments"]
    for key in ("5.2", "5.4"):  # seeds fixed: the same numbers as the first run
        assert again[key]["values"] == json.loads(json.dumps(summary["experiments"][key]["values"]))
    stamp = (tmp_path / "5.4" / "result.json").stat().st_mtime_ns
    assert main(["reproduce", *args]) != 0
    assert "--force" in capsys.readouterr().err
    assert (tmp_path / "5.4" / "result.json").stat().st_mtime_ns == stamp  # nothing recomputed
    # another experiment joins the folder: the summary and report now hold all three
    result = CliRunner().invoke(
        command, ["--tiny", "--only", "5.6", "--no-progress", "-o", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert list(json.loads((tmp_path / "summary.json").read_text())["experiments"]) == [
        "5.2",
        "5.4",
        "5.6",
    ]
    result = CliRunner().invoke(
        command, [*args[:3], "--force", "--no-progress", "-o", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert (tmp_path / "5.4" / "result.json").stat().st_mtime_ns != stamp


def test_experiments_in_worker_processes_give_the_same_numbers(run, tmp_path):
    _out, summary = run
    got = reproduce(tmp_path, scale="tiny", only="5.2,5.3", jobs=2)
    for key in ("5.2", "5.3"):
        want = json.loads(json.dumps(summary["experiments"][key]["values"]))
        assert json.loads(json.dumps(got["experiments"][key]["values"])) == want


def test_bad_selections_are_refused_before_anything_runs(tmp_path):
    result = CliRunner().invoke(command, ["--only", "5.9", "-o", str(tmp_path)])
    assert result.exit_code == 2 and "5.1, 5.2" in result.output
    result = CliRunner().invoke(command, ["--quick", "--tiny", "-o", str(tmp_path)])
    assert result.exit_code == 2
    assert not any(tmp_path.iterdir())
    assert parse_only("5.4, 5.1") == ["5.1", "5.4"]
    with pytest.raises(ValueError, match="choose from"):
        parse_only("")


def test_the_example_maps_are_read_when_present(shared_maps, tmp_path):
    ctx = Context(tmp_path, "quick", {}, maps=shared_maps)
    grid = ctx.load("building_31_incomplete")
    assert grid.shape == (648, 693) and not ctx.notes
    ctx = Context(tmp_path, "quick", {}, maps=None)
    assert ctx.load("building_31_incomplete") is None and "absent" in ctx.notes[0]
