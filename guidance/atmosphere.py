"""US Standard Atmosphere 1976 (0-86 km) and inverse-square gravity.

The atmosphere is the seven-layer lower part of the U.S. Standard Atmosphere,
1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562, U.S. Government Printing Office,
Washington, D.C., 1976): a piecewise-linear molecular-temperature profile in
geopotential altitude ``H`` from 0 to 84.852 km (geometric 86 km), with the
hydrostatic pressure law integrated exactly in each layer.  Geometric altitude
``h`` is converted with ``H = r0 h / (r0 + h)``, ``r0 = 6 356 766 m``.  The
accepted range is geometric -500 m to 86 km; the standard's first layer covers
the sub-sea-level part.

All quantities are SI. The numbers are computed by the compiled kernels of
:mod:`guidance.core.atmosphere`; these wrappers turn their status into
:class:`AtmosphereRangeError`.
"""

from guidance.core import atmosphere as _core
from guidance.errors import AtmosphereRangeError, atmosphere_range_error
from guidance.ghame_constants import EARTH_RADIUS_M, G0_MPS2

__all__ = [
    "EARTH_RADIUS_M",
    "G0_MPS2",
    "AtmosphereRangeError",
    "gravity",
    "us76",
    "us76_density_sound",
]


def range_error(h_m: float) -> AtmosphereRangeError:
    return atmosphere_range_error(h_m, _core.H_MIN_M, _core.H_MAX_M)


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
    status, t, p, rho, a = _core.us76(float(h_m))
    if status:
        raise range_error(h_m)
    return t, p, rho, a


def us76_density_sound(h_m: float) -> tuple[float, float, float, float]:
    """Density, speed of sound and their geometric-altitude derivatives (US76).

    Scalar path for estimator and MPC inner loops, with per-layer base values
    precomputed at import.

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
    status, rho, drho_dh, a, da_dh = _core.density_sound(float(h_m))
    if status:
        raise range_error(h_m)
    return rho, drho_dh, a, da_dh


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
    return _core.gravity(float(h_m))
