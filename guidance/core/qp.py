"""DAQP's C entry point ``daqp_quadprog`` called from compiled code.

``daqp.solve`` (the Cython wrapper) fills three C structs, ``DAQPProblem``, ``DAQPSettings`` and
``DAQPResult``, and calls ``daqp_quadprog`` of the library compiled into its own extension
module. :func:`solve` does the same from a numba kernel, so a T-MPSP window iterates without
coming back to Python per QP (:func:`guidance.core.tmpsp.window_solve_qp`). The structs are
written into int64 buffers with the layouts of DAQP 0.11 (``types.h``, ``api.h``): the x86-64
C layout of the field lists below. The settings are those ``daqp.solve`` passes by default,
which equal the C defaults of ``daqp_default_settings``; the library copies ``sense`` into its
workspace and writes nothing else it is given but ``x``, ``lam`` and the result, so the numbers
are ``daqp.solve``'s to the bit (tests/unit/test_qp.py).

The ABI is guarded at import: the installed daqp must be of the tested minor series, export the
two symbols, and its ``daqp_default_settings`` must write exactly the struct below with the
defaults of ``daqp.solve``'s signature. Otherwise :data:`AVAILABLE` is False, one warning is
logged, and ``guidance.tmpsp`` calls ``daqp.solve`` as before (same numbers, slower).

With the JIT the symbol is registered with LLVM under a private name and called as a numba
``ExternalFunction`` (:func:`guidance.core.cfunc.external`): it is resolved by name when a
cached kernel is loaded, so the disk cache holds no process address. Under
``NUMBA_DISABLE_JIT=1`` the same calls go through ctypes.
"""

from __future__ import annotations

import ctypes
import inspect
import logging
from importlib import metadata

import daqp
import numpy as np
from numba import njit

from guidance.core.cfunc import external

_log = logging.getLogger(__name__)

TESTED_SERIES = "0.11"  # daqp minor series whose struct layouts are written here
_SYMBOL = "guidance_daqp_quadprog"  # private LLVM name of daqp_quadprog

# DAQPSettings of daqp 0.11 in declaration order: (field, C type), "d" double, "i" int.
SETTINGS_FIELDS = (
    ("primal_tol", "d"),
    ("dual_tol", "d"),
    ("zero_tol", "d"),
    ("pivot_tol", "d"),
    ("progress_tol", "d"),
    ("cycle_tol", "i"),
    ("iter_limit", "i"),
    ("fval_bound", "d"),
    ("eps_prox", "d"),
    ("eta_prox", "d"),
    ("rho_soft", "d"),
    ("rel_subopt", "d"),
    ("abs_subopt", "d"),
    ("sing_tol", "d"),
    ("refactor_tol", "d"),
    ("time_limit", "d"),
    ("w_soft", "d"),
    ("eq_reduction", "i"),
    ("presolve", "i"),
)
# DAQPProblem, 80 bytes: int n, m, ms; 6 pointers (H, f, A, bupper, blower, sense) from byte
# 16; int* break_points; int nh, problem_type. DAQPResult, 64 bytes: double *x, *lam; double
# fval, soft_slack; int exitflag, iter, nodes; double solve_time, setup_time.
PROBLEM_WORDS = 10
RESULT_WORDS = 8
_EXITFLAG_WORD = 4  # int exitflag at byte 32 of DAQPResult
_NO_LOWER = -1e30  # -DAQP_INF, the lower bound daqp.solve uses when none is given


