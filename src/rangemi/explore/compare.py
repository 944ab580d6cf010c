"""A grid of exploration runs (worlds x planners x starts) and its summary table.

Run ``s`` of every planner in a world starts from the same place (the start
is drawn from seed ``s``), so planners are compared on equal terms.
"""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..progress import as_progress
from .run import ExplorationConfig, explore

__all__ = ["TABLE_COLUMNS", "run_grid", "summarise", "write_table"]

TABLE_COLUMNS = (
    "world",
    "planner",
    "runs",
    "reached_90",
    "distance_to_90_mean",
    "distance_to_90_std",
    "reached_95",
    "distance_to_95_mean",
    "distance_to_95_std",
    "final_coverage_mean",
    "planning_time_mean",
)


def run_grid(worlds, planners, seeds, base: ExplorationConfig, *, on_result=None, progress=None):
    """Explore every world with every planner from ``seeds`` starts.

    Parameters
    ----------
    worlds : list of World
    planners : list of str
    seeds : int or list of int
        Number of starts (seeds ``0 .. n-1``) or the seeds themselves.
    base : ExplorationConfig
        Every other parameter (its ``planner``, ``seed`` and ``start`` are replaced).
    on_result : callable, optional
        ``on_result(result)`` after each run (e.g. to write its files).
    progress : callable, optional
        ``progress(done, total, label)`` after each run.

    Returns
    -------
    list of dict
        Per run: world, planner, seed, summary and log.
    """
    progress = as_progress(progress)
    seeds = list(range(seeds)) if isinstance(seeds, int) else list(seeds)
    if not seeds:
        raise ValueError("seeds must name at least one start")
    total = len(worlds) * len(planners) * len(seeds)
    out = []
    for world in worlds:
        for seed in seeds:
            for planner in planners:
                cfg = replace(base, planner=planner, seed=seed, start=None)
                result = explore(world, cfg)
                if on_result is not None:
                    on_result(result)
                out.append(
                    {
                        "world": world.name,
                        "planner": planner,
                        "seed": seed,
                        "summary": result.summary,
                        "log": result.log,
                    }
                )
                if progress is not None:
                    progress(len(out), total, f"{world.name}/{planner}/{seed}")
    return out


def _stats(values):
    v = [x for x in values if x is not None]
    if not v:
        return None, None
    return float(np.mean(v)), float(np.std(v))


def summarise(runs) -> list[dict]:
    """One row per (world, planner): distances to 90 % / 95 % coverage over the starts.

    Means and standard deviations are over the runs that reached the level;
    ``reached_90``/``reached_95`` count them.
    """
    rows = []
    keys = sorted({(r["world"], r["planner"]) for r in runs}, key=lambda k: (k[0], k[1]))
    order = {p: i for i, p in enumerate(dict.fromkeys(r["planner"] for r in runs))}
    keys.sort(key=lambda k: (k[0], order[k[1]]))
    for world, planner in keys:
        sel = [r["summary"] for r in runs if r["world"] == world and r["planner"] == planner]
        d90 = [s["distance_to_90"] for s in sel]
        d95 = [s["distance_to_95"] for s in sel]
        m90, s90 = _stats(d90)
        m95, s95 = _stats(d95)
        rows.append(
            {
                "world": world,
                "planner": planner,
                "runs": len(sel),
                "reached_90": sum(v is not None for v in d90),
                "distance_to_90_mean": m90,
                "distance_to_90_std": s90,
                "reached_95": sum(v is not None for v in d95),
                "distance_to_95_mean": m95,
                "distance_to_95_std": s95,
                "final_coverage_mean": float(np.mean([s["coverage"] for s in sel])),
                "planning_time_mean": float(np.mean([s["planning_time_mean"] for s in sel])),
            }
        )
    return rows


def _cell(v, digits=1):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def markdown_table(rows) -> str:
    """The summary as a markdown table (distances in metres)."""
    head = (
        "| world | planner | runs | to 90 % (m) | to 95 % (m) | final coverage | "
        "planning (s) |\n|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        d90 = f"{_cell(r['distance_to_90_mean'])} ± {_cell(r['distance_to_90_std'])}"
        d95 = f"{_cell(r['distance_to_95_mean'])} ± {_cell(r['distance_to_95_std'])}"
        if r["reached_90"] < r["runs"]:
            d90 += f" ({r['reached_90']}/{r['runs']})"
        if r["reached_95"] < r["runs"]:
            d95 += f" ({r['reached_95']}/{r['runs']})"
        lines.append(
            f"| {r['world']} | {r['planner']} | {r['runs']} | {d90} | {d95} | "
            f"{100 * r['final_coverage_mean']:.1f} % | {_cell(r['planning_time_mean'], 3)} |"
        )
    return head + "\n".join(lines) + "\n"


def write_table(rows, csv_path, md_path) -> tuple[Path, Path]:
    """Write the summary as CSV and markdown."""
    csv_path, md_path = Path(csv_path), Path(md_path)
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=TABLE_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in TABLE_COLUMNS})
    md_path.write_text(markdown_table(rows))
    return csv_path, md_path
