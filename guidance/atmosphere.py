"""US Standard Atmosphere 1976 (0-86 km) and inverse-square gravity.

The atmosphere is the seven-layer lower part of the U.S. Standard Atmosphere,
1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562, U.S. Government Printing Office,
Washington, D.C., 1976): a piecewise-linear molecular-temperature profile in
geopotential altitude ``H`` from 0 to 84.852 km (geometric 86 km), with the
hydrostatic pressure law integrated exactly in each layer.  Geometric altitude
``h`` is converted with ``H = r0 h / (r0 + h)``, ``r0 = 6 356 766 m``.  The
accepted range is geometric -500 m to 86 km; the standard's first layer covers
the sub-sea-level part.

All quantities are SI.  The scalar functions use :mod:`math` only, because
they sit inside estimator/MPC inner loops where NumPy call overhead dominates.
"""

from bisect import bisect_right
from math import exp, sqrt

from guidance.errors import EnvelopeError
from guidance.ghame_constants import EARTH_RADIUS_M, G0_MPS2

__all__ = [
    "EARTH_RADIUS_M",
    "G0_MPS2",
    "AtmosphereRangeError",
    "gravity",
    "us76",
    "us76_density_sound",
]

# USSA1976 defining constants.  r0 is the standard's geopotential radius, which
# is deliberately not EARTH_RADIUS_M: the tables are defined with it.
_R0_M = 6_356_766.0
_R_AIR = 8314.32 / 28.9644  # R*/M0 [J/(kg K)]
_GAMMA = 1.4
_GMR = G0_MPS2 / _R_AIR  # hydrostatic constant g0/R [K/m]
_GAMMA_R = _GAMMA * _R_AIR

_H_MIN_M = -500.0
_H_MAX_M = 86_000.0

# Layer bases: geopotential altitude [m] and molecular-temperature gradient [K/m].
_HB = (0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)
_LB = (-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002)
# Base temperatures follow from _LB; listed exactly to avoid accumulated rounding.
_TB = (288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65)
_P0_PA = 101_325.0

# Upper bounds of layers 0..5 for bisect; layer 6 extends to the range limit.
_H_TOPS = _HB[1:]


def _build_tables() -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[float, ...], ...]]:
    """Integrate base pressures layer by layer, as the standard does."""
    pb = _P0_PA
    p_rows = []
    rho_rows = []
    for i, (hb, tb, lb) in enumerate(zip(_HB, _TB, _LB, strict=True)):
        rhob = pb / (_R_AIR * tb)
        ab = sqrt(_GAMMA_R * tb)
        # rho-law coefficient: isothermal decay rate g0/(R Tb), else exponent 1 + g0/(R L).
        c = _GMR / tb if lb == 0.0 else 1.0 + _GMR / lb
        p_rows.append((hb, tb, lb, pb))
        rho_rows.append((hb, tb, lb, rhob, c, ab))
        if i + 1 < len(_HB):
            if lb == 0.0:
                pb *= exp(-_GMR * (_HB[i + 1] - hb) / tb)
            else:
                pb *= (tb / _TB[i + 1]) ** (_GMR / lb)
    return tuple(p_rows), tuple(rho_rows)


_P_LAYERS, _RHO_LAYERS = _build_tables()


class AtmosphereRangeError(EnvelopeError):
    """Geometric altitude outside the supported range [-500 m, 86 km] (or NaN)."""


def _range_error(h_m: float) -> AtmosphereRangeError:
    return AtmosphereRangeError(
        f"geometric altitude {float(h_m)!r} m is outside the US76 model range "
        f"[{_H_MIN_M:g}, {_H_MAX_M:g}] m"
    )


