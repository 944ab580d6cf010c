"""``rangemi reproduce``: every experiment of the thesis's chapter 5, by one call.

:data:`EXPERIMENTS` lists them (SPEC §9), keyed by their section: 5.1 speed,
5.2 accuracy, 5.3 the volume element, 5.4 the conditional bounds, 5.5 the
unknown prior, 5.6 distortion, 5.7 next-best-path heuristics. Each is one
function of a :class:`Context` that computes with the existing experiment
code (:mod:`.speed`, :mod:`.accuracy`, :mod:`.conditional`, :mod:`.prior`,
:mod:`.noise`, :mod:`rangemi.explore`), writes its data (CSV, JSON, NPZ) and
figures (PNG) into its folder ``DIR/5.x/`` and returns an :data:`Outcome`:
its key figures (``values``, reproducible; ``timed``, measured times that
change from run to run), the thesis's claims beside our measurements, tables,
figures with captions and notes. :func:`reproduce` runs a selection at one
:data:`SCALES` size, writes ``DIR/5.x/params.json`` (every parameter) and
``DIR/5.x/result.json`` (the outcome) per experiment, then ``DIR/summary.json``
and ``DIR/report.md`` (:mod:`.report`) from every experiment folder in
``DIR``: running some experiments into a folder that holds others adds to
its summary and report without losing any.

Seeds are fixed: two runs give the same ``values``. Experiments that use the
example maps (``../shared/maps``; ``maps=``) fall back to generated maps, with
a note, when they are absent.
"""

from __future__ import annotations

import json
import math
import os
import time
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validation import check_choice, check_int
from ..progress import as_progress
from .report import RESULT, write_report, write_summary
from .surfaces import best_view, compare_surfaces, view_cells

__all__ = [
    "EXPERIMENTS",
    "SCALES",
    "Context",
    "Experiment",
    "parse_only",
    "reproduce",
]

#: Sizes of a run: ``tiny`` (the test suite, seconds), ``quick`` (minutes on
#: two cores, ``--quick``) and ``full`` (hours: the figures in docs/experiments.md).
SCALES = ("tiny", "quick", "full")

#: Where the thesis's claims quoted in the report come from.
THESIS = "Henderson 2019"

#: What an experiment returns: ``headline`` (its key figure, one line), ``values``
#: (reproducible key figures), ``timed`` (figures that are timings), ``claims``
#: (the thesis's claim, where it says so, our measurement), ``tables`` (markdown),
#: ``figures`` (``{"file", "caption"}`` in its folder) and ``notes``.
Outcome = dict


@dataclass
class Context:
    """What an experiment function gets: its folder, size, parameters, the maps
    folder (None when absent), a ``progress(done, total, label)`` for its steps
    and a dask ``client`` for experiments made of independent runs (None: run
    them here)."""

    out: Path
    scale: str
    params: dict
    maps: Path | None = None
    progress: Callable | None = None
    notes: list = field(default_factory=list)
    client: object | None = None

    def step(self, done, total, label: str) -> None:
        if self.progress is not None:
            self.progress(done, total, label)

    def map_path(self, name: str) -> Path | None:
        """``maps/NAME.yaml`` if it exists, else None (and a note says so)."""
        path = None if self.maps is None else Path(self.maps) / f"{name}.yaml"
        if path is None or not path.is_file():
            where = "no maps folder given" if self.maps is None else f"not in {self.maps}"
            self.notes.append(
                f"The example map {name} is absent ({where}; see `--maps`): "
                "a generated map stands in."
            )
            return None
        return path

    def load_or_generated(self, name: str):
        """``(grid, name)`` of the author's map ``name``, or of the demo's generated
        floor plan (:func:`rangemi.experiments.demo.floor_plan`) when it is absent."""
        from .demo import floor_plan

        grid = self.load(name)
        return (floor_plan(), "generated floor plan") if grid is None else (grid, name)

    def load(self, name: str):
        """The thesis author's map ``name`` read with ``values="metre"``, or None
        (also when the parameters say ``real_maps: False``, as the tiny form does)."""
        from ..io import load_map

        if not self.params.get("real_maps", True):
            self.notes.append(
                f"This form uses no example map: a generated map stands in for {name}."
            )
            return None
        path = self.map_path(name)
        return None if path is None else load_map(path, values="metre")


@dataclass(frozen=True)
class Experiment:
    """One experiment: its section, title, function and parameters per scale.

    ``alone``: it measures times, so it never runs beside another experiment
    and keeps every numba thread. ``distributed``: it is a grid of independent
    runs that go to a dask client's workers when one is given (it then runs in
    the calling process, which alone writes its files).
    """

    key: str
    title: str
    run: Callable[[Context], Outcome]
    params: dict
    alone: bool = False
    distributed: bool = False


# ---------------------------------------------------------------------- helpers
def _write_csv(path: Path, rows: list[dict], columns=None) -> Path:
    columns = list(columns or rows[0].keys()) if rows else list(columns or [])
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(_csv_cell(row.get(c)) for c in columns))
    path.write_text("\n".join(lines) + "\n")
    return path


def _csv_cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)  # the shortest text that reads back as the same float
    if isinstance(v, (list, tuple)):
        return " ".join(_csv_cell(x) for x in v)
    return str(v)


def _write_json(path: Path, data) -> Path:
    path.write_text(json.dumps(data, indent=1, default=_json_default) + "\n")
    return path


def _json_default(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Path):
        return str(v)
    raise TypeError(f"cannot write {type(v).__name__} as JSON")


def _save(fig, ctx: Context, name: str, caption: str, figures: list, dpi: int = 80) -> None:
    from ..viz import palette_png, save_figure

    palette_png(save_figure(fig, ctx.out / name, dpi=dpi))
    figures.append({"file": name, "caption": caption})


