"""Pictures of the bench experiments (speed, accuracy); matplotlib imported lazily.

Each function returns a Figure from :func:`rangemi.viz.new_figure` (its own
Agg canvas, no pyplot), so this module has no import-time side effects and
needs no display; write it with :func:`rangemi.viz.save_figure`.
"""

from __future__ import annotations

import numpy as np

from .maps import new_figure

__all__ = ["speed_figure", "volume_element_figure"]

_COLOURS = {"algorithm1": "tab:green", "fsmi": "tab:blue", "csqmi": "tab:orange"}
_LABELS = {"algorithm1": "Algorithm 1", "fsmi": "FSMI (noiseless)", "csqmi": "CSQMI (truncated)"}


def speed_figure(rows, ratios, *, thesis_ratios=None, note: str = ""):
    """Log-log time and ratio against the number of cells: a Figure.

    ``rows`` are :class:`rangemi.experiments.speed.SpeedRow`; extrapolated rows
    are drawn open and dashed and said so in the legend. ``ratios`` is
    ``{method: {side: ratio}}`` (:func:`rangemi.experiments.speed.ratios`).
    """
    fig, (ax_t, ax_r) = new_figure(2, width=5.5, height=4.5)
    for method in ("algorithm1", "fsmi", "csqmi"):
        for measured, style in ((True, "-"), (False, "--")):
            pts = sorted(
                (r.cells, r.seconds) for r in rows if r.method == method and r.measured == measured
            )
            if not pts:
                continue
            if not measured:  # join the dashed line to the last measured point
                last = max((r.cells, r.seconds) for r in rows if r.method == method and r.measured)
                pts = [last, *pts]
            x, y = np.array(pts).T
            label = _LABELS[method] + ("" if measured else " (extrapolated ∝ side³)")
            ax_t.loglog(
                x,
                y,
                style,
                marker="o",
                color=_COLOURS[method],
                label=label,
                markerfacecolor=_COLOURS[method] if measured else "white",
            )
    ax_t.set_xlabel("cells in the map")
    ax_t.set_ylabel("seconds for the MI at every cell")
    ax_t.set_title("Full-map MI, 200 beams")
    ax_t.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize="small")
    measured_sides = {r.side for r in rows if r.method != "algorithm1" and r.measured}
    for method, by_side in ratios.items():
        sides = sorted(by_side)
        if not sides:
            continue
        x = np.array(sides, dtype=float) ** 2
        y = np.array([by_side[s] for s in sides])
        meas = np.array([s in measured_sides for s in sides])
        ax_r.loglog(x, y, "-", color=_COLOURS[method], label=_LABELS[method] + " / Algorithm 1")
        ax_r.loglog(x[meas], y[meas], "o", color=_COLOURS[method])
        ax_r.loglog(x[~meas], y[~meas], "o", color=_COLOURS[method], markerfacecolor="white")
    if thesis_ratios:
        s = sorted(thesis_ratios)
        ax_r.loglog(
            np.array(s, float) ** 2,
            [thesis_ratios[k] for k in s],
            "k^:",
            label="thesis author's C++ harness (FSMI)",
        )
    for level in (200, 1500):
        ax_r.axhline(level, color="grey", lw=0.8, ls=":")
    ax_r.axhspan(200, 1500, color="grey", alpha=0.08, label="thesis: 200-1500x")
    ax_r.set_xlabel("cells in the map")
    ax_r.set_ylabel("time ratio (baseline / Algorithm 1)")
    ax_r.set_title("Speed-up")
    if note:
        ax_r.text(
            0.02, 0.98, note, transform=ax_r.transAxes, fontsize="x-small", va="top", wrap=True
        )
    ax_r.grid(True, which="both", alpha=0.3)
    ax_r.legend(fontsize="small")
    return fig


def volume_element_figure(volume: dict):
    """Monte Carlo, Algorithm 1 and no volume element side by side, with scatter plots."""
    fig, axes = new_figure(5, width=3.6, height=3.6)
    grid = volume["grid"]
    extent = [0, grid.shape[1] * grid.resolution, 0, grid.shape[0] * grid.resolution]
    names = ("monte_carlo", "algorithm1", "no_volume_element")
    titles = ("Monte Carlo (nats)", "Algorithm 1, n = 2 (nats·m)", "no volume element (nats)")
    for ax, name, title in zip(axes[:3], names, titles, strict=True):
        image = ax.imshow(
            np.ma.masked_invalid(volume[name]),
            origin="lower",
            extent=extent,
            cmap="viridis",
            interpolation="nearest",
        )
        ax.set_title(title, fontsize="medium")
        ax.set_xlabel("x (m)")
        fig.colorbar(image, ax=ax, shrink=0.8)
    axes[0].set_ylabel("y (m)")
    mc = volume["monte_carlo"]
    ok = np.isfinite(mc)
    for ax, name in zip(axes[3:], names[1:], strict=True):
        corr = volume["correlation"][name]
        ax.plot(mc[ok], volume[name][ok], ".", ms=2, alpha=0.5)
        ax.set_xlabel("Monte Carlo (nats)")
        ax.set_ylabel(name.replace("_", " "))
        ax.set_title(
            f"Pearson {corr['pearson']:.3f}, Spearman {corr['spearman']:.3f}", fontsize="small"
        )
    return fig