def us76(h_m: float) -> tuple[float, float, float, float]:
    """Evaluate the US Standard Atmosphere 1976 at a geometric altitude.

    Parameters
    ----------
    h_m : float
        Geometric altitude above mean sea level [m], in [-500, 86 000].

    Returns
    -------
    temperature_K : float
        Molecular-scale temperature [K]; the kinetic temperature below 80 km.
    pressure_Pa : float
        Static pressure [Pa].
    density_kgpm3 : float
        Density [kg/m^3].
    speed_of_sound_mps : float
        Speed of sound ``sqrt(gamma R T)`` [m/s].

    Raises
    ------
    AtmosphereRangeError
        If `h_m` is outside [-500, 86 000] m or is NaN.

    Notes
    -----
    Between 80 and 86 km the standard's kinetic temperature is ``T M/M0``,
    below the molecular-scale temperature returned here by at most 0.05 %
    (dissociation lowers M).  Pressure, density and speed of sound are defined
    by the standard through the molecular-scale temperature, so they are exact.
    """
    if not _H_MIN_M <= h_m <= _H_MAX_M:
        raise _range_error(h_m)
    h_geop = _R0_M * h_m / (_R0_M + h_m)
    hb, tb, lb, pb = _P_LAYERS[bisect_right(_H_TOPS, h_geop)]
    if lb == 0.0:
        t = tb
        p = pb * exp(-_GMR * (h_geop - hb) / tb)
    else:
        t = tb + lb * (h_geop - hb)
        p = pb * (tb / t) ** (_GMR / lb)
    return t, p, p / (_R_AIR * t), sqrt(_GAMMA_R * t)


def us76_density_sound(h_m: float) -> tuple[float, float, float, float]:
    """Density, speed of sound and their geometric-altitude derivatives (US76).

    Scalar fast path for estimator and MPC inner loops: pure :mod:`math`, with
    per-layer base values precomputed at import.

    Parameters
    ----------
    h_m : float
        Geometric altitude above mean sea level [m], in [-500, 86 000].

    Returns
    -------
    rho : float
        Density [kg/m^3].
    drho_dh : float
        d(rho)/dh with respect to geometric altitude [kg/m^4].
    a : float
        Speed of sound [m/s].
    da_dh : float
        d(a)/dh with respect to geometric altitude [1/s].  Zero in the
        isothermal layers; discontinuous at layer boundaries.

    Raises
    ------
    AtmosphereRangeError
        If `h_m` is outside [-500, 86 000] m or is NaN.

    Notes
    -----
    With ``dT/dH = L``, the hydrostatic law gives
    ``dln(rho)/dH = -(g0/R + L)/T`` and ``dln(a)/dH = L/(2T)``; both are
    multiplied by ``dH/dh = (r0/(r0 + h))**2``.
    """
    if not _H_MIN_M <= h_m <= _H_MAX_M:
        raise _range_error(h_m)
    q = _R0_M / (_R0_M + h_m)
    h_geop = h_m * q
    dgeop = q * q
    hb, tb, lb, rhob, c, ab = _RHO_LAYERS[bisect_right(_H_TOPS, h_geop)]
    if lb == 0.0:
        rho = rhob * exp(-c * (h_geop - hb))
        return rho, -rho * c * dgeop, ab, 0.0
    t = tb + lb * (h_geop - hb)
    ratio = t / tb
    rho = rhob * ratio**-c
    a = ab * sqrt(ratio)
    k = lb * dgeop / t
    # lb*c = L + g0/R, so drho/dH = -rho (g0/R + L)/T.
    return rho, -rho * c * k, a, 0.5 * a * k


def gravity(h_m: float) -> tuple[float, float]:
    """Inverse-square gravitational acceleration and its altitude derivative.

    Parameters
    ----------
    h_m : float
        Geometric altitude above the sphere of radius ``EARTH_RADIUS_M`` [m];
        must exceed ``-EARTH_RADIUS_M``.

    Returns
    -------
    g : float
        ``G0_MPS2 * (R / (R + h))**2`` [m/s^2].
    dg_dh : float
        ``-2 g / (R + h)`` [1/s^2].
    """
    r = EARTH_RADIUS_M + h_m
    q = EARTH_RADIUS_M / r
    g = G0_MPS2 * q * q
    return g, -2.0 * g / r
