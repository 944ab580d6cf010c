"""Symmetric bounded range noise and Algorithm 2 along one beam (seed §3.5).

A range reading is ``Z = R + N``: the true range ``R`` plus independent
additive noise ``N`` that is symmetric (``f_N(-x) = f_N(x)``) and bounded
(``|N| <= Δ``). Algorithm 2 needs from the noise only its density on
``[-Δ, Δ]`` and three constants (Lemmas 3.4-3.5): ``E[I(N)] = h(N)``,
``E[N²]`` and ``E[N² I(N)]``, where ``I(N) = -ln f_N(N)``.

* :class:`GaussianNoise` — a normal density of standard deviation ``σ``
  truncated at ``±truncate·σ`` and renormalised; its constants are those of
  the *truncated* density, in closed form.
* :class:`UniformNoise` — uniform on ``[-Δ, Δ]``.
* :class:`NoiseModel` — the base class: subclass it with a vectorised
  :meth:`~NoiseModel.pdf` and a ``half_width`` for any other symmetric
  bounded noise; the constants then come from numerical quadrature unless
  the subclass overrides them with closed forms.

Lengths are metres, information nats. :func:`parse_noise` reads the
command line's ``gaussian:0.05`` / ``uniform:0.1``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._validation import check_positive, whole_steps
from ..defaults import (
    DEFAULT_STEPS_PER_HALF_WIDTH,
    GAUSSIAN_STEPS_PER_SIGMA,
    GAUSSIAN_TRUNCATE,
    UNIFORM_STEPS_PER_HALF_WIDTH,
)
from ..kernels.box import BISECTION_COLUMNS, box_capacity
from ..kernels.distorted import ORDERS, work_columns
from ..kernels.params import (
    CUT_STRIDE,
    ENTROPY,
    EXACT_BOX,
    GRID,
    INV_STEP,
    MODE,
    PARAMS,
    STEP,
    STEPS,
    VARIANCE,
    VARIANCE_INFO,
)

#: The widest noise accepted (metres): beyond, lengths are not a range sensor's.
MAX_HALF_WIDTH = 1e6
#: The Gaussian's widest truncation (σ): e^{-38²/2} underflows double precision.
MAX_TRUNCATE = 38.0
#: Most steps of the kernel tables across the noise's half-width (``K = Δ/dr``).
MAX_TABLE_STEPS = 1 << 16
#: Most integration steps per cell (the node grid's work per partly free cell).
MAX_STEPS_PER_CELL = 1 << 14
#: A Gaussian truncated at least this many σ out is smooth to 1e-7 of its peak.
_SMOOTH_TRUNCATE = 5.7

__all__ = [
    "MAX_HALF_WIDTH",
    "MAX_STEPS_PER_CELL",
    "MAX_TABLE_STEPS",
    "MAX_TRUNCATE",
    "GaussianNoise",
    "NoiseModel",
    "NoiseTables",
    "UniformNoise",
    "as_noise",
    "check_noise",
    "check_work",
    "cut_stride",
    "noise_tables",
    "parse_noise",
    "table_steps",
]


class NoiseModel:
    """Additive, symmetric range noise bounded by ``|N| <= half_width``.

    Subclass it for your own noise: call ``super().__init__(half_width)``
    and implement :meth:`pdf`. The three constants of Algorithm 2 default to
    adaptive quadrature of the density; override :attr:`entropy`,
    :attr:`variance` and :attr:`second_moment_information` when closed forms
    are known. The density must be symmetric, integrate to 1 over
    ``[-Δ, Δ]``, and be smooth inside except possibly at whole multiples of
    the integration step (``0`` and ``±Δ`` always are).

    Parameters
    ----------
    half_width : float
        ``Δ`` in metres: ``f_N(x) = 0`` for ``|x| > Δ``.

    Examples
    --------
    >>> import numpy as np
    >>> class Triangular(NoiseModel):
    ...     def pdf(self, x):
    ...         x = np.abs(np.asarray(x, dtype=float))
    ...         d = self.half_width
    ...         return np.where(x < d, (d - x) / d**2, 0.0)
    >>> round(Triangular(0.1).variance, 6)   # Δ²/6
    0.001667
    """

    def __init__(self, half_width):
        self._half_width = check_positive(half_width, "half_width")
        if self._half_width > MAX_HALF_WIDTH:
            raise ValueError(
                f"half_width = {self._half_width:g} m: a range noise wider than "
                f"{MAX_HALF_WIDTH:g} m is not a sensor's; give the noise in metres"
            )

    @property
    def half_width(self) -> float:
        """``Δ`` in metres: the noise never exceeds it in magnitude."""
        return self._half_width

    def pdf(self, x) -> np.ndarray:
        """Density ``f_N(x)`` (per metre), vectorised; 0 outside ``[-Δ, Δ]``."""
        raise NotImplementedError(
            f"{type(self).__name__} must implement pdf(x), the noise density per metre"
        )

    # ---- constants of Algorithm 2 (numerical defaults) ----
    def _moment(self, kind: str) -> float:
        from scipy.integrate import quad

        d = self.half_width

        def integrand(x):
            f = float(np.asarray(self.pdf(np.array([x])))[0])
            if f <= 0.0:
                return 0.0
            info = -math.log(f)
            return {"mass": f, "info": f * info, "var": f * x * x, "var_info": f * x * x * info}[
                kind
            ]

        # symmetric: twice the integral over [0, Δ]
        value, _ = quad(integrand, 0.0, d, limit=200, epsabs=0.0, epsrel=1e-12)
        return 2.0 * value

    @property
    def entropy(self) -> float:
        """``E[I(N)] = h(N)``, the differential entropy of the noise (nats)."""
        return self._moment("info")

    @property
    def variance(self) -> float:
        """``E[N²]`` in m²."""
        return self._moment("var")

    @property
    def second_moment_information(self) -> float:
        """``E[N² I(N)]`` in m²·nats (the 3-D term of Lemma 3.4)."""
        return self._moment("var_info")

    @property
    def default_step(self) -> float:
        """Default integration step: ``Δ / 16`` metres."""
        return self.half_width / DEFAULT_STEPS_PER_HALF_WIDTH

    @property
    def smooth_step(self):
        """Largest step (metres) at which a plain node sum integrates a range density
        smoothed by this noise to rounding, or ``None`` (the default: no such
        claim; the integration step is used). With a maximum range, Algorithm 2
        sums the window at each cut on nodes this far apart
        (:mod:`rangemi.kernels.distorted_range`)."""
        return None

    def check(self) -> None:
        """Raise ValueError unless :meth:`pdf` is a symmetric density on ``[-Δ, Δ]``."""
        d = self.half_width
        x = np.linspace(-d, d, 1001)[1:-1]
        try:
            f = np.asarray(self.pdf(x), dtype=np.float64)
        except NotImplementedError:
            raise
        except Exception as exc:  # a user's pdf may raise anything
            raise ValueError(
                f"{type(self).__name__}.pdf failed on an array of points: {exc}; "
                "pdf(x) must accept a numpy array"
            ) from exc
        if f.shape != x.shape:
            raise ValueError(
                f"{type(self).__name__}.pdf must return one value per point (vectorised); "
                f"got shape {f.shape} for {x.shape}"
            )
        if not np.all(np.isfinite(f)) or (f < 0).any():
            raise ValueError(f"{type(self).__name__}.pdf must be finite and >= 0 on [-Δ, Δ]")
        g = np.asarray(self.pdf(-x), dtype=np.float64)
        if not np.allclose(f, g, rtol=1e-9, atol=1e-12 * max(f.max(), 1e-300)):
            raise ValueError(
                f"{type(self).__name__}.pdf is not symmetric (f(x) != f(-x)); Algorithm 2 "
                "needs symmetric noise (Lemmas 3.4-3.5)"
            )
        outside = np.asarray(self.pdf(np.array([-1.01 * d, 1.01 * d, -2 * d, 2 * d])))
        if np.any(outside != 0.0):
            raise ValueError(
                f"{type(self).__name__}.pdf is not 0 beyond half_width={d:g}; give the noise "
                "a half_width that bounds it"
            )
        mass = self._moment("mass")
        if abs(mass - 1.0) > 1e-6:
            raise ValueError(
                f"{type(self).__name__}.pdf integrates to {mass:.9g} over [-Δ, Δ], not 1; "
                "normalise the density"
            )

    def sample(self, rng, size) -> np.ndarray:
        """``size`` draws of ``N`` (metres) from ``rng`` (a numpy Generator), by
        inverting the distribution function tabulated on 4096 steps of ``[-Δ, Δ]``."""
        d = self.half_width
        x = np.linspace(-d, d, 4097)
        f = np.maximum(np.asarray(self.pdf(x), dtype=np.float64), 0.0)
        cdf = np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(x))))
        return np.interp(rng.random(size) * cdf[-1], cdf, x)

    @property
    def spec(self) -> str:
        """How the command line writes this noise (:func:`parse_noise` reads it back),
        or its ``repr`` for a model the command line has no name for."""
        return repr(self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(half_width={self.half_width!r})"


class GaussianNoise(NoiseModel):
    """Normal range noise of standard deviation ``sigma``, truncated and renormalised.

    The density is ``φ(x/σ) / (σ Z)`` on ``|x| <= truncate·σ`` (``Z`` the
    normal mass there) and 0 beyond, so ``Δ = truncate·σ``. The constants are
    exact for this truncated density (they tend to ``ln(σ√(2πe))``, ``σ²``
    and ``σ² ln(σ√(2πe³))`` as ``truncate`` grows).

    Parameters
    ----------
    sigma : float
        Standard deviation ``σ`` of the untruncated normal, metres (> 0).
    truncate : float
        Truncation in units of ``σ`` (> 0; default 6, where the density has
        dropped to ``e^{-18}`` of its peak). The truncation is what makes the
        noise bounded (Lemma 3.6); its jumps at ``±Δ`` are features that the
        node grid of Algorithm 2 does not resolve. At 6σ they are invisible
        (within 1e-5 of the MI at the default step wherever surveyed,
        docs/noise.md). ``truncate=4`` (the thesis's ``±4σ``, jumps of
        ``e^{-8}``) is ~1.25x faster and as accurate while σ is at most about
        one cell width, but where the noise is wider than the cells and some
        cells are nearly opaque it misses by up to a few 1e-3 of the (then
        small) MI.

    Examples
    --------
    >>> n = GaussianNoise(0.05)
    >>> round(n.half_width, 12)
    0.3
    >>> abs(n.entropy - math.log(0.05 * math.sqrt(2 * math.pi * math.e))) < 1e-3
    True
    """

    def __init__(self, sigma, truncate=GAUSSIAN_TRUNCATE):
        self._sigma = check_positive(sigma, "sigma")
        self._truncate = check_positive(truncate, "truncate")
        if not 1.0 <= self._truncate <= MAX_TRUNCATE:
            raise ValueError(
                f"truncate = {self._truncate:g}: the Gaussian is cut at ±truncate·σ, with "
                f"truncate from 1 to {MAX_TRUNCATE:g} (beyond, its density is 0 in double "
                "precision; the default is 6)"
            )
        super().__init__(self._sigma * self._truncate)
        c = self._truncate
        self._mass = math.erf(c / math.sqrt(2.0))
        self._phi_c = math.exp(-0.5 * c * c) / math.sqrt(2.0 * math.pi)

    @property
    def sigma(self) -> float:
        """``σ`` in metres."""
        return self._sigma

    @property
    def truncate(self) -> float:
        """``Δ/σ``."""
        return self._truncate

    def pdf(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        s = self._sigma
        f = np.exp(-0.5 * (x / s) ** 2) / (s * math.sqrt(2.0 * math.pi) * self._mass)
        return np.where(np.abs(x) <= self.half_width, f, 0.0)

    # standardised truncated moments E[X²], E[X⁴] (X = N/σ)
    def _std_moments(self):
        c, z, ph = self._truncate, self._mass, self._phi_c
        m2 = 1.0 - 2.0 * c * ph / z
        m4 = 3.0 - 2.0 * ph * (c**3 + 3.0 * c) / z
        return m2, m4

    @property
    def _log_norm(self) -> float:
        return math.log(self._sigma * math.sqrt(2.0 * math.pi) * self._mass)

    @property
    def entropy(self) -> float:
        m2, _ = self._std_moments()
        return self._log_norm + 0.5 * m2

    @property
    def variance(self) -> float:
        m2, _ = self._std_moments()
        return self._sigma**2 * m2

    @property
    def second_moment_information(self) -> float:
        m2, m4 = self._std_moments()
        return self._sigma**2 * (self._log_norm * m2 + 0.5 * m4)

    @property
    def default_step(self) -> float:
        """Default integration step: ``σ/4`` metres (``Δ/24`` at the default 6σ
        truncation), whatever the truncation: the density varies on the scale
        of ``σ``."""
        return self._sigma / GAUSSIAN_STEPS_PER_SIGMA

    @property
    def smooth_step(self):
        """``σ/2`` for a truncation of at least 5.7σ, else ``None``: a density
        smoothed by a Gaussian has Fourier modes ``e^{-σ²ω²/2}``, so the node
        sum's error at step ``h`` is ``~e^{-2π²σ²/h²}`` (``e^{-79}`` at ``σ/2``),
        apart from the truncation's jumps of ``e^{-t²/2}`` at ``±tσ`` (below 1e-7
        of the peak from ``t = 5.7``; the thesis's ``4σ`` jumps by 3e-4)."""
        return 0.5 * self._sigma if self._truncate >= _SMOOTH_TRUNCATE else None

    def sample(self, rng, size) -> np.ndarray:
        """``size`` draws of the truncated normal (metres) from ``rng``."""
        from scipy.special import ndtr, ndtri

        c = ndtr(self._truncate)
        return self._sigma * ndtri(1.0 - c + (2.0 * c - 1.0) * rng.random(size))

    @property
    def spec(self) -> str:
        return f"gaussian:{self._sigma!r}:{self._truncate!r}"

    def __repr__(self) -> str:
        return f"GaussianNoise(sigma={self._sigma!r}, truncate={self._truncate!r})"


