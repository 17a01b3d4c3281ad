"""numpy's own LAPACK ``dgesv`` called from compiled code: ``np.linalg.solve``'s numbers to the bit.

numba's ``np.linalg.solve`` calls scipy's LAPACK (``scipy.linalg.cython_lapack``), which is a
different OpenBLAS build than numpy's (here 0.3.30 against numpy's 0.3.31): on recorded T-MPSP
window Hessians it differs from numpy's result in the last bits in about a fifth of the solves,
and the closed loop amplifies that. :func:`solve` calls instead the ``dgesv`` that numpy's
``_umath_linalg`` links (``scipy_dgesv_64_`` of the scipy-openblas64 that numpy's wheels
bundle), with the column-major copy of ``a`` numpy passes it, so the solution is numpy's.

The symbol is looked up through ``_umath_linalg``'s own handle (the library numpy resolved it
in), and checked at import by one solve against ``np.linalg.solve``. Otherwise (another numpy
build: MKL, Accelerate, a system LAPACK) :data:`AVAILABLE` is False, one warning is logged and
``guidance.tmpsp`` solves in Python as before. As in :mod:`guidance.core.qp`, the symbol is
registered with LLVM under a private name (:func:`guidance.core.cfunc.external`: no process
address in the disk cache); under ``NUMBA_DISABLE_JIT=1`` the same call goes through ctypes.
"""

from __future__ import annotations

import ctypes
import logging

import numpy as np
from numba import njit

from guidance.core.cfunc import external

_log = logging.getLogger(__name__)

_SYMBOL = "guidance_numpy_dgesv"  # private LLVM name of numpy's dgesv
_NUMPY_SYMBOL = "scipy_dgesv_64_"  # ILP64 dgesv of the scipy-openblas64 in numpy's wheels
_N_ARGS = 8  # dgesv(N, NRHS, A, LDA, IPIV, B, LDB, INFO), every argument by address


def _bind() -> tuple[object, str]:
    """The dgesv numpy calls, as a ctypes function, and (when it cannot be used) why."""
    try:
        from numpy.linalg import _umath_linalg

        func = getattr(ctypes.CDLL(_umath_linalg.__file__), _NUMPY_SYMBOL)
    except (ImportError, OSError, AttributeError) as exc:
        return None, f"numpy's LAPACK does not export {_NUMPY_SYMBOL} ({exc})"
    func.argtypes, func.restype = [ctypes.c_void_p] * _N_ARGS, None
    return func, ""


_CTYPES_DGESV, UNAVAILABLE_REASON = _bind()

_dgesv_c = external(_SYMBOL, _CTYPES_DGESV, _N_ARGS)


@njit(cache=True)
def _call(ints, lu, ipiv, x):
    """Call dgesv on the arrays; ``ints`` holds N, NRHS, LDA, LDB, INFO (int64, ILP64).

    The arrays are arguments so that the caller's references keep them alive during the call.
    """
    p = ints.ctypes.data
    _dgesv_c(p, p + 8, lu.ctypes.data, p + 16, ipiv.ctypes.data, x.ctypes.data, p + 24, p + 32)


@njit(cache=True)
def solve(a, b):
    """``np.linalg.solve(a, b)`` for ``a`` (n, n) and ``b`` (n,), by the same dgesv call.

    Only when :data:`AVAILABLE`. Returns ``(x, info)``: LAPACK's ``info`` is > 0 for an exactly
    singular ``a`` (where ``np.linalg.solve`` raises ``LinAlgError("Singular matrix")``), and
    ``x`` is then meaningless.
    """
    n = a.shape[0]
    lu = np.empty((n, n))
    for i in range(n):  # column-major a, the copy numpy's linearize_matrix hands to dgesv
        for j in range(n):
            lu[j, i] = a[i, j]
    x = b.copy()
    ipiv = np.empty(n, dtype=np.int64)
    ints = np.zeros(5, dtype=np.int64)
    ints[0] = n
    ints[1] = 1
    ints[2] = n
    ints[3] = n
    _call(ints, lu, ipiv, x)
    return x, ints[4]


def _check() -> str:
    """Why the bound dgesv is not numpy's (empty when it is): one solve compared to the bit."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal((6, 6))
    b = rng.standard_normal(6)
    x, info = solve(a, b)
    if info != 0 or not np.array_equal(x, np.linalg.solve(a, b)):
        return f"{_NUMPY_SYMBOL} does not give np.linalg.solve's result"
    return ""


if _CTYPES_DGESV is not None:
    UNAVAILABLE_REASON = _check()
AVAILABLE = not UNAVAILABLE_REASON
"""Whether :func:`solve` may be called (numpy's dgesv was found and gives numpy's numbers)."""
if not AVAILABLE:
    _log.warning("%s: the T-MPSP Newton step solves in Python", UNAVAILABLE_REASON)
