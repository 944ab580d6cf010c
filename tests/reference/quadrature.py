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

                h_z += mp.quad(lambda t: dens(t) * info(t), [0, 1, 10, 50, mp.inf])
                moment += mp.quad(dens, [0, 1, 10, 50, mp.inf])
                break
            w = mp.mpf(width)
            if lam > 0:
                x = lam * w
                # r = s + u, u in [0, w]; substitute u = τ/λ when the cell is opaque
                def f(u, lam=lam, log_t=log_t):
                    return mp.exp(log_t - lam * u) * lam

                def integrand_h(u, lam=lam, log_t=log_t, s=s):
                    return f(u) * (log_t + mp.log(lam) - lam * u) * (s + u) ** n1

                def integrand_m(u, s=s):
                    return f(u) * (s + u) ** n1

                if x > 50:
                    cut = [0] + [k / lam for k in (1, 10, 50)] + [w]
                    cut = sorted(set(c for c in cut if c <= w))
                else:
                    cut = [0, w]
                h_z -= mp.quad(integrand_h, cut)  # integrand is f ln f
                moment += mp.quad(integrand_m, cut)
                log_t -= x
            start = s + w
        h_given = (1 - mp.log(lam_max)) * moment
        return h_z - h_given
