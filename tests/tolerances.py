"""Every numerical tolerance of the test suite, in one place, with its reason."""

#: Algorithm 1 per beam against mpmath quadrature (issue 3: 1e-9 relative).
QUADRATURE_RTOL = 1e-9
#: ...plus this fraction of the entropy terms h(Z), h(Z|M) whose difference
#: is the MI: where the MI is ~0 (a wall) only absolute accuracy is meaningful.
QUADRATURE_ATOL_OF_ENTROPY = 1e-13
#: The range-limited recursion against quadrature: relative to the line's largest MI (the
#: subtraction S = U − (beyond the cut) costs a few ulps of U where S << U).
RANGE_RTOL = 1e-9
#: g_k(x) = γ(k+1, x)/x^k against mpmath, relative, for every x.
GAMMA_RTOL = 1e-14
#: Symmetries of a surface (rotation, mirror, parallel vs serial): only
#: rounding differs.
SYMMETRY_RTOL = 1e-9
#: The same world at another resolution: discretisation error of the sweeps.
RESOLUTION_RTOL = 0.05
#: Monte Carlo expected entropy reduction vs the 2-D/3-D MI surfaces
#: (Pearson correlation, issue 3 §4).
MC_CORRELATION_MIN = 0.97
#: How much lower the no-volume-element correlation must be ("clearly less").
MC_CORRELATION_GAP = 0.02
#: Mirror images (direction sets without 45° beams): the same lines, only
#: rounding differs.
MIRROR_RTOL = 1e-9

#: Entropies and probabilities computed two ways in float64 (sums over a few hundred cells).
FLOAT_RTOL = 1e-12
#: World <-> cell round trips through a rotation: a few ulps of the coordinates.
COORD_ATOL = 1e-9
#: Per-cell occupancy written as an 8-bit grey level comes back within half a level.
EIGHT_BIT_ATOL = 0.5 / 255 + 1e-12
#: Conditional bounds vs Monte Carlo (issue 4 §3): ratios conditional /
#: unconditional may fall outside [lower, upper] by this much (MC sampling
#: error of the ratio with the samples used, ~0.02-0.03, and the different
#: weighting of near and far cells by the discrete count).
MC_RATIO_MARGIN = 0.05
#: Share of cells whose Monte Carlo ratio must lie within the bounds.
MC_RATIO_INSIDE = 0.95
#: The upper conditional bound where it is tight (independent paths) against the
#: Monte Carlo ratio: 400 samples of a probability near 1/2 (standard error 0.025,
#: this is 3.2 of them) plus the spread of a scan's coverage over a cell (~0.02).
MC_TIGHT_ATOL = 0.08

#: A scan's coverage of a cell from 3600 beams against the reach-weighted area
#: sampled on 8 x 8 points per cell: the sampling's granularity at shadow
#: edges (1/64 of a cell per point row, measured 0.017) and the beams' spacing
#: (measured 0.004). A wrong swept area or reach is off by 0.5 or more.
COVERAGE_SAMPLING_ATOL = 0.03

# --- baselines (rangemi.baselines) -------------------------------------------------
#: Closed forms against sums of the same terms in another order (float64, <= 100 cells).
BASELINE_RTOL = 1e-10
#: Whole-map kernels against their serial Python twins (same terms, same order or close).
TWIN_RTOL = 1e-9
#: CSQMI closed form against enumeration + trapezoid integration over the reading.
CSQMI_ENUM_RTOL = 1e-7
#: FSMI limit σ -> 0, δ_occ -> ∞, δ_emp -> 0 at δ = 1e12 (error ~ δ_emp ln δ_emp, 1/δ_occ).
FSMI_LIMIT_RTOL = 1e-8
#: Monte Carlo means against their exact expectation: this many standard errors.
MC_SIGMAS = 4.5

