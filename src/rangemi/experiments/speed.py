"""Speed of Algorithm 1 against FSMI and CSQMI on full maps (thesis §5.1).

Square random maps (per-cell occupancy uniform in [0, 1]), 200 beams, the MI
at every cell, all methods timed in one run on the same maps and the same
numba threads. The baselines are as optimised as Algorithm 1: their per-cell
terms (FSMI's ``f(δ, r)``, CSQMI's ``q``-ratios) are computed once per map,
their beams use the same exact traversal, their inner loops allocate nothing
(:mod:`rangemi.baselines`). They still pay O(l) per beam per cell, ``l`` the
beam's length in cells, where Algorithm 1 pays O(1): the ratio grows like the
side of the map.

The baselines take minutes beyond 256 x 256, so the default run measures
them up to :data:`BASELINE_SIDES` and extrapolates larger maps as
``t ∝ side³`` (cells × beam length) from the largest measured one. Larger
maps only get slower per visit (cache misses), so the extrapolated times,
hence ratios, are underestimates. ``full=True`` measures everything.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import platform
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numba
import numpy as np

from ..baselines import csqmi, fsmi
from ..grid import OccupancyGrid
from ..mi.information import mutual_information
from ..progress import as_progress

__all__ = [
    "BASELINE_SIDES",
    "FULL_BASELINE_SIDES",
    "FULL_SIDES",
    "RANGES",
    "RANGE_SIDES",
    "SIDES",
    "THESIS_CPP_RATIOS",
    "RangeRow",
    "SpeedRow",
    "crossing_side",
    "crossings",
    "machine",
    "random_map",
    "range_ratios",
    "ratios",
    "run_range_speed",
    "run_speed",
    "write_range_speed",
    "write_speed",
]

#: Map sides timed for Algorithm 1 in the default run.
SIDES = (64, 128, 256, 512, 1024, 2048)
#: Map sides timed for the baselines in the default run (larger ones extrapolated).
BASELINE_SIDES = (64, 128, 256)
#: ``full=True``: sides for Algorithm 1 and for the baselines.
FULL_SIDES = (64, 128, 256, 512, 1024, 2048, 4096)
FULL_BASELINE_SIDES = (64, 128, 256, 512, 1024)
#: The thesis author's C++ harness (FSMI recomputing its logarithms at every
#: cell visit) against its Algorithm 1: side -> ratio.
THESIS_CPP_RATIOS = {64: 25.0, 128: 55.0, 256: 108.0}
METHODS = ("algorithm1", "fsmi", "csqmi")


@dataclass(frozen=True)
class SpeedRow:
    """One timing: ``seconds`` for the MI at all ``cells`` with ``beams`` beams."""

    method: str
    side: int
    cells: int
    beams: int
    seconds: float
    measured: bool

    @property
    def ns_per_cell_beam(self) -> float:
        return self.seconds / (self.cells * self.beams) * 1e9


def random_map(side: int, seed: int, resolution: float = 0.05):
    """A ``side x side`` map with per-cell occupancy uniform in [0, 1]."""
    rng = np.random.default_rng(seed)
    return OccupancyGrid.from_occupancy(rng.uniform(0.0, 1.0, (side, side)), resolution)


def _methods(beams: int, sigma: float):
    return {
        "algorithm1": lambda g: mutual_information(g, beams),
        "fsmi": lambda g: fsmi(g, beams),
        "csqmi": lambda g: csqmi(g, beams, sigma=sigma, truncate="auto"),
    }


def _best_time(fn, grid, budget: float, clock) -> float:
    """Best of up to 5 runs, repeating only while the total stays within ``budget`` s."""
    best = math.inf
    spent = 0.0
    for _ in range(5):
        start = clock()
        fn(grid)
        took = clock() - start
        best = min(best, took)
        spent += took
        if spent + took > budget:
            break
    return best


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def run_speed(
    *,
    full: bool = False,
    beams: int = 200,
    sigma_cells: float = 0.5,
    resolution: float = 0.05,
    seed: int = 0,
    sides=None,
    baseline_sides=None,
    clock: str = "wall",
    progress=None,
) -> list[SpeedRow]:
    """Time the three methods on square random maps.

    Parameters
    ----------
    full : bool
        Measure the baselines on every side too (tens of minutes) instead of
        extrapolating beyond :data:`BASELINE_SIDES`.
    beams : int
        Beams per scan (the thesis: 200).
    sigma_cells : float
        CSQMI's range noise σ in cells (truncated to Charrow's
        ``⌊4√2 σ/h⌋ + 1`` cells); FSMI is the noiseless O(n) form the
        thesis author timed (δ_occ = 1.5, δ_emp = 1/1.5).
    resolution : float
        Cell side in metres (results do not depend on it).
    seed : int
        Seed of the random maps.
    sides, baseline_sides : sequence of int, optional
        Override the sides timed for Algorithm 1 / the baselines.
    clock : {"wall", "cpu"}
        ``"wall"``: elapsed time (default). ``"cpu"``: CPU time of the process,
        which on a busy machine leaves out the time other programs held the
        cores; it adds up all threads, so compare it with one numba thread.
    progress : callable, optional
        ``progress(done, total, label)`` before each timing (:mod:`rangemi.progress`;
        the label names the method and the map).

    Returns
    -------
    list of SpeedRow
        Measured rows, then extrapolated baseline rows (``measured=False``).
    """
    sides = tuple(sides or (FULL_SIDES if full else SIDES))
    baseline_sides = tuple(baseline_sides or (FULL_BASELINE_SIDES if full else BASELINE_SIDES))
    if clock not in CLOCKS:
        raise ValueError(f"clock must be 'wall' or 'cpu', got {clock!r}")
    methods = _methods(beams, sigma_cells * resolution)
    warm = random_map(8, seed, resolution)
    for fn in methods.values():  # compile (or load the cache) outside the timings
        fn(warm)
    progress = as_progress(progress)
    rows = []
    total = len(sides) + 2 * len(baseline_sides)
    for side in sorted(set(sides) | set(baseline_sides)):
        grid = random_map(side, seed, resolution)
        for name, fn in methods.items():
            wanted = sides if name == "algorithm1" else baseline_sides
            if side not in wanted:
                continue
            if progress is not None:
                progress(len(rows), total, f"{name} {side}x{side}")
            seconds = _best_time(fn, grid, budget=3.0, clock=CLOCKS[clock])
            rows.append(SpeedRow(name, side, side * side, beams, seconds, True))
    for name in ("fsmi", "csqmi"):
        measured = [r for r in rows if r.method == name]
        if not measured:
            continue
        last = max(measured, key=lambda r: r.side)
        for side in sides:
            if side > last.side:
                seconds = last.seconds * (side / last.side) ** 3
                rows.append(SpeedRow(name, side, side * side, beams, seconds, False))
    return rows


def ratios(rows: list[SpeedRow]) -> dict[str, dict[int, float]]:
    """Baseline time over Algorithm 1 time, per baseline and side (where both exist)."""
    alg1 = {r.side: r.seconds for r in rows if r.method == "algorithm1"}
    out: dict[str, dict[int, float]] = {}
    for name in ("fsmi", "csqmi"):
        out[name] = {
            r.side: r.seconds / alg1[r.side] for r in rows if r.method == name and r.side in alg1
        }
    return out


def crossing_side(ratio_by_side: dict[int, float], target: float) -> float | None:
    """Side at which the ratio reaches ``target``: interpolated in log-log between
    timed sides, or extended by a power law fitted to the last three sides."""
    sides = sorted(ratio_by_side)
    if len(sides) < 2:
        return None
    values = [ratio_by_side[s] for s in sides]
    for (s0, r0), (s1, r1) in itertools.pairwise(zip(sides, values, strict=True)):
        if r0 <= target <= r1:
            t = math.log(target / r0) / math.log(r1 / r0) if r1 != r0 else 0.0
            return s0 * (s1 / s0) ** t
    if values[0] >= target:
        return float(sides[0])
    tail = sides[-3:]
    slope, intercept = np.polyfit(np.log(tail), np.log([ratio_by_side[s] for s in tail]), 1)
    if slope <= 0:
        return None
    return float(math.exp((math.log(target) - intercept) / slope))


def crossings(rows: list[SpeedRow], targets=(200, 1500)) -> dict:
    """Where each baseline's ratio reaches each target, from the *measured* rows only.

    Returns ``{method: {target: {"side": s, "how": how}}}`` with ``how``
    ``"measured"`` (interpolated between measured sides, or below the
    smallest), ``"fitted"`` (a power law through the last three measured
    sides, beyond them) or ``"not reached"`` (``side`` None).
    """
    by = ratios([r for r in rows if r.measured])
    out = {}
    for method, ratio_by_side in by.items():
        top = max(ratio_by_side, default=0)
        out[method] = {}
        for target in targets:
            side = crossing_side(ratio_by_side, target)
            how = "not reached" if side is None else "measured" if side <= top else "fitted"
            out[method][target] = {"side": side, "how": how}
    return out


def machine() -> dict:
    """What the timings ran on."""
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "numba_threads": numba.get_num_threads(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }


def write_speed(rows: list[SpeedRow], out_dir, *, settings: dict | None = None) -> list[Path]:
    """Write ``speed.csv`` (one row per timing) and ``speed.json`` (ratios, crossings,
    machine, settings) into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv = out_dir / "speed.csv"
    lines = ["method,side,cells,beams,seconds,ns_per_cell_beam,measured"]
    for r in rows:
        lines.append(
            f"{r.method},{r.side},{r.cells},{r.beams},{r.seconds:.6g},"
            f"{r.ns_per_cell_beam:.4g},{int(r.measured)}"
        )
    csv.write_text("\n".join(lines) + "\n")
    by = ratios(rows)
    summary = {
        "rows": [asdict(r) | {"ns_per_cell_beam": r.ns_per_cell_beam} for r in rows],
        "ratios": {k: {str(s): v for s, v in d.items()} for k, d in by.items()},
        "side_reaching": {
            k: {str(t): crossing_side(d, t) for t in (50, 200, 1500)} for k, d in by.items()
        },
        "thesis_cpp_ratios": {str(k): v for k, v in THESIS_CPP_RATIOS.items()},
        "machine": machine(),
        "settings": settings or {},
    }
    js = out_dir / "speed.json"
    js.write_text(json.dumps(summary, indent=2) + "\n")
    return [csv, js]


