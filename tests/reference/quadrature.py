"""Direct quadrature of h(Z) − h(Z|M) along one beam (SPEC §2), in mpmath.

Independent of the recursion: the range density is written down from
Theorem 3.2 / Lemma 3.1 (piecewise exponential, the barely distorted noise
approximated by clipping λ to Λ, an occupied wall of rate Λ beyond the last
cell) and every piece is integrated numerically with ``mpmath.quad`` with the
volume element ``r^(n-1)``.
"""

from __future__ import annotations

import mpmath as mp


def beam_mi_quadrature(rates, widths, dimension, noise_rate, dps=40):
    """MI (nats, per unit dθ) of a beam starting at the first cell.

    ``rates`` are λ per metre (``inf`` allowed), ``widths`` metres.
    """
    return _entropies(rates, widths, dimension, noise_rate, dps)[0]


def entropy_scale(rates, widths, dimension, noise_rate, dps=40):
    """``|h(Z)| + |h(Z|M)|``: the size of the terms whose difference is the MI."""
    _, h_z, h_given = _entropies(rates, widths, dimension, noise_rate, dps)
    return abs(h_z) + abs(h_given)


def _quad(f, cut, scale):
    """``∫ f`` to relative precision: mpmath's stopping rule is absolute, so the
    integrand is normalised by its size ``scale`` first."""
    if scale == 0:
        return mp.mpf(0)
    return scale * mp.quad(lambda t: f(t) / scale, cut)


def _entropies(rates, widths, dimension, noise_rate, dps):
    with mp.workdps(dps):
        lam_max = mp.mpf(noise_rate)
        n1 = dimension - 1
        h_z = mp.mpf(0)  # -∫ f ln f r^{n-1} dr
        moment = mp.mpf(0)  # ∫ f r^{n-1} dr
        log_t = mp.mpf(0)  # ln of the probability of reaching the current cell
        start = mp.mpf(0)
        pieces = [(r, w) for r, w in zip(rates, widths, strict=True)] + [(float("inf"), None)]
        for rate, width in pieces:
            lam = lam_max if rate == float("inf") or mp.mpf(rate) > lam_max else mp.mpf(rate)
            s = start
            if width is None:
                # wall: r = s + t/Λ, t in [0, inf)
                def dens(t, lam=lam, s=s, log_t=log_t):
                    return mp.exp(log_t - t) * (s + t / lam) ** n1

                def info(t, lam=lam, log_t=log_t):
                    return -(log_t + mp.log(lam) - t)

                size = mp.exp(log_t) * (s + 1 / lam) ** n1
                h_z += _quad(
                    lambda t: dens(t) * info(t),
                    [0, 1, 10, 50, mp.inf],
                    size * (abs(log_t + mp.log(lam)) + 1),
                )
                moment += _quad(dens, [0, 1, 10, 50, mp.inf], size)
                break
            w = mp.mpf(width)
            if lam > 0:
                x = lam * w

                # cell piece in the scaled variable τ = λu, u = r - s in [0, w]:
                # f(u) du = T e^{-τ} dτ, ln f = ln T + ln λ - τ
                def integrand_h(t, lam=lam, log_t=log_t, s=s):
                    return mp.exp(log_t - t) * (log_t + mp.log(lam) - t) * (s + t / lam) ** n1

                def integrand_m(t, lam=lam, log_t=log_t, s=s):
                    return mp.exp(log_t - t) * (s + t / lam) ** n1

                if x > 700:  # opaque: the mass beyond x is below e^-700, integrate to ∞
                    cut = [0, 1, 10, 50, mp.inf]
                else:
                    cut = sorted({mp.mpf(0), x} | {mp.mpf(c) for c in (1, 10, 50) if c < x})
                size = mp.exp(log_t) * (s + min(w, 1 / lam)) ** n1
                h_z -= _quad(integrand_h, cut, size * (abs(log_t + mp.log(lam)) + 1))  # f ln f
                moment += _quad(integrand_m, cut, size)
                log_t -= x
            start = s + w
        h_given = (1 - mp.log(lam_max)) * moment
        return h_z - h_given, h_z, h_given
