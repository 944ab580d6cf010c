"""Pictures of maps and surfaces, and the figure helpers every picture uses.

matplotlib is imported inside the functions, and figures are drawn on
their own Agg canvas (:func:`new_figure`: no pyplot, no global backend
switch), so importing :mod:`rangemi` or :mod:`rangemi.viz` has no side
effects and works without a display. Pass ``ax=`` to draw into an existing
matplotlib axes instead; :func:`save_figure` writes any figure.

Maps are drawn in the map frame with row 0 at the bottom (the ROS
convention), axes in metres from the grid's origin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..grid import check_grid

__all__ = [
    "OCCUPIED_COLOUR",
    "UNKNOWN_COLOUR",
    "bounds_side_by_side",
    "map_and_surface",
    "new_figure",
    "palette_png",
    "plot_map",
    "plot_surface",
    "save_figure",
    "surfaces_row",
]

#: How occupied cells are drawn over a surface.
OCCUPIED_COLOUR = "black"
#: Unknown cells: a light grey-blue wash, hatched on surfaces.
UNKNOWN_COLOUR = "#a9b8c8"
_UNKNOWN_HATCH = "////"


def new_figure(
    columns: int = 1, *, rows: int = 1, width: float = 6.0, height: float = 5.0, sharex=False
):
    """A matplotlib Figure on its own Agg canvas and its axes.

    Parameters
    ----------
    columns, rows : int
        The grid of axes; the figure is ``width * columns`` by
        ``height * rows`` inches.
    sharex : bool
        Whether the axes share their x axis.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        Row by row.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * columns, height * rows), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.subplots(rows, columns, sharex=sharex, squeeze=False)
    return fig, list(grid.ravel())


def _axes(ax):
    if ax is None:
        _, (ax,) = new_figure(1)
    return ax


def _check_2d(grid) -> None:
    check_grid(grid)
    if grid.ndim != 2:
        raise ValueError(
            f"only 2-D maps can be drawn, this one is {grid.ndim}-D; draw a slice "
            "(e.g. OccupancyGrid(grid.rate[k], grid.resolution))"
        )


def _extent(grid) -> list[float]:
    x0, y0 = grid.origin
    width, height = grid.extent
    return [x0, x0 + width, y0, y0 + height]


def _label_axes(ax, grid, title) -> None:
    frame = " (map frame)" if grid.yaw != 0.0 else ""
    ax.set_xlabel(f"x (m){frame}")
    ax.set_ylabel(f"y (m){frame}")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)


def _overlay(ax, mask: np.ndarray, colour, extent, alpha: float = 1.0) -> None:
    """Paint the cells of ``mask`` in ``colour`` (others transparent) over the axes."""
    from matplotlib.colors import to_rgba

    rgba = np.zeros((*mask.shape, 4))
    rgba[mask] = to_rgba(colour, alpha)
    ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest")


def _legend(ax, occupied: bool, unknown: bool, hatched: bool) -> None:
    from matplotlib.patches import Patch

    handles = []
    if occupied:
        handles.append(Patch(facecolor=OCCUPIED_COLOUR, edgecolor="none", label="occupied"))
    if unknown:
        handles.append(
            Patch(
                facecolor=UNKNOWN_COLOUR,
                edgecolor="0.25" if hatched else "none",
                hatch=_UNKNOWN_HATCH if hatched else None,
                label="unknown",
            )
        )
    if handles:
        ax.legend(handles=handles, loc="upper right", fontsize="small", framealpha=0.85)