# ---------------------------------------------------------------------- sensor ranges
#: Sensor ranges (cells) of the range-limited comparison, besides unlimited (None).
RANGES = (None, 100, 400)
#: Map sides of the range-limited comparison (``full=True``: up to 1024).
RANGE_SIDES = (64, 128, 256)
FULL_RANGE_SIDES = (64, 128, 256, 512, 1024)


@dataclass(frozen=True)
class RangeRow:
    """One measured timing of the range-limited comparison.

    ``reach`` is the sensor's range in cells (None: unlimited); ``map`` says
    which kind of map (``"random"`` or the name of the real map cropped).
    """

    map: str
    method: str
    side: int
    reach: int | None
    beams: int
    seconds: float

    @property
    def ns_per_cell_beam(self) -> float:
        return self.seconds / (self.side * self.side * self.beams) * 1e9


def _crop(grid, side: int):
    """The central ``side x side`` crop of a 2-D map (None if the map is smaller)."""
    ny, nx = grid.shape
    if side > ny or side > nx:
        return None
    y0, x0 = (ny - side) // 2, (nx - side) // 2
    rate = grid.rate[y0 : y0 + side, x0 : x0 + side]
    known = grid.known[y0 : y0 + side, x0 : x0 + side]
    return OccupancyGrid(rate, grid.resolution, known=known)


