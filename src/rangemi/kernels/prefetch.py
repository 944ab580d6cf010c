"""A software prefetch for numba kernels whose memory walks the hardware cannot guess.

The 3-D sweeps (:mod:`.sweep3`) read and write each walk entry's voxels in
three arrays, a row of the layout apart from the last entry's; asking for
the voxels a few entries ahead lets those cache misses overlap the
arithmetic (measured 1.3-1.6x on a 128 x 128 x 64 grid).
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["prefetch"]

_I8P = ir.IntType(8).as_pointer()
_I32 = ir.IntType(32)


@intrinsic
def prefetch(typingctx, arr, index):
    """Ask for the cache line of ``arr[index]`` (a hint: no bounds check, never faults)."""
    if isinstance(arr, types.Array) and isinstance(index, types.Integer):

        def codegen(context, builder, signature, args):
            ary = context.make_array(signature.args[0])(context, builder, args[0])
            ptr = builder.bitcast(builder.gep(ary.data, [args[1]]), _I8P)
            fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I32, _I32, _I32])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
            # read, keep in all cache levels, data cache
            builder.call(fn, [ptr, _I32(0), _I32(3), _I32(1)])
            return context.get_dummy_value()

        return types.none(arr, index), codegen
    return None
