"""US Standard Atmosphere 1976 (0-86 km) and inverse-square gravity, compiled.

Equation numbers are those of the standard (NOAA-S/T 76-1562): geopotential altitude (18),
molecular-scale temperature (23), pressure (33a) for a gradient layer and (33b) for an
isothermal one, density (42), speed of sound (50). See :mod:`guidance.atmosphere`.
"""

from __future__ import annotations

from math import exp, sqrt

import numpy as np
from numba import njit

from guidance.core.errors import ATMOSPHERE, H_MAX_M, H_MIN_M, OK
from guidance.ghame_constants import EARTH_RADIUS_M, G0_MPS2

# USSA1976 defining constants. r0 is the standard's geopotential radius, which is deliberately
# not EARTH_RADIUS_M: the tables are defined with it.
R0_M = 6_356_766.0
R_AIR = 8314.32 / 28.9644  # R*/M0 [J/(kg K)]
GAMMA = 1.4
GMR = G0_MPS2 / R_AIR  # hydrostatic constant g0/R [K/m]
GAMMA_R = GAMMA * R_AIR

# Layer bases: geopotential altitude [m] and molecular-temperature gradient [K/m].
HB = (0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)
LB = (-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002)
# Base temperatures follow from LB; listed exactly to avoid accumulated rounding.
TB = (288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65)
P0_PA = 101_325.0


def _build_tables() -> tuple[np.ndarray, np.ndarray]:
    """Integrate base pressures layer by layer, as the standard does.

    Returns rows ``(Hb, Tb, Lb, Pb)`` and ``(Hb, Tb, Lb, rho_b, c, a_b)`` per layer, where ``c``
    is the density law's coefficient: isothermal decay rate g0/(R Tb), else 1 + g0/(R L).
    """
    pb = P0_PA
    p_rows, rho_rows = [], []
    for i, (hb, tb, lb) in enumerate(zip(HB, TB, LB, strict=True)):
        rhob = pb / (R_AIR * tb)
        ab = sqrt(GAMMA_R * tb)
        c = GMR / tb if lb == 0.0 else 1.0 + GMR / lb
        p_rows.append((hb, tb, lb, pb))
        rho_rows.append((hb, tb, lb, rhob, c, ab))
        if i + 1 < len(HB):
            if lb == 0.0:
                pb *= exp(-GMR * (HB[i + 1] - hb) / tb)
            else:
                pb *= (tb / TB[i + 1]) ** (GMR / lb)
    return np.array(p_rows), np.array(rho_rows)


P_LAYERS, RHO_LAYERS = _build_tables()
H_TOPS = np.array(HB[1:])  # upper bounds of layers 0..5; layer 6 runs to the range limit


@njit(cache=True)
def _layer(h_geop: float) -> int:
    """Index of the layer holding ``h_geop`` (``bisect_right`` on the layer tops)."""
    i = 0
    while i < H_TOPS.shape[0] and H_TOPS[i] <= h_geop:
        i += 1
    return i


@njit(cache=True)
def us76(h_m: float) -> tuple[int, float, float, float, float]:
    """US76 temperature (23), pressure (33a/b), density (42), speed of sound (50).

    Returns ``(status, T_K, p_Pa, rho_kgpm3, a_mps)``; status ``ATMOSPHERE`` if ``h_m`` is
    outside [-500, 86 000] m or NaN (the other values are then NaN).
    """
    if not (H_MIN_M <= h_m <= H_MAX_M):
        return ATMOSPHERE, np.nan, np.nan, np.nan, np.nan
    h_geop = R0_M * h_m / (R0_M + h_m)  # (18)
    k = _layer(h_geop)
    hb, tb, lb, pb = P_LAYERS[k, 0], P_LAYERS[k, 1], P_LAYERS[k, 2], P_LAYERS[k, 3]
    if lb == 0.0:
        t = tb
        p = pb * exp(-GMR * (h_geop - hb) / tb)
    else:
        t = tb + lb * (h_geop - hb)
        p = pb * (tb / t) ** (GMR / lb)
    return OK, t, p, p / (R_AIR * t), sqrt(GAMMA_R * t)


@njit(cache=True)
def density_sound(h_m: float) -> tuple[int, float, float, float, float]:
    """Density, speed of sound and their geometric-altitude derivatives (42), (50).

    Returns ``(status, rho, drho_dh, a, da_dh)``. With ``dT/dH = L`` the hydrostatic law gives
    ``dln(rho)/dH = -(g0/R + L)/T`` and ``dln(a)/dH = L/(2T)``, times ``dH/dh = (r0/(r0+h))^2``.
    """
    if not (H_MIN_M <= h_m <= H_MAX_M):
        return ATMOSPHERE, np.nan, np.nan, np.nan, np.nan
    q = R0_M / (R0_M + h_m)
    h_geop = h_m * q
    dgeop = q * q
    k = _layer(h_geop)
    row = RHO_LAYERS[k]
    hb, tb, lb, rhob, c, ab = row[0], row[1], row[2], row[3], row[4], row[5]
    if lb == 0.0:
        rho = rhob * exp(-c * (h_geop - hb))
        return OK, rho, -rho * c * dgeop, ab, 0.0
    t = tb + lb * (h_geop - hb)
    ratio = t / tb
    rho = rhob * ratio**-c
    a = ab * sqrt(ratio)
    kk = lb * dgeop / t
    # lb*c = L + g0/R, so drho/dH = -rho (g0/R + L)/T.
    return OK, rho, -rho * c * kk, a, 0.5 * a * kk


@njit(cache=True)
def gravity(h_m: float) -> tuple[float, float]:
    """Inverse-square gravity ``g0 (R/(R+h))^2`` and ``dg/dh = -2 g/(R+h)``."""
    r = EARTH_RADIUS_M + h_m
    q = EARTH_RADIUS_M / r
    g = G0_MPS2 * q * q
    return g, -2.0 * g / r


@njit(cache=True)
def density_profile(h_m: np.ndarray) -> tuple[int, float, np.ndarray, np.ndarray]:
    """US76 density and speed of sound along an altitude history.

    Returns ``(status, bad_h_m, rho, a)``, shapes (N,); the first altitude out of range is
    reported.
    """
    n = h_m.shape[0]
    rho = np.empty(n)
    a = np.empty(n)
    for i in range(n):
        st, _t, _p, r, s = us76(h_m[i])
        if st != OK:
            return st, h_m[i], rho, a
        rho[i] = r
        a[i] = s
    return OK, 0.0, rho, a