def run_range_speed(
    *,
    full: bool = False,
    beams: int = 200,
    sigma_cells: float = 0.5,
    seed: int = 0,
    sides=None,
    reaches=RANGES,
    real=None,
    random: bool = True,
    clock: str = "wall",
    progress=None,
) -> list[RangeRow]:
    """Time Algorithm 1, FSMI and CSQMI with sensor ranges, all measured, same run.

    FSMI's and CSQMI's cost grows with the range in cells (every cell visits
    the cells its beams reach), Algorithm 1's does not (:mod:`rangemi.kernels.reach`).

    Parameters
    ----------
    full : bool
        Measure up to 1024 x 1024 (hours for the baselines at a 400-cell range)
        instead of :data:`RANGE_SIDES`.
    beams, sigma_cells, seed, clock
        As in :func:`run_speed`.
    sides : sequence of int, optional
        Map sides to time.
    reaches : sequence of int or None
        Sensor ranges in cells (None: unlimited).
    real : (str, OccupancyGrid), optional
        A named real 2-D map whose central crops are timed too (sides larger
        than the map are skipped).
    random : bool
        Time the random maps (False: only the crops of ``real``).
    progress : callable, optional
        ``progress(done, total, label)`` before each timing.

    Returns
    -------
    list of RangeRow
    """
    sides = tuple(sides or (FULL_RANGE_SIDES if full else RANGE_SIDES))
    if clock not in CLOCKS:
        raise ValueError(f"clock must be 'wall' or 'cpu', got {clock!r}")
    progress = as_progress(progress)
    resolution = 0.05 if real is None else real[1].resolution
    maps = [("random", lambda side: random_map(side, seed, resolution))] if random else []
    if real is not None:
        maps.append((real[0], lambda side: _crop(real[1], side)))
    sigma = sigma_cells * resolution
    warm = random_map(8, seed, resolution)
    todo = [(m, side, reach) for m, _ in maps for side in sides for reach in reaches]
    rows = []
    for done, (name, side, reach) in enumerate(todo):
        grid = dict(maps)[name](side)
        if grid is None:
            continue
        r = None if reach is None else reach * grid.resolution
        methods = {
            "algorithm1": lambda g, r=r: mutual_information(g, beams, max_range=r),
            "fsmi": lambda g, r=r: fsmi(g, beams, max_range=r),
            "csqmi": lambda g, r=r: csqmi(g, beams, sigma=sigma, truncate="auto", max_range=r),
        }
        for method, fn in methods.items():
            if progress is not None:
                progress(done, len(todo), f"{name} {side}x{side} {method} range {reach}")
            fn(warm)  # compiled (or loaded) outside the timing
            seconds = _best_time(fn, grid, budget=3.0, clock=CLOCKS[clock])
            rows.append(RangeRow(name, method, side, reach, beams, seconds))
    return rows


