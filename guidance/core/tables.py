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
from numba import njit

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
def coefficients(tab, mach: float, alpha_deg: float, throttle: float):
    """All GHAME3 table values and slopes at one flight condition.

    Returns ``(status, bad_value, c)`` with ``c`` the 16-tuple ``(cd0, cd0_M, cl0, cl0_M, ckk,
    ckk_M, cla, cla_M, cla0, cla0_M, ct, dct/dalpha_deg, dct/dM, isp, disp/dthrottle,
    disp/dM)``; status ``MACH``, ``ALPHA`` or ``THROTTLE`` names the variable that left its
    table (checked in that order), ``bad_value`` its value.
    """
    n_m, n_a, n_t = int(tab[0, 0]), int(tab[0, 1]), int(tab[0, 2])
    bp, y = tab[1, :n_m], tab[2:7]
    ca_bp, ca_z = tab[7, :n_a], tab[8 : 8 + n_a]
    spi_bp, spi_z = tab[8 + n_a, :n_t], tab[9 + n_a :]
    ok, j, t = locate(bp, mach)
    if not ok:
        return MACH, mach, _ZERO
    j1 = j + 1
    dm = bp[j1] - bp[j]
    ok, i, s = locate(ca_bp, alpha_deg)
    if not ok:
        return ALPHA, alpha_deg, _ZERO
    a00, a01, a10, a11 = ca_z[i, j], ca_z[i, j1], ca_z[i + 1, j], ca_z[i + 1, j1]
    aa, ab = a00 + t * (a01 - a00), a10 + t * (a11 - a10)
    ok, k, r = locate(spi_bp, throttle)
    if not ok:
        return THROTTLE, throttle, _ZERO
    b00, b01, b10, b11 = spi_z[k, j], spi_z[k, j1], spi_z[k + 1, j], spi_z[k + 1, j1]
    ba, bb = b00 + t * (b01 - b00), b10 + t * (b11 - b10)
    d_cd0, d_cl0, d_ckk = y[0, j1] - y[0, j], y[1, j1] - y[1, j], y[2, j1] - y[2, j]
    d_cla, d_cla0 = y[3, j1] - y[3, j], y[4, j1] - y[4, j]
    return (
        OK,
        0.0,
        (
            y[0, j] + t * d_cd0,
            d_cd0 / dm,
            y[1, j] + t * d_cl0,
            d_cl0 / dm,
            y[2, j] + t * d_ckk,
            d_ckk / dm,
            y[3, j] + t * d_cla,
            d_cla / dm,
            y[4, j] + t * d_cla0,
            d_cla0 / dm,
            aa + s * (ab - aa),
            (ab - aa) / (ca_bp[i + 1] - ca_bp[i]),
            ((1.0 - s) * (a01 - a00) + s * (a11 - a10)) / dm,
            ba + r * (bb - ba),
            (bb - ba) / (spi_bp[k + 1] - spi_bp[k]),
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
