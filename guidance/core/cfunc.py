"""A C function of a loaded library, made callable from kernels (``qp``, ``lapack``)."""

from __future__ import annotations

import ctypes

from numba import config, types


def external(symbol: str, func: object | None, n_args: int) -> object:
    """``func`` (a ctypes function, or None) as a kernel-callable ``void f(intp, ..., intp)``.

    ``n_args`` is the number of arguments, every one an integer (an address or a value).

    With the JIT, the function's address is registered with LLVM under the private name
    ``symbol`` and a numba ``ExternalFunction`` of that name is returned: it is resolved by
    name when a cached kernel is loaded, so the disk cache holds no process address. Pointers
    are passed as integers (the same register class on x86-64). Under ``NUMBA_DISABLE_JIT=1``
    it is ``func`` itself. With ``func`` None (the library does not have it) only the
    declaration is made: a kernel calling it compiles but must not run.
    """
    if config.DISABLE_JIT:
        return func
    if func is not None:
        import llvmlite.binding as llvm

        llvm.add_symbol(symbol, ctypes.cast(func, ctypes.c_void_p).value)
    return types.ExternalFunction(symbol, types.void(*([types.intp] * n_args)))
