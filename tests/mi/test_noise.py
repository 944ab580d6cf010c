"""Noise models and Algorithm 2 along one beam (issue 5), against independent references."""

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from rangemi import beam_mutual_information
from rangemi.mi.distorted import distorted_beam_mutual_information
from rangemi.mi.noise import (
    GaussianNoise,
    NoiseModel,
    UniformNoise,
    noise_tables,
    parse_noise,
)
from tests.reference.distorted import brute_force_line
from tests.tolerances import (
    BRUTE_FORCE_RTOL,
    CLOSED_FORM_RTOL,
    DISTORTED_ATOL_OF_ENTROPY,
    DISTORTED_EXACT_RTOL,
    DISTORTED_RTOL,
    DISTORTED_UNIFORM_RTOL,
    KERNEL_FIT_ATOL,
    KERNEL_QUINTIC_FIT_ATOL,
    NOISE_CONSTANT_RTOL,
    SMALL_NOISE_RTOL,
    SPLIT_RTOL,
    SYMMETRY_RTOL,
)


class Triangular(NoiseModel):
    """A user's noise: triangular on [-Δ, Δ], constants left to quadrature."""

    def pdf(self, x):
        x = np.abs(np.asarray(x, dtype=float))
        d = self.half_width
        return np.where(x < d, (d - x) / d**2, 0.0)


def _quad_constants(noise):
    """E[I(N)], E[N²], E[N² I(N)] by scipy quadrature of the density alone."""
    d = noise.half_width

    def f(x):
        return float(noise.pdf(np.array([x]))[0])

    def info(x):
        v = f(x)
        return -v * math.log(v) if v > 0 else 0.0

    kw = {"limit": 200, "epsabs": 0.0, "epsrel": 1e-13, "points": [0.0]}
    return (
        quad(info, -d, d, **kw)[0],
        quad(lambda x: f(x) * x * x, -d, d, **kw)[0],
        quad(lambda x: info(x) * x * x, -d, d, **kw)[0],
    )


# ---------------------------------------------------------------- noise models


@pytest.mark.parametrize(
    "noise",
    [
        GaussianNoise(0.05),
        GaussianNoise(2.0, truncate=2.5),
        GaussianNoise(0.3, truncate=1.0),
        UniformNoise(0.1),
        UniformNoise(3.0),
    ],
    ids=repr,
)
def test_closed_form_constants_match_quadrature(noise):
    h, var, var_info = _quad_constants(noise)
    mass = quad(
        lambda x: float(noise.pdf(np.array([x]))[0]),
        -noise.half_width,
        noise.half_width,
        epsrel=1e-13,
    )[0]
    assert mass == pytest.approx(1.0, rel=NOISE_CONSTANT_RTOL)
    assert noise.entropy == pytest.approx(h, rel=NOISE_CONSTANT_RTOL)
    assert noise.variance == pytest.approx(var, rel=NOISE_CONSTANT_RTOL)
    assert noise.second_moment_information == pytest.approx(var_info, rel=NOISE_CONSTANT_RTOL)


def test_gaussian_constants_approach_the_untruncated_ones():
    s = 0.07
    n = GaussianNoise(s, truncate=12.0)
    assert n.entropy == pytest.approx(math.log(s * math.sqrt(2 * math.pi * math.e)), rel=1e-12)
    assert n.variance == pytest.approx(s * s, rel=1e-12)
    assert n.second_moment_information == pytest.approx(
        s * s * math.log(s * math.sqrt(2 * math.pi * math.e**3)), rel=1e-12
    )
    # truncation at 4σ changes them visibly (that is why they are computed exactly)
    t = GaussianNoise(s, truncate=4.0)
    assert abs(t.variance / (s * s) - 1) > 1e-4


def test_user_noise_constants_by_quadrature():
    n = Triangular(0.2)
    n.check()
    d = 0.2
    assert n.variance == pytest.approx(d * d / 6, rel=1e-9)
    # h(triangular) = 1/2 + ln Δ
    assert n.entropy == pytest.approx(0.5 + math.log(d), rel=1e-9)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: GaussianNoise(0.0), "sigma"),
        (lambda: GaussianNoise(-1.0), "sigma"),
        (lambda: GaussianNoise(float("nan")), "sigma"),
        (lambda: GaussianNoise(float("inf")), "sigma"),
        (lambda: GaussianNoise(True), "sigma"),
        (lambda: GaussianNoise("0.1"), "sigma"),
        (lambda: GaussianNoise(0.1, truncate=0.0), "truncate"),
        (lambda: UniformNoise(0.0), "half_width"),
        (lambda: UniformNoise(-2), "half_width"),
    ],
)
def test_bad_parameters_are_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


