"""The one place that defines how rangemi compiles its numba kernels.

Every kernel module imports :func:`jit` (serial) or :func:`pjit` (parallel)
from here, so the compilation options are chosen once and deliberately:

* ``cache=True``: compiled machine code is stored on disk (``__pycache__`` or
  ``NUMBA_CACHE_DIR``) so a second process does not recompile.
* ``nogil=True``: kernels release the GIL, so callers may use threads.
* ``fastmath=FASTMATH``: only the flags that cannot change what a finite
  result means. ``contract`` lets LLVM fuse multiply-adds (FMA), ``nsz``
  ignores the sign of zero and ``arcp`` allows reciprocal multiplication.
  We do **not** use ``fastmath=True``: its ``nnan``/``ninf`` flags would let
  the compiler delete the ``isnan``/``isinf`` checks the kernels rely on
  (occupied cells carry ``inf`` rates), and ``reassoc`` would make results
  depend on vectorisation order.

A function is compiled either serial or parallel, never both with caching:
a parallel kernel's serial twin lives in the tests as plain Python.

Kernels that allocate nothing and whose per-cell helpers take arrays are
declared :func:`borrowing_jit`: compiled without numba's reference counting
(NRT). With it, every array passed into an inlined helper is increfed and
decrefed (atomic operations) wherever numba's pruning cannot pair them up —
inside branches, per cell: Algorithm 2's line loop spent ~70 ns per *free* cell
on them (3.5 ns without). Such a kernel borrows its callers' arrays: it may
not create, return or keep one.

Small per-cell helpers are declared ``jit(inline="always")``: numba pastes
them into their callers at the IR level. Without it every call would cross
a compiled-library boundary (cached code is not re-inlined by LLVM), with
its arguments and results spilled through memory — several times the cost
of the arithmetic itself. Note that numba's cache of a caller is keyed on
the caller's source file only: after editing an inlined helper, clear the
cache (``__pycache__/*.nbi``, ``*.nbc``) when developing.
"""

from __future__ import annotations

import numba

__all__ = ["FASTMATH", "borrowing_jit", "jit", "pjit"]

FASTMATH = frozenset({"contract", "nsz", "arcp"})

_COMMON = {"cache": True, "nogil": True, "fastmath": set(FASTMATH), "error_model": "numpy"}


def jit(func=None, **overrides):
    """Compile ``func`` as a serial nopython kernel with rangemi's options."""
    options = {**_COMMON, **overrides}
    if func is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(func)


def pjit(func=None, **overrides):
    """Compile ``func`` as a parallel (``prange``) nopython kernel."""
    options = {**_COMMON, "parallel": True, **overrides}
    if func is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(func)


def borrowing_jit(func=None, **overrides):
    """Compile ``func`` as a serial kernel without reference counting (see module).

    For allocation-free kernels only: arrays are borrowed from the caller.
    """
    return jit(func, **{"_nrt": False, **overrides})
