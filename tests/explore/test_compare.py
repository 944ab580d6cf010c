"""The comparison table from run summaries, and curve resampling for the overlays."""

from __future__ import annotations

import numpy as np
import pytest

from rangemi.explore.compare import markdown_table, summarise
from rangemi.viz.explore import resample_curve


def _run(world, planner, d90, d95, cov=0.96, t=0.1):
    summary = {
        "distance_to_90": d90,
        "distance_to_95": d95,
        "coverage": cov,
        "planning_time_mean": t,
    }
    return {"world": world, "planner": planner, "summary": summary}


def test_summarise_means_over_runs_that_reached():
    runs = [
        _run("a", "gbl", 10.0, 14.0),
        _run("a", "gbl", 20.0, None, cov=0.93),
        _run("a", "frontier", 12.0, 13.0),
        _run("b", "gbl", 1.0, 2.0),
    ]
    rows = summarise(runs)
    assert [(r["world"], r["planner"]) for r in rows] == [
        ("a", "gbl"),
        ("a", "frontier"),
        ("b", "gbl"),
    ]
    gbl = rows[0]
    assert gbl["runs"] == 2 and gbl["reached_90"] == 2 and gbl["reached_95"] == 1
    assert gbl["distance_to_90_mean"] == 15.0
    assert gbl["distance_to_90_std"] == 5.0
    assert gbl["distance_to_95_mean"] == 14.0
    assert gbl["final_coverage_mean"] == pytest.approx(0.945)
    text = markdown_table(rows)
    assert "| a | gbl | 2 | 15.0 ± 5.0 | 14.0 ± 0.0 (1/2) | 94.5 % |" in text


def test_resample_curve_holds_steps_and_the_last_value():
    d = np.array([0.0, 1.0, 1.0, 3.0])
    v = np.array([10.0, 8.0, 7.0, 2.0])
    got = resample_curve(d, v, np.array([0.0, 0.5, 1.0, 2.9, 3.0, 10.0]))
    assert got.tolist() == [10.0, 10.0, 7.0, 7.0, 2.0, 2.0]