class _Lopsided(NoiseModel):
    def pdf(self, x):
        x = np.asarray(x, dtype=float)
        return np.where(
            (x >= -self.half_width) & (x <= self.half_width),
            (1 + x / self.half_width) / (2 * self.half_width),
            0.0,
        )


class _Unnormalised(NoiseModel):
    def pdf(self, x):
        x = np.asarray(x, dtype=float)
        return np.where(np.abs(x) <= self.half_width, 1.0, 0.0)


class _Unbounded(NoiseModel):
    def pdf(self, x):
        x = np.asarray(x, dtype=float)
        return np.exp(-0.5 * (x / (0.5 * self.half_width)) ** 2) / (
            0.5 * self.half_width * math.sqrt(2 * math.pi)
        )


class _Scalar(NoiseModel):
    def pdf(self, x):
        return 1.0 / (2 * self.half_width)


class _NoPdf(NoiseModel):
    pass


@pytest.mark.parametrize(
    ("cls", "match"),
    [
        (_Lopsided, "symmetric"),
        (_Unnormalised, "integrates"),
        (_Unbounded, "beyond half_width"),
        (_Scalar, "vectorised"),
    ],
)
def test_user_noise_is_checked(cls, match):
    with pytest.raises(ValueError, match=match):
        distorted_beam_mutual_information([0.5], [1.0], noise=cls(1.0))


def test_noise_without_pdf_says_what_to_implement():
    with pytest.raises(NotImplementedError, match="pdf"):
        distorted_beam_mutual_information([0.5], [1.0], noise=_NoPdf(1.0))


