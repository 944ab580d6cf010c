"""Pictures of a real robot's log replayed (:mod:`rangemi.experiments.killian`).

* :func:`log_step_figure` — one step: the map so far around the robot with
  its path, and the MI there with the next best view and where the robot
  actually went next;
* :func:`log_overview_figure` — the map of the whole log, the path, and
  where the drawn steps were.
"""

from __future__ import annotations

import math

import numpy as np

from .maps import new_figure, plot_map

__all__ = ["log_overview_figure", "log_step_figure"]

_PATH = "#d62728"
_VIEW = "#ff7f0e"
_NEXT = "#17becf"


def _arrow(ax, pose, colour, length: float, label=None, marker="o") -> None:
    x, y, yaw = pose
    ax.plot([x], [y], marker=marker, color=colour, markersize=9, markeredgecolor="black",
            linestyle="none", label=label, zorder=5)  # fmt: skip
    ax.annotate(
        "",
        xy=(x + length * math.cos(yaw), y + length * math.sin(yaw)),
        xytext=(x, y),
        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.8},
        zorder=5,
    )


def _limits(ax, grid, mask=None, margin: float = 5.0) -> None:
    """Axes limits: the grid, or the box of ``mask``'s cells plus ``margin`` metres."""
    x0, y0 = grid.origin
    w, h = grid.extent
    if mask is None or not mask.any():
        ax.set_xlim(x0, x0 + w)
        ax.set_ylim(y0, y0 + h)
        return
    rows, cols = np.nonzero(mask)
    r = grid.resolution
    ax.set_xlim(x0 + r * cols.min() - margin, x0 + r * (cols.max() + 1) + margin)
    ax.set_ylim(y0 + r * rows.min() - margin, y0 + r * (rows.max() + 1) + margin)


def _information(ax, grid, values, label: str) -> None:
    """The map in grey with ``values`` (NaN: not shown) coloured over it."""
    plot_map(grid, ax)
    x0, y0 = grid.origin
    w, h = grid.extent
    shown = np.ma.masked_invalid(np.asarray(values, dtype=np.float64))
    image = ax.imshow(
        shown, origin="lower", extent=[x0, x0 + w, y0, y0 + h], interpolation="nearest"
    )
    ax.figure.colorbar(image, ax=ax, label=label, shrink=0.85)


def log_step_figure(step, path_so_far, path_ahead):
    """The map so far and the MI at one step of a replayed log.

    Parameters
    ----------
    step : rangemi.experiments.killian.KillianStep
        A step with its ``window`` and ``information`` kept.
    path_so_far : ndarray, shape (N, 3)
        The poses up to the step.
    path_ahead : ndarray, shape (M, 3)
        The poses from the step to the next one.

    Returns
    -------
    matplotlib.figure.Figure
    """
    grid, mi = step.window, step.information
    if grid is None or mi is None:
        raise ValueError("this step kept no window: pass its number in keep= to killian_run")
    fig, (left, right) = new_figure(2, width=4.6, height=4.0)
    plot_map(grid, left, title=f"map after {step.scan} scans")
    so_far = np.asarray(path_so_far)
    left.plot(so_far[:, 0], so_far[:, 1], color=_PATH, lw=0.8, label="path so far")
    _arrow(left, step.pose, _PATH, 3.0, marker="^")
    left.legend(loc="lower left", fontsize="x-small", framealpha=0.85)
    _limits(left, grid)
    _information(right, grid, mi, "MI (nats·m)")
    right.set_title("MI of a 180° scan (best yaw)")
    ahead = np.asarray(path_ahead)
    right.plot(ahead[:, 0], ahead[:, 1], color=_NEXT, lw=1.2, ls="--")
    _arrow(right, step.view, _VIEW, 3.0, label="next best view", marker="*")
    _arrow(right, step.next_pose, _NEXT, 3.0, label="where it went next")
    right.legend(loc="lower left", fontsize="x-small", framealpha=0.85)
    _limits(right, grid)
    fig.suptitle(
        f"scan {step.scan}: the robot's next pose ranks at the "
        f"{100 * step.percentile:.0f}th percentile of the reachable cells' MI; "
        f"{step.distance:.0f} m from the next best view",
        fontsize="small",
    )
    return fig


def log_overview_figure(grid, poses, steps=()):
    """The map of a whole log, the robot's path, and where ``steps`` were.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows, cols = np.nonzero(grid.known)
    ny = rows.max() - rows.min() + 1 if rows.size else grid.shape[0]
    nx = cols.max() - cols.min() + 1 if cols.size else grid.shape[1]
    fig, (ax,) = new_figure(1, width=5.6 * min(max(nx / ny, 0.7), 1.6), height=5.6)
    plot_map(grid, ax, title=f"the whole log: {len(poses)} scans")
    poses = np.asarray(poses)
    ax.plot(poses[:, 0], poses[:, 1], color=_PATH, lw=0.5, label="path")
    if steps:
        xs, ys = zip(*[step.pose[:2] for step in steps], strict=True)
        scans = ", ".join(str(step.scan) for step in steps)
        ax.plot(xs, ys, "o", color=_VIEW, markeredgecolor="black", markersize=6,
                linestyle="none", label=f"drawn: after scans {scans}")  # fmt: skip
    ax.legend(loc="lower right", fontsize="small", framealpha=0.85)
    _limits(ax, grid, grid.known)
    return fig
