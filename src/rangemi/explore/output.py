"""Writing exploration runs: ``log.csv`` and ``run.json``.

Nothing is overwritten unless asked: writers raise ``FileExistsError`` for an
existing file when ``overwrite`` is False. A log with a NaN or an infinity
is not written (``ValueError``); in ``run.json`` a quantity that does not
exist (no distance budget, 95 % never reached) is ``null``.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .._files import check_finite, refuse_overwrite
from .run import LOG_COLUMNS, ExplorationResult

__all__ = ["read_log_csv", "write_log_csv", "write_run_json"]


def write_log_csv(result: ExplorationResult, path, overwrite: bool = False) -> Path:
    """One row per scan with the columns of :data:`~rangemi.explore.run.LOG_COLUMNS`."""
    path = Path(path)
    refuse_overwrite([path], overwrite)
    for column in LOG_COLUMNS:
        check_finite(result.log[column], f"the log's column {column!r}", path)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(LOG_COLUMNS)
        for i in range(len(result.log["step"])):
            w.writerow([_fmt(result.log[c][i]) for c in LOG_COLUMNS])
    return path


def _fmt(v):
    if isinstance(v, (np.integer, int)):
        return int(v)
    return repr(float(v))


def read_log_csv(path) -> dict:
    """A ``log.csv`` back as column arrays."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path} holds no rows")
    return {c: np.array([float(r[c]) for r in rows]) for c in rows[0]}


def _clean(obj):
    """JSON-ready: numpy scalars to Python, inf/NaN to None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def write_run_json(result: ExplorationResult, path, extra=None, overwrite: bool = False) -> Path:
    """Every parameter, the world, the summary and the goals of a run."""
    path = Path(path)
    refuse_overwrite([path], overwrite)
    world = result.world
    doc = {
        "parameters": result.config.to_dict(),
        "world": {
            "name": world.name,
            "shape": list(world.shape),
            "resolution": world.resolution,
            "origin": world.origin.tolist(),
            **(extra or {}),
        },
        "summary": result.summary,
        "goals": result.goals,
        "units": {
            "x, y, distance, max_range, robot_radius": "metres",
            "yaw, fov": "radians",
            "entropy": "nats",
            "information": "nats·metres (2-D MI with the volume element)",
            "coverage": "fraction of the reachable free space",
            "planning_time": "seconds",
        },
    }
    path.write_text(json.dumps(_clean(doc), indent=2))
    return path