# ---------------------------------------------------------------- parse_noise


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("gaussian:0.05", GaussianNoise(0.05)),
        ("Gaussian:0.05:3", GaussianNoise(0.05, truncate=3)),
        (" uniform:0.1 ", UniformNoise(0.1)),
    ],
)
def test_parse_noise(spec, expected):
    got = parse_noise(spec)
    assert type(got) is type(expected)
    assert got.half_width == pytest.approx(expected.half_width)
    assert repr(got) == repr(expected)


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("gauss:0.1", "unknown noise kind"),
        ("gaussian", "has 0 number"),
        ("uniform:0.1:2", "has 2 number"),
        ("gaussian:abc", "not a number"),
        ("gaussian:-0.1", "sigma"),
        ("uniform:0", "half_width"),
        ("", "unknown noise kind"),
    ],
)
def test_parse_noise_errors(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_noise(spec)


def test_parse_noise_wants_a_string():
    with pytest.raises(ValueError, match="string"):
        parse_noise(0.05)


# ---------------------------------------------------------------- kernel tables


@pytest.mark.parametrize(
    "noise",
    [GaussianNoise(0.3), GaussianNoise(0.3, truncate=6.0), UniformNoise(0.2), Triangular(0.5)],
    ids=repr,
)
def test_kernel_tables_interpolate_the_density(noise):
    """Cubic rows within KERNEL_FIT_ATOL of the peak; the quintic rows, what
    steep pieces (density varying within a step) need, far closer: such
    pieces meet the kernel nearly pointwise, where the cubic's ~4e-6 of the
    peak would show. Rows 10-19 interpolate ``f_N ln f_N`` (the 2-D term of
    readings below 0) as well, where it is smooth (not for triangular noise,
    whose ``f ln f`` behaves like ``s ln s`` at its edges)."""
    t = noise_tables(noise)
    K, dr = t.K, t.step
    assert K * dr == pytest.approx(noise.half_width, rel=1e-14)

    def plogp(x):
        f = noise.pdf(x)
        return np.where(f > 0, f * np.log(np.where(f > 0, f, 1.0)), 0.0)

    peak = noise.pdf(np.array([0.0]))[0]
    nu = np.linspace(-1, 1, 201)
    assert t.kern.shape == (20, 2 * K)
    blocks = [(0, noise.pdf, peak), (10, plogp, peak * (1 + abs(math.log(peak))))]
    for first, fun, size in blocks[: 1 if isinstance(noise, Triangular) else 2]:
        for rows, atol in ((slice(0, 4), KERNEL_FIT_ATOL), (slice(4, 10), KERNEL_QUINTIC_FIT_ATOL)):
            coef = t.kern[first + rows.start : first + rows.stop]
            powers = nu[None, :] ** np.arange(coef.shape[0])[:, None]
            for col, d in enumerate(range(-K + 1, K + 1)):
                x = (0.5 - d) * dr + 0.5 * dr * nu
                inside = np.abs(x) < noise.half_width
                fit = coef[:, col] @ powers
                np.testing.assert_allclose(fit[inside], fun(x[inside]), rtol=0, atol=atol * size)
    wall = (np.arange(-K + 1, K + 1) - 0.5) * dr
    np.testing.assert_allclose(t.wallv, np.concatenate((noise.pdf(wall), plogp(wall))))


def test_step_is_rounded_down_to_a_whole_fraction_of_the_half_width():
    t = noise_tables(GaussianNoise(0.1), step=0.035)  # Δ = 0.6: 17.1 steps
    assert t.K == 18
    assert t.step == pytest.approx(0.6 / 18)
    assert noise_tables(GaussianNoise(0.1)).step == pytest.approx(0.025)  # σ/4


# ---------------------------------------------------------------- accuracy vs brute force


def _line(seed, n=7, scale=1.0):
    rng = np.random.default_rng(seed)
    rates = rng.choice([0.0, 0.05, 0.7, 2.0, 9.0], size=n) * rng.uniform(0.5, 1.5, n)
    widths = rng.uniform(0.2, 1.4, n)
    return rates / scale, widths * scale


# lines like those of a map with 1 m cells: free, unknown (p = 1/2), grey, occupied
_MAP_LINES = [
    ([0.697] * 10, [0.6, 1.0, 1.4, 0.7, 1.0, 0.9, 1.3, 0.5, 1.0, 0.8]),
    (
        [0.0, 0.004, 0.004, 0.636, 0.697, 0.697, 0.697, 0.697, 0.697, 0.697],
        [0.55, 0.99, 0.39, 1.22, 1.17, 0.57, 1.27, 0.37, 0.67, 0.47],
    ),
    (
        [0.636, 0.697, 0.099, 0.0, 0.0, np.inf, 0.0, 0.697, 2.4, 0.697],
        [1.18, 0.56, 0.36, 0.75, 0.52, 0.40, 0.94, 0.63, 1.05, 0.52],
    ),
]


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize(
    ("line", "sigma"),
    [
        (_line(0), 0.3),
        (_line(1), 0.08),
        (_line(3), 0.5),
        (_line(6), 0.7),
        (_MAP_LINES[0], 1.0),
        (_MAP_LINES[1], 1.0),
        (_MAP_LINES[2], 1.0),
        (_MAP_LINES[2], 0.3),
    ],
)
def test_gaussian_matches_brute_force(line, sigma, dimension):
    rates, widths = (np.asarray(a, dtype=float) for a in line)
    noise = GaussianNoise(sigma)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension, dtheta=0.5
    )
    ref = 0.5 * brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_RTOL * scale)


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize(("seed", "sigma"), [(2, 1.1), (4, 1.0), (5, 2.0)])
def test_steep_cells_and_wide_noise(seed, sigma, dimension):
    """Nearly opaque cells (λ·dr > 1) under noise as wide as the beam: MI ~ 0.1 nats.

    The default 6σ model holds 1e-4 of the MI. The thesis's 4σ truncation
    (jumps of e^{-8}, features the node grid does not resolve) is held only
    to a fraction of the entropy terms whose small difference is the MI
    (docs/noise.md, "Accuracy").
    """
    rates, widths = _line(seed)
    noise = GaussianNoise(sigma)
    assert noise.truncate == 6.0
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_RTOL * np.max(np.abs(ref)))
    thesis = GaussianNoise(sigma, truncate=4.0)
    got4 = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=thesis, dimension=dimension
    )
    ref4, size = brute_force_line(
        rates, widths, thesis.pdf, thesis.half_width, dimension, entropy=True
    )
    tol = DISTORTED_RTOL * np.max(np.abs(ref4)) + DISTORTED_ATOL_OF_ENTROPY * size
    assert np.all(np.abs(got4 - ref4) <= tol)