def _fmt(v, digits: int = 3) -> str:
    """A number for the report: 3 significant digits, scientific when tiny or huge."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    v = float(v)
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def _md_table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _claim(claim: str, source: str, measured: str) -> dict:
    return {"claim": claim, "source": source, "measured": measured}


def _outcome(headline, *, values, claims, tables, figures, notes, timed=None) -> Outcome:
    """What an experiment function returns (see :data:`Outcome`)."""
    return {
        "headline": headline,
        "values": values,
        "timed": timed or {},
        "claims": claims,
        "tables": tables,
        "figures": figures,
        "notes": notes,
    }


def _xy(grid, cell) -> list[float]:
    """World (x, y) of the centre of array cell ``(iy, ix)``."""
    return [float(v) for v in grid.cell_to_world([cell])[0]]


# ---------------------------------------------------------------------- 5.1 speed
def _threads() -> int:
    import numba

    return numba.get_num_threads()


def _set_threads(n: int | None) -> int:
    import numba

    top = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(top if n is None else min(n, top))
    return numba.get_num_threads()


def _reaching(target, crossing) -> str:
    """``"200x at ≈310² (fitted)"`` or ``"200x not reached"``."""
    if crossing["side"] is None:
        return f"{target}x not reached"
    return f"{target}x at ≈{crossing['side']:.0f}² ({crossing['how']})"


def _speed(ctx: Context) -> Outcome:
    from ..viz.bench import speed_figure
    from ..viz.experiments import range_speed_figure
    from . import speed as sp

    p = ctx.params
    figures, tables = [], []
    common = {"beams": p["beams"], "sigma_cells": p["sigma_cells"], "seed": p["seed"]}
    all_threads = _set_threads(None)
    parts = 3 if all_threads > 1 else 2

    def part(i, what):
        return lambda d, t, label: ctx.step(i + d / max(t, 1), parts, f"{what}: {label}")

    try:
        _set_threads(1)
        one = sp.run_speed(
            sides=p["sides"],
            baseline_sides=p["baseline_sides"],
            clock="cpu",
            progress=part(0, "1 thread"),
            **common,
        )
        many = []
        if all_threads > 1:
            _set_threads(None)
            many = sp.run_speed(
                sides=p["sides"],
                baseline_sides=p["thread_baseline_sides"],
                clock="wall",
                progress=part(1, f"{all_threads} threads"),
                **common,
            )
        _set_threads(1)
        real = ctx.load("building_31_incomplete")
        ranges = sp.run_range_speed(
            sides=p["range_sides"],
            reaches=tuple(p["reaches"]),
            clock="cpu",
            progress=part(parts - 1, "ranges"),
            **common,
        )
        if real is not None:
            ranges += sp.run_range_speed(
                sides=p["real_sides"],
                reaches=(None, *p["reaches"]),
                real=("building_31_incomplete", real),
                random=False,
                clock="cpu",
                progress=part(parts - 1, "ranges, real map"),
                **common,
            )
    finally:
        _set_threads(None)
    settings = {**common, "clock": "cpu"}
    sp.write_speed(one, ctx.out / "one_thread", settings=settings)
    if many:
        sp.write_speed(many, ctx.out / "all_threads", settings={**settings, "clock": "wall"})
    sp.write_range_speed(ranges, ctx.out / "ranges", settings=settings)
    note = "open markers: extrapolated ∝ side³ beyond the largest measured map"
    fig = speed_figure(one, sp.ratios(one), thesis_ratios=sp.THESIS_CPP_RATIOS, note=note)
    fig.axes[0].set_title(f"Full-map MI, {p['beams']} beams, 1 thread (CPU time)")
    _save(fig, ctx, "speed_1thread.png", "Time and speed-up, one numba thread.", figures, 90)
    if many:
        fig = speed_figure(many, sp.ratios(many), note=note)
        fig.axes[0].set_title(f"Full-map MI, {p['beams']} beams, {all_threads} threads (wall)")
        _save(fig, ctx, "speed_threads.png", f"The same with {all_threads} threads.", figures, 90)
    by_range = sp.range_ratios(ranges)
    for method, by_side in sp.ratios(one).items():  # unlimited, random maps: the first run
        measured = {r.side for r in one if r.method == method and r.measured}
        by_range.setdefault(("random", None, method), {}).update(
            {s: v for s, v in by_side.items() if s in measured}
        )
    _save(
        range_speed_figure(by_range),
        ctx,
        "speed_ranges.png",
        "Speed-up with sensor ranges of "
        + " and ".join(f"{r} cells" for r in p["reaches"])
        + " (every point measured, one thread).",
        figures,
        90,
    )

    timed: dict = {}
    rows_md = []
    for label, rows, n in (("1 thread", one, 1), (f"{all_threads} threads", many, all_threads)):
        if not rows:
            continue
        by = sp.ratios(rows)
        cross = sp.crossings(rows)
        alg = sorted((r for r in rows if r.method == "algorithm1"), key=lambda r: r.side)
        entry = {
            "threads": n,
            "algorithm1_ns_per_cell_beam": {str(r.side): r.ns_per_cell_beam for r in alg},
            "largest_measured_side": {},
            "ratio_at_largest_measured_side": {},
            "side_reaching": {},
        }
        for method in ("fsmi", "csqmi"):
            top = max(r.side for r in rows if r.method == method and r.measured)
            entry["largest_measured_side"][method] = top
            entry["ratio_at_largest_measured_side"][method] = by[method][top]
            entry["side_reaching"][method] = {
                str(t): {"side": c["side"], "how": c["how"]} for t, c in cross[method].items()
            }
            reach = ", ".join(_reaching(t, c) for t, c in cross[method].items())
            rows_md.append([label, method.upper(), f"{top}²", f"{by[method][top]:.0f}x", reach])
        timed["threads_1" if n == 1 else "threads_all"] = entry
    tables.append(
        "Speed-up at the largest map where the baseline was measured, and where the "
        "ratio reaches 200x and 1500x (interpolated between measured maps, or a power "
        "law fitted to the last three measured maps beyond them):\n\n"
        + _md_table(["threads", "baseline", "largest measured", "ratio", "reaches"], rows_md)
    )
    range_rows = []
    timed["ranges"] = {}
    for (name, reach, method), by_side in sorted(
        by_range.items(), key=lambda kv: (kv[0][0], kv[0][1] or 0, kv[0][2])
    ):
        what = "unlimited" if reach is None else f"{reach} cells"
        timed["ranges"][f"{name}/{what}/{method}"] = {str(s): v for s, v in by_side.items()}
        cells = ", ".join(f"{s}²: {v:.0f}x" for s, v in sorted(by_side.items()))
        range_rows.append([name, what, method.upper(), cells])
    tables.append(
        "Baseline time over Algorithm 1's with a sensor range, one thread, every timing "
        "measured:\n\n" + _md_table(["map", "range", "baseline", "ratio by map side"], range_rows)
    )
    alg_ns = [r.ns_per_cell_beam for r in one if r.method == "algorithm1"]
    one_t = timed["threads_1"]
    best = max(
        ("fsmi", "csqmi"), key=lambda m: one_t["ratio_at_largest_measured_side"][m]
    )  # the baseline with the larger ratio
    claims = [
        _claim(
            "Algorithm 1 runs 200 to 1500 times faster than CSQMI and FSMI when the MI is "
            "wanted at every cell",
            "abstract, §1",
            "; ".join(
                f"{m.upper()}: {one_t['ratio_at_largest_measured_side'][m]:.0f}x at "
                f"{one_t['largest_measured_side'][m]}² (measured), "
                + ", ".join(_reaching(t, c) for t, c in one_t["side_reaching"][m].items())
                for m in ("fsmi", "csqmi")
            ),
        ),
        _claim(
            "O(|Θ||M|) against the baselines' O(l|Θ||M|): Algorithm 1's cost per cell·beam "
            "does not grow with the map",
            "§1",
            f"Algorithm 1: {min(alg_ns):.1f}-{max(alg_ns):.1f} ns per cell·beam from "
            f"{min(p['sides'])}² to {max(p['sides'])}² (1 thread); the ratio grows with the "
            "side (figure)",
        ),
        _claim(
            "the author's C++ Algorithm 1: about 20-24 ns per cell·beam on one thread",
            "SPEC §10",
            f"{min(alg_ns):.1f}-{max(alg_ns):.1f} ns per cell·beam on random maps "
            "(Algorithm 1's worst case: every cell partly occupied)",
        ),
    ]
    headline = (
        f"{best.upper()} / Algorithm 1 = "
        f"{one_t['ratio_at_largest_measured_side'][best]:.0f}x at "
        f"{one_t['largest_measured_side'][best]}² (1 thread)"
    )
    notes = [
        "One-thread timings are CPU time of the process (the machine is shared), "
        f"the {all_threads}-thread ones wall time; FSMI is the noiseless O(n) form the "
        "thesis author timed, CSQMI truncated to ⌊4√2σ/h⌋ + 1 cells (σ = h/2); both are "
        "optimised like Algorithm 1 (README, Performance). Baselines beyond the largest "
        "measured map are extrapolated ∝ side³ in the figures (open markers); the "
        "tables use measured maps only.",
    ]
    if all_threads == 1:
        notes.append("numba has one thread here: the all-threads run is skipped.")
    return _outcome(
        headline,
        values={"sides": list(p["sides"]), "baseline_sides": list(p["baseline_sides"])},
        timed=timed | {"machine": sp.machine()},
        claims=claims,
        tables=tables,
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.2 accuracy
def _accuracy(ctx: Context) -> Outcome:
    from ..viz.experiments import optical_depth_figure
    from .accuracy import optical_depth_sweep, quadrature_table

    p = ctx.params
    figures = []
    ctx.step(0, 2, "random beams")
    table = quadrature_table(beams=p["beams"], cells=p["cells"], seed=p["seed"])
    ctx.step(1, 2, "optical depths")
    sweep = optical_depth_sweep(
        depths=tuple(p["depths"]),
        beams=p["sweep_beams"],
        cells=p["sweep_cells"],
        seed=p["seed"],
        noise_rates=tuple(p["noise_rates"]),
    )
    _write_csv(ctx.out / "quadrature_random_beams.csv", table)
    _write_csv(ctx.out / "quadrature_optical_depth.csv", sweep)
    _save(
        optical_depth_figure(sweep),
        ctx,
        "optical_depth.png",
        "Algorithm 1 against quadrature on beams whose every cell has one optical depth λw.",
        figures,
        90,
    )
    thick = [r for r in sweep if r["lambda_w"] >= 1e-3]
    worst = max(sweep, key=lambda r: r["max_rel_error"])
    values = {
        "random_beams_max_rel_error": max(r["max_rel_error"] for r in table),
        "max_rel_error_lambda_w_from_1e-3": max(r["max_rel_error"] for r in thick)
        if thick
        else None,
        "max_rel_error": worst["max_rel_error"],
        "max_rel_error_at_lambda_w": worst["lambda_w"],
        "max_error_of_entropy_terms": max(r["max_error_of_entropy"] for r in sweep + table),
    }
    rows = [
        [
            r["dimension"],
            _fmt(r["noise_rate"]),
            _fmt(r["max_rel_error"]),
            _fmt(r["median_rel_error"]),
            _fmt(r["max_error_of_entropy"]),
        ]
        for r in table
    ]
    decades = sorted({r["lambda_w"] for r in sweep})
    sweep_rows = []
    for depth in decades:
        cells = [
            r for r in sweep if r["lambda_w"] == depth and r["noise_rate"] == p["noise_rates"][0]
        ]
        sweep_rows.append(
            [_fmt(depth)]
            + [
                _fmt(next(r["max_rel_error"] for r in cells if r["dimension"] == n))
                for n in (1, 2, 3)
            ]
            + [_fmt(max(r["max_error_of_entropy"] for r in cells))]
        )
    tables = [
        f"Random beams ({p['beams']} beams of {p['cells']} cells: free, unknown (ℓ = 3 m), "
        "partly occupied and occupied cells), errors relative to the MI and to the entropy "
        "terms:\n\n"
        + _md_table(["n", "Λ (per m)", "max rel. error", "median", "of entropy terms"], rows),
        f"Every cell of optical depth λw (Λ = {_fmt(p['noise_rates'][0])} per metre), "
        "largest relative error per dimension:\n\n"
        + _md_table(["λw", "n = 1", "n = 2", "n = 3", "of entropy terms"], sweep_rows),
    ]
    claims = [
        _claim(
            "Algorithm 1 agrees with direct numerical integration of h(Z) − h(Z|M) "
            "(Theorems 3.1-3.3 are exact for a map of cells)",
            "§5.2 (title); SPEC §2: within 1e-9",
            f"random beams: largest relative error {_fmt(values['random_beams_max_rel_error'])}; "
            f"λw from 1e-3 to 1e3: {_fmt(values['max_rel_error_lambda_w_from_1e-3'])}; "
            f"largest {_fmt(worst['max_rel_error'])} at λw = {_fmt(worst['lambda_w'])}, "
            f"where the MI is tiny (nearly free cells): "
            f"{_fmt(values['max_error_of_entropy_terms'])} of the entropy terms",
        )
    ]
    notes = [
        "The quadrature (scipy, one integrand per cell, the wall in closed form) agrees "
        "with 40-digit mpmath quadrature (tests/reference/quadrature.py) to 2e-16 from "
        "λw = 1e-12 to 1e3. Where the cells are nearly free, the MI of a beam (~λw) is a "
        "difference of two entropy terms of order ln Λ; Algorithm 1's absolute error stays "
        "at their rounding (the right-hand column), so its relative error grows as 1/λw.",
    ]
    return _outcome(
        f"largest relative error {_fmt(values['random_beams_max_rel_error'])} on random beams",
        values=values,
        claims=claims,
        tables=tables,
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.3 volume
def _volume(ctx: Context) -> Outcome:
    from ..baselines import no_volume_element
    from ..mi.information import mutual_information
    from ..viz import surfaces_row
    from ..viz.bench import volume_element_figure
    from .accuracy import demo_room, volume_element, write_volume_element

    p = ctx.params
    figures = []
    ctx.step(0, 2, f"Monte Carlo, {p['samples']} samples")
    room = demo_room(p["side"], seed=p["seed"])
    volume = volume_element(room, beams=p["beams"], samples=p["samples"], seed=p["seed"])
    write_volume_element(volume, ctx.out)
    _write_json(ctx.out / "volume_element.json", volume["correlation"])
    _save(
        volume_element_figure(volume),
        ctx,
        "volume_element.png",
        "Figs. 5-2/5-3: Monte Carlo gain, Algorithm 1 (n = 2) and the per-beam sum without "
        "volume element on a generated room; scatter against Monte Carlo.",
        figures,
        80,
    )
    ctx.step(1, 2, "real map with and without the volume element")
    grid, name = ctx.load_or_generated("building_31_incomplete")
    alg1 = mutual_information(grid, p["real_beams"])
    nve = no_volume_element(grid, p["real_beams"])
    cells = view_cells(grid)
    diff = compare_surfaces(alg1, nve, cells, grid.resolution)
    np.savez_compressed(
        ctx.out / "real_map_surfaces.npz",
        algorithm1=alg1.astype(np.float32),
        no_volume_element=nve.astype(np.float32),
    )
    _write_json(ctx.out / "real_map.json", {"map": name, **diff})
    fig = surfaces_row(
        grid,
        [alg1, nve],
        ["Algorithm 1 (nats·m)", "no volume element (nats)"],
        marks=[_xy(grid, diff["best_reference_yx"]), _xy(grid, diff["best_other_yx"])],
        label="mutual information",
    )
    _save(
        fig,
        ctx,
        "real_map.png",
        f"Fig. 5-4: {name} with (left) and without (right) the volume element; stars: the "
        "best view of each.",
        figures,
        70,
    )
    c = volume["correlation"]
    values = {
        "monte_carlo_pearson_algorithm1": c["algorithm1"]["pearson"],
        "monte_carlo_pearson_no_volume_element": c["no_volume_element"]["pearson"],
        "monte_carlo_spearman_algorithm1": c["algorithm1"]["spearman"],
        "monte_carlo_spearman_no_volume_element": c["no_volume_element"]["spearman"],
        "real_map": name,
        "real_map_spearman": diff["spearman"],
        "real_map_top_1pct_overlap": diff["top_overlap"],
        "real_map_best_view_shift_m": diff["best_view_shift_m"],
    }
    tables = [
        "Against Monte Carlo on the generated room (cells not certainly occupied):\n\n"
        + _md_table(
            ["surface", "Pearson", "Spearman"],
            [
                [
                    "Algorithm 1 (volume element)",
                    _fmt(c["algorithm1"]["pearson"], 4),
                    _fmt(c["algorithm1"]["spearman"], 4),
                ],
                [
                    "no volume element (Julian et al.)",
                    _fmt(c["no_volume_element"]["pearson"], 4),
                    _fmt(c["no_volume_element"]["spearman"], 4),
                ],
            ],
        ),
        f"{name}, the two surfaces as rankings of the views (known free cells):\n\n"
        + _md_table(
            ["Spearman", "best 1 % shared", "best views apart"],
            [
                [
                    _fmt(diff["spearman"], 4),
                    f"{100 * diff['top_overlap']:.0f} %",
                    f"{diff['best_view_shift_m']:.2f} m",
                ]
            ],
        ),
    ]
    claims = [
        _claim(
            "The volume element is supported empirically by experiments that compute the MI "
            "in a Monte Carlo fashion",
            "§1, §3.3",
            f"Pearson correlation with Monte Carlo {c['algorithm1']['pearson']:.3f} with the "
            f"volume element, {c['no_volume_element']['pearson']:.3f} without",
        ),
        _claim(
            "The addition of dV makes an enormous difference in the information surfaces "
            "(Fig. 5-4, a real map)",
            "§3.3",
            f"{name}: rank correlation {diff['spearman']:.3f}, {100 * diff['top_overlap']:.0f} % "
            f"of the best 1 % of views shared, best views {diff['best_view_shift_m']:.1f} m apart",
        ),
    ]
    notes = [
        'building_31_incomplete is read as its author wrote it (values="metre": grey 127, '
        "the unknown space, is a vacancy of 0.498 per metre), as in Fig. 5-4.",
    ]
    return _outcome(
        f"Pearson with Monte Carlo {c['algorithm1']['pearson']:.3f} (volume element) "
        f"vs {c['no_volume_element']['pearson']:.3f} (none)",
        values=values,
        claims=claims,
        tables=tables,
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.4 bounds
#: Given scans of 5.4 (world metres, at cell centres of :func:`conditional.bounds_room`).
GIVEN_SCANS = ((1.05, 0.85), (2.05, 1.65), (0.65, 1.95))


def _bounds(ctx: Context) -> Outcome:
    from ..baselines import monte_carlo
    from ..viz import surfaces_row
    from ..viz.experiments import bounds_scatter_figure
    from .conditional import bounds_against_monte_carlo, bounds_room

    p = ctx.params
    grid = bounds_room()
    cases = []
    figures = []
    ctx.step(0, 3, "unconditional Monte Carlo")
    mc = monte_carlo(grid, p["beams"], p["samples"], p["seed"] + 1)
    for i, k in enumerate((1, 3)):
        given = GIVEN_SCANS[:k]

        def tick(d, t, label, i=i, k=k):
            ctx.step(1 + i + d / t, 3, f"{k} given: {label}")

        c = bounds_against_monte_carlo(
            grid,
            given,
            beams=p["beams"],
            samples=p["samples"],
            seed=p["seed"],
            unconditional=mc,
            progress=tick,
        )
        cases.append((k, given, c))
        rows = [
            {
                "iy": int(iy),
                "ix": int(ix),
                "monte_carlo_ratio": float(m),
                "monte_carlo_error": float(e),
                "lower_ratio": float(lo),
                "upper_ratio": float(hi),
            }
            for (iy, ix), m, e, lo, hi in zip(
                c["cells"], c["monte_carlo"], c["error"], c["lower"], c["upper"], strict=True
            )
        ]
        _write_csv(ctx.out / f"given_{k}.csv", rows)
        np.savez_compressed(
            ctx.out / f"given_{k}_surfaces.npz",
            **{n: c[n] for n in ("mc", "mc_given", "lower_mi", "upper_mi", "mi")},
        )
    title = {1: "1 given scan", 3: "3 given scans"}
    _save(
        bounds_scatter_figure([(title[k], c) for k, _, c in cases]),
        ctx,
        "bounds_scatter.png",
        "Per cell, the bounds (over the unconditional MI) against the Monte Carlo "
        "conditional gain (over the unconditional gain); grey: the margin.",
        figures,
        90,
    )
    k, given, c = cases[-1]
    fig = surfaces_row(
        grid,
        [c["mc_given"], c["lower_mi"], c["upper_mi"]],
        ["Monte Carlo given 3 scans (nats)", "lower bound (nats·m)", "upper bound (nats·m)"],
        label="conditional MI",
    )
    for ax in fig.axes[:3]:
        pts = np.asarray(given)
        ax.plot(pts[:, 0], pts[:, 1], "r*", ms=10, markeredgecolor="white")
    _save(fig, ctx, "bounds_surfaces.png", "Given 3 scans (red stars).", figures, 90)
    values = {}
    table_rows = []
    for k, _, c in cases:
        values[f"given_{k}"] = {
            "inside": c["inside"],
            "inside_margin": c["inside_margin"],
            "below_lower": c["below"],
            "above_upper": c["above"],
            "cells": len(c["monte_carlo"]),
        }
        table_rows.append(
            [
                k,
                len(c["monte_carlo"]),
                f"{100 * c['inside']:.1f} %",
                f"{100 * c['inside_margin']:.1f} %",
                f"{100 * c['below']:.1f} %",
                f"{100 * c['above']:.1f} %",
                _fmt(float(np.median(c["error"]))),
            ]
        )
    values["margin"] = cases[0][2]["margin"]
    tables = [
        _md_table(
            [
                "given scans",
                "cells",
                "between the bounds",
                f"within ±{values['margin']:g}",
                "below the lower",
                "above the upper",
                "median MC error",
            ],
            table_rows,
        )
    ]
    claims = [
        _claim(
            "On small maps the Monte Carlo conditional information gain lies between the "
            "two bounds",
            "§5.4 (title), SPEC §6",
            "; ".join(
                f"{k} given: {100 * c['inside']:.1f} % of cells strictly between, "
                f"{100 * c['inside_margin']:.1f} % within ±{c['margin']:g}"
                for k, _, c in cases
            ),
        )
    ]
    notes = [
        "The map: a free room (2.4 x 3 m, 0.1 m cells) open to unknown space (ℓ = 1 m) "
        "above and below, with an inner wall. The bounds are in nats·m, Monte Carlo counts "
        "nats of revealed cells, so each is divided by its own unconditional value. The "
        "conditional Monte Carlo (experiments.conditional) samples a map, reveals what the "
        "given scans see, and runs the baseline Monte Carlo on that posterior; it shares no "
        "code with the bounds.",
    ]
    return _outcome(
        f"{100 * cases[0][2]['inside']:.1f} % / {100 * cases[1][2]['inside']:.1f} % "
        f"of cells between the bounds (1 / 3 given; "
        f"{100 * cases[0][2]['inside_margin']:.0f} % / "
        f"{100 * cases[1][2]['inside_margin']:.0f} % within ±{values['margin']:g})",
        values=values,
        claims=claims,
        tables=tables,
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.5 prior
def _change(row) -> str:
    """The fine drawing's mean MI against the coarse one's, as a signed percentage."""
    return f"{100 * (row['mean_ratio_fine_over_coarse'] - 1):+.1f} %"


def _prior(ctx: Context) -> Outcome:
    from ..viz import surfaces_row
    from .demo import floor_plan
    from .prior import grey_unknown, prior_label, prior_surfaces, resolution_dependence

    p = ctx.params
    figures, tables = [], []
    values: dict = {"maps": {}}
    names = ("building_31_incomplete", "classroom_incomplete")
    maps = []
    for name in names:
        grid = ctx.load(name)
        if grid is not None:
            maps.append((name, grid, grey_unknown(grid)))
    if not maps:
        plan = floor_plan()
        maps.append(("generated floor plan", plan, ~plan.known))
    total = len(maps) + 1
    priors = [v if v == "half" else float(v) for v in p["priors"]]
    reference = float(p["reference"])
    for i, (name, grid, unknown) in enumerate(maps):

        def tick(d, t, label, i=i, name=name):
            ctx.step(i + d / t, total, f"{name}: {label}")

        surfaces = prior_surfaces(grid, unknown, priors, beams=p["beams"], progress=tick)
        ref_grid, ref = surfaces[reference]
        cells = view_cells(ref_grid)
        rows, entry = [], {}
        for prior, (_g, s) in surfaces.items():
            d = compare_surfaces(ref, s, cells, grid.resolution)
            entry[prior_label(prior)] = d | {"mean_mi": float(s[cells].mean())}
            rows.append(
                [
                    prior_label(prior),
                    _fmt(float(s[cells].mean())),
                    _fmt(d["spearman"], 4),
                    f"{100 * d['top_overlap']:.0f} %",
                    f"{d['best_view_shift_m']:.2f} m",
                ]
            )
        values["maps"][name] = entry
        np.savez_compressed(
            ctx.out / f"{name.replace(' ', '_')}.npz",
            **{
                prior_label(k).replace(" ", ""): v[1].astype(np.float32)
                for k, v in surfaces.items()
            },
        )
        tables.append(
            f"{name} ({grid.shape[1]} x {grid.shape[0]} cells of {grid.resolution:g} m, "
            f"{100 * unknown.mean():.0f} % unknown), each prior against ℓ = {reference:g} m "
            "over the known free cells:\n\n"
            + _md_table(
                ["prior", "mean MI", "Spearman", "best 1 % shared", "best view moves"], rows
            )
        )
        fig = surfaces_row(
            grid,
            [v[1] for v in surfaces.values()],
            [prior_label(k) for k in surfaces],
            grids=[v[0] for v in surfaces.values()],
            marks=[_xy(grid, best_view(v[1], cells)) for v in surfaces.values()],
        )
        _save(
            fig,
            ctx,
            f"prior_{name.replace(' ', '_')}.png",
            f"{name} under each prior of its unknown space (hatched); stars: the best view.",
            figures,
            p["dpi"],
        )
    ctx.step(len(maps), total, "the same room at two resolutions")
    res = resolution_dependence(priors=(reference, "half"), beams=p["beams"])
    _write_json(ctx.out / "resolution.json", res)
    values["resolution"] = {
        r["label"]: {
            "mean_ratio_fine_over_coarse": r["mean_ratio_fine_over_coarse"],
            "median_cell_ratio_fine_over_coarse": r["median_cell_ratio_fine_over_coarse"],
            "unknown_mean_free_path_m": r["unknown_mean_free_path_m"],
        }
        for r in res
    }
    tables.append(
        "The demo's floor plan drawn at 0.1 m and at 0.05 m (every cell split in 2 x 2 of "
        "the same rate per metre: the same world):\n\n"
        + _md_table(
            [
                "prior",
                "mean free path (0.1 m / 0.05 m)",
                "mean MI (0.1 m / 0.05 m)",
                "ratio",
                "median per place",
            ],
            [
                [
                    r["label"],
                    " / ".join(f"{v:.3g} m" for v in r["unknown_mean_free_path_m"]),
                    " / ".join(_fmt(v) for v in r["mean_mi"]),
                    f"{r['mean_ratio_fine_over_coarse']:.3f}",
                    f"{r['median_cell_ratio_fine_over_coarse']:.3f}",
                ]
                for r in res
            ],
        )
    )
    first = maps[0][0]
    half = values["maps"][first]["p = 1/2"]
    res_half = values["resolution"]["p = 1/2"]
    res_ref = values["resolution"][prior_label(reference)]
    claims = [
        _claim(
            "Initialising occupancy to 1/2 is arbitrary and in application often an "
            "overestimate; it can make the MI a poor indicator of the actual expected "
            "information gain",
            "abstract, §1",
            f"{first}: p = 1/2 against ℓ = {reference:g} m ranks the views with Spearman "
            f"{half['spearman']:.3f}, shares {100 * half['top_overlap']:.0f} % of the best 1 %, "
            f"and moves the best view {half['best_view_shift_m']:.1f} m",
        ),
        _claim(
            "p = 1/2 per cell is synonymous with a beam travelling ≈ 2 cells into unknown "
            "space, almost always a gross underestimate; occupancy and vacancy per metre, "
            "unlike an occupancy probability, are invariant to the map resolution",
            "Remark 2.2, §2.1",
            f"p = 1/2 is a mean free path of h / ln 2: "
            f"{res_half['unknown_mean_free_path_m'][0]:.3f} m at 0.1 m cells, "
            f"{res_half['unknown_mean_free_path_m'][1]:.3f} m at 0.05 m; the same room at the "
            f"two resolutions: mean MI {_change(res_half)} with p = 1/2, {_change(res_ref)} with "
            f"ℓ = {reference:g} m (the sweeps' discretisation)",
        ),
    ]
    notes = [
        "Unknown space in the thesis author's maps is the grey level 127; it is marked "
        "unknown and given each prior (OccupancyGrid.with_unknown); the views compared are "
        "the known free cells.",
    ]
    return _outcome(
        f"{first}: Spearman {half['spearman']:.3f} between p = 1/2 and "
        f"ℓ = {reference:g} m, best view moves {half['best_view_shift_m']:.1f} m",
        values=values,
        claims=claims,
        tables=tables,
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.6 noise
def _noise(ctx: Context) -> Outcome:
    from ..viz import surfaces_row
    from .noise import distortion_surfaces, summarise, write_noise

    p = ctx.params
    figures = []
    grid, name = ctx.load_or_generated("building_31_incomplete")
    sigmas = [float(s) for s in p["sigmas"]]
    surfaces = distortion_surfaces(grid, sigmas, p["beams"], progress=ctx.step)
    rows = summarise(grid, surfaces)
    write_noise(rows, ctx.out, settings={"map": name, "beams": p["beams"]})
    cells = view_cells(grid)
    ref = surfaces[sigmas[0]][0]
    base_seconds = surfaces[sigmas[0]][1]
    values, timed, table = {}, {}, []
    cell_beams = grid.size * p["beams"]
    for row in rows:
        s = row["sigma_m"]
        d = compare_surfaces(ref, surfaces[s][0], cells, grid.resolution)
        label = f"sigma_{s:g}_m"
        values[label] = {
            "pearson_with_sigma0": row["correlation_with_sigma0"],
            "spearman_with_sigma0": d["spearman"],
            "best_view_shift_m": d["best_view_shift_m"],
            "frontier_share": row["frontier_share"],
        }
        seconds = surfaces[s][1]
        timed[label] = {
            "seconds": seconds,
            "ns_per_cell_beam": 1e9 * seconds / cell_beams,
            "over_algorithm1": seconds / base_seconds,
        }
        table.append(
            [
                "0 (Algorithm 1)" if s == 0 else f"{s:g} m ({s / grid.resolution:g} cells)",
                _fmt(row["correlation_with_sigma0"], 4),
                _fmt(d["spearman"], 4),
                f"{d['best_view_shift_m']:.2f} m",
                _fmt(row["frontier_share"]),
                f"{1e9 * seconds / cell_beams:.0f} ns",
                f"{seconds / base_seconds:.1f}x",
            ]
        )
    fig = surfaces_row(
        grid,
        [surfaces[s][0] for s in sigmas],
        [("σ = 0 (Algorithm 1)" if s == 0 else f"σ = {s:g} m") for s in sigmas],
        marks=[_xy(grid, best_view(surfaces[s][0], cells)) for s in sigmas],
    )
    _save(
        fig,
        ctx,
        "noise_sigma.png",
        f"{name}: the MI surface for Gaussian range noise of each σ (Algorithm 2); stars: "
        "the best view.",
        figures,
        p["dpi"],
    )
    one_cell = [s for s in sigmas if math.isclose(s, grid.resolution)]
    cost = (
        f"σ = 1 cell: {timed[f'sigma_{one_cell[0]:g}_m']['ns_per_cell_beam']:.0f} ns per "
        f"cell·beam, {timed[f'sigma_{one_cell[0]:g}_m']['over_algorithm1']:.0f}x Algorithm 1"
        if one_cell
        else "no σ of one cell in this run"
    )
    widest = rows[-1]
    widest_key = f"sigma_{widest['sigma_m']:g}_m"
    claims = [
        _claim(
            "The author's C++ Algorithm 2 with σ = 1 cell: ≈3.9 µs per cell·beam, ~200x its "
            "Algorithm 1",
            "SPEC §5, §10",
            cost + f" ({p['beams']} beams, {grid.shape[1]} x {grid.shape[0]} cells, "
            f"{_threads()} numba thread(s), wall clock)",
        ),
        _claim(
            "The distortionless algorithm is more practical and the one used in the rest of "
            "the thesis",
            "§3.2",
            f"the surfaces keep their shape: Pearson {_fmt(widest['correlation_with_sigma0'])} "
            f"with σ = 0 at σ = {widest['sigma_m']:g} m; the best view moves "
            f"{values[widest_key]['best_view_shift_m']:.1f} m",
        ),
    ]
    notes = [
        "Algorithm 1's barely distorted noise has Λ = 9e100 per metre, so its MI values "
        "(≈ ln Λ per beam that may stop) are not on the scale of Algorithm 2's; the "
        "surfaces are compared by correlation and by their best views.",
    ]
    return _outcome(
        "Pearson with σ = 0: "
        + ", ".join(
            f"{_fmt(r['correlation_with_sigma0'])} (σ = {r['sigma_m']:g} m)" for r in rows[1:]
        ),
        values=values,
        timed=timed,
        claims=claims,
        tables=[
            f"{name}, {p['beams']} beams:\n\n"
            + _md_table(
                [
                    "σ",
                    "Pearson with σ = 0",
                    "Spearman",
                    "best view moves",
                    "share next to uncertain cells",
                    "time per cell·beam",
                    "time / Algorithm 1",
                ],
                table,
            )
        ],
        figures=figures,
        notes=notes,
    )


# ---------------------------------------------------------------------- 5.7 heuristics
def _worlds(ctx: Context) -> tuple[list, str]:
    from ..explore import generate_world, load_world

    p = ctx.params
    if p.get("shared_worlds"):
        folder = None if ctx.maps is None else Path(ctx.maps) / "worlds"
        paths = sorted(folder.glob("*.yaml")) if folder is not None and folder.is_dir() else []
        if p.get("worlds"):
            paths = [path for path in paths if path.stem in p["worlds"]]
        if paths:
            worlds = []
            for path in paths:
                fine = load_world(path)
                worlds.append(fine.coarsened(max(1, round(p["cell"] / fine.resolution))))
            return worlds, f"the worlds of {folder} coarsened to about {p['cell']:g} m cells"
        ctx.notes.append("The example worlds (maps/worlds) are absent: generated worlds stand in.")
    worlds = [generate_world(k, tuple(s), r, seed) for k, s, r, seed in p["generated"]]
    return worlds, "generated worlds (" + ", ".join(w.name for w in worlds) + ")"


def _wins_headline(wins: dict, worlds: int) -> str:
    """Which planner needed the fewest metres to 95 % coverage in how many worlds.

    >>> _wins_headline({"gbl": 2, "rate": 5}, 7)
    'fewest metres to 95 %: rate in 5 of 7 worlds, gbl in 2'
    """
    if not wins:
        return f"no planner reached 95 % in any of {worlds} worlds"
    ranked = sorted(wins.items(), key=lambda kv: (-kv[1], kv[0]))
    parts = [f"{name} in {count}" for name, count in ranked]
    parts[0] += f" of {worlds} world{'s' if worlds != 1 else ''}"
    return "fewest metres to 95 %: " + ", ".join(parts)


def _exploration(ctx: Context) -> Outcome:
    from ..distributed import run_grid
    from ..explore import ExplorationConfig, summarise
    from ..explore.compare import write_table
    from ..viz.explore import compare_figure

    p = ctx.params
    figures = []
    worlds, where = _worlds(ctx)
    base = ExplorationConfig(beams=p["beams"], max_range=p["max_range"], eta=p["eta"])
    # with a client every run is a task on its cluster (the same seeds, the same rows)
    runs = run_grid(
        worlds, list(p["planners"]), p["seeds"], base, client=ctx.client, progress=ctx.step
    )
    rows = summarise(runs)
    write_table(rows, ctx.out / "table.csv", ctx.out / "table.md")
    with (ctx.out / "runs.jsonl").open("w") as f:
        for r in runs:
            f.write(json.dumps({k: r[k] for k in ("world", "planner", "seed", "summary")}) + "\n")
    shown = next((w for w in worlds if w.name == p.get("figure_world")), worlds[0])
    curves = {
        pl: [r["log"] for r in runs if r["world"] == shown.name and r["planner"] == pl]
        for pl in p["planners"]
    }
    _save(
        compare_figure(curves, title=f"{shown.name}: entropy vs distance"),
        ctx,
        "entropy.png",
        f"Fig. 5-7: the map's entropy against the distance travelled in {shown.name}, per "
        "heuristic (mean over the starts, band: min to max).",
        figures,
        90,
    )
    values: dict = {"worlds": {}}
    timed: dict = {"planning_time_mean_s": {}}
    best_rows = []
    for world in dict.fromkeys(r["world"] for r in rows):
        sel = [r for r in rows if r["world"] == world]
        values["worlds"][world] = {
            r["planner"]: {
                "distance_to_95_mean": r["distance_to_95_mean"],
                "distance_to_90_mean": r["distance_to_90_mean"],
                "reached_95": r["reached_95"],
                "runs": r["runs"],
            }
            for r in sel
        }
        timed["planning_time_mean_s"][world] = {r["planner"]: r["planning_time_mean"] for r in sel}
        done = [r for r in sel if r["distance_to_95_mean"] is not None]
        best = min(done, key=lambda r: r["distance_to_95_mean"]) if done else None
        values["worlds"][world]["best_to_95"] = None if best is None else best["planner"]
        best_rows.append(
            [
                world,
                "-" if best is None else f"{best['planner']} ({best['distance_to_95_mean']:.1f} m)",
            ]
        )
    wins: dict = {}
    for w in values["worlds"].values():
        if w["best_to_95"]:
            wins[w["best_to_95"]] = wins.get(w["best_to_95"], 0) + 1
    values["wins_to_95"] = wins
    table = (ctx.out / "table.md").read_text().strip()
    claims = [
        _claim(
            "González-Baños and Latombe's heuristic works well where unknown space is sparse; "
            "the conditional heuristic is built to work where it does not (views that overlap)",
            "§4.2, §4.3",
            "best planner to 95 % coverage per world: "
            + "; ".join(f"{w}: {b}" for w, b in best_rows),
        ),
        _claim(
            "Frontier exploration is easy to compute and in some cases still one of the best "
            "performing options",
            "§2",
            f"frontier is best in {wins.get('frontier', 0)} of {len(best_rows)} worlds",
        ),
        _claim(
            "Next-best-path heuristics weigh information against distance (ch. 4); rangemi's "
            "default weighs information per metre (rate, not a thesis heuristic)",
            "§4.1",
            f"rate is best in {wins.get('rate', 0)} of {len(best_rows)} worlds",
        ),
    ]
    return _outcome(
        _wins_headline(wins, len(best_rows)),
        values=values,
        timed=timed,
        claims=claims,
        tables=[
            f"{where}; {p['beams']}-beam 360° lidar with a {p['max_range']:g} m range, "
            f"η = {p['eta']:g}, {p['seeds']} start(s) per world (the same for every planner). "
            "Distance travelled (m) to 90 % and 95 % of the reachable free space known, mean ± "
            "std over the starts that reached it:\n\n" + table
        ],
        figures=figures,
        notes=[
            "Three starts or fewer are few: differences within about one standard deviation "
            "are not findings.",
        ],
    )


# ---------------------------------------------------------------------- registry
_GENERATED_QUICK = [("rooms", (48, 48), 0.2, 0), ("offices", (48, 48), 0.2, 1)]

EXPERIMENTS: dict[str, Experiment] = {
    e.key: e
    for e in (
        Experiment(
            "5.1",
            "The speed of Algorithm 1",
            _speed,
            {
                "tiny": {
                    "sides": (8, 16),
                    "baseline_sides": (8,),
                    "thread_baseline_sides": (8,),
                    "range_sides": (16,),
                    "real_sides": (16,),
                    "reaches": (3, 6),
                    "real_maps": False,
                    "beams": 8,
                    "sigma_cells": 0.5,
                    "seed": 0,
                },
                "quick": {
                    "sides": (64, 128, 256, 512, 1024),
                    "baseline_sides": (64, 128, 256),
                    "thread_baseline_sides": (64, 128),
                    "range_sides": (256,),
                    "real_sides": (128,),
                    "reaches": (100, 400),
                    "beams": 200,
                    "sigma_cells": 0.5,
                    "seed": 0,
                },
                "full": {
                    "sides": (64, 128, 256, 512, 1024, 2048, 4096),
                    "baseline_sides": (64, 128, 256, 512, 1024),
                    "thread_baseline_sides": (64, 128, 256, 512),
                    "range_sides": (256, 512, 1024),
                    "real_sides": (256, 512),
                    "reaches": (100, 400),
                    "beams": 200,
                    "sigma_cells": 0.5,
                    "seed": 0,
                },
            },
            alone=True,
        ),
        Experiment(
            "5.2",
            "The accuracy of Algorithm 1",
            _accuracy,
            {
                "tiny": {
                    "beams": 2,
                    "cells": 5,
                    "depths": (1e-12, 1e-3, 1e3),
                    "sweep_beams": 1,
                    "sweep_cells": 4,
                    "noise_rates": (9e100, 1e3),
                    "seed": 0,
                },
                "quick": {
                    "beams": 12,
                    "cells": 25,
                    "depths": tuple(10.0**e for e in range(-12, 4)),
                    "sweep_beams": 4,
                    "sweep_cells": 12,
                    "noise_rates": (9e100, 1e3),
                    "seed": 0,
                },
                "full": {
                    "beams": 48,
                    "cells": 25,
                    "depths": tuple(10.0**e for e in range(-12, 4)),
                    "sweep_beams": 16,
                    "sweep_cells": 25,
                    "noise_rates": (9e100, 1e3),
                    "seed": 0,
                },
            },
        ),
        Experiment(
            "5.3",
            "Empirical justification of the volume element",
            _volume,
            {
                "tiny": {
                    "side": 12,
                    "beams": 24,
                    "samples": 4,
                    "real_beams": 16,
                    "real_maps": False,
                    "seed": 0,
                },
                "quick": {"side": 40, "beams": 200, "samples": 200, "real_beams": 200, "seed": 0},
                "full": {"side": 60, "beams": 200, "samples": 1000, "real_beams": 200, "seed": 0},
            },
        ),
        Experiment(
            "5.4",
            "Empirical verification of the conditional bounds",
            _bounds,
            {
                "tiny": {"beams": 24, "samples": 6, "seed": 0},
                "quick": {"beams": 120, "samples": 200, "seed": 0},
                "full": {"beams": 180, "samples": 2000, "seed": 0},
            },
        ),
        Experiment(
            "5.5",
            "The effect of the unknown prior on mutual information",
            _prior,
            {
                "tiny": {
                    "beams": 16,
                    "priors": (1.0, 3.0, "half"),
                    "reference": 3.0,
                    "real_maps": False,
                    "dpi": 40,
                },
                "quick": {
                    "beams": 100,
                    "priors": (0.5, 1.0, 3.0, 10.0, "half"),
                    "reference": 3.0,
                    "dpi": 60,
                },
                "full": {
                    "beams": 200,
                    "priors": (0.5, 1.0, 3.0, 10.0, "half"),
                    "reference": 3.0,
                    "dpi": 60,
                },
            },
        ),
        Experiment(
            "5.6",
            "The effect of distortion",
            _noise,
            {
                "tiny": {"beams": 8, "sigmas": (0.0, 0.1), "real_maps": False, "dpi": 40},
                "quick": {"beams": 100, "sigmas": (0.0, 0.05, 0.25), "dpi": 60},
                "full": {"beams": 200, "sigmas": (0.0, 0.025, 0.05, 0.1, 0.25), "dpi": 60},
            },
        ),
        Experiment(
            "5.7",
            "A comparison of next-best-path heuristics",
            _exploration,
            {
                "tiny": {
                    "generated": [("rooms", (24, 24), 0.25, 0)],
                    "planners": ("frontier", "nbv"),
                    "seeds": 1,
                    "beams": 24,
                    "max_range": 4.0,
                    "eta": 0.5,
                },
                "quick": {
                    "generated": _GENERATED_QUICK,
                    "planners": ("rate", "nbv", "gbl", "conditional", "frontier", "random"),
                    "seeds": 1,
                    "beams": 60,
                    "max_range": 8.0,
                    "eta": 0.5,
                },
                "full": {
                    "shared_worlds": True,
                    "worlds": None,
                    "cell": 0.2,
                    "generated": [
                        ("rooms", (120, 120), 0.1, 0),
                        ("offices", (120, 120), 0.1, 1),
                        ("caves", (120, 120), 0.1, 2),
                    ],
                    "planners": ("rate", "nbv", "gbl", "conditional", "frontier", "random"),
                    "seeds": 5,
                    "beams": 100,
                    "max_range": 8.0,
                    "eta": 0.5,
                    "figure_world": "mrpb_office02",
                },
            },
            distributed=True,
        ),
    )
}


def parse_only(text) -> list[str]:
    """``"5.1,5.4"`` (or a list) as experiment keys, in the registry's order.

    Raises
    ------
    ValueError
        A key that names no experiment (the message lists them).
    """
    if text is None:
        return list(EXPERIMENTS)
    items = text.split(",") if isinstance(text, str) else list(text)
    keys = [str(k).strip() for k in items if str(k).strip()]
    bad = [k for k in keys if k not in EXPERIMENTS]
    if bad or not keys:
        raise ValueError(
            f"unknown experiment(s) {', '.join(bad) or '(none given)'}; choose from "
            f"{', '.join(EXPERIMENTS)}"
        )
    return [k for k in EXPERIMENTS if k in keys]


# ---------------------------------------------------------------------- running
def _check_folders(out: Path, keys, force: bool) -> None:
    """Refuse (before computing anything) experiment folders that hold files."""
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"{out} exists and is not a folder")
    for key in keys:
        folder = out / key
        if folder.exists() and not folder.is_dir():
            raise FileExistsError(f"{folder} exists and is not a folder")
        if folder.is_dir() and any(folder.iterdir()) and not force:
            raise FileExistsError(
                f"{folder} holds the results of an earlier run; pass --force (force=True) to "
                "replace them, or choose another output folder"
            )


def _clear(folder: Path) -> None:
    """Remove what an earlier run wrote into ``folder`` (the files its result lists)."""
    import shutil

    result = folder / RESULT
    listed = []
    if result.is_file():
        try:
            listed = json.loads(result.read_text()).get("files", [])
        except (OSError, ValueError):
            listed = []
    for name in [*listed, RESULT, "params.json"]:
        path = folder / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def _listing(folder: Path) -> list[str]:
    return sorted(
        str(p.relative_to(folder))
        for p in folder.rglob("*")
        if p.is_file() and p.name not in (RESULT, "params.json")
    )


def _parameters(key: str, scale: str, overrides) -> tuple[dict, dict]:
    """The experiment's parameters at ``scale`` with ``overrides[key]`` applied."""
    params = dict(EXPERIMENTS[key].params[scale])
    changed = dict((overrides or {}).get(key, {}))
    unknown = set(changed) - set(params) - {"real_maps"}
    if unknown:
        raise ValueError(
            f"experiment {key} has no parameter(s) {', '.join(sorted(unknown))}; it has "
            f"{', '.join(sorted(params))}"
        )
    return params | changed, changed


