"""Numba kernel of the Julian-style beam MI: numerical integration over the reading."""

from __future__ import annotations

import math

from ..._numba import jit

__all__ = ["julian_beam_kernel"]


@jit
def julian_beam_kernel(terms, edges, sigma, points_per_cell):
    """``∫ p(z) C(z) dz`` over the beam by the midpoint rule.

    ``terms`` are FSMI's per-cell terms ``[o, 1 - o, f(δ_emp, r), f(δ_occ, r)]``
    (see ``_fsmi_kernels``), ``edges`` the cell edges in metres. The reading
    density is ``p(z) = Σ_j P(e_j) N(z; μ_j, σ²)`` (μ_j cell centres) and a
    reading in cell k updates the cells before it as empty and cell k as
    occupied, gaining ``C_k = f(δ_occ, r_k) + Σ_{i<k} f(δ_emp, r_i)``.
    ``points_per_cell`` midpoints per cell, each evaluating all n events:
    O(n² points_per_cell).
    """
    n = terms.shape[0]
    prob = terms[:, 0].copy()
    mu = 0.5 * (edges[:-1] + edges[1:])
    survive = 1.0
    for j in range(n):
        prob[j] *= survive
        survive *= terms[j, 1]
    norm = 1.0 / (sigma * math.sqrt(2.0 * math.pi))
    inv = 0.5 / (sigma * sigma)
    f_empty = 0.0
    total = 0.0
    for k in range(n):
        cost = f_empty + terms[k, 3]
        f_empty += terms[k, 2]
        dz = (edges[k + 1] - edges[k]) / points_per_cell
        mass = 0.0
        for q in range(points_per_cell):
            z = edges[k] + (q + 0.5) * dz
            density = 0.0
            for j in range(n):
                d = z - mu[j]
                density += prob[j] * math.exp(-d * d * inv)
            mass += density
        total += cost * mass * norm * dz
    return total