def test_brute_force_reference_is_converged():
    rates, widths = _line(0)
    noise = GaussianNoise(0.3)
    a = brute_force_line(rates, widths, noise.pdf, noise.half_width, 2)
    b = brute_force_line(rates, widths, noise.pdf, noise.half_width, 2, nodes=64, conv_nodes=64)
    np.testing.assert_allclose(a, b, rtol=0, atol=BRUTE_FORCE_RTOL * np.max(np.abs(b)))


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_occupied_cells_and_walls(dimension):
    rates = np.array([0.4, np.inf, 1.0, 0.0, np.inf, 0.3, 2.0])
    widths = np.array([0.7, 0.5, 0.9, 1.2, 0.4, 0.8, 0.6])
    noise = GaussianNoise(0.25)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_RTOL * np.max(np.abs(ref)))
    assert got[1] == 0.0 and got[4] == 0.0  # a beam starting in an occupied cell learns nothing
    # what lies beyond an occupied cell does not matter before it
    other = rates.copy()
    other[5:] = [0.0, 0.0]
    again = distorted_beam_mutual_information(
        np.exp(-other), widths, noise=noise, dimension=dimension
    )
    np.testing.assert_array_equal(again[:5], got[:5])


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_uniform_and_user_noise_match_brute_force(dimension):
    """The node grid with noise that has kinks: second order in the step."""
    rates, widths = _line(5)
    for noise in (UniformNoise(0.4, exact=False), Triangular(0.6)):
        step = noise.half_width / 128
        got = distorted_beam_mutual_information(
            np.exp(-rates), widths, noise=noise, dimension=dimension, step=step
        )
        ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
        np.testing.assert_allclose(
            got, ref, rtol=0, atol=DISTORTED_UNIFORM_RTOL * np.max(np.abs(ref))
        )


@pytest.mark.parametrize("dimension", [1, 2, 3])
@pytest.mark.parametrize(("seed", "half_width"), [(5, 0.1), (2, 0.4), (4, 1.0), (6, 3.5)])
def test_uniform_noise_is_integrated_exactly(seed, half_width, dimension):
    """Box noise from a fraction of a cell to several cells wide, over free,
    grey and nearly opaque cells (λ up to 13/m on ~1 m cells): the exact
    quadrature holds 1e-5 of the MI (measured <= 3.4e-6, the reference's own
    error; the node grid at its default Δ/64 misses by up to 5e-3)."""
    rates, widths = _line(seed)
    noise = UniformNoise(half_width)
    assert noise.exact and noise_tables(noise).exact
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_EXACT_RTOL * np.max(np.abs(ref)))


@pytest.mark.parametrize("dimension", [1, 3])
def test_uniform_exact_walls_wide_cells_and_splits(dimension):
    """Occupied cells restart the line; cells much wider than Δ; and a cell cut
    into many thin pieces of its rate is the same cell (f_Z does not change),
    even when far more pieces than the default scratch holds lie within 2Δ."""
    rates = np.array([0.4, np.inf, 1.0, 0.0, 6.0, 0.05, 2.0])
    widths = np.array([0.7, 0.5, 9.0, 1.2, 0.4, 12.0, 0.6])
    noise = UniformNoise(0.5)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_EXACT_RTOL * np.max(np.abs(ref)))
    assert got[1] == 0.0
    # cut cell 4 (6/m, 0.4 m) into 2000 pieces: within 2Δ of each lie ~2000 cells
    k = 2000
    r2 = np.concatenate([rates[:4], np.full(k, rates[4]), rates[5:]])
    w2 = np.concatenate([widths[:4], np.full(k, widths[4] / k), widths[5:]])
    split = distorted_beam_mutual_information(np.exp(-r2), w2, noise=noise, dimension=dimension)
    keep = np.r_[0:5, 4 + k : 6 + k]
    np.testing.assert_allclose(split[keep], got, rtol=0, atol=SPLIT_RTOL * np.max(np.abs(got)))


@pytest.mark.parametrize(
    ("rates", "widths", "half_width", "dimension"),
    [
        ([1.0, 20.0, 0.5], [1.0, 300.0, 1.0], 0.5, 1),
        ([5.0], [400.0], 0.5, 2),
        ([0.5, 5.0, 1.0, 0.3], [1.0, 50.0, 1.0, 2.0], 0.5, 3),
        ([700.0, 0.5], [1.0, 1.0], 1e-3, 3),
    ],
)
def test_uniform_exact_sees_narrow_features_of_long_pieces(rates, widths, half_width, dimension):
    """λw in the hundreds with w >> Δ, or λ >> 1/Δ: the cell's own mass sits
    within 1/λ of a window piece hundreds of 1/λ long (review of session 5:
    the first version of the quadrature saw none of it and erred up to 110 %)."""
    rates, widths = np.array(rates), np.array(widths)
    noise = UniformNoise(half_width)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_EXACT_RTOL * np.max(np.abs(ref)))


