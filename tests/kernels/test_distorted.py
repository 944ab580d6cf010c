"""The Algorithm 2 line kernel and its helpers, against independent references."""

import math

import mpmath as mp
import numpy as np
import pytest

from rangemi._numba import jit
from rangemi.kernels.distorted import (
    _HI,
    _OFF,
    _U,
    STATE,
    WORK_ROWS,
    _exp_moments,
    distorted_line,
    distorted_line_backward,
    distorted_start,
    distorted_step,
)
from rangemi.kernels.fastlog import fast_ln
from rangemi.mi.noise import GaussianNoise, UniformNoise, noise_tables
from tests.reference.distorted import _pieces, density_z
from tests.tolerances import FAST_LN_ATOL, KERNEL_FIT_ATOL


@jit
def _ln_array(x, out):
    for i in range(x.shape[0]):
        out[i] = fast_ln(x[i])


def test_fast_ln_against_numpy():
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [
            10.0 ** rng.uniform(-300, 300, 20000),
            1.0 + rng.uniform(-1e-6, 1e-6, 1000),
            [1.0, 2.0, 0.5, math.sqrt(0.5), math.sqrt(2.0), 2.2250738585072014e-308, 1e308],
        ]
    )
    out = np.empty_like(x)
    _ln_array(x, out)
    ref = np.log(x)
    assert np.all(np.abs(out - ref) <= FAST_LN_ATOL * np.maximum(1.0, np.abs(ref)))


def test_fast_ln_of_zero_is_finite():
    out = np.empty(2)
    _ln_array(np.array([0.0, 5e-324]), out)
    assert np.all(np.isfinite(out)) and np.all(out < -700)


@jit
def _moments(x, quintic):
    return _exp_moments(x, quintic)


_XS = [1e-12, 1e-5, 0.003, 0.0999, 0.1, 0.37, 0.9999, 1.0, 4.2, 60.0, 800.0]


@pytest.mark.parametrize("x", _XS)
def test_exp_moments_against_mpmath(x):
    p, *g = _moments(x, True)
    p4, *g4 = _moments(x, False)
    with mp.workdps(40):
        X = mp.mpf(x)
        assert p == pytest.approx(float(mp.exp(-X)), rel=1e-15)
        for r in range(6):
            exact = mp.gammainc(r + 1, 0, X) / X**r  # γ(r+1, x)/x^r
            assert g[r] == pytest.approx(float(exact), rel=1e-11)
    # without the quintic terms: the same first four, zeros after
    assert p4 == p and g4[:4] == g[:4] and g4[4:] == [0.0, 0.0]


def _run_line(rates, widths, noise, dimension, backward=False):
    t = noise_tables(noise)
    st = np.zeros(STATE)
    work = np.zeros((WORK_ROWS, t.cols))
    out = np.empty(len(rates))
    r = np.ascontiguousarray(rates, dtype=float)
    w = np.ascontiguousarray(widths, dtype=float)
    if backward:
        distorted_line_backward(
            r[::-1].copy(),
            w[::-1].copy(),
            r.size,
            dimension,
            1.0,
            t.kern,
            t.wallv,
            t.params,
            st,
            work,
            out,
        )
        return out[::-1], st, work, t
    distorted_line(r, w, r.size, dimension, 1.0, t.kern, t.wallv, t.params, st, work, out)
    return out, st, work, t


@pytest.mark.parametrize("noise", [GaussianNoise(0.2), UniformNoise(0.3)], ids=repr)
@pytest.mark.parametrize("dimension", [1, 2, 3])
def test_backward_order_and_step_api_agree(dimension, noise):
    rng = np.random.default_rng(3)
    rates = rng.choice([0.0, 0.5, 3.0, np.inf], size=30, p=[0.3, 0.4, 0.2, 0.1])
    widths = rng.uniform(0.1, 1.5, 30)
    a = _run_line(rates, widths, noise, dimension)[0]
    b = _run_line(rates, widths, noise, dimension, backward=True)[0]
    np.testing.assert_array_equal(a, b)
    # the per-cell API a sweep would call
    t = noise_tables(noise)
    st = np.zeros(STATE)
    work = np.zeros((WORK_ROWS, t.cols))
    distorted_start(st, work, t.wallv, t.params)
    c = np.empty(30)
    for i in range(29, -1, -1):
        c[i] = distorted_step(st, work, t.kern, t.wallv, t.params, rates[i], widths[i], dimension)
    np.testing.assert_array_equal(a, c)


@pytest.mark.parametrize("noise", [GaussianNoise(0.3), UniformNoise(0.25, exact=False)], ids=repr)
def test_buffered_density_is_the_convolution(noise):
    """After a line, the buffer holds f_Z of the first cell's beam near its start."""
    rates = np.array([0.8, 0.0, 2.5, 0.4, 7.0, 1.1])
    widths = np.array([0.45, 0.3, 0.7, 0.55, 0.2, 0.9])
    _, st, work, t = _run_line(rates, widths, noise, 2)
    dr, K = t.step, t.K
    off, hi, U = int(st[_OFF]), int(st[_HI]), st[_U]
    # node m sits at distance m dr before the wall; the wall at U_wall = dr/2
    total = widths.sum()
    nodes = np.arange(off, hi + 1)
    keep = (nodes * dr > U - noise.half_width) & (nodes * dr < U + noise.half_width)
    nodes = nodes[keep]
    z = U - nodes * dr  # range from the first cell's entry
    # the wall sits half a step off the grid, steep cells may move the grid by < 1 step
    assert abs(U - (total + 0.5 * dr)) < dr
    pieces, wall, mass = _pieces(rates, widths)
    ref = density_z(z, pieces, wall, mass, noise.pdf, noise.half_width, nodes=48)
    got = work[0, nodes - off]
    peak = noise.pdf(np.array([0.0]))[0]
    np.testing.assert_allclose(got, ref, rtol=0, atol=KERNEL_FIT_ATOL * peak)
    assert K * dr == pytest.approx(noise.half_width)
