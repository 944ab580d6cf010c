"""Every numerical tolerance of the test suite, in one place, with its reason."""

#: Entropies and probabilities computed two ways in float64 (sums over a few hundred cells).
FLOAT_RTOL = 1e-12
#: World <-> cell round trips through a rotation: a few ulps of the coordinates.
COORD_ATOL = 1e-9
#: Per-cell occupancy written as an 8-bit grey level comes back within half a level.
EIGHT_BIT_ATOL = 0.5 / 255 + 1e-12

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