@pytest.mark.parametrize("rate", [1e3, 1e4, 1e6])
def test_uniform_exact_steep_cell_has_the_closed_form(rate):
    """One cell with λΔ >> 1 before a wall, 1-D: f_Z rises as c(1 − e^{-λs}) at
    the support's start and falls as c e^{-λs} at its end, so
    MI = (c/λ)(1 − ∫(1 − e^{-u}) ln(1 − e^{-u}) du) = c π²/(6λ), c = 1/2Δ."""
    from rangemi.kernels.distorted import STATE, WORK_ROWS, distorted_line

    half_width = 0.5
    t = noise_tables(UniformNoise(half_width), unit=1.0)
    st, work, out = np.zeros(STATE), np.zeros((WORK_ROWS, t.cols)), np.empty(1)
    distorted_line(
        np.array([rate]), np.array([1.0]), 1, 1, 1.0, t.kern, t.wallv, t.params, st, work, out
    )
    assert out[0] == pytest.approx(math.pi**2 / (12 * half_width * rate), rel=CLOSED_FORM_RTOL)


def test_three_dimensions_needs_the_second_moment_information_term():
    """Lemma 3.4 in 3-D: h(Z|M) has E[N² I(N)] dθ; without it the brute force disagrees."""
    rates = np.array([0.3, 0.5, 0.2])
    widths = np.array([0.5, 0.6, 0.4])
    noise = GaussianNoise(0.4)
    got = distorted_beam_mutual_information(np.exp(-rates), widths, noise=noise, dimension=3)
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, 3)
    tol = DISTORTED_RTOL * np.max(np.abs(ref))
    np.testing.assert_allclose(got, ref, rtol=0, atol=tol)
    term = noise.second_moment_information
    assert abs(term) > 100 * tol  # dropping the term would fail the comparison above


def test_wide_cells_are_cut_into_pieces_exactly():
    noise = GaussianNoise(0.02)  # step 0.005: a 1.7 m cell is 340 steps, > SUB_BINS
    rates = np.array([0.3, 1.2, 0.05])
    widths = np.array([1.7, 0.9, 2.3])
    got = distorted_beam_mutual_information(np.exp(-rates), widths, noise=noise)
    # the same beam with every cell split by hand into 10 equal parts
    split_r = np.repeat(rates, 10)
    split_w = np.repeat(widths / 10, 10)
    fine = distorted_beam_mutual_information(np.exp(-split_r), split_w, noise=noise)
    np.testing.assert_allclose(got, fine[::10], rtol=1e-9)


def test_long_lines_reuse_the_buffer_correctly():
    """The f_Z ring buffer moves many times along a long line; results must not notice."""
    from rangemi.kernels.distorted import STATE, WORK_ROWS, distorted_line, work_columns

    rng = np.random.default_rng(7)
    n = 600
    rates = rng.choice([0.0, 0.3, 1.5], size=n)
    widths = rng.uniform(0.3, 1.3, n)
    t = noise_tables(GaussianNoise(0.3))
    out = {}
    for cols in (work_columns(t.K), 40 * work_columns(t.K)):
        st = np.zeros(STATE)
        work = np.zeros((WORK_ROWS, cols))
        o = np.empty(n)
        distorted_line(rates, widths, n, 2, 1.0, t.kern, t.wallv, t.params, st, work, o)
        out[cols] = o
    a, b = out.values()
    np.testing.assert_array_equal(a, b)
    # and the far end still agrees with the brute force
    noise = GaussianNoise(0.3)
    ref = brute_force_line(rates[-6:], widths[-6:], noise.pdf, noise.half_width, 2)
    np.testing.assert_allclose(a[-6:], ref, rtol=0, atol=DISTORTED_RTOL * np.max(np.abs(ref)))


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_units_scale_like_the_volume_element(dimension):
    """The same world in other length units: MI scales like length^(n-1)."""
    rates, widths = _line(3)
    a = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=GaussianNoise(0.2), dimension=dimension
    )
    c = 7.5
    b = distorted_beam_mutual_information(
        np.exp(-rates / c), widths * c, noise=GaussianNoise(0.2 * c), dimension=dimension
    )
    np.testing.assert_allclose(
        b,
        a * c ** (dimension - 1),
        rtol=SYMMETRY_RTOL,
        atol=SYMMETRY_RTOL * np.max(np.abs(a)) * c ** (dimension - 1),
    )


# ---------------------------------------------------------------- σ -> 0: Algorithm 1


