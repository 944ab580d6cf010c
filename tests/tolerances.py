"""Every numerical tolerance of the test suite, in one place, with its reason."""

#: Algorithm 1 per beam against mpmath quadrature (issue 3: 1e-9 relative).
QUADRATURE_RTOL = 1e-9
#: ...plus this fraction of the entropy terms h(Z), h(Z|M) whose difference
#: is the MI: where the MI is ~0 (a wall) only absolute accuracy is meaningful.
QUADRATURE_ATOL_OF_ENTROPY = 1e-13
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
