"""Every numerical tolerance of the test suite, in one place, with its reason."""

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