def _equal_entropy_rate(noise):
    """Λ whose exponential noise Λe^{-Λr} has the same entropy: 1 - ln Λ = h(N)."""
    return math.exp(1.0 - noise.entropy)


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_small_noise_approaches_algorithm_1(dimension):
    """Both algorithms give C − h(N)·E_cont[R^(n−1)] as the noise vanishes.

    The MI of either diverges like −h(N) times the expected volume of the
    continuous part of the range (the wall's point mass contributes −P ln P
    to both), so Algorithm 2 with σ must be compared with Algorithm 1 at the
    noise rate of equal entropy, Λ = e^{1 − h(N)} (≈ 0.66/σ for a Gaussian).
    The difference then shrinks like σ.
    """
    vac = np.array([0.6, 0.9, 1.0, 0.3, 0.75])
    widths = np.array([0.5, 1.0, 0.7, 0.8, 0.6])
    errors = []
    sigmas = (0.05, 0.0125, 0.003125)
    for sigma in sigmas:
        noise = GaussianNoise(sigma)
        a2 = distorted_beam_mutual_information(
            vac, widths, noise=noise, dimension=dimension, dtheta=0.3
        )
        a1 = beam_mutual_information(
            vac, widths, dimension=dimension, dtheta=0.3, noise_rate=_equal_entropy_rate(noise)
        )
        errors.append(np.max(np.abs(a2 - a1)) / np.max(np.abs(a1)))
    # linear convergence: each 4x smaller σ cuts the difference about 4x
    for big, small in itertools.pairwise(errors):
        assert 3.0 < big / small < 5.0
    assert errors[-1] < SMALL_NOISE_RTOL


# ---------------------------------------------------------------- API errors


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"vacancy": [0.5, 1.2], "widths": [1, 1]}, r"\[0, 1\]"),
        ({"vacancy": [0.5, 0.5], "widths": [1, -1]}, "widths"),
        ({"vacancy": [0.5, 0.5], "widths": [1]}, "one length"),
        ({"vacancy": [[0.5]], "widths": [[1]]}, "1-D"),
        ({"vacancy": [0.5, np.nan], "widths": [1, 1]}, "NaN"),
        ({"vacancy": [0.5], "widths": [1], "dimension": 4}, "dimension"),
        ({"vacancy": [0.5], "widths": [1], "dtheta": 0}, "dtheta"),
        ({"vacancy": [0.5], "widths": [1], "step": -0.1}, "step"),
        ({"vacancy": [0.5], "widths": [1], "noise": 0.05}, "NoiseModel"),
    ],
)
def test_api_errors(kwargs, match):
    kwargs.setdefault("noise", GaussianNoise(0.1))
    with pytest.raises(ValueError, match=match):
        distorted_beam_mutual_information(**kwargs)


@pytest.mark.parametrize("noise", [GaussianNoise(0.05), UniformNoise(0.1)], ids=repr)
def test_beam_mutual_information_takes_the_noise(noise):
    """``rangemi.beam_mutual_information(..., noise=...)`` is Algorithm 2 (it once
    ignored the noise and returned Algorithm 1)."""
    from rangemi import beam_mutual_information

    rates, widths = _line(3)
    v = np.exp(-rates)
    got = beam_mutual_information(v, widths, dimension=3, dtheta=0.1, noise=noise)
    want = distorted_beam_mutual_information(v, widths, noise=noise, dimension=3, dtheta=0.1)
    np.testing.assert_array_equal(got, want)
    plain = beam_mutual_information(v, widths, dimension=3, dtheta=0.1)
    assert np.max(np.abs(plain - got)) > 10 * np.max(np.abs(got))  # ln Λ vs h(N)


def test_empty_beam():
    assert distorted_beam_mutual_information([], [], noise=GaussianNoise(0.1)).shape == (0,)


# the beam that went negative on classroom_incomplete (issue 16): a grey cell,
# free cells, the map edge 0.18 m away, noise wider than the whole beam
_BEHIND_RATES = [2.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
_BEHIND_WIDTHS = [0.0185, 0.007, 0.030, 0.021, 0.016, 0.035, 0.002, 0.037, 0.012]


@pytest.mark.parametrize(
    ("noise", "rtol"),
    [
        (UniformNoise(0.5), DISTORTED_EXACT_RTOL),
        (UniformNoise(0.5, exact=False), DISTORTED_UNIFORM_RTOL),
        (GaussianNoise(0.1), DISTORTED_RTOL),
        (GaussianNoise(0.05, truncate=4.0), DISTORTED_RTOL),
    ],
    ids=repr,
)
def test_readings_behind_the_sensor_count_by_their_distance(noise, rtol):
    """Issue 16: noise wider than the range makes readings z < 0 likely; such a
    reading is a point |z| behind the sensor, so its volume element in 2-D is |z|,
    not z (which made this beam's MI -0.0054 with UniformNoise(0.5), and the MI
    of 17 cells of a classroom crop negative). With a weight >= 0 the MI is
    E[w(Z) KL(f_{R|Z} || f_R)] >= 0; the reference integrates |z| directly."""
    rates = np.array(_BEHIND_RATES)
    widths = np.array(_BEHIND_WIDTHS)
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, 2)
    got = distorted_beam_mutual_information(
        np.exp(-rates),
        widths,
        noise=noise,
        dimension=2,
        step=noise.half_width / 128
        if isinstance(noise, UniformNoise) and not noise.exact
        else None,
    )
    assert ref[0] > 0.0
    assert got.min() >= 0.0
    np.testing.assert_allclose(got, ref, rtol=0, atol=rtol * np.abs(ref).max())


