"""Algorithm 2 accuracy survey: the line kernel against the brute force (issue 5).

Run:  python benchmarks/accuracy_noise.py [--sigmas 0.5,1,2,4] [--truncate 4,6]
      [--divs 4,8] [--dims 1,2,3] [--seeds 4] [--family steep] [--uniform]

For random lines of 7 cells about 1 m wide (``--family steep``: rates per
metre drawn from {0, 0.1, 0.7, 4} x U(0.7, 1.3), i.e. free, unknown-ish, grey
and nearly opaque cells; ``--family map``: {0, 0.004, 0.7, 3.5}, the rates of
a map's free, unknown, grey and 97 %-occupied 1 m cells), Gaussian noise of
width ``σ`` (metres = cell widths), each truncation, integration step
``σ/div`` and dimension, it prints the largest error over the line's cells
relative to the largest MI of the line (the measure of the issue:
<= 1e-4 at the default step σ/4), worst over the seeds, and the line's MI
scale. ``--uniform`` surveys uniform noise of half-width ``σ`` instead: the
exact quadrature (its default) and the node grid at steps ``Δ/div`` (try
``--divs 64,128``). The reference is :mod:`tests.reference.distorted` (direct
convolution, Gauss–Legendre between all kinks), which knows nothing of the
kernel. A few seconds per (σ, truncation, dimension).

The survey behind docs/noise.md, "Accuracy": the 4σ model meets 1e-4 at σ/4
for σ up to about one cell width; above, its e^-8 truncation jumps seen
through nearly opaque cells cost up to a few 1e-3 of the (then small) MI,
and finer steps converge only slowly.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(_ROOT / "src"))
sys.path.insert(0, str(_ROOT))

import numpy as np  # noqa: E402
from tests.reference.distorted import brute_force_line  # noqa: E402

from rangemi.mi.distorted import distorted_beam_mutual_information  # noqa: E402
from rangemi.mi.noise import GaussianNoise, UniformNoise  # noqa: E402

FAMILIES = {
    "steep": (0.0, 0.1, 0.7, 4.0),
    "map": (0.0, 0.004, 0.7, 3.5),
}


def random_line(seed, family, n=7):
    """Rates per metre and widths (metres) of a random line of ``n`` cells."""
    rng = np.random.default_rng(seed)
    widths = rng.uniform(0.5, 1.5, n)
    rates = rng.choice(FAMILIES[family], size=n) * rng.uniform(0.7, 1.3, n)
    return rates, widths


def _floats(text):
    return [float(t) for t in text.split(",") if t]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sigmas", default="0.5,1,1.5,2,3,4", help="σ in cell widths")
    ap.add_argument("--truncate", default="4,6", help="truncations of the Gaussian, in σ")
    ap.add_argument("--divs", default="4,8", help="steps σ/div")
    ap.add_argument("--dims", default="1,2,3")
    ap.add_argument("--seeds", type=int, default=4, help="random lines per σ")
    ap.add_argument("--family", choices=sorted(FAMILIES), default="steep")
    ap.add_argument("--uniform", action="store_true", help="uniform noise, Δ = each σ")
    args = ap.parse_args(argv)
    if args.uniform:
        return _uniform(args)
    divs = _floats(args.divs)
    dims = [int(d) for d in _floats(args.dims)]
    head = " ".join(f"{'σ/' + format(d, 'g'):>9s}" for d in divs)
    print(f"family {args.family}, {args.seeds} lines of 7 cells per σ; error / max MI of the line")
    print(f"{'σ':>5s} {'trunc':>5s} {'n':>2s} {head} {'max MI':>9s}")
    for sigma in _floats(args.sigmas):
        for trunc in _floats(args.truncate):
            noise = GaussianNoise(sigma, truncate=trunc)
            for dim in dims:
                runs = [(noise, sigma / div) for div in divs]
                worst, scale = _worst(args, noise, runs, dim)
                cells = " ".join(f"{e:9.1e}" for e in worst)
                print(f"{sigma:5g} {trunc:5g} {dim:2d} {cells} {scale:9.2g}", flush=True)


def _worst(args, reference, runs, dim):
    """Largest error / largest MI over the random lines for each ``(noise,
    step)`` of ``runs``, against the brute force of ``reference``; and the
    smallest line's MI scale."""
    worst = np.zeros(len(runs))
    scale = np.inf
    for seed in range(args.seeds):
        rates, widths = random_line(1000 + seed, args.family)
        ref = brute_force_line(rates, widths, reference.pdf, reference.half_width, dim)
        top = np.max(np.abs(ref))
        scale = min(scale, top)
        for i, (noise, step) in enumerate(runs):
            got = distorted_beam_mutual_information(
                np.exp(-rates), widths, noise=noise, dimension=dim, step=step
            )
            worst[i] = max(worst[i], np.max(np.abs(got - ref)) / top)
    return worst, scale


def _uniform(args):
    """The survey for uniform noise: exact quadrature, then the node grid at Δ/div."""
    divs = _floats(args.divs)
    dims = [int(d) for d in _floats(args.dims)]
    head = " ".join(f"{'Δ/' + format(d, 'g'):>9s}" for d in divs)
    print(f"family {args.family}, uniform noise, {args.seeds} lines of 7 cells per Δ")
    print(f"{'Δ':>5s} {'n':>2s} {'exact':>9s} {head}")
    for half_width in _floats(args.sigmas):
        exact = UniformNoise(half_width)
        grid = UniformNoise(half_width, exact=False)
        for dim in dims:
            runs = [(exact, None)] + [(grid, half_width / d) for d in divs]
            worst, _ = _worst(args, exact, runs, dim)
            cells = " ".join(f"{e:9.1e}" for e in worst)
            print(f"{half_width:5g} {dim:2d} {cells}", flush=True)


if __name__ == "__main__":
    main()
