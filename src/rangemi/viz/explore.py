"""Pictures of exploration runs: the final map with the path (thesis Fig. 5-8),
entropy and coverage against distance (Fig. 5-7), and planner comparisons.

Every function returns a matplotlib Figure on its own canvas
(:func:`rangemi.viz.new_figure`: no pyplot, no backend switch); write it with
:func:`rangemi.viz.save_figure`. Nothing here changes a result.
"""

from __future__ import annotations

import numpy as np

from .maps import new_figure

__all__ = ["compare_figure", "curves_figure", "resample_curve", "run_figure"]


def _map_image(grid, world):
    """RGB picture of a map: free white, occupied black, unknown grey; world walls faint."""
    img = np.full((*grid.shape, 3), 0.62)
    known = grid.known
    p = grid.occupancy
    shade = 1.0 - p[known]
    img[known] = shade[:, None]
    if world is not None:
        unseen_wall = world.occupied & ~known
        img[unseen_wall] = (0.45, 0.45, 0.5)
    return img


def run_figure(result):
    """The final map of a run, the path followed, the start and the goals.

    Parameters
    ----------
    result : ExplorationResult
        From :func:`rangemi.explore.explore`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    grid, world = result.grid, result.world
    ox, oy = grid.origin
    ex, ey = grid.extent
    fig, (ax,) = new_figure(1, width=6.5, height=6.5 * ey / ex + 0.6)
    ax.imshow(
        _map_image(grid, world),
        origin="lower",
        extent=(ox, ox + ex, oy, oy + ey),
        interpolation="nearest",
    )
    traj = result.trajectory
    if len(traj):
        ax.plot(traj[:, 0], traj[:, 1], color="tab:blue", lw=1.2, label="path")
        ax.plot(*traj[0], "o", color="tab:green", ms=7, label="start")
        ax.plot(*traj[-1], "s", color="tab:red", ms=6, label="end")
    goals = np.array([g["position"] for g in result.goals]) if result.goals else np.empty((0, 2))
    if len(goals):
        ax.plot(goals[:, 0], goals[:, 1], "x", color="tab:orange", ms=5, label="goals")
    s = result.summary
    ax.set_title(
        f"{s['world']} - {s['planner']}: {s['distance']:.1f} m, coverage {s['coverage']:.1%}",
        fontsize=10,
    )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    return fig


def curves_figure(result):
    """Map entropy (nats) and coverage against distance travelled (metres): a Figure."""
    log = result.log
    fig, (a1, a2) = new_figure(1, rows=2, width=6.5, height=2.75, sharex=True)
    a1.plot(log["distance"], log["entropy"], color="tab:blue")
    a1.set_ylabel("map entropy (nats)")
    a2.plot(log["distance"], 100 * log["coverage"], color="tab:green")
    a2.axhline(100 * result.config.coverage_target, color="grey", lw=0.8, ls="--")
    a2.set_ylabel("coverage (%)")
    a2.set_xlabel("distance travelled (m)")
    a1.set_title(f"{result.summary['world']} - {result.summary['planner']}", fontsize=10)
    return fig


def resample_curve(distance, values, grid):
    """``values`` (a step curve over ``distance``) at the distances ``grid``; after
    the run ended, its last value holds."""
    distance = np.asarray(distance, dtype=float)
    values = np.asarray(values, dtype=float)
    idx = np.searchsorted(distance, grid, side="right") - 1
    return values[np.clip(idx, 0, len(values) - 1)]


def compare_figure(runs, *, column: str = "entropy", title: str = ""):
    """Mean (line) and spread (min-max band) of ``column`` against distance, per planner.

    Parameters
    ----------
    runs : dict of str -> list of dict
        Planner name -> logs (each a dict with ``distance`` and ``column`` arrays).
        Curves are normalised by their first value when ``column`` is
        ``"entropy"`` so that several worlds and starts share one scale.
    column : {"entropy", "coverage"}
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,) = new_figure(1, width=7, height=4.5)
    top = max(float(np.max(log["distance"])) for logs in runs.values() for log in logs)
    grid = np.linspace(0.0, top, 400)
    for name, logs in runs.items():
        curves = []
        for log in logs:
            v = np.asarray(log[column], dtype=float)
            if column == "entropy":
                v = v / v[0]
            elif column == "coverage":
                v = 100 * v
            curves.append(resample_curve(log["distance"], v, grid))
        curves = np.array(curves)
        (line,) = ax.plot(grid, curves.mean(axis=0), label=f"{name} (n={len(curves)})")
        ax.fill_between(
            grid, curves.min(axis=0), curves.max(axis=0), alpha=0.2, color=line.get_color()
        )
    ax.set_xlabel("distance travelled (m)")
    ax.set_ylabel("entropy / initial entropy" if column == "entropy" else "coverage (%)")
    ax.set_title(title or f"{column} vs distance", fontsize=10)
    ax.legend(fontsize=8)
    return fig
