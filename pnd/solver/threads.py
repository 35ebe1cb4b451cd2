"""The thread count inside compiled kernels, without a compiled reference to ``print``.

``numba.get_num_threads()`` called from a jitted function compiles numba's own overload, whose
never-taken error branch calls ``print``.  Numba types ``print`` only while ``builtins.print`` is
the built-in: Ray's driver replaces it (``ray.experimental.tqdm_ray`` patches it once actors'
log lines arrive), and every pnd kernel compiled after that failed with "Untyped global name
'print'".  :func:`num_threads` reads the same count through numba's intrinsic.
"""
from __future__ import annotations

import numba
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from pnd.jit import njit


try:
    from numba.np.ufunc.parallel import _iget_num_threads as _count
    from numba.np.ufunc.parallel import _launch_threads
except ImportError:  # pragma: no cover - a numba without the intrinsic: the public call (it references print)
    _count = numba.get_num_threads  # type: ignore[assignment]
    _launch_threads = None


@intrinsic
def _set_count(typingctx, n):
    """The threading layer's ``set_num_threads(int)`` called by its linker symbol.

    ``numba.set_num_threads`` in nopython code calls the same C function through a ctypes pointer,
    a constant address that makes every kernel holding it impossible to cache on disk (``pnd.jit``).
    """
    if _launch_threads is not None:
        _launch_threads()

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [ir.IntType(32)])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "set_num_threads")
        builder.call(fn, [context.cast(builder, args[0], signature.args[0], types.int32)])
        return context.get_dummy_value()

    return types.void(n), codegen


@njit(inline="always", cache=False)
def num_threads():
    """Threads numba uses now (what ``numba.get_num_threads()`` returns), callable in nopython code."""
    return _count()


@njit(inline="always")
def set_threads(n):
    """``numba.set_num_threads(n)`` for nopython code, without its range check (``1 <= n <=
    NUMBA_NUM_THREADS`` is the caller's: pnd only restores a count it read or sets 1)."""
    _set_count(n)


__all__ = ["num_threads", "set_threads"]
