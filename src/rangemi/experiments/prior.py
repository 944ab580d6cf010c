"""Thesis §5.5: what the prior of unknown space does to the MI surface.

Unknown space gets a rate ``λ = 1/ℓ`` per metre, ``ℓ`` a mean free path
(rangemi's default 3 m), or the customary occupancy ``p = 1/2`` per cell
(``unknown="half"``), which is the rate ``ln 2 / h``: a mean free path of
``h / ln 2``, 1.44 cells *whatever the cell size*. :func:`prior_surfaces`
computes the surface of one map under several priors;
:func:`resolution_dependence` computes one map drawn at two resolutions
under a mean free path and under ``p = 1/2``: the first describes the same
world at both, the second does not.
"""

from __future__ import annotations

import numpy as np

from ..grid import OccupancyGrid
from ..mi.information import mutual_information
from ..progress import as_progress
from .demo import floor_plan
from .surfaces import view_cells

__all__ = [
    "PRIORS",
    "grey_unknown",
    "prior_label",
    "prior_surfaces",
    "refined",
    "resolution_dependence",
]

#: Priors of unknown space compared: mean free paths in metres, and p = 1/2 per cell.
PRIORS = (0.5, 1.0, 3.0, 10.0, "half")

#: The grey level that marks unknown space in the thesis author's maps.
UNKNOWN_GREY = 127


def prior_label(prior) -> str:
    """``"ℓ = 3 m"`` or ``"p = 1/2"``."""
    return "p = 1/2" if prior == "half" else f"ℓ = {prior:g} m"


def grey_unknown(grid, level: int = UNKNOWN_GREY) -> np.ndarray:
    """Cells of a map read with ``values="metre"`` whose grey level is ``level``."""
    return np.rint(grid.vacancy * 255.0) == level


def prior_surfaces(grid, unknown, priors=PRIORS, *, beams: int, progress=None) -> dict:
    """The MI surface of ``grid`` with the cells of ``unknown`` under each prior.

    Returns ``{prior: (grid with that prior, surface)}``.
    """
    progress = as_progress(progress)
    out = {}
    for i, prior in enumerate(priors):
        g = grid.with_unknown(unknown, prior)
        out[prior] = (g, mutual_information(g, beams))
        if progress is not None:
            progress(i + 1, len(priors), prior_label(prior))
    return out


def _block_mean(fine: np.ndarray, factor: int) -> np.ndarray:
    ny, nx = fine.shape[0] // factor, fine.shape[1] // factor
    return fine.reshape(ny, factor, nx, factor).mean(axis=(1, 3))


def refined(grid, factor: int):
    """The same world drawn with cells ``factor`` times smaller: every cell becomes
    ``factor x factor`` cells of its rate per metre (and its known flag)."""
    block = np.ones((factor, factor))
    rate = np.kron(grid.rate, block)
    known = np.kron(grid.known, block).astype(bool)
    return OccupancyGrid(rate, grid.resolution / factor, origin=grid.origin, known=known)


def resolution_dependence(grid=None, factor: int = 2, priors=(3.0, "half"), *, beams: int) -> list:
    """One map at its resolution and ``factor`` times finer (:func:`refined`), under
    each prior of its unknown cells (default map: the demo's floor plan,
    :func:`rangemi.experiments.demo.floor_plan`, at 0.1 m).

    A mean free path is a property of the world: the two drawings give the
    same MI at the same places, up to the discretisation of the sweeps.
    ``p = 1/2`` per cell is a rate ``ln 2 / h``: the finer drawing's unknown
    space is twice as dense, and its MI differs. Per prior: ``mean_mi`` over
    the view cells at each resolution, their ratio, and the median over the
    coarse view cells with an MI above 1 % of the largest (those that see
    unknown space) of the fine surface's block mean over the coarse value.
    """
    grid = floor_plan(0.1) if grid is None else grid
    fine_map = refined(grid, factor)
    rows = []
    for prior in priors:
        coarse = grid.with_unknown(~grid.known, prior)
        fine = fine_map.with_unknown(~fine_map.known, prior)
        mi_c, mi_f = mutual_information(coarse, beams), mutual_information(fine, beams)
        cells_c, cells_f = view_cells(coarse), view_cells(fine)
        seen = cells_c & (mi_c > 0.01 * mi_c[cells_c].max())
        ratio = _block_mean(mi_f, factor)[seen] / mi_c[seen]
        means = [float(mi_c[cells_c].mean()), float(mi_f[cells_f].mean())]
        rows.append(
            {
                "prior": prior,
                "label": prior_label(prior),
                "resolutions_m": [grid.resolution, fine.resolution],
                "unknown_mean_free_path_m": [
                    1.0 / float(coarse.rate[~coarse.known][0]),
                    1.0 / float(fine.rate[~fine.known][0]),
                ],
                "mean_mi": means,
                "mean_ratio_fine_over_coarse": means[1] / means[0],
                "median_cell_ratio_fine_over_coarse": float(np.median(ratio)),
                "cells_compared": int(seen.sum()),
            }
        )
    return rows
