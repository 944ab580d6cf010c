"""How two MI surfaces of one map differ as rankings of views (thesis §5.3, §5.5, §5.6).

A planner uses a surface to rank the places it could scan from; two
surfaces that differ by a factor rank them alike. So they are compared on
the cells a robot could stand in (:func:`view_cells`: known free cells) by
rank correlation (Spearman), by how many of the best 1 % of views they share,
and by how far apart their best views are.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import spearmanr

__all__ = ["TOP_SHARE", "best_view", "compare_surfaces", "view_cells"]

#: The share of the best views whose overlap :func:`compare_surfaces` reports.
TOP_SHARE = 0.01


def view_cells(grid) -> np.ndarray:
    """Cells a robot could scan from: known and free (rate 0)."""
    return grid.known & (grid.rate == 0.0)


def best_view(surface, cells) -> tuple[int, int]:
    """Array index ``(iy, ix)`` of the largest value of ``surface`` over ``cells``."""
    masked = np.where(cells, surface, -np.inf)
    iy, ix = np.unravel_index(int(np.argmax(masked)), masked.shape)
    return int(iy), int(ix)


def _top(values: np.ndarray, share: float) -> set:
    k = max(1, round(share * values.size))
    return set(np.argsort(-values, kind="stable")[:k].tolist())


def compare_surfaces(reference, other, cells, resolution: float, share: float = TOP_SHARE) -> dict:
    """Spearman and Pearson correlation over ``cells``, the overlap of the best
    ``share`` of views, both best views (array indices) and their distance (metres)."""
    a = np.asarray(reference)[cells]
    b = np.asarray(other)[cells]
    top_a, top_b = _top(a, share), _top(b, share)
    best_a, best_b = best_view(reference, cells), best_view(other, cells)
    return {
        "spearman": float(spearmanr(a, b).statistic),
        "pearson": float(np.corrcoef(a, b)[0, 1]),
        "top_overlap": len(top_a & top_b) / len(top_a),
        "best_reference_yx": list(best_a),
        "best_other_yx": list(best_b),
        "best_view_shift_m": float(resolution * np.hypot(*np.subtract(best_a, best_b))),
    }
