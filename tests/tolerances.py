"""Every numerical tolerance of the test suite, in one place, with its reason."""

#: Entropies and probabilities computed two ways in float64 (sums over a few hundred cells).
FLOAT_RTOL = 1e-12
#: World <-> cell round trips through a rotation: a few ulps of the coordinates.
COORD_ATOL = 1e-9
#: Per-cell occupancy written as an 8-bit grey level comes back within half a level.
EIGHT_BIT_ATOL = 0.5 / 255 + 1e-12