def plot_map(grid, ax=None, *, title: str | None = None):
    """Draw an occupancy map: free white, occupied black, levels grey, unknown tinted.

    Parameters
    ----------
    grid : OccupancyGrid
        A 2-D map (indexed ``[y, x]``, row 0 at the origin, drawn at the bottom).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure on an Agg canvas by default.
    title : str, optional
        The axes' title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _check_2d(grid)
    ax = _axes(ax)
    extent = _extent(grid)
    shade = 1.0 - grid.occupancy
    ax.imshow(
        shade,
        cmap="gray",
        vmin=0.0,
        vmax=1.0,
        origin="lower",
        extent=extent,
        interpolation="nearest",
    )
    unknown = ~grid.known
    if unknown.any():
        _overlay(ax, unknown, UNKNOWN_COLOUR, extent)
    _legend(ax, occupied=False, unknown=bool(unknown.any()), hatched=False)
    _label_axes(ax, grid, title)
    return ax


def plot_surface(
    values,
    grid,
    ax=None,
    *,
    title: str | None = None,
    colorbar: bool = True,
    label: str = "mutual information (nats·m)",
    cmap: str = "viridis",
):
    """Draw a per-cell surface (e.g. MI) over a map, occupied and unknown cells marked.

    Occupied cells (``rate = inf``) are drawn black over the surface; unknown
    cells keep their value's colour under a hatched grey wash, so the two are
    told apart at a glance. The colour scale spans the values of the cells
    that are not occupied; NaN values are left blank.

    Parameters
    ----------
    values : array_like, shape ``grid.shape``
        One number per cell, indexed ``[y, x]`` like the grid.
    grid : OccupancyGrid
        The 2-D map the values belong to.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure on an Agg canvas by default.
    title : str, optional
        The axes' title.
    colorbar : bool, optional
        Add a colour bar labelled ``label`` (default True).
    label : str, optional
        The colour bar's label.
    cmap : str, optional
        A matplotlib colour map name.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _check_2d(grid)
    surface = np.asarray(values, dtype=np.float64)
    if surface.shape != grid.shape:
        raise ValueError(f"values have shape {surface.shape}, the map {grid.shape}")
    ax = _axes(ax)
    extent = _extent(grid)
    occupied = np.isinf(grid.rate)
    unknown = ~grid.known & ~occupied
    shown = np.ma.masked_array(surface, mask=occupied | ~np.isfinite(surface))
    image = ax.imshow(shown, cmap=cmap, origin="lower", extent=extent, interpolation="nearest")
    if occupied.any():
        _overlay(ax, occupied, OCCUPIED_COLOUR, extent)
    if unknown.any():
        _overlay(ax, unknown, UNKNOWN_COLOUR, extent, alpha=0.45)
        x0, x1, y0, y1 = extent
        h = grid.resolution
        xs = np.linspace(x0 + h / 2, x1 - h / 2, grid.shape[1])
        ys = np.linspace(y0 + h / 2, y1 - h / 2, grid.shape[0])
        hatch = ax.contourf(
            xs,
            ys,
            unknown.astype(float),
            levels=[0.5, 1.5],
            colors="none",
            hatches=[_UNKNOWN_HATCH],
        )
        hatch.set_edgecolor("0.25")
        hatch.set_linewidth(0.0)
    if colorbar:
        ax.figure.colorbar(image, ax=ax, label=label, shrink=0.9)
    _legend(ax, occupied=bool(occupied.any()), unknown=bool(unknown.any()), hatched=True)
    _label_axes(ax, grid, title)
    return ax


def map_and_surface(
    grid,
    values,
    *,
    map_title: str = "map",
    surface_title: str | None = None,
    label: str = "mutual information (nats·m)",
):
    """A figure with the map (left) and a surface over it (right).

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_2d(grid)
    ny, nx = grid.shape
    height = 4.0
    width = height * min(max(nx / ny, 0.6), 2.5) + 0.8  # room for labels and a colour bar
    fig, (left, right) = new_figure(2, width=width, height=height)
    plot_map(grid, left, title=map_title)
    plot_surface(values, grid, right, title=surface_title, label=label)
    return fig


def bounds_side_by_side(
    lower,
    upper,
    grid,
    given=(),
    *,
    title: str | None = None,
    label: str = "mutual information (nats·m)",
):
    """Lower and upper bounds of the conditional MI side by side, on one colour scale,
    with the given scan positions (world metres) marked.

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_2d(grid)
    ny, nx = grid.shape
    height = 4.0
    width = height * min(max(nx / ny, 0.6), 2.5) + 0.8
    fig, (left, right) = new_figure(2, width=width, height=height)
    for ax, values, name in ((left, lower, "lower bound"), (right, upper, "upper bound")):
        plot_surface(values, grid, ax, title=name, label=label)
        for image in ax.get_images()[:1]:
            finite = np.asarray(upper)[np.isfinite(upper)]
            image.set_clim(0.0, float(finite.max()) if finite.size else 1.0)
        if len(given):
            pts = np.asarray(given, dtype=float).reshape(-1, 2)
            ax.plot(pts[:, 0], pts[:, 1], "r*", markersize=10, label="given scans")
    if title:
        fig.suptitle(title)
    return fig


