"""Thesis §5.6: what range noise does to the MI surface (Algorithm 2 for several σ).

``python -m rangemi.experiments.noise MAP.yaml -o docs/img`` computes the MI
surface of one map for ``σ = 0`` (Algorithm 1, barely distorted) and for
Gaussian noise of a small and a large ``σ``, prints how the surfaces differ
(correlation with the noiseless one, how much of the information sits next
to unknown space, where the best view is) and saves a figure
(``noise_sigma.png``) and the numbers (``noise_sigma.json``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

__all__ = ["distortion_surfaces", "summarise"]


def distortion_surfaces(grid, sigmas, beams=100):
    """MI surfaces of ``grid`` for each noise ``σ`` (metres; 0 = Algorithm 1).

    Returns
    -------
    dict
        ``{σ: (surface, seconds)}``.
    """
    from ..information import mutual_information
    from ..noise import GaussianNoise, distorted_mutual_information

    out = {}
    for sigma in sigmas:
        t0 = time.perf_counter()
        if sigma == 0:
            surface = mutual_information(grid, beams)
        else:
            surface = distorted_mutual_information(grid, beams, noise=GaussianNoise(sigma))
        out[sigma] = (surface, time.perf_counter() - t0)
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
                "frontier_share": float(surface[band].sum() / surface[free].sum()),
                "contrast_p95_over_p50": float(np.percentile(v, 95) / np.percentile(v, 50)),
                "correlation_with_sigma0": float(np.corrcoef(v, ref)[0, 1]),
                "best_view_cell_yx": [int(best[0]), int(best[1])],
            }
        )
    return rows


def main(argv=None):
    from .. import viz
    from ..grid import OccupancyGrid

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map", type=Path)
    ap.add_argument("-o", "--out", type=Path, default=Path("."))
    ap.add_argument("--values", default="metre", choices=["metre", "cell"])
    ap.add_argument("--sigmas", default="0,0.05,0.25", help="comma-separated σ in metres")
    ap.add_argument("--beams", type=int, default=100)
    ap.add_argument("--dpi", type=int, default=80)
    args = ap.parse_args(argv)
    grid = OccupancyGrid.load(args.map, values=args.values)
    sigmas = [float(s) for s in args.sigmas.split(",")]
    surfaces = distortion_surfaces(grid, sigmas, args.beams)
    rows = summarise(grid, surfaces)
    for r in rows:
        print(json.dumps(r))
    args.out.mkdir(parents=True, exist_ok=True)
    titles = [("σ = 0 (Algorithm 1)" if s == 0 else f"σ = {s:g} m") for s in sigmas]
    fig = viz.surfaces_row(grid, [surfaces[s][0] for s in sigmas], titles)
    viz.save_figure(fig, args.out / "noise_sigma.png", dpi=args.dpi)
    (args.out / "noise_sigma.json").write_text(
        json.dumps({"map": args.map.name, "beams": args.beams, "rows": rows}, indent=1)
    )


if __name__ == "__main__":
    main()
