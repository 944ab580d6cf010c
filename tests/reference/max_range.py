"""Independent reference for the range-limited MI of one line of cells (Algorithm 1).

Direct quadrature of the definition with mpmath, written from the model alone
(no rangemi code, no recursion, no window). Lengths in metres, rates per metre
(``inf`` = occupied), MI in nats per unit dθ, volume element ``r^(n-1)``.

A beam from the line's start meets cells ``(rate_i, width_i)``; beyond the last
cell lies an occupied wall (the map edge). The true range ``R`` has the
piecewise exponential density of Theorem 3.2. A sensor with maximum range
``c`` reports

* ``end="wall"`` — ``min(R, c)`` read with the barely distorted noise: ``c``
  acts as an occupied wall of rate Λ, like the map edge (what the kernels
  compute);
* ``end="symbol"`` — the **no-return symbol** when ``R >= c`` (probability
  ``P``, weight ``c^(n-1)``, contributing ``-P ln P c^(n-1)``), otherwise the
  range: the limit Λ → ∞ of the wall (they differ by ``O(P/Λ)``).

``h(Z) − h(Z|M)`` with ``h(Z|M) = (1 − ln Λ) E[R^(n-1)]`` over the continuous
part (Lemma 3.3); rates are clipped to Λ (Lemma 3.2). Every piece is
integrated by ``mpmath.quad``.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np

__all__ = ["beam_mi_barely", "entropy_scale_barely", "line_mi_barely", "truncate"]


def truncate(rates, widths, max_range):
    """Cells of a beam up to ``max_range``: ``(rates, widths, cut)``.

    The cell holding ``max_range`` is shortened to end there (and dropped if
    that leaves nothing: a range ending on a cell boundary). ``cut`` is True
    when the beam can reach ``max_range`` (the line is at least that long):
    then ``R >= max_range`` is the no-return event; False when the whole line
    lies within range and the map edge ends it.
    """
    out_r, out_w = [], []
    s = 0.0
    for r, w in zip(rates, widths, strict=True):
        if s + w > max_range:
            if max_range - s > 0:
                out_r.append(r)
                out_w.append(max_range - s)
            return out_r, out_w, True
        out_r.append(r)
        out_w.append(w)
        s += w
    return out_r, out_w, s >= max_range


# ------------------------------------------------------------ Algorithm 1 --


def _quad(f, cut, scale):
    """``∫ f`` to relative precision (mpmath's rule is absolute: normalise first)."""
    if scale == 0:
        return mp.mpf(0)
    return scale * mp.quad(lambda t: f(t) / scale, cut)


def _barely_parts(rates, widths, dimension, noise_rate, max_range, end, dps):
    """``(h(Z), h(Z|M))`` of one beam under Algorithm 1's model, mpmath."""
    if end not in ("wall", "symbol"):
        raise ValueError(f"end must be 'wall' or 'symbol', got {end!r}")
    rates, widths, cut = truncate(list(rates), list(widths), max_range)
    with mp.workdps(dps):
        lam_max = mp.mpf(noise_rate)
        n1 = dimension - 1
        h_z = mp.mpf(0)
        moment = mp.mpf(0)  # ∫ f r^(n-1) over the continuous part
        log_t = mp.mpf(0)  # ln P(R >= start of the current piece)
        s = mp.mpf(0)
        for rate, width in zip(rates, widths, strict=True):
            lam = lam_max if (rate == math.inf or mp.mpf(rate) > lam_max) else mp.mpf(rate)
            w = mp.mpf(width)
            if lam > 0 and w > 0:
                x = lam * w

                # r = s + t/λ, t in [0, λw]: f dr = T e^{-t} dt, ln f = ln T + ln λ − t
                def dens(t, lam=lam, log_t=log_t, s=s):
                    return mp.exp(log_t - t) * (s + t / lam) ** n1

                def ent(t, lam=lam, log_t=log_t, s=s):
                    return -dens(t) * (log_t + mp.log(lam) - t)

                if x > 700:
                    pts = [0, 1, 10, 50, mp.inf]
                else:
                    pts = sorted({mp.mpf(0), x} | {mp.mpf(c) for c in (1, 10, 50) if c < x})
                size = mp.exp(log_t) * (s + min(w, 1 / lam)) ** n1
                h_z += _quad(ent, pts, size * (abs(log_t + mp.log(lam)) + 1))
                moment += _quad(dens, pts, size)
                log_t -= x
            s += w
        if cut and end == "symbol":
            P = mp.exp(log_t)
            if P > 0:
                h_z += -P * log_t * s**n1  # −P ln P c^(n−1); s = c here
        else:
            # a wall of rate Λ at s (the map edge, or the cut with end="wall")
            lam = lam_max

            def dens_w(t, lam=lam, log_t=log_t, s=s):
                return mp.exp(log_t - t) * (s + t / lam) ** n1

            def ent_w(t, lam=lam, log_t=log_t, s=s):
                return -dens_w(t) * (log_t + mp.log(lam) - t)

            size = mp.exp(log_t) * (s + 1 / lam) ** n1
            h_z += _quad(ent_w, [0, 1, 10, 50, mp.inf], size * (abs(log_t + mp.log(lam)) + 1))
            moment += _quad(dens_w, [0, 1, 10, 50, mp.inf], size)
        h_given = (1 - mp.log(lam_max)) * moment
        return h_z, h_given


def beam_mi_barely(rates, widths, dimension, noise_rate, max_range=math.inf, end="wall", dps=30):
    """Range-limited MI (nats per dθ) of a beam starting at the first cell, Algorithm 1's model.

    Parameters
    ----------
    rates : sequence of float
        λ per metre of each cell from the sensor outward (``inf`` = occupied).
    widths : sequence of float
        Length of the beam in each cell (metres).
    dimension : {1, 2, 3}
        Volume element ``r^(n-1)``.
    noise_rate : float
        Λ per metre (rates are clipped to it, Lemma 3.2).
    max_range : float
        Maximum range ``c`` in metres (``inf``: none).
    end : {"wall", "symbol"}
        How the range limit ends the beam (module notes).
    dps : int
        mpmath working precision.
    """
    h_z, h_given = _barely_parts(rates, widths, dimension, noise_rate, max_range, end, dps)
    return float(h_z - h_given)


def entropy_scale_barely(
    rates, widths, dimension, noise_rate, max_range=math.inf, end="wall", dps=30
):
    """``|h(Z)| + |h(Z|M)|``: the size of the two terms whose difference is the MI."""
    h_z, h_given = _barely_parts(rates, widths, dimension, noise_rate, max_range, end, dps)
    return float(abs(h_z) + abs(h_given))


def line_mi_barely(rates, widths, dimension, noise_rate, max_range=math.inf, end="wall", dps=30):
    """:func:`beam_mi_barely` for a beam starting at every cell (element i: from cell i on)."""
    rates = list(rates)
    widths = list(widths)
    return np.array(
        [
            beam_mi_barely(rates[i:], widths[i:], dimension, noise_rate, max_range, end, dps)
            for i in range(len(rates))
        ]
    )
