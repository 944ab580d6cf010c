"""The summary and the report of a ``rangemi reproduce`` run, from its folders.

A run's folder holds one folder per experiment (``5.1/`` ...) with its
``result.json`` (:mod:`.reproduce`). :func:`write_summary` collects their key
figures into ``summary.json``; :func:`write_report` writes ``report.md``: an
overview table, then per experiment the thesis's claims beside our
measurements, the tables, the figures and the notes. Both read every
experiment folder present, so they can be rewritten at any time.
:func:`publish` copies a run's light files (figures, JSON, small CSV) to
another folder, e.g. ``docs/experiments/``, and writes the report beside it.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from ..viz import palette_png

__all__ = [
    "REPORT",
    "RESULT",
    "SUMMARY",
    "publish",
    "read_results",
    "report_text",
    "write_report",
    "write_summary",
]

RESULT = "result.json"
SUMMARY = "summary.json"
REPORT = "report.md"

_FORMS = {
    "tiny": "the **tiny form** (the test suite's: toy sizes, the numbers mean little)",
    "quick": "the **quick form** (`--quick`: smaller maps, fewer beams and samples, fewer "
    "exploration runs than the full run; the same experiments, less precise)",
    "full": "the full form",
}

_SOURCES = (
    "The thesis text we have stops in §4.3, so chapter 5's own figures and numbers are "
    "not available. The claims quoted are those the thesis states in its abstract and "
    "chapters 1-4 (section given), the titles of chapter 5's sections, and the reference "
    "figures of the author's C++ code (SPEC §10)."
)


def _order(key: str):
    return tuple(int(p) if p.isdigit() else p for p in key.split("."))


def read_results(run_dir) -> dict:
    """``{key: result}`` of every ``run_dir/*/result.json``, in section order."""
    run_dir = Path(run_dir)
    found = {}
    for path in run_dir.glob(f"*/{RESULT}"):
        found[path.parent.name] = json.loads(path.read_text())
    return {k: found[k] for k in sorted(found, key=_order)}