def _settings_offsets() -> tuple[list[int], int]:
    """Byte offsets of SETTINGS_FIELDS and the struct size under the x86-64 C rules."""
    offsets, pos = [], 0
    for _, kind in SETTINGS_FIELDS:
        size = 8 if kind == "d" else 4
        pos = -(-pos // size) * size
        offsets.append(pos)
        pos += size
    return offsets, -(-pos // 8) * 8


def _bind() -> tuple[np.ndarray | None, object, str]:
    """The default settings buffer, the C function and, on a mismatch, why it is not used."""
    version = metadata.version("daqp")
    if version.split(".")[:2] != TESTED_SERIES.split("."):
        return None, None, f"daqp {version} is not the tested {TESTED_SERIES} series"
    try:
        lib = ctypes.CDLL(daqp.__file__)
        quadprog, defaults = lib.daqp_quadprog, lib.daqp_default_settings
    except (OSError, AttributeError) as exc:
        return None, None, f"daqp {version} does not export the C API ({exc})"
    offsets, size = _settings_offsets()
    sentinel = 0x5A5A5A5A5A5A5A5A
    buf = np.full(2 * size // 8, sentinel, dtype=np.int64)
    defaults.argtypes, defaults.restype = [ctypes.c_void_p], None
    defaults(buf.ctypes.data)
    raw = buf.view(np.uint8)
    wrapper = inspect.signature(daqp.solve).parameters
    for (name, kind), off in zip(SETTINGS_FIELDS, offsets, strict=True):
        dtype = np.float64 if kind == "d" else np.int32
        value = raw[off : off + (8 if kind == "d" else 4)].view(dtype)[0]
        if name not in wrapper or value != wrapper[name].default:
            return None, None, f"daqp {version}: DAQPSettings.{name} differs from daqp.solve's"
    if np.any(buf[size // 8 :] != sentinel):
        return None, None, f"daqp {version}: DAQPSettings is larger than {size} bytes"
    quadprog.argtypes, quadprog.restype = [ctypes.c_void_p] * 3, None
    settings = buf[: size // 8].copy()
    settings.flags.writeable = False
    return settings, quadprog, ""


SETTINGS, _CTYPES_QUADPROG, UNAVAILABLE_REASON = _bind()
AVAILABLE = SETTINGS is not None
"""Whether :func:`solve` may be called (the installed daqp has the tested ABI)."""
if not AVAILABLE:
    _log.warning("%s: the T-MPSP QP falls back to daqp.solve", UNAVAILABLE_REASON)
    SETTINGS = np.zeros(0, dtype=np.int64)

_quadprog_c = external(_SYMBOL, _CTYPES_QUADPROG, 3)  # (result, problem, settings)

PRIMAL_TOL = float(inspect.signature(daqp.solve).parameters["primal_tol"].default)
"""DAQP's primal feasibility tolerance (``daqp.solve``'s default, which :data:`SETTINGS` holds).

A solution may leave a row ``a z <= b`` by up to this much: an optimum on the box (5) can put a
control this far outside it (a throttle of -6.35e-7 was seen)."""
BOX_TOL = PRIMAL_TOL + 1e-12
"""How far a control leaving the QP (43) may lie outside the box (5) and still be round-off.

The box rows are unit rows, so their residual is the distance outside; ``U + dU`` adds a few
ulps of ``|U| <= 2`` (< 1e-15), covered by the 1e-12. A control further out is a defect."""


@njit(cache=True)
def _call(res, prob, settings, x, lam, hess, grad, a, bupper, blower, sense):
    """Point ``prob``/``res`` at the arrays and call daqp_quadprog.

    The arrays are arguments so that the caller's references keep them alive during the call:
    numba frees a local array after its last use, and an address taken as an integer is no use.
    """
    m = bupper.shape[0]
    prob[2] = hess.ctypes.data
    prob[3] = grad.ctypes.data
    prob[4] = a.ctypes.data if a.shape[0] else 0
    if m:
        prob[5] = bupper.ctypes.data
        prob[6] = blower.ctypes.data
        prob[7] = sense.ctypes.data
        res[1] = lam.ctypes.data
    res[0] = x.ctypes.data
    _quadprog_c(res.ctypes.data, prob.ctypes.data, settings.ctypes.data)


@njit(cache=True)
def solve(hess, grad, a, b, settings):
    """``min 1/2 z' H z + g' z`` subject to ``A z <= b`` by DAQP, as ``daqp.solve`` does it.

    The call ``daqp.solve(hess, grad, a, b, -1e30 * ones, zeros(intc))`` makes, with its default
    settings (``settings`` is :data:`SETTINGS`; only when :data:`AVAILABLE`). All arrays
    C-contiguous float64: ``hess`` (n, n), ``grad`` (n,), ``a`` (m, n), ``b`` (m,).

    Returns
    -------
    z : numpy.ndarray, shape (n,)
        The solution (meaningful only for ``exitflag > 0``).
    exitflag : int
        DAQP's exit flag (1 optimal, < 0 failure, -1 infeasible).
    """
    n = hess.shape[0]
    m = b.shape[0]
    z = np.empty(n)
    lam = np.empty(m)
    blower = np.full(m, _NO_LOWER)
    sense = np.zeros(m, dtype=np.int32)
    prob = np.zeros(PROBLEM_WORDS, dtype=np.int64)
    prob[0] = n + m * 4294967296  # int n, int m
    prob[1] = m - a.shape[0]  # int ms: no simple bounds here
    res = np.zeros(RESULT_WORDS, dtype=np.int64)
    # a fresh copy per call, as daqp.solve builds its settings per call
    _call(res, prob, settings.copy(), z, lam, hess, grad, a, b, blower, sense)
    flag = res[_EXITFLAG_WORD] & 0xFFFFFFFF
    if flag >= 0x80000000:
        flag -= 0x100000000
    return z, flag