def test_noisy_map_is_never_negative():
    """A small map where readings behind the sensor are likely (0.03 m cells, a
    grey block, uniform noise of half-width 0.5 m): the MI was negative in 24 of
    144 cells (-0.017) before the volume element was |z|."""
    from rangemi import OccupancyGrid, mutual_information

    occ = np.zeros((12, 12))
    occ[3:9, 4:8] = 0.075
    grid = OccupancyGrid.from_occupancy(occ, resolution=0.03)
    mi = mutual_information(grid, 32, noise=UniformNoise(0.5))
    assert mi.min() > 0.0  # every cell sees the grey block


@pytest.mark.parametrize("shape", [(20, 20), (5, 6, 7)])
def test_rounding_of_a_zero_mi_is_zero(shape):
    """An all-free map: every beam ends at the map edge with nothing uncertain on
    the way, so its MI is 0, and h(Z) - h(Z|M) is a difference of equal terms.
    Algorithm 1 sums non-negative terms (no rounding below 0); Algorithm 2's
    rounding (it was -1e-15 in 80 % of the cells) is returned as 0 (docs/noise.md)."""
    from rangemi import OccupancyGrid, mutual_information

    grid = OccupancyGrid.from_occupancy(np.zeros(shape), resolution=0.05)
    for noise in (GaussianNoise(0.05), UniformNoise(0.05)):
        mi = mutual_information(grid, 16, noise=noise)
        assert np.all(mi == 0.0), noise


# ---------------------------------------------------------------- whole maps


def _grid(seed, shape, h=0.5, occupied=1.0):
    from rangemi import OccupancyGrid

    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, occupied, 0.3, 0.97, np.nan], size=shape, p=[0.45, 0.1, 0.2, 0.1, 0.15])
    return OccupancyGrid.from_occupancy(p, h, unknown=2.0)


@pytest.mark.parametrize(
    ("noise", "rtol"), [(GaussianNoise(0.4), SYMMETRY_RTOL), (UniformNoise(0.6), SPLIT_RTOL)]
)
def test_map_sweep_equals_per_beam_sums_on_axis_beams(noise, rtol):
    """With the 4 axis beams every line is a row or column: each cell's value is
    the sum of the per-beam API along its row/column (checked above vs brute force).
    The exact uniform quadrature bisects to a tolerance that depends on the
    length unit (cells here, steps there): equal to its accuracy."""
    from rangemi.mi.information import distorted_mutual_information

    grid = _grid(1, (5, 7))
    got = distorted_mutual_information(grid, 4, noise=noise)
    v = np.exp(-grid.rate)
    h = grid.resolution
    ref = np.zeros(grid.shape)
    ny, nx = grid.shape
    for y in range(ny):
        for x in range(nx):
            for cells in (v[y, x:], v[y, x::-1], v[y:, x], v[y::-1, x]):
                ref[y, x] += distorted_beam_mutual_information(
                    cells, np.full(cells.size, h), noise=noise, dtheta=np.pi / 2
                )[0]
    np.testing.assert_allclose(got, ref, rtol=rtol, atol=rtol * np.abs(ref).max())


def test_uniform_noise_on_a_3d_map_is_the_limit_of_the_node_grid():
    """The exact uniform quadrature through the 3-D sweep (lattice lines, the
    stack of cells behind sized for them) against the node grid, which
    converges to it like step² (measured 3.8e-5, 9.5e-6 of the largest MI at
    Δ/64, Δ/128)."""
    from rangemi.mi.information import distorted_mutual_information

    grid = _grid(3, (4, 5, 6))
    exact = distorted_mutual_information(grid, 12, noise=UniformNoise(0.7))
    top = np.max(np.abs(exact))
    gaps = []
    for div in (64, 128):
        node_grid = UniformNoise(0.7, exact=False)
        approx = distorted_mutual_information(grid, 12, noise=node_grid, step=0.7 / div)
        gaps.append(np.max(np.abs(approx - exact)) / top)
    assert gaps[1] < gaps[0] / 3
    assert gaps[1] < DISTORTED_UNIFORM_RTOL


