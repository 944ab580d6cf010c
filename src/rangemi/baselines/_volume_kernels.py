"""Numba kernel of the per-beam 1-D recursion (Algorithm 1 with n = 1).

For one beam the recursion carries ``α_0 ≈ E[I(Z)]`` (``β_0 = 1`` is the total
probability) backwards from the occupied wall beyond the map towards the
sensor. We carry ``m = α_0 - (1 - ln Λ)``, the beam's MI, directly:

    m ← p (m + λw) + γ_1(λw) - γ_0(λw) (1 + ln(λ/Λ)),   p = e^{-λw},

with ``γ_0 = 1 - p`` and ``γ_1 = 1 - p (1 + λw)`` the lower incomplete gammas.
This is the SPEC §2 update for k = 0 with ``(1 - ln Λ) β_0`` subtracted on
both sides, which avoids cancelling two numbers of size ``ln Λ`` at the end.
The wall starts at ``m = 0``. Per-cell terms ``[λ, 1 + ln(λ/Λ)]`` (λ clipped
to Λ, per metre) are computed once per map.
"""

from __future__ import annotations

import math

from .._numba import jit
from ._fsmi_kernels import MIN_WIDTH

__all__ = ["gamma1", "line_recursion_1d", "volume_terms"]


@jit
def gamma1(x):
    """``γ(2, x) = 1 - e^{-x} (1 + x)`` without cancellation for small ``x``."""
    if x < 1e-2:
        # Σ_{k>=2} (-1)^k (k-1) x^k / k!, to x^8 (relative error < 1e-16 here)
        return (
            x
            * x
            * (
                0.5
                - x
                * (
                    1.0 / 3.0
                    - x
                    * (
                        1.0 / 8.0
                        - x
                        * (1.0 / 30.0 - x * (1.0 / 144.0 - x * (1.0 / 840.0 - x * (1.0 / 5760.0))))
                    )
                )
            )
        )
    return -math.expm1(-x) - x * math.exp(-x)


@jit
def volume_terms(rate, noise_rate, out):
    """``out[c] = [min(λ, Λ), 1 + ln(min(λ, Λ)/Λ)]``; the log is 0 where λ = 0 (unused)."""
    log_noise = math.log(noise_rate)
    for c in range(rate.shape[0]):
        lam = min(rate[c], noise_rate)
        out[c, 0] = lam
        out[c, 1] = 1.0 + math.log(lam) - log_noise if lam > 0.0 else 0.0


@jit
def line_recursion_1d(idx, w, n, terms, resolution):
    """MI (nats) of the 1-D beam through ``idx[:n]`` (widths ``w`` in cells)."""
    m = 0.0
    for t in range(n - 1, -1, -1):
        if w[t] <= MIN_WIDTH:
            continue
        lam = terms[idx[t], 0]
        if lam == 0.0:
            continue  # a free cell shifts the beam and adds nothing
        x = lam * w[t] * resolution
        p = math.exp(-x)
        m = p * (m + x) + gamma1(x) + math.expm1(-x) * terms[idx[t], 1]
    return m
