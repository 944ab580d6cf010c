"""A vectorisable natural logarithm for numba kernels.

LLVM turns a loop over ``math.log`` into one libm call per element; the
Algorithm 2 kernel takes tens of logarithms per cell, so it uses this one,
which inlines into the loop and vectorises: the exponent comes from the
float's bits, the mantissa is brought into ``[√½, √2)`` and
``ln m = 2 atanh s = 2 (s + s³/3 + …)`` with ``s = (m − 1)/(m + 1)``,
``|s| <= 0.1716``, summed to ``s^19`` (truncation < 1e-18).

Accuracy: within 1 ulp-ish (``|error| < 1e-15`` absolute for ``x`` in
``[1e-300, 1e300]``) for positive normal ``x``. ``x = 0`` returns a finite
``-1023 ln 2`` (so ``x ln x`` is 0); subnormals return wrong but finite
values whose ``x ln x`` is within 1e-305 of 0. Not for negative, inf or NaN
input (callers clamp).
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic

from .._numba import jit

__all__ = ["bits_to_float", "fast_ln", "float_to_bits", "xlogx"]

_LN2 = 0.6931471805599453
# bit pattern of sqrt(1/2): subtracting it before taking the exponent puts the
# mantissa in [sqrt(1/2), sqrt(2)).
_SQRT_HALF_BITS = 0x3FE6A09E667F3BCD


@intrinsic
def float_to_bits(typingctx, x):
    """The IEEE-754 bits of a float64 as an int64 (a bitcast, no conversion)."""
    if isinstance(x, types.Float) and x.bitwidth == 64:

        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], context.get_value_type(types.int64))

        return types.int64(types.float64), codegen
    return None


@intrinsic
def bits_to_float(typingctx, b):
    """The float64 whose IEEE-754 bits are the int64 ``b`` (a bitcast)."""
    if isinstance(b, types.Integer) and b.bitwidth == 64:

        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], context.get_value_type(types.float64))

        return types.float64(b), codegen
    return None


@jit(inline="always")
def fast_ln(x):
    """``ln x`` for positive normal ``x``, inlined and vectorisable (see module)."""
    b = float_to_bits(x)
    e = (b - _SQRT_HALF_BITS) >> 52
    m = bits_to_float(b - (e << 52))
    s = (m - 1.0) / (m + 1.0)
    s2 = s * s
    p = 1.0 / 19.0
    p = p * s2 + 1.0 / 17.0
    p = p * s2 + 1.0 / 15.0
    p = p * s2 + 1.0 / 13.0
    p = p * s2 + 1.0 / 11.0
    p = p * s2 + 1.0 / 9.0
    p = p * s2 + 1.0 / 7.0
    p = p * s2 + 1.0 / 5.0
    p = p * s2 + 1.0 / 3.0
    p = p * s2 + 1.0
    return e * _LN2 + 2.0 * s * p


@jit(inline="always")
def xlogx(v):
    """``φ(v) = v ln v`` for ``v >= 0`` (0 at 0), with :func:`fast_ln`."""
    return v * fast_ln(v) if v > 0.0 else 0.0
