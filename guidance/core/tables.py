"""GHAME3 point-mass tables as arrays, and their piecewise-(bi)linear lookups, compiled.

The seven GHAME3 tables share one set of Mach breakpoints, so Mach is located once per
evaluation. ``tab`` is the one 2-D array built by :func:`pack` (``model.arrays`` of
:class:`guidance.vehicle.GhameModel`; one array, not a tuple of seven, because unboxing a tuple
costs about a microsecond per kernel call), its rows:

``0``                      header ``[nM, nA, nT, S_ref m^2, capture area m^2]``
``1``                      ``mach_bp`` (nM,), Mach breakpoints shared by all tables
``2 .. 6``                 ``mach_y`` (5, nM), cd0, cl0, ckk, cla, cla0 of the drag polar
``7``                      ``ca_bp`` (nA,), alpha_deg breakpoints of the capture-area ratio
``8 .. 8+nA-1``            ``ca_z`` (nA, nM), ca, the thrust coefficient C_T of (2)
``8+nA``                   ``spi_bp`` (nT,), throttle breakpoints of the specific impulse
``9+nA .. 9+nA+nT-1``      ``spi_z`` (nT, nM), spi [s]

Rows are padded with zeros to the widest; the header gives the lengths.
"""

from __future__ import annotations

import numpy as np
from numba import config, njit
from numba.core import cgutils
from numba.extending import intrinsic

from guidance.core.errors import ALPHA, MACH, OK, THROTTLE

# Relative slack at the table ends, so that a value equal to a breakpoint up to round-off
# (e.g. alpha = -3 deg converted through radians) is not reported as leaving the table.
END_SLACK = 1e-9
_ZERO = (0.0,) * 16


def pack(mach_bp, mach_y, ca_bp, ca_z, spi_bp, spi_z, consts) -> np.ndarray:
    """The tables as the one array ``tab`` the kernels take (layout in the module docstring)."""
    mach_bp, mach_y = np.asarray(mach_bp, float), np.asarray(mach_y, float)
    ca_bp, ca_z = np.asarray(ca_bp, float), np.asarray(ca_z, float)
    spi_bp, spi_z = np.asarray(spi_bp, float), np.asarray(spi_z, float)
    n_m, n_a, n_t = mach_bp.size, ca_bp.size, spi_bp.size
    if mach_y.shape != (5, n_m) or ca_z.shape != (n_a, n_m) or spi_z.shape != (n_t, n_m):
        raise ValueError("GHAME3 table shapes do not match their breakpoints")
    tab = np.zeros((9 + n_a + n_t, max(n_m, n_a, n_t, 5)))
    tab[0, :5] = n_m, n_a, n_t, consts[0], consts[1]
    tab[1, :n_m] = mach_bp
    tab[2:7, :n_m] = mach_y
    tab[7, :n_a] = ca_bp
    tab[8 : 8 + n_a, :n_m] = ca_z
    tab[8 + n_a, :n_t] = spi_bp
    tab[9 + n_a :, :n_m] = spi_z
    return tab


def _borrow_py(tab: np.ndarray) -> np.ndarray:
    """Pure-Python :func:`borrow` (``NUMBA_DISABLE_JIT=1``): the array itself."""
    return tab


@intrinsic
def _borrow_jit(typingctx, tab):
    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, value=args[0])
        ary.meminfo = cgutils.get_null_value(ary.meminfo.type)
        return ary._getvalue()

    return tab(tab), codegen


# ``borrow(tab)`` in a kernel: ``tab`` without its reference count (a view that owns nothing).
# Every compiled function taking an array increments and decrements its count on entry and
# exit, atomically; on a borrowed array both are a null test. Valid while the caller holds
# ``tab``: the kernels only read it, and nothing they return holds it.
borrow = _borrow_py if config.DISABLE_JIT else _borrow_jit


@njit(cache=True)
def locate(bp, x: float) -> tuple[bool, int, float]:
    """Segment ``i`` and fraction ``s`` with ``x = bp[i] + s (bp[i+1] - bp[i])``.

    Returns ``(inside, i, s)``; ``inside`` is False outside the breakpoints (with the slack
    ``END_SLACK``) or for NaN.
    """
    n = bp.shape[0]
    lo, hi = bp[0], bp[n - 1]
    slack = END_SLACK * max(1.0, abs(lo), abs(hi))
    if not (lo - slack <= x <= hi + slack):
        return False, 0, 0.0
    i = 0  # bisect_right(bp, x) - 1, held to the end segments
    while i < n and bp[i] <= x:
        i += 1
    i = min(max(i - 1, 0), n - 2)
    return True, i, (x - bp[i]) / (bp[i + 1] - bp[i])


@njit(cache=True)
def _locate_row(tab, row: int, n: int, x: float) -> tuple[bool, int, float]:
    """:func:`locate` on the breakpoints ``tab[row, :n]``, indexing ``tab`` in place.

    A slice of ``tab`` would cost an atomic reference count increment and decrement each.
    """
    lo, hi = tab[row, 0], tab[row, n - 1]
    slack = END_SLACK * max(1.0, abs(lo), abs(hi))
    if not (lo - slack <= x <= hi + slack):
        return False, 0, 0.0
    i = 0  # bisect_right(bp, x) - 1, held to the end segments
    while i < n and tab[row, i] <= x:
        i += 1
    i = min(max(i - 1, 0), n - 2)
    b0 = tab[row, i]
    return True, i, (x - b0) / (tab[row, i + 1] - b0)


