"""The default planner against nearest-frontier exploration, from explore_table runs.

Reads the ``runs.jsonl`` that ``benchmarks/explore_table.py`` appends to and prints a
markdown table: per world, the mean ± std distance to 90 % and 95 % coverage of
``--planner`` (default ``rate``) and of ``frontier``, their ratio at 95 %, and a mark
where the planner is longer than frontier by more than frontier's standard deviation;
then the mean of the per-world ratios and the ratio of the summed means.

Run: ``python benchmarks/explore_gain.py OUT/runs.jsonl [--planner rate]``.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np


def _stats(values):
    v = np.array([np.nan if x is None else x for x in values], dtype=float)
    return float(np.mean(v)), float(np.std(v)), int(np.isnan(v).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path)
    ap.add_argument("--planner", default="rate")
    args = ap.parse_args()
    rows = [json.loads(line) for line in args.runs.read_text().splitlines() if line.strip()]
    by = defaultdict(list)
    for r in rows:
        by[(r["world"], r["planner"])].append(r["summary"])
    worlds = list(dict.fromkeys(r["world"] for r in rows))
    p = args.planner
    print(
        f"| world | starts | {p} to 90 % | {p} to 95 % | frontier to 90 % | frontier to 95 % "
        f"| ratio at 95 % |"
    )
    print("|---|---|---|---|---|---|---|")
    ratios, sums, worse = [], [0.0, 0.0], []
    for w in worlds:
        a, b = by.get((w, p)), by.get((w, "frontier"))
        if not a or not b:
            continue
        cells, means = [], []
        for runs in (a, b):
            for key in ("distance_to_90", "distance_to_95"):
                m, s, miss = _stats([x[key] for x in runs])
                cells.append(f"{m:.1f} ± {s:.1f}" + (f" ({miss} never)" if miss else ""))
                means.append((m, s))
        (m95, _), (f95, fs95) = means[1], means[3]
        ratio = m95 / f95
        ratios.append(ratio)
        sums[0] += m95
        sums[1] += f95
        mark = " (longer by > 1 std)" if m95 > f95 + fs95 else ""
        if mark:
            worse.append(w)
        print(f"| {w} | {len(a)} | " + " | ".join(cells) + f" | {ratio:.2f}{mark} |")
    print()
    print(
        f"mean of the per-world ratios {np.mean(ratios):.3f} "
        f"({100 * (1 - np.mean(ratios)):.1f} % shorter), ratio of the summed means "
        f"{sums[0] / sums[1]:.3f}, {len(ratios)} worlds; longer by > 1 std in: "
        + (", ".join(worse) or "none")
    )


if __name__ == "__main__":
    main()