def range_ratios(rows: list[RangeRow]) -> dict:
    """``{(map, reach, baseline): {side: baseline time / Algorithm 1 time}}``."""
    alg1 = {(r.map, r.reach, r.side): r.seconds for r in rows if r.method == "algorithm1"}
    out: dict = {}
    for r in rows:
        if r.method != "algorithm1" and (r.map, r.reach, r.side) in alg1:
            out.setdefault((r.map, r.reach, r.method), {})[r.side] = (
                r.seconds / alg1[(r.map, r.reach, r.side)]
            )
    return out


def write_range_speed(rows: list[RangeRow], out_dir, *, settings=None) -> list[Path]:
    """Write ``speed_ranges.csv`` (one row per timing) and ``speed_ranges.json``
    (ratios by map, range and baseline, machine, settings) into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv = out_dir / "speed_ranges.csv"
    lines = ["map,method,side,reach_cells,beams,seconds,ns_per_cell_beam"]
    for r in rows:
        reach = "" if r.reach is None else r.reach
        lines.append(
            f"{r.map},{r.method},{r.side},{reach},{r.beams},{r.seconds:.6g},"
            f"{r.ns_per_cell_beam:.4g}"
        )
    csv.write_text("\n".join(lines) + "\n")
    ratios_ = {
        f"{m}/{'unlimited' if reach is None else f'{reach} cells'}/{method}": {
            str(side): v for side, v in d.items()
        }
        for (m, reach, method), d in range_ratios(rows).items()
    }
    js = out_dir / "speed_ranges.json"
    js.write_text(
        json.dumps(
            {
                "rows": [asdict(r) | {"ns_per_cell_beam": r.ns_per_cell_beam} for r in rows],
                "ratios": ratios_,
                "machine": machine(),
                "settings": settings or {},
            },
            indent=2,
        )
        + "\n"
    )
    return [csv, js]