@njit(cache=True)
def coefficients(tab, mach: float, alpha_deg: float, throttle: float):
    """All GHAME3 table values and slopes at one flight condition.

    Returns ``(status, bad_value, c)`` with ``c`` the 16-tuple ``(cd0, cd0_M, cl0, cl0_M, ckk,
    ckk_M, cla, cla_M, cla0, cla0_M, ct, dct/dalpha_deg, dct/dM, isp, disp/dthrottle,
    disp/dM)``; status ``MACH``, ``ALPHA`` or ``THROTTLE`` names the variable that left its
    table (checked in that order), ``bad_value`` its value.
    """
    # Rows of tab indexed in place (module docstring), no slices: each slice of tab costs an
    # atomic reference count increment and decrement, most of this function's time.
    tab = borrow(tab)
    n_m, n_a, n_t = int(tab[0, 0]), int(tab[0, 1]), int(tab[0, 2])
    ok, j, t = _locate_row(tab, 1, n_m, mach)
    if not ok:
        return MACH, mach, _ZERO
    j1 = j + 1
    dm = tab[1, j1] - tab[1, j]
    ok, i, s = _locate_row(tab, 7, n_a, alpha_deg)
    if not ok:
        return ALPHA, alpha_deg, _ZERO
    ra = 8 + i  # ca_z row i
    a00, a01, a10, a11 = tab[ra, j], tab[ra, j1], tab[ra + 1, j], tab[ra + 1, j1]
    aa, ab = a00 + t * (a01 - a00), a10 + t * (a11 - a10)
    ok, k, r = _locate_row(tab, 8 + n_a, n_t, throttle)
    if not ok:
        return THROTTLE, throttle, _ZERO
    rb = 9 + n_a + k  # spi_z row k
    b00, b01, b10, b11 = tab[rb, j], tab[rb, j1], tab[rb + 1, j], tab[rb + 1, j1]
    ba, bb = b00 + t * (b01 - b00), b10 + t * (b11 - b10)
    y0, y1, y2, y3, y4 = tab[2, j], tab[3, j], tab[4, j], tab[5, j], tab[6, j]
    d_cd0, d_cl0, d_ckk = tab[2, j1] - y0, tab[3, j1] - y1, tab[4, j1] - y2
    d_cla, d_cla0 = tab[5, j1] - y3, tab[6, j1] - y4
    return (
        OK,
        0.0,
        (
            y0 + t * d_cd0,
            d_cd0 / dm,
            y1 + t * d_cl0,
            d_cl0 / dm,
            y2 + t * d_ckk,
            d_ckk / dm,
            y3 + t * d_cla,
            d_cla / dm,
            y4 + t * d_cla0,
            d_cla0 / dm,
            aa + s * (ab - aa),
            (ab - aa) / (tab[7, i + 1] - tab[7, i]),
            ((1.0 - s) * (a01 - a00) + s * (a11 - a10)) / dm,
            ba + r * (bb - ba),
            (bb - ba) / (tab[8 + n_a, k + 1] - tab[8 + n_a, k]),
            ((1.0 - r) * (b01 - b00) + r * (b11 - b10)) / dm,
        ),
    )


@njit(cache=True)
def interp_columns(t, grid, values):
    """``np.interp`` of every column of ``values`` (N, k) on ``grid`` (N,) at each ``t`` (m,).

    numpy's algorithm, term for term (so the results are the same to the bit): outside the grid
    the end values; on a breakpoint its value; else ``slope (t - x_j) + y_j``, with the
    fallbacks numpy uses for a non-finite result. Returns shape (m, k).
    """
    m = t.shape[0]
    n, k = values.shape
    out = np.empty((m, k))
    for p in range(m):
        x = t[p]
        if not (x >= grid[0]):  # below the grid, or NaN (numpy also gives the left value)
            j = -1
        elif x >= grid[n - 1]:
            j = n - 1
        else:
            lo, hi = 0, n - 1  # grid[lo] <= x < grid[hi]
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if grid[mid] <= x:
                    lo = mid
                else:
                    hi = mid
            j = lo
        for c in range(k):
            if j == -1:
                out[p, c] = values[0, c] if not np.isnan(x) else np.nan
            elif j == n - 1:
                out[p, c] = values[n - 1, c]
            elif grid[j] == x:
                out[p, c] = values[j, c]
            else:
                slope = (values[j + 1, c] - values[j, c]) / (grid[j + 1] - grid[j])
                r = slope * (x - grid[j]) + values[j, c]
                if np.isnan(r):
                    r = slope * (x - grid[j + 1]) + values[j + 1, c]
                    if np.isnan(r) and values[j, c] == values[j + 1, c]:
                        r = values[j, c]
                out[p, c] = r
    return out
