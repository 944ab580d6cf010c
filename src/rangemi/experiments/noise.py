"""Thesis §5.6: what range noise does to the MI surface (Algorithm 2 for several σ).

``rangemi bench noise MAP.yaml -o docs/img`` computes the MI surface of one
map for ``σ = 0`` (Algorithm 1, barely distorted) and for Gaussian noise of a
small and a large ``σ``, prints how the surfaces differ (correlation with
the noiseless one, how much of the information sits next to unknown space,
where the best view is) and saves a figure (``noise_sigma.png``) and the
numbers (``noise_sigma.json``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ..mi.information import mutual_information
from ..mi.noise import GaussianNoise
from ..progress import as_progress

__all__ = ["DEFAULT_SIGMAS", "NOISE_FILES", "distortion_surfaces", "summarise", "write_noise"]

#: σ (metres) of the default sweep: Algorithm 1, a small and a large noise.
DEFAULT_SIGMAS = (0.0, 0.05, 0.25)

#: What :func:`write_noise` writes.
NOISE_FILES = ("noise_sigma.json",)


def distortion_surfaces(grid, sigmas, beams=100, progress=None):
    """MI surfaces of ``grid`` for each noise ``σ`` (metres; 0 = Algorithm 1).

    ``progress(done, total, label)`` is told after each σ.

    Returns
    -------
    dict
        ``{σ: (surface, seconds)}``.
    """
    progress = as_progress(progress)
    out = {}
    for i, sigma in enumerate(sigmas):
        t0 = time.perf_counter()
        noise = None if sigma == 0 else GaussianNoise(sigma)
        surface = mutual_information(grid, beams, noise=noise)
        out[sigma] = (surface, time.perf_counter() - t0)
        if progress is not None:
            progress(i + 1, len(sigmas), f"sigma {sigma:g} m")
    return out


def summarise(grid, surfaces):
    """Numbers that say how the surfaces differ (on the free cells).

    "Uncertain" cells are those neither free nor occupied (unknown space and
    grey levels); the frontier band is the free cells within 2 cells of one.
    """
    rate = grid.rate
    free = rate == 0
    uncertain = np.isfinite(rate) & (rate > 0)
    near = np.zeros_like(uncertain)
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            near |= np.roll(np.roll(uncertain, dy, 0), dx, 1)
    band = free & near
    ref = None
    rows = []
    for sigma, (surface, seconds) in surfaces.items():
        v = surface[free]
        if ref is None:
            ref = v
        best = np.unravel_index(np.argmax(np.where(free, surface, -np.inf)), surface.shape)
        rows.append(
            {
                "sigma_m": sigma,
                "seconds": round(seconds, 2),
                "mean_free": float(v.mean()),
                "max_free": float(v.max()),
                "frontier_share": _ratio(surface[band].sum(), surface[free].sum()),
                "contrast_p95_over_p50": _ratio(np.percentile(v, 95), np.percentile(v, 50)),
                "correlation_with_sigma0": (
                    float(np.corrcoef(v, ref)[0, 1]) if v.std() > 0 and ref.std() > 0 else None
                ),
                "best_view_cell_yx": [int(best[0]), int(best[1])],
            }
        )
    return rows


def _ratio(num, den):
    """``num / den``, or ``None`` (JSON null) where ``den`` is 0: a surface that is
    0 on most free cells (a tiny map, a few beams) has no median contrast."""
    return float(num / den) if den > 0 else None


def write_noise(rows, out_dir, *, settings: dict) -> Path:
    """Write the numbers of :func:`summarise` and the run's ``settings`` to
    ``out_dir/noise_sigma.json``; returns the path."""
    path = Path(out_dir) / NOISE_FILES[0]
    path.write_text(json.dumps({**settings, "rows": rows}, indent=1) + "\n")
    return path