class UniformNoise(NoiseModel):
    """Range noise uniform on ``[-half_width, half_width]``.

    Its density jumps at ``±Δ`` by its full height, so ``f_Z`` has a kink at
    every cell boundary ± Δ and vanishes like ``s`` at the edges of its
    support: the node grid of Algorithm 2 resolves that only to second order
    in the step (about 3e-4 of the MI at ``Δ/64`` when ``Δ`` is a cell width,
    5e-3 when it is four). But box noise needs no convolution:
    ``f_Z(z) = [F_R(z + Δ) − F_R(z − Δ)] / 2Δ`` with the range CDF ``F_R`` in
    closed form, so by default (``exact=True``) the window integrals are done
    by Gauss–Legendre between all its kinks with ``f_Z`` exact at every point
    (:mod:`rangemi.kernels.box`): within ~2e-8 of the MI, 2-3 µs per
    cell·beam. ``exact=False`` uses the node grid (default step ``Δ/64``).

    Parameters
    ----------
    half_width : float
        ``Δ`` in metres (> 0).
    exact : bool
        Integrate exactly between the kinks (default) or on the node grid.

    Examples
    --------
    >>> UniformNoise(0.1).entropy == math.log(0.2)
    True
    """

    def __init__(self, half_width, exact=True):
        super().__init__(half_width)
        if not isinstance(exact, (bool, np.bool_)):
            raise ValueError(f"exact must be True or False, got {exact!r}")
        self._exact = bool(exact)

    @property
    def exact(self) -> bool:
        """Whether Algorithm 2 integrates exactly between the kinks."""
        return self._exact

    def sample(self, rng, size) -> np.ndarray:
        """``size`` draws, uniform on ``[-Δ, Δ]`` (metres), from ``rng``."""
        return rng.uniform(-self.half_width, self.half_width, size)

    @property
    def spec(self) -> str:
        return f"uniform:{self.half_width!r}"

    def __repr__(self) -> str:
        extra = "" if self._exact else ", exact=False"
        return f"UniformNoise(half_width={self.half_width!r}{extra})"

    def pdf(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        return np.where(np.abs(x) <= self.half_width, 0.5 / self.half_width, 0.0)

    @property
    def entropy(self) -> float:
        return math.log(2.0 * self.half_width)

    @property
    def variance(self) -> float:
        return self.half_width**2 / 3.0

    @property
    def second_moment_information(self) -> float:
        return self.variance * self.entropy

    @property
    def default_step(self) -> float:
        """Default integration step: ``Δ / 64`` metres (see the class notes)."""
        return self.half_width / UNIFORM_STEPS_PER_HALF_WIDTH


def table_steps(half_width: float, step: float) -> int:
    """``K``: the whole number of steps of at most ``step`` in ``[0, Δ]`` (>= 1)."""
    return max(1, whole_steps(half_width, step))


def check_work(noise, step, K, cell, exact) -> None:
    """Refuse kernel tables or integration grids too large to compute (a clear error
    before any work, instead of hours or an out-of-memory kill).

    ``K`` steps across the half-width; ``cell`` the largest cell or crossing the
    kernel will integrate (metres). Exact uniform noise integrates without a grid.
    """
    if exact:
        return
    if K > MAX_TABLE_STEPS:
        raise ValueError(
            f"step = {step:g} m puts {K} steps across the noise's half-width "
            f"{noise.half_width:g} m (at most {MAX_TABLE_STEPS}: the kernel tables grow with "
            f"it); use step >= {noise.half_width / MAX_TABLE_STEPS:.3g} m"
        )
    per_cell = cell / (noise.half_width / K)
    if cell / noise.half_width > MAX_STEPS_PER_CELL:
        raise ValueError(
            f"the noise ({noise!r}) is {cell / noise.half_width:.3g} times narrower than a "
            f"cell of {cell:g} m (at most {MAX_STEPS_PER_CELL}): for noise this much narrower "
            "than the cells use Algorithm 1 (noise=None), its limit as the noise vanishes"
        )
    if per_cell > MAX_STEPS_PER_CELL:
        raise ValueError(
            f"the noise ({noise!r}) with its step {noise.half_width / K:.3g} m is "
            f"{per_cell:.3g} integration steps per cell of {cell:g} m (at most "
            f"{MAX_STEPS_PER_CELL}): use a step >= {cell / MAX_STEPS_PER_CELL:.3g} m, or, "
            "for noise this much narrower than the cells, Algorithm 1 (noise=None), its "
            "limit as the noise vanishes"
        )


def check_noise(noise) -> NoiseModel:
    """``noise`` itself if it is a valid :class:`NoiseModel` (a user's subclass is
    checked to be a symmetric density on ``[-Δ, Δ]``)."""
    if not isinstance(noise, NoiseModel):
        raise ValueError(
            f"noise must be a NoiseModel (GaussianNoise(sigma), UniformNoise(half_width) or "
            f"a subclass), got {type(noise).__name__}; parse_noise('gaussian:0.05') builds one"
        )
    if type(noise) not in (GaussianNoise, UniformNoise):
        noise.check()  # a user's subclass: make sure it is a symmetric density
    return noise


class NoiseTables:
    """What the Algorithm 2 kernel needs of a noise model at one step.

    Attributes
    ----------
    step : float
        Integration step ``dr = Δ/K`` actually used (metres, or the unit the
        tables were built in).
    K : int
        ``Δ / dr``, a whole number so that ``±Δ`` fall on grid nodes.
    kern : numpy.ndarray, shape (20, 2K)
        Chebyshev interpolants of ``f_N`` on each bin of the grid, in powers
        of the scaled offset: cubic (rows 0-3) and quintic (rows 4-9); then
        the same for ``f_N ln f_N`` (rows 10-19: the 2-D term of readings
        below 0, docs/noise.md).
    wallv : numpy.ndarray, shape (4K,)
        ``f_N((m - 1/2) dr)`` for ``m = -K+1..K``: a wall's ``f_Z`` at the
        nodes (walls sit half a step off the node grid); then ``f_N ln f_N``
        at the same points.
    params : numpy.ndarray, shape (7,)
        The step, ``K``, the noise constants and the quadrature mode, slot by
        slot as :mod:`rangemi.kernels.params` names them.
    cols : int
        Columns of the kernel's ``work`` scratch for lines traced across a
        grid of cells of side ``unit``.
    """

    def __init__(self, step, K, kern, wallv, params, cols):
        self.step = step
        self.K = K
        self.kern = kern
        self.wallv = wallv
        self.params = params
        self.cols = cols

    @property
    def exact(self) -> bool:
        """Whether the tables select the exact quadrature of uniform noise."""
        return bool(self.params[MODE] == EXACT_BOX)


def noise_tables(noise: NoiseModel, step=None, *, unit=1.0) -> NoiseTables:
    """Kernel tables of ``noise`` for integration step ``step``.

    Parameters
    ----------
    noise : NoiseModel
        The noise (lengths in metres), already checked by :func:`check_noise`
        (the API does it once per call; this function does not repeat it).
    step : float, optional
        Requested integration step in metres; rounded **down** to ``Δ/K``
        with ``K`` whole. Default :attr:`NoiseModel.default_step` (``Δ/16``,
        ``σ/4`` for a Gaussian; ``Δ/64`` for uniform noise). Cost per
        partly free cell and beam grows like ``(w + 2Δ)/step`` on top of a
        fixed part; the error falls fast with the step: for the default 6σ
        Gaussian on map-like lines at most ~1e-6 of the MI at ``σ/4``, 1.3e-4
        at ``σ/2``, 7e-2 at ``σ`` (docs/noise.md). Uniform noise has kinks
        that the node sum resolves only to ``O(step²)``; with ``exact=True``
        (its default) it is integrated exactly and the step is not used.
    unit : float
        Length unit of the returned tables in metres (e.g. the cell side
        when the caller works in cells); everything is divided by it.

    Returns
    -------
    NoiseTables
    """
    if not isinstance(noise, NoiseModel):
        noise = check_noise(noise)  # raises the API's error
    unit = check_positive(unit, "unit")
    exact = isinstance(noise, UniformNoise) and noise.exact  # box noise: kernels.box
    delta = noise.half_width
    if step is None:
        step = noise.default_step
    step = check_positive(step, "step")
    K = table_steps(delta, step)
    dr = delta / K
    check_work(noise, step, K, unit, exact)
    h = 0.5 * dr
    # Chebyshev interpolants on [-1, 1] (scaled ν = (u - c)/h) in the monomial
    # basis, one block of rows per order (cubic, quintic)
    D = np.arange(-K + 1, K + 1)  # m - j
    fits = []
    phi_fits = []  # the same for f_N ln f_N (f_N per unit), the 2-D term of readings < 0
    for order in ORDERS:
        nodes = np.cos((2.0 * np.arange(order) + 1.0) * math.pi / (2.0 * order))
        vander = np.vander(nodes, order, increasing=True)
        args = (0.5 - D)[:, None] * dr + h * nodes[None, :]
        vals = np.asarray(noise.pdf(args), dtype=np.float64)
        fits.append(np.linalg.solve(vander, vals.T))  # (order, 2K)
        phi_fits.append(np.linalg.solve(vander, _plogp(vals * unit).T))
    coef = np.vstack(fits)
    # f_N at the nodes seen from a wall half a step above node 0
    wallv = np.asarray(noise.pdf((np.arange(-K + 1, K + 1) - 0.5) * dr), dtype=np.float64)
    # rescale to the requested unit: densities ×unit, lengths ÷unit
    ln_u = math.log(unit)
    var = noise.variance / unit**2
    du = dr / unit
    fw = wallv * unit
    kern = np.vstack((coef * unit, np.vstack(phi_fits)))
    fw = np.concatenate((fw, _plogp(fw)))
    params = np.empty(PARAMS)
    params[STEP] = du
    params[STEPS] = float(K)
    params[ENTROPY] = noise.entropy - ln_u
    params[VARIANCE] = var
    params[VARIANCE_INFO] = noise.second_moment_information / unit**2 - ln_u * var
    params[INV_STEP] = 1.0 / du
    params[MODE] = EXACT_BOX if exact else GRID
    params[CUT_STRIDE] = cut_stride(noise, dr)
    cols = work_columns(K)
    if exact:  # the stack of cells within 2Δ, and the bisection stack
        cols = max(cols, box_capacity(delta / unit), BISECTION_COLUMNS)
    return NoiseTables(du, K, np.ascontiguousarray(kern), np.ascontiguousarray(fw), params, cols)


def cut_stride(noise: NoiseModel, step: float) -> float:
    """Node steps between the nodes of the range kernel's window at a cut: the
    largest power of two (at most 8) whose multiple of ``step`` is within the
    noise's :attr:`~NoiseModel.smooth_step`; 1 where it makes no claim."""
    smooth = noise.smooth_step
    stride = 1
    if smooth is not None:
        while stride < 8 and 2 * stride * step <= smooth * (1.0 + 1e-12):
            stride *= 2
    return float(stride)


def _plogp(f):
    """``f ln f`` (0 where ``f = 0``)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f > 0.0, f * np.log(np.where(f > 0.0, f, 1.0)), 0.0)


_NOISE_KINDS = {"gaussian": GaussianNoise, "uniform": UniformNoise}


def parse_noise(spec: str) -> NoiseModel:
    """Build a noise model from a command-line spec.

    ``gaussian:SIGMA[:TRUNCATE]`` (metres; truncation in σ, default 6) or
    ``uniform:HALF_WIDTH`` (metres).

    Examples
    --------
    >>> parse_noise("gaussian:0.05")
    GaussianNoise(sigma=0.05, truncate=6.0)
    >>> parse_noise("uniform:0.1")
    UniformNoise(half_width=0.1)
    """
    usage = "use gaussian:SIGMA[:TRUNCATE] or uniform:HALF_WIDTH, lengths in metres"
    if not isinstance(spec, str):
        raise ValueError(f"noise spec must be a string, got {type(spec).__name__}; {usage}")
    parts = spec.strip().split(":")
    kind = parts[0].strip().lower()
    if kind not in _NOISE_KINDS:
        raise ValueError(f"unknown noise kind {parts[0]!r} in {spec!r}; {usage}")
    nargs = {"gaussian": (1, 2), "uniform": (1, 1)}[kind]
    values = parts[1:]
    if not nargs[0] <= len(values) <= nargs[1]:
        raise ValueError(f"noise spec {spec!r} has {len(values)} number(s); {usage}")
    numbers_ = []
    for text in values:
        try:
            numbers_.append(float(text))
        except ValueError:
            raise ValueError(f"{text!r} in noise spec {spec!r} is not a number; {usage}") from None
    try:
        return _NOISE_KINDS[kind](*numbers_)
    except ValueError as exc:
        raise ValueError(f"noise spec {spec!r}: {exc}") from None


def as_noise(value) -> NoiseModel | None:
    """The one reading of a ``noise`` setting: a :class:`NoiseModel` or ``None``.

    ``None`` and ``0`` mean no noise; a :class:`NoiseModel` is checked and
    kept; a string is a command-line spec (:func:`parse_noise`); a positive
    number is the σ (metres) of a :class:`GaussianNoise` at the default
    truncation. Used wherever a setting rather than the API names the noise
    (the command line, the exploration simulator's sensor).

    Examples
    --------
    >>> as_noise("uniform:0.1"), as_noise(0.05), as_noise(0)
    (UniformNoise(half_width=0.1), GaussianNoise(sigma=0.05, truncate=6.0), None)
    """
    if value is None:
        return None
    if isinstance(value, NoiseModel):
        return check_noise(value)
    if isinstance(value, str):
        text = value.strip()
        try:
            number = float(text)
        except ValueError:
            return parse_noise(text)
        return as_noise(number)
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating)):
        raise ValueError(
            f"noise must be a NoiseModel, a spec such as 'gaussian:0.05', a σ in metres or "
            f"None, got {value!r}"
        )
    sigma = float(value)
    if sigma == 0.0:
        return None
    if not (math.isfinite(sigma) and sigma > 0.0):
        raise ValueError(f"noise σ must be a finite number of metres >= 0, got {value!r}")
    return GaussianNoise(sigma)