def run_experiment(
    key: str, out, scale: str, maps=None, progress=None, overrides=None, client=None
) -> dict:
    """Run one experiment into ``out/key`` and write its ``params.json`` and
    ``result.json``; returns the result (``status`` "done" or "failed").
    ``client``: a dask client for the runs of the exploration grid (5.7)."""
    exp = EXPERIMENTS[key]
    folder = Path(out) / key
    folder.mkdir(parents=True, exist_ok=True)
    params, changed = _parameters(key, scale, overrides)
    maps = None if maps is None else Path(maps)
    ctx = Context(folder, scale, params, maps, progress, client=client)
    _write_json(
        folder / "params.json",
        {"experiment": key, "scale": scale, "params": params, "changed": changed},
    )
    start = time.perf_counter()
    result = {
        "key": key,
        "title": exp.title,
        "scale": scale,
        "params": params,
        "changed": changed,
    }
    try:
        outcome = exp.run(ctx)
        result |= {"status": "done", **outcome}
    except Exception as exc:
        result |= {
            "status": "failed",
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
        }
    result["notes"] = [*ctx.notes, *result.get("notes", [])]
    result["seconds"] = time.perf_counter() - start
    result["files"] = _listing(folder)
    _write_json(folder / RESULT, result)
    return result


def _one_thread() -> None:
    """Worker start: numba gets one thread (the workers share the cores)."""
    import numba

    numba.set_num_threads(1)


