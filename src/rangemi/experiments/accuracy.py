"""Accuracy of Algorithm 1 and the volume element (thesis §5.2 and §5.3).

1. Algorithm 1 along single beams against direct numerical integration of
   ``h(Z) − h(Z|M)`` (Theorem 3.1/3.2) with the volume element ``r^{n−1}``,
   for n = 1, 2, 3: a table of relative errors. The quadrature
   (``scipy.integrate.quad`` per cell of the piecewise exponential range
   density, substituted to ``τ = λu`` so that opaque cells are smooth) does
   not share code with the recursion.
2. The volume element (Fig. 5-3): on one small map, the Monte Carlo expected
   information gain (sampled maps, simulated scans) against Algorithm 1
   (n = 2) and against the same per-beam sum without the volume element,
   with their correlations over the cells a robot could stand in.
"""

from __future__ import annotations

import itertools
import json
import math
import warnings
from pathlib import Path

import numpy as np
from scipy.integrate import IntegrationWarning, quad
from scipy.stats import spearmanr

from ..baselines import monte_carlo, no_volume_element
from ..grid import OccupancyGrid
from ..mi.information import beam_mutual_information, mutual_information

__all__ = [
    "OPTICAL_DEPTHS",
    "beam_quadrature",
    "demo_room",
    "optical_depth_sweep",
    "quadrature_table",
    "volume_element",
    "write_accuracy",
    "write_volume_element",
]


#: Beams whose MI is below this (nats; e.g. free space then a wall) count by absolute error.
MEANINGFUL_MI = 1e-9