def test_one_dimensional_map_has_two_beams():
    from rangemi import OccupancyGrid
    from rangemi.mi.information import distorted_mutual_information

    grid = OccupancyGrid.from_occupancy(np.array([0.0, 0.3, np.nan, 1.0, 0.1, 0.0]), 0.2)
    noise = GaussianNoise(0.05)
    got = distorted_mutual_information(grid, noise=noise)
    v = np.exp(-grid.rate)
    w = np.full(6, 0.2)
    ref = [
        distorted_beam_mutual_information(v[i:], w[i:], noise=noise, dimension=1)[0]
        + distorted_beam_mutual_information(v[i::-1], w[: i + 1], noise=noise, dimension=1)[0]
        for i in range(6)
    ]
    np.testing.assert_allclose(got, ref, rtol=SYMMETRY_RTOL)


@pytest.mark.parametrize("shape", [(6, 8), (4, 5, 6)])
def test_map_small_noise_approaches_algorithm_1(shape):
    """As for one beam; no certainly occupied cells, though: Algorithm 1 clips
    their rate to Λ, so a beam grazing one (width ~1e-6 m) passes, while
    Algorithm 2 stops there, as an occupied cell should."""
    from rangemi import mutual_information
    from rangemi.mi.information import distorted_mutual_information

    grid = _grid(2, shape, occupied=0.999)
    errs = []
    for sigma in (0.02, 0.005, 0.00125):
        noise = GaussianNoise(sigma)
        a2 = distorted_mutual_information(grid, 12, noise=noise)
        a1 = mutual_information(grid, 12, noise_rate=_equal_entropy_rate(noise))
        errs.append(np.max(np.abs(a2 - a1)) / np.max(np.abs(a1)))
    # at least linear in σ (faster while Λ ~ 0.66/σ still clips the 0.999 cells)
    assert errs[1] < errs[0] / 2
    assert errs[2] < errs[1] / 2
    assert errs[2] < 2 * SMALL_NOISE_RTOL


def test_noise_works_with_fields_of_view_and_refuses_conditionals():
    import math

    from rangemi import OccupancyGrid, conditional_mutual_information, mutual_information

    p = np.full((12, 15), np.nan)
    p[2:10, 2:10] = 0.0
    grid = OccupancyGrid.from_occupancy(p, 0.1, unknown=1.0)
    noise = GaussianNoise(0.05)
    full = mutual_information(grid, 24, noise=noise)
    quarters = mutual_information(grid, 24, noise=noise, fov=math.pi / 2, orientations=4)
    np.testing.assert_allclose(quarters.sum(axis=0), full, rtol=1e-10)
    with pytest.raises(ValueError, match="noise"):
        conditional_mutual_information(grid, [(0.5, 0.5)], 24, noise=noise)


def test_gaussian_default_step_is_a_quarter_sigma_at_any_truncation():
    for truncate, K in ((4.0, 16), (6.0, 24), (2.5, 10)):
        noise = GaussianNoise(0.2, truncate=truncate)
        assert noise.default_step == pytest.approx(0.05)
        assert noise_tables(noise).K == K


@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_noise_four_cells_wide(dimension):
    """σ = 4 cell widths over nearly opaque cells (λσ ≈ 20): the default 6σ
    model holds 1e-4 of the MI (a 4σ truncation's jumps cost ~2e-3 there)."""
    rng = np.random.default_rng(101)
    widths = rng.uniform(0.5, 1.5, 7)
    rates = rng.choice([0.0, 0.1, 0.7, 4.0], size=7) * rng.uniform(0.7, 1.3, 7)
    noise = GaussianNoise(4.0)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_RTOL * np.max(np.abs(ref)))


@pytest.mark.parametrize("dimension", [2, 3])
@pytest.mark.parametrize("rates", [[4.0], [0.0, 4.0, 0.7, 9.0]])
def test_steep_cells_meet_the_kernel_pointwise(rates, dimension):
    """A nearly opaque cell four steps deep (λ·dr = 4): its density sits within
    a quarter step of its entry, so the kernel's interpolant of ``f_N`` is met
    nearly pointwise. With the cubic tables alone the single cell erred 1.2e-3
    of its MI in 3-D (smooth 6σ noise, 4 cells wide); the quintic rows hold it
    to ~1e-5."""
    rates = np.asarray(rates)
    widths = np.linspace(1.0, 1.3, rates.size)
    noise = GaussianNoise(4.0, truncate=6.0)
    got = distorted_beam_mutual_information(
        np.exp(-rates), widths, noise=noise, dimension=dimension
    )
    ref = brute_force_line(rates, widths, noise.pdf, noise.half_width, dimension)
    np.testing.assert_allclose(got, ref, rtol=0, atol=DISTORTED_RTOL * np.max(np.abs(ref)))