def reproduce(
    out_dir,
    *,
    scale: str = "full",
    only=None,
    jobs: int = 1,
    force: bool = False,
    maps=None,
    overrides=None,
    progress=None,
    detail=None,
    client=None,
) -> dict:
    """Run the experiments of :data:`EXPERIMENTS` into ``out_dir``; write the summary
    and the report.

    Parameters
    ----------
    out_dir : str or Path
        The run's folder: ``5.x/`` per experiment, ``summary.json``, ``report.md``.
    scale : {"tiny", "quick", "full"}
        :data:`SCALES`.
    only : str or list of str, optional
        Experiment keys (``"5.1,5.4"``); default all.
    jobs : int
        Experiments run at once, in worker processes of one numba thread each;
        the speed experiment (5.1) always runs alone, after the others, with
        every thread. The workers are started fresh ("spawn"): a script that
        calls this with ``jobs > 1`` must do so under
        ``if __name__ == "__main__":``.
    force : bool
        Replace the folders of the selected experiments if they hold results
        (without it they are refused before anything is computed).
    maps : str or Path, optional
        The example maps' folder (``../shared/maps``); None or absent maps:
        generated stand-ins, said in the report.
    overrides : dict, optional
        ``{key: {parameter: value}}`` replacing parameters of the scale (e.g. a
        reduced full run: ``{"5.1": {"baseline_sides": (64, 128, 256, 512)}}``);
        recorded in ``params.json`` and shown in the report.
    progress : callable, optional
        ``progress(done, total, label)`` over the experiments.
    detail : callable, optional
        ``progress(done, total, label)`` within the experiment running (only
        with ``jobs=1``: workers do not report their steps).
    client : distributed.Client, optional
        Run the exploration grid's runs (5.7) as tasks on this dask cluster
        (:func:`rangemi.distributed.run_grid`: the same seeds, so the same
        table); only this process writes files. The other experiments run here.

    Returns
    -------
    dict
        The summary (as written to ``summary.json``).

    Raises
    ------
    FileExistsError
        An experiment's folder holds results and ``force`` is False.
    RuntimeError
        An experiment failed (after the others ran and the report was written;
        the error and its traceback are in its ``result.json``).
    """
    scale = check_choice(scale, "scale", SCALES)
    keys = parse_only(only)
    jobs = check_int(jobs, "jobs", minimum=1)
    for key in overrides or {}:
        if key not in keys:
            raise ValueError(f"overrides name experiment {key!r}, which is not run")
        _parameters(key, scale, overrides)  # refuse unknown parameters before running
    out = Path(out_dir)
    _check_folders(out, keys, force)
    out.mkdir(parents=True, exist_ok=True)
    for key in keys:
        if force and (out / key).is_dir():
            _clear(out / key)
    progress, detail = as_progress(progress), as_progress(detail)
    results: dict = {}

    def tell(label: str) -> None:
        if progress is not None:
            progress(len(results), len(keys), label)

    def pooled(key: str) -> bool:
        exp = EXPERIMENTS[key]
        return not exp.alone and not (exp.distributed and client is not None)

    parallel = [k for k in keys if pooled(k)] if jobs > 1 else []
    if len(parallel) > 1:
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        workers = min(jobs, len(parallel))
        tell(f"{', '.join(parallel)} in {workers} processes")
        with ProcessPoolExecutor(workers, mp_context=context, initializer=_one_thread) as pool:
            futures = {
                pool.submit(
                    run_experiment,
                    k,
                    out,
                    scale,
                    None if maps is None else str(maps),
                    None,
                    overrides,
                ): k
                for k in parallel
            }
            try:
                for future in as_completed(futures):
                    results[futures[future]] = future.result()
                    tell(f"{futures[future]} done")
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
    for key in keys:
        if key in results:
            continue
        tell(f"{key} {EXPERIMENTS[key].title}")
        results[key] = run_experiment(key, out, scale, maps, detail, overrides, client)
    tell("report")
    summary = write_summary(out)
    write_report(out)
    failed = [k for k in keys if results[k]["status"] == "failed"]
    if failed:
        raise RuntimeError(
            "experiment(s) "
            + "; ".join(f"{k} failed: {results[k]['error']}" for k in failed)
            + f" (tracebacks in {out}/<key>/{RESULT}; the others are in {out / 'report.md'})"
        )
    return summary


def default_maps() -> Path | None:
    """``$RANGEMI_SHARED_MAPS`` if set (the example maps' folder), else None."""
    value = os.environ.get("RANGEMI_SHARED_MAPS")
    return Path(value) if value else None
