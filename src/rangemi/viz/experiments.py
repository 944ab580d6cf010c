"""Pictures of ``rangemi reproduce`` (thesis chapter 5) that no other module draws.

Every function returns a Figure from :func:`rangemi.viz.new_figure` (its own
Agg canvas, no pyplot); the speed figure (:func:`rangemi.viz.bench.speed_figure`),
the volume-element figure and rows of surfaces (:func:`rangemi.viz.surfaces_row`)
are drawn by the modules that already do.
"""

from __future__ import annotations

import numpy as np

from .maps import new_figure

__all__ = ["bounds_scatter_figure", "optical_depth_figure", "range_speed_figure"]

_METHOD_COLOURS = {"fsmi": "tab:blue", "csqmi": "tab:orange"}
_REACH_STYLES = ("-", "--", ":", "-.")
_MAP_MARKERS = ("o", "s", "^", "D")


def range_speed_figure(ratios: dict, *, title: str = "Speed-up with a sensor range"):
    """Baseline time over Algorithm 1's against the number of cells, per sensor range.

    ``ratios`` is ``{(map, reach, method): {side: ratio}}``
    (:func:`rangemi.experiments.speed.range_ratios`; ``reach`` in cells, None
    for unlimited). Colour: the baseline; line style: the range; marker: the map.
    """
    fig, (ax,) = new_figure(1, width=6.5, height=4.5)
    reaches = sorted({k[1] for k in ratios}, key=lambda r: (r is not None, r or 0))
    maps = list(dict.fromkeys(k[0] for k in ratios))
    for (name, reach, method), by_side in sorted(
        ratios.items(), key=lambda kv: (kv[0][0], str(kv[0][1]), kv[0][2])
    ):
        sides = sorted(by_side)
        what = "unlimited" if reach is None else f"range {reach} cells"
        ax.loglog(
            np.array(sides, float) ** 2,
            [by_side[s] for s in sides],
            _REACH_STYLES[reaches.index(reach) % len(_REACH_STYLES)],
            marker=_MAP_MARKERS[maps.index(name) % len(_MAP_MARKERS)],
            color=_METHOD_COLOURS.get(method, "k"),
            label=f"{method.upper()}, {what}, {name}",
        )
    ax.axhspan(200, 1500, color="grey", alpha=0.08, label="thesis: 200-1500x")
    ax.set_xlabel("cells in the map")
    ax.set_ylabel("time ratio (baseline / Algorithm 1)")
    ax.set_title(title, fontsize="medium")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    return fig


def optical_depth_figure(rows):
    """Algorithm 1's error against quadrature per optical depth ``λw`` of the cells.

    ``rows`` from :func:`rangemi.experiments.accuracy.optical_depth_sweep`: left,
    the largest relative error of the MI; right, the largest error relative to
    the entropy terms ``|h(Z)| + |h(Z|M)|`` whose difference the MI is.
    """
    fig, (ax_rel, ax_ent) = new_figure(2, width=4.8, height=3.8)
    floor = 1e-18  # exact agreement drawn at the bottom of the log axis
    for dimension, colour in ((1, "tab:green"), (2, "tab:blue"), (3, "tab:purple")):
        for noise_rate, style in zip(
            sorted({r["noise_rate"] for r in rows}, reverse=True), ("-o", "--s"), strict=False
        ):
            sel = sorted(
                (r for r in rows if r["dimension"] == dimension and r["noise_rate"] == noise_rate),
                key=lambda r: r["lambda_w"],
            )
            x = [r["lambda_w"] for r in sel]
            label = f"n = {dimension}, Λ = {noise_rate:.3g}/m"
            for ax, key in ((ax_rel, "max_rel_error"), (ax_ent, "max_error_of_entropy")):
                ax.loglog(
                    x, [max(r[key], floor) for r in sel], style, color=colour, ms=3, label=label
                )
    ax_rel.set_ylabel("largest relative error of the MI")
    ax_ent.set_ylabel("largest error / (|h(Z)| + |h(Z|M)|)")
    for ax in (ax_rel, ax_ent):
        ax.axhline(2.2e-16, color="grey", lw=0.8, ls=":")
        ax.set_xlabel("optical depth λw of every cell")
        ax.grid(True, which="both", alpha=0.3)
    ax_rel.set_title("Algorithm 1 vs quadrature", fontsize="medium")
    ax_ent.set_title("relative to the entropy terms", fontsize="medium")
    ax_rel.legend(fontsize="x-small")
    return fig


def bounds_scatter_figure(cases):
    """Per case, the bounds' ratios against the Monte Carlo ratio, cell by cell.

    ``cases`` is a list of ``(title, comparison)`` with ``comparison`` from
    :func:`rangemi.experiments.conditional.bounds_against_monte_carlo`. A cell
    is inside when its lower-bound point lies below the diagonal and its
    upper-bound point above it.
    """
    fig, axes = new_figure(len(cases), width=4.2, height=4.2)
    for ax, (title, c) in zip(axes, cases, strict=True):
        mc = c["monte_carlo"]
        ax.plot(mc, c["upper"], ".", ms=3, alpha=0.6, color="tab:orange", label="upper bound")
        ax.plot(mc, c["lower"], ".", ms=3, alpha=0.6, color="tab:blue", label="lower bound")
        ax.plot([0, 1], [0, 1], "k-", lw=0.8, label="= Monte Carlo")
        m = c["margin"]
        ax.fill_between([0, 1], [-m, 1 - m], [m, 1 + m], color="grey", alpha=0.15, lw=0)
        ax.set_xlim(-0.02, 1.05)
        ax.set_ylim(-0.02, 1.05)
        ax.set_xlabel("Monte Carlo: conditional / unconditional gain")
        ax.set_ylabel("bound / unconditional MI")
        ax.set_title(
            f"{title}: {100 * c['inside']:.1f} % between the bounds\n"
            f"({100 * c['inside_margin']:.1f} % within ±{m:g})",
            fontsize="small",
        )
        ax.legend(fontsize="x-small", loc="upper left")
    return fig