def surfaces_row(
    grid,
    surfaces,
    titles,
    *,
    label: str = "mutual information (nats·m)",
    marks=None,
    mark_label: str = "best view",
    grids=None,
):
    """A figure with several surfaces over one map side by side, each its own colour scale.

    Parameters
    ----------
    grid : OccupancyGrid
        The 2-D map.
    surfaces : sequence of array_like
        One per panel, shaped like the grid.
    titles : sequence of str
        One per panel.
    label : str, optional
        The colour bars' label.
    marks : sequence of (x, y) or None, optional
        One world position (metres) per panel to mark with a red star
        (None: no mark on that panel).
    mark_label : str, optional
        The legend entry of the marks.
    grids : sequence of OccupancyGrid, optional
        One map per panel when they differ (e.g. in which cells are unknown);
        default ``grid`` for every panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_2d(grid)
    if len(surfaces) != len(titles) or not surfaces:
        raise ValueError(f"give one title per surface, got {len(surfaces)} and {len(titles)}")
    ny, nx = grid.shape
    height = 3.6
    width = height * min(max(nx / ny, 0.6), 2.5) + 0.9
    fig, axes = new_figure(len(surfaces), width=width, height=height)
    fig.get_layout_engine().set(h_pad=0.08)  # room for the titles of equal-aspect panels
    marks = [None] * len(surfaces) if marks is None else list(marks)
    grids = [grid] * len(surfaces) if grids is None else list(grids)
    panels = zip(np.atleast_1d(axes), surfaces, titles, marks, grids, strict=True)
    for ax, values, title, mark, panel_grid in panels:
        plot_surface(values, panel_grid, ax, title=title, label=label)
        if mark is not None:
            (star,) = ax.plot(*mark, "r*", markersize=11, markeredgecolor="white")
            legend = ax.get_legend()
            handles = [] if legend is None else list(legend.legend_handles)
            names = [] if legend is None else [t.get_text() for t in legend.get_texts()]
            ax.legend(
                [*handles, star],
                [*names, mark_label],
                loc="upper right",
                fontsize="small",
                framealpha=0.85,
            )
    return fig


def palette_png(path) -> Path:
    """Rewrite a PNG with a 256-colour palette (no dithering): a third to a fifth of
    the bytes for pictures of surfaces, which hold few distinct colours per region."""
    from PIL import Image

    path = Path(path)
    with Image.open(path) as image:
        rgb = image.convert("RGB")
    rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
        path, optimize=True
    )
    return path


def save_figure(fig, path, *, dpi: int = 150) -> Path:
    """Write a figure to ``path`` (format from the suffix: .png, .pdf, .svg, ...).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (e.g. ``ax.figure``).
    path : str or Path
        The file; it is replaced if it exists (an explicit request).
    dpi : int, optional
        Resolution of raster formats.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    ValueError
        The suffix names no format matplotlib can write.
    FileNotFoundError
        The folder does not exist.
    """
    path = Path(path)
    formats = fig.canvas.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in formats:
        raise ValueError(
            f"cannot write a figure as {path.name!r}; use one of "
            f"{', '.join('.' + f for f in sorted(formats))}"
        )
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist; create it first")
    fig.savefig(path, dpi=dpi)
    return path