# --- Algorithm 2 (rangemi.mi.noise) ----------------------------------------------------
#: Algorithm 2 per beam against brute-force convolution + quadrature at the
#: default step (issue 5: 1e-4 relative; measured ~1e-5), relative to the
#: largest |MI| along the line.
DISTORTED_RTOL = 1e-4
#: ...for the thesis's 4σ truncation where the MI is a small difference of
#: entropy terms (steep cells under noise as wide as the beam): this fraction
#: of |h(Z)| + |h(Z|M)| more (its e^-8 jumps are not resolved by the node grid).
DISTORTED_ATOL_OF_ENTROPY = 5e-5
#: The brute-force reference itself, checked by refining its quadrature.
BRUTE_FORCE_RTOL = 1e-8
#: Algorithm 2 with uniform noise at a step of Δ/128 (its kinks make the node
#: sum O(step²); measured ~2e-4 at Δ/64).
DISTORTED_UNIFORM_RTOL = 2e-4
#: Uniform noise integrated exactly between its kinks (kernels.box) against the
#: brute force, relative to the largest |MI| of the line: the reference's own
#: error (~1e-6 for noise several cells wide; the kernel agrees with a refined
#: reference to 3e-8).
DISTORTED_EXACT_RTOL = 1e-5
#: The range kernel's windows at the cut against its zone re-run (the same model by
#: other quadratures), relative to the largest |MI| of the line: for box noise
#: adaptive Gauss-Kronrod stopping at 1e-4 of the 7-point estimate against 1e-6
#: (measured 1e-9 on one harsh line, 2.5e-8 on three).
RANGE_WINDOW_RTOL = 1e-7
#: ...for Gaussian noise, whose window is summed on every second node: the coarse
#: sum sees the node-level error of the interpolated densities that the fine sum
#: averages out (measured <= 1.1e-7 on lines with near-opaque cells just beyond
#: the cut; the kernel itself is ~1e-5 from the definition, DISTORTED_RTOL).
RANGE_COARSE_RTOL = 1e-6
#: ...on every node (``CUT_STRIDE`` 1): the same node sums telescoped (measured 1e-15).
RANGE_TELESCOPE_RTOL = 1e-12
#: Exact uniform quadrature against a closed form (measured 1e-12..1e-14).
CLOSED_FORM_RTOL = 1e-10
#: The same line with a cell cut into thin pieces of its rate: the same f_Z,
#: integrated over another partition (measured 6e-9 of the line's largest MI).
SPLIT_RTOL = 3e-8
#: Closed-form noise constants against adaptive quadrature of the density.
NOISE_CONSTANT_RTOL = 1e-9
#: The vectorised logarithm against numpy's (absolute, plus this times |ln x|).
FAST_LN_ATOL = 1e-15
#: The cached Chebyshev kernel against the noise density (fraction of the peak).
KERNEL_FIT_ATOL = 1e-5
#: ... its quintic rows (a Gaussian at the default step σ/4: 2.4e-9; noise that is
#: polynomial between multiples of the step: exact).
KERNEL_QUINTIC_FIT_ATOL = 1e-8
#: Algorithm 2 (σ -> 0) against Algorithm 1 with the noise rate of equal
#: entropy, at σ = 3 mm on ~0.7 m cells: the difference shrinks like σ.
SMALL_NOISE_RTOL = 4e-3

# ---- exploration (tests/explore)
#: Ranges (metres) from the grid walk vs the slab-test reference: sums of a few
#: hundred cell widths in float64, then scaled by the resolution.
RANGE_ATOL = 1e-9
#: Segment lengths (cells) below which the slab-test reference calls a crossing a
#: corner touch (the kernels use 1e-9; random poses never come this close).
CROSSING_EPS = 1e-7
#: Geodesic distances (metres) from the numba Dijkstra vs scipy's: sums of up
#: to a few hundred steps of 1 and sqrt(2).
DISTANCE_ATOL = 1e-9
#: Relative spread allowed for the sample standard deviation of 4000 Gaussian
#: range errors (its standard error is 1.1 %; 5 % is > 4 standard errors).
NOISE_STD_RTOL = 0.05

# --- line tables (rangemi.kernels.lines) --------------------------------------------
#: Widths of a line's cells from the shared table vs a fresh walk of that line:
#: both exact intersections, differing by the rounding of the crossing parameters.
TABLE_WIDTH_ATOL = 1e-9