def _integrate(f, a: float, b: float, epsabs: float) -> float:
    """``∫_a^b f`` to 1e-13 relative or ``epsabs``; where rounding keeps quad from
    that (a piece whose integrand changes sign), to 100 times ``epsabs``."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", IntegrationWarning)
        try:
            return quad(f, a, b, epsabs=epsabs, epsrel=1e-13, limit=200)[0]
        except IntegrationWarning:
            pass
    return quad(f, a, b, epsabs=100.0 * epsabs, epsrel=1e-13, limit=200)[0]


def beam_quadrature(rates, widths, dimension: int, noise_rate: float, *, terms: bool = False):
    """MI (nats·m^(n−1), per unit dθ) of one beam by numerical integration.

    ``rates`` λ per metre (``inf`` = occupied, clipped to Λ), ``widths`` in
    metres, from the sensor outward; an occupied wall (rate Λ) lies beyond.
    ``MI = h(Z) − h(Z|M) = −∫ f ln f r^{n−1} dr − (1 − ln Λ) ∫ f r^{n−1} dr``,
    the second term being ``h(Z|M)`` for the barely distorted noise
    ``Λ e^{−Λr}``. The two are integrated as one integrand per cell,
    ``t e^{−τ} r^{n−1} (τ − 1 − ln t + ln(Λ/λ))`` in ``τ = λu`` (``t`` the
    probability of reaching the cell), so that nearly free cells (``λw`` down
    to 1e-12), whose MI is a tiny difference of two entropy terms of order
    ``ln Λ``, lose no digits to cancellation; the wall's piece, whose terms
    cancel to ``−t ln t``, is integrated in closed form.

    With ``terms=True`` returns ``(MI, |h(Z)| + |h(Z|M)|)``: the size of the
    entropy terms, the scale that rounding errors of any method are relative to.
    """
    n1 = dimension - 1
    log_t = 0.0  # log probability of reaching the current cell
    start = 0.0
    mi = 0.0
    h_z = 0.0
    moment = 0.0
    log_noise = math.log(noise_rate)
    pieces = [*zip(rates, widths, strict=True), (math.inf, math.inf)]
    for rate, width in pieces:
        lam = min(float(rate), noise_rate)
        if lam == 0.0:
            start += width
            continue
        x = lam * width
        if log_t < -745.0:
            break
        t = math.exp(log_t)
        log_l = math.log(lam)
        if math.isinf(width):  # the wall: in closed form (its terms cancel to -t ln t)
            wall = sum(  # (k+1)! - k! (1 + ln t + ln(λ/Λ)), summed small terms first
                math.comb(n1, k)
                * start ** (n1 - k)
                * lam**-k
                * math.factorial(k)
                * (k - (log_l - log_noise) - log_t)
                for k in range(n1 + 1)
            )
            mi += t * wall
            if terms:
                moments = [math.comb(n1, k) * start ** (n1 - k) * lam**-k for k in range(n1 + 1)]
                mass = sum(m * math.factorial(k) for k, m in enumerate(moments))
                h_z -= t * sum(
                    m * ((log_t + log_l) * math.factorial(k) - math.factorial(k + 1))
                    for k, m in enumerate(moments)
                )
                moment += t * mass
            break

        def radius(tau, s=start, lam=lam):
            return (s + tau / lam) ** n1

        def info(tau, t=t, shift=-1.0 - log_t + log_noise - log_l):
            return t * math.exp(-tau) * (tau + shift) * radius(tau)

        def ent(tau, t=t, log_t=log_t, log_l=log_l):
            return -t * math.exp(-tau) * (log_t + log_l - tau) * radius(tau)

        def mass(tau, t=t):
            return t * math.exp(-tau) * radius(tau)

        # tolerances: 1e-13 relative, or 1e-15 of the integrand's size over the piece
        size = t * min(x, 1.0) * (start + width) ** n1
        shift = abs(log_noise - log_l - log_t) + 1.0
        cuts = [0.0] + [c for c in (1.0, 10.0, 50.0) if c < x] + [min(x, 800.0)]
        for a, b in itertools.pairwise(cuts):
            mi += _integrate(info, a, b, 1e-15 * size * shift)
            if terms:
                h_z += _integrate(ent, a, b, 1e-15 * size * shift)
                moment += _integrate(mass, a, b, 1e-15 * size)
        log_t -= x
        start += width
    if terms:
        return mi, abs(h_z) + abs((1.0 - log_noise) * moment)
    return mi


def _random_beam(rng, cells: int):
    kind = rng.integers(0, 4, cells)
    rate = np.where(kind == 0, 0.0, rng.uniform(0.05, 20.0, cells))
    rate = np.where(kind == 1, 1.0 / 3.0, rate)  # unknown space, mean free path 3 m
    rate[rng.random(cells) < 0.05] = np.inf
    rate[0] = min(rate[0], 1.0)  # the sensor does not stand inside a wall
    widths = rng.uniform(0.01, 0.14, cells)
    return rate, widths


def _error_row(samples, dimension: int, noise_rate: float) -> dict:
    """Errors of Algorithm 1 against :func:`beam_quadrature` over the beams ``samples``."""
    errors, values, scales = [], [], []
    for rate, widths in samples:
        exact, scale = beam_quadrature(rate, widths, dimension, noise_rate, terms=True)
        ours = beam_mutual_information(
            np.exp(-rate), widths, dimension=dimension, noise_rate=noise_rate
        )[0]
        errors.append(abs(ours - exact))
        values.append(exact)
        scales.append(scale)
    errors, values = np.array(errors), np.abs(values)
    informative = values > MEANINGFUL_MI
    rel = errors[informative] / values[informative]
    return {
        "dimension": dimension,
        "noise_rate": noise_rate,
        "beams": len(samples),
        "max_abs_error": float(errors.max()),
        "max_rel_error": float(rel.max()) if rel.size else 0.0,
        "median_rel_error": float(np.median(rel)) if rel.size else 0.0,
        "max_error_of_entropy": float((errors / np.array(scales)).max()),
        "mean_mi": float(values.mean()),
    }


def quadrature_table(
    *, beams: int = 12, cells: int = 25, seed: int = 0, noise_rates=(1e3, 9e100)
) -> list[dict]:
    """Relative error of Algorithm 1 against quadrature, per dimension and Λ.

    Returns one dict per (dimension, Λ): ``dimension``, ``noise_rate``,
    ``beams``, ``max_abs_error`` (nats·m^(n−1)), ``max_rel_error`` and
    ``median_rel_error`` (over beams with MI above :data:`MEANINGFUL_MI`),
    ``mean_mi``.
    """
    rng = np.random.default_rng(seed)
    samples = [_random_beam(rng, cells) for _ in range(beams)]
    return [
        _error_row(samples, dimension, noise_rate)
        for noise_rate in noise_rates
        for dimension in (1, 2, 3)
    ]


#: Decades of the optical depth ``λw`` of one cell swept by :func:`optical_depth_sweep`.
OPTICAL_DEPTHS = tuple(10.0**e for e in range(-12, 4))


def optical_depth_sweep(
    *,
    depths=OPTICAL_DEPTHS,
    beams: int = 6,
    cells: int = 12,
    seed: int = 0,
    noise_rates=(9e100,),
) -> list[dict]:
    """Errors of Algorithm 1 against quadrature on beams whose cells all have one ``λw``.

    For each optical depth ``λw`` of :data:`OPTICAL_DEPTHS` (1e-12: nearly
    free cells, where the recursion's series take over; 1e3: opaque ones),
    ``beams`` random beams of ``cells`` cells of random widths (1-14 cm, wider
    where ``λw > 5`` so that ``λ = λw / w`` stays below 500 per metre, whose
    vacancy ``e^{−λ}`` is still a float), an occupied wall beyond; per
    dimension n = 1, 2, 3 and Λ the row of :func:`quadrature_table` plus
    ``lambda_w``.
    """
    rng = np.random.default_rng(seed)
    rows = []
    for depth in depths:
        samples = []
        base = max(0.01, depth / 500.0)  # λ <= 500 per metre: its vacancy is a float
        for _ in range(beams):
            widths = rng.uniform(base, 14.0 * base, cells)
            samples.append((depth / widths, widths))
        for noise_rate in noise_rates:
            for dimension in (1, 2, 3):
                rows.append({"lambda_w": depth, **_error_row(samples, dimension, noise_rate)})
    return rows


def demo_room(side: int = 40, resolution: float = 0.1, seed: int = 0):
    """A small generated map: walls, a door, a few boxes, the far part unknown.

    Occupied walls around and across the middle (with a door), a few random
    boxes, the left part known free, the right third unknown (prior: the
    default mean free path).
    """
    rng = np.random.default_rng(seed)
    p = np.zeros((side, side))
    p[0, :] = p[-1, :] = p[:, 0] = p[:, -1] = 1.0
    mid = side // 2
    p[:, mid] = 1.0
    door = slice(side // 3, side // 3 + max(2, side // 8))
    p[door, mid] = 0.0
    for _ in range(max(1, side // 10)):
        y, x = rng.integers(2, side - 5, 2)
        p[y : y + 3, x : x + 3] = 1.0
    p[1:-1, 2 * side // 3 : -1] = np.nan
    return OccupancyGrid.from_occupancy(p, resolution)


def _pearson(a, b) -> float:
    return float(np.corrcoef(a, b)[0, 1])


def _spearman(a, b) -> float:
    return float(spearmanr(a, b).statistic)


def volume_element(grid=None, *, beams: int = 200, samples: int = 200, seed: int = 0) -> dict:
    """Monte Carlo vs Algorithm 1 vs no volume element on one map (Fig. 5-3).

    Returns a dict with the three surfaces (``monte_carlo``, ``algorithm1``,
    ``no_volume_element``; shaped like the grid, NaN at occupied cells), the
    Monte Carlo standard errors, the grid, and the Pearson and Spearman
    correlations of each method with Monte Carlo over the cells that are not
    certainly occupied.
    """
    grid = demo_room(seed=seed) if grid is None else grid
    mc, mc_err = monte_carlo(grid, beams, samples, seed, return_error=True)
    alg1 = mutual_information(grid, beams)
    nve = no_volume_element(grid, beams)
    free = grid.occupancy < 1.0
    out = {"grid": grid, "monte_carlo_error": mc_err, "correlation": {}}
    for name, values in (("monte_carlo", mc), ("algorithm1", alg1), ("no_volume_element", nve)):
        shown = values.astype(float).copy()
        shown[~free] = np.nan
        out[name] = shown
    for name, values in (("algorithm1", alg1), ("no_volume_element", nve)):
        out["correlation"][name] = {
            "pearson": _pearson(mc[free], values[free]),
            "spearman": _spearman(mc[free], values[free]),
        }
    out["settings"] = {
        "beams": beams,
        "samples": samples,
        "seed": seed,
        "shape": list(grid.shape),
        "resolution": grid.resolution,
    }
    return out


def write_volume_element(volume: dict, out_dir) -> Path:
    """Write the surfaces of :func:`volume_element` (and the map's occupancy) to
    ``out_dir/volume_element.npz``; returns the path."""
    npz = Path(out_dir) / "volume_element.npz"
    np.savez_compressed(
        npz,
        monte_carlo=volume["monte_carlo"],
        monte_carlo_error=volume["monte_carlo_error"],
        algorithm1=volume["algorithm1"],
        no_volume_element=volume["no_volume_element"],
        occupancy=volume["grid"].occupancy,
    )
    return npz


def write_accuracy(table: list[dict], volume: dict, out_dir) -> list[Path]:
    """Write ``accuracy_quadrature.csv``, ``volume_element.npz`` and ``accuracy.json``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv = out_dir / "accuracy_quadrature.csv"
    keys = [
        "dimension",
        "noise_rate",
        "beams",
        "max_abs_error",
        "max_rel_error",
        "median_rel_error",
        "mean_mi",
    ]
    lines = [",".join(keys)] + [",".join(f"{row[k]:.6g}" for k in keys) for row in table]
    csv.write_text("\n".join(lines) + "\n")
    npz = write_volume_element(volume, out_dir)
    js = out_dir / "accuracy.json"
    js.write_text(
        json.dumps(
            {
                "quadrature": table,
                "volume_element": {
                    "correlation": volume["correlation"],
                    "settings": volume["settings"],
                },
            },
            indent=2,
        )
        + "\n"
    )
    return [csv, npz, js]