def write_summary(run_dir) -> dict:
    """Write ``run_dir/summary.json``: per experiment its title, form, status, key
    figure, ``values`` (reproducible), ``timed`` (timings) and seconds."""
    results = read_results(run_dir)
    summary = {
        "experiments": {
            k: {
                "title": r["title"],
                "scale": r["scale"],
                "status": r["status"],
                "headline": r.get("headline"),
                "values": r.get("values", {}),
                "timed": r.get("timed", {}),
                "seconds": r.get("seconds"),
                "changed": r.get("changed", {}),
                **({"error": r["error"]} if r["status"] == "failed" else {}),
            }
            for k, r in results.items()
        },
    }
    (Path(run_dir) / SUMMARY).write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def _duration(seconds) -> str:
    if seconds is None:
        return "-"
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def report_text(run_dir, link_root: str = ".", preface: str = "") -> str:
    """The report of the run in ``run_dir`` as markdown; links to its files start
    with ``link_root`` (the run folder as seen from where the report lies);
    ``preface`` (markdown) goes under the title."""
    results = read_results(run_dir)
    root = link_root.rstrip("/") or "."
    scales = sorted({r["scale"] for r in results.values()})
    lines = ["# The experiments of the thesis's chapter 5, reproduced", ""]
    if preface:
        lines += [preface.strip(), ""]
    lines.append("Made by `rangemi reproduce`. " + _SOURCES)
    lines.append("")
    if len(scales) == 1:
        lines.append(f"This is {_FORMS[scales[0]]}.")
    else:
        lines.append(
            "The experiments come from runs of different forms: "
            + "; ".join(f"{k}: {r['scale']}" for k, r in results.items())
            + "."
        )
    lines += ["", "| | experiment | key figure | form | time |", "|---|---|---|---|---|"]
    total = 0.0
    for k, r in results.items():
        figure = r.get("headline") if r["status"] == "done" else f"**failed**: {r.get('error')}"
        total += r.get("seconds") or 0.0
        lines.append(
            f"| [{k}](#{k.replace('.', '')}-{_anchor(r['title'])}) | {_cell(r['title'])} | "
            f"{_cell(figure)} | {r['scale']} | {_duration(r.get('seconds'))} |"
        )
    lines += ["", f"Computing time, all experiments: {_duration(total)}."]
    machine = results.get("5.1", {}).get("timed", {}).get("machine")
    if machine:
        lines.append(
            f"Machine: {machine['processor']}, {machine['cpu_count']} cores, "
            f"{machine['platform']}, Python {machine['python']}, numba {machine['numba']}."
        )
    for k, r in results.items():
        lines += ["", f"## {k} {r['title']}", ""]
        lines.append(f"*{r['scale']} form, {_duration(r.get('seconds'))}.*")
        if r.get("changed"):
            lines += [
                "",
                f"**Parameters changed from the {r['scale']} form**: "
                + "; ".join(f"`{n}` = {_value(v)}" for n, v in r["changed"].items())
                + ".",
            ]
        if r["status"] != "done":
            lines += [
                "",
                f"**Failed**: `{_cell(r.get('error'))}` (traceback in "
                f"[{k}/{RESULT}]({root}/{k}/{RESULT})).",
            ]
        claims = r.get("claims", [])
        if claims:
            lines += ["", "| the thesis | where | measured here |", "|---|---|---|"]
            for c in claims:
                lines.append(
                    f"| {_cell(c['claim'])} | {_cell(c['source'])} | {_cell(c['measured'])} |"
                )
        for table in r.get("tables", []):
            lines += ["", table]
        for fig in r.get("figures", []):
            lines += [
                "",
                f"![{_cell(fig['caption'])}]({root}/{k}/{fig['file']})",
                "",
                f"*{fig['caption']}*",
            ]
        notes = r.get("notes", [])
        if notes:
            lines.append("")
            lines += [f"- {n}" for n in notes]
        data = [
            f
            for f in r.get("files", [])
            if not f.endswith(".png") and (Path(run_dir) / k / f).is_file()
        ]
        lines += [
            "",
            f"Every parameter: [{k}/params.json]({root}/{k}/params.json); the numbers: "
            f"[{k}/{RESULT}]({root}/{k}/{RESULT})"
            + (f"; data: {', '.join(f'`{f}`' for f in data)}" if data else "")
            + ".",
        ]
    return "\n".join(lines) + "\n"


def _value(v) -> str:
    if isinstance(v, (list, tuple)):
        return ", ".join(str(x) for x in v)
    return str(v)


def _anchor(title: str) -> str:
    """GitHub's anchor of a heading's title part (lower case, spaces to dashes)."""
    keep = "".join(c for c in title.lower() if c.isalnum() or c in " -")
    return keep.replace(" ", "-")


def write_report(run_dir, path=None, *, preface: str = "") -> Path:
    """Write the report (default ``run_dir/report.md``); returns its path."""
    run_dir = Path(run_dir)
    path = run_dir / REPORT if path is None else Path(path)
    root = os.path.relpath(run_dir, path.parent)
    path.write_text(report_text(run_dir, root, preface))
    return path


def publish(
    run_dir,
    target,
    report,
    *,
    preface: str = "",
    max_csv_bytes: int = 100_000,
    max_png_bytes: int = 200_000,
) -> Path:
    """Copy a run's figures, JSON files and small CSVs to ``target`` (folder by
    folder, nothing else) and write its report to ``report``, linking there,
    with ``preface`` under its title. Figures above ``max_png_bytes`` are
    rewritten with a 256-colour palette (:func:`rangemi.viz.palette_png`).

    For the documentation: ``publish(RUN, "docs/experiments", "docs/experiments.md")``.
    """
    run_dir, target = Path(run_dir), Path(target)
    for key in read_results(run_dir):
        for path in (run_dir / key).rglob("*"):
            if not path.is_file():
                continue
            light = path.suffix in (".png", ".json", ".md") or (
                path.suffix == ".csv" and path.stat().st_size <= max_csv_bytes
            )
            if light:
                dest = target / path.relative_to(run_dir)
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(path, dest)
                if dest.suffix == ".png" and dest.stat().st_size > max_png_bytes:
                    palette_png(dest)
    write_summary(target)
    return write_report(target, report, preface=preface)
