"""Slow, independent references for the baselines, written from their definitions.

Nothing here shares code with ``rangemi.baselines`` except the ray traversal
(``trace2d``/``trace3d``) and, for the whole-map twins, the per-beam API that
the other references check.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import rel_entr
from scipy.stats import norm

from rangemi.geometry import beam_directions
from rangemi.kernels.raycast import trace2d, trace3d

#: Cells a beam crosses for less than this (cell units) are corner touches.
CORNER = 1e-9


def bernoulli_kl(a, b):
    """KL divergence (nats) of Bernoulli(a) from Bernoulli(b).

    ``a`` and ``b`` are ``(p, 1 - p)`` pairs, so that probabilities near 1
    keep the digits of their complements.
    """
    return float(rel_entr(a[0], b[0]) + rel_entr(a[1], b[1]))


def prior(o):
    """The pair ``(o, 1 - o)`` of a cell's prior."""
    return (o, 1.0 - o)


def posterior(o, delta):
    """The pair ``(o', 1 - o')`` after multiplying the odds of ``o`` by ``delta``."""
    d = o * delta + (1.0 - o)
    return (o * delta / d, (1.0 - o) / d)


def first_hit(o):
    """``P(e_j)`` for j = 1..n (first hit in cell j) and ``P(e_0)`` (no hit)."""
    o = np.asarray(o, dtype=float)
    reach = np.concatenate(([1.0], np.cumprod(1.0 - o)))
    return o * reach[:-1], reach[-1]


def fsmi_expected_gain(o, edges, sigma, delta_occ, delta_emp):
    """Expected information gain of the inverse-sensor-model update of one beam.

    The first hit is in cell j with probability ``P(e_j)``; the reading falls
    in cell k with the mass of ``N(centre_j, σ²)`` over cell k (k = j when
    σ = 0); the update makes cells before k empty (odds × δ_emp) and cell k
    occupied (odds × δ_occ); the gain is the sum of the cells' KL divergences
    from their priors.
    """
    o = np.asarray(o, dtype=float)
    n = o.size
    prob, _ = first_hit(o)
    centre = 0.5 * (edges[:-1] + edges[1:])
    total = 0.0
    for j in range(n):
        if sigma == 0.0:
            readings = [(j, 1.0)]
        else:
            readings = [
                (k, norm.cdf(edges[k + 1], centre[j], sigma) - norm.cdf(edges[k], centre[j], sigma))
                for k in range(n)
            ]
        for k, mass in readings:
            gain = bernoulli_kl(posterior(o[k], delta_occ), prior(o[k]))
            gain += sum(bernoulli_kl(posterior(o[i], delta_emp), prior(o[i])) for i in range(k))
            total += prob[j] * mass * gain
    return total


def csqmi_enumerated(o, edges, sigma, points=6001):
    """CS-QMI of one beam by enumerating all 2^n maps and integrating over z.

    ``I = ln ∫Σ_m p(m,z)² + ln ∫Σ_m p(m)² p(z)² - 2 ln ∫Σ_m p(m,z) p(m) p(z)``,
    with ``p(z|m) = N(z; μ_e(m), σ²)``, e(m) the first occupied cell of map m
    (its centre) or, with none, the end of the beam. The z integrals are
    trapezoid sums on a fine grid (spectrally accurate for Gaussians).
    """
    o = np.asarray(o, dtype=float)
    n = o.size
    maps = ((np.arange(2**n)[:, None] >> np.arange(n)) & 1).astype(bool)
    p_map = np.prod(np.where(maps, o, 1.0 - o), axis=1)
    centre = 0.5 * (edges[:-1] + edges[1:])
    hit = maps.any(axis=1)
    mean = np.where(hit, centre[np.argmax(maps, axis=1)], edges[-1])
    z = np.linspace(mean.min() - 12 * sigma, mean.max() + 12 * sigma, points)
    joint = p_map[:, None] * norm.pdf(z[None, :], mean[:, None], sigma)
    p_z = joint.sum(axis=0)
    a = np.trapezoid((joint**2).sum(axis=0), z)
    b = np.trapezoid((p_map**2).sum() * p_z**2, z)
    c = np.trapezoid((joint * p_map[:, None]).sum(axis=0) * p_z, z)
    return math.log(a) + math.log(b) - 2.0 * math.log(c)


def beam_cells(grid_shape, start, direction, reach=np.inf):
    """Flat indices and widths (cells) of a beam from ``start`` (cell coordinates),
    ``reach`` cells long at most."""
    cap = sum(grid_shape) + 4
    idx = np.empty(cap, dtype=np.int64)
    w = np.empty(cap)
    if len(grid_shape) == 3:
        nz, ny, nx = grid_shape
        n = trace3d(nz, ny, nx, *start, *direction, reach, idx, w)
    else:
        ny, nx = grid_shape
        n = trace2d(ny, nx, *start, *direction, reach, idx, w)
    return idx[:n].copy(), w[:n].copy()


def per_cell_twin(grid, beams, beam_value, weighted=False, max_range=None):
    """Σ over beams of ``beam_value(idx, widths, spacing_metres, dtheta)`` from every centre.

    A serial Python twin of the casting sweep; corner touches are dropped
    before ``beam_value`` sees the cells; beams end ``max_range`` metres away.
    """
    reach = np.inf if max_range is None else max_range / grid.resolution
    shape = grid.shape if grid.ndim > 1 else (1, grid.shape[0])
    dirs, dtheta = beam_directions(grid.ndim, beams)
    if grid.ndim == 1:
        dirs = np.concatenate([dirs, np.zeros_like(dirs)], axis=1)
    out = np.zeros(shape)
    for cell in np.ndindex(*shape):
        start = tuple(c + 0.5 for c in cell[::-1])
        for d, dt in zip(dirs, dtheta, strict=True):
            idx, w = beam_cells(shape, start, d, reach)
            keep = w > CORNER
            spacing = grid.resolution / np.abs(d).sum()
            out[cell] += beam_value(idx[keep], w[keep], spacing, dt)
    return out.reshape(grid.shape)


def monte_carlo_twin(grid, beams, samples, seed, max_range=None):
    """Serial Monte Carlo: same samples as ``monte_carlo`` (one ``rng.random`` per map)."""
    reach = np.inf if max_range is None else max_range / grid.resolution
    rng = np.random.default_rng(seed)
    shape = grid.shape if grid.ndim > 1 else (1, grid.shape[0])
    dirs, _ = beam_directions(grid.ndim, beams)
    if grid.ndim == 1:
        dirs = np.concatenate([dirs, np.zeros_like(dirs)], axis=1)
    entropy = grid.cell_entropy().ravel()
    out = np.zeros(shape)
    for _ in range(samples):
        occupied = (rng.random(grid.shape) < grid.occupancy).ravel()
        for cell in np.ndindex(*shape):
            start = tuple(c + 0.5 for c in cell[::-1])
            seen = set()
            for d in dirs:
                idx, w = beam_cells(shape, start, d, reach)
                for k, width in zip(idx, w, strict=True):
                    if width <= CORNER:
                        continue
                    seen.add(int(k))
                    if occupied[k]:
                        break
            out[cell] += sum(entropy[k] for k in seen)
    return (out / samples).reshape(grid.shape)
