"""Point-mass dynamics (1), (2), (7), (10) and measurements (13)-(14), with analytic Jacobians.

State ``x = [h_m, v_mps, gamma_rad, m_kg]``, control ``u = [alpha_rad, throttle]``,
deviations ``beta = [d_rho, d_CT, d_CL, d_CD]`` of (7)-(8). The EKF's augmented state is
``x_a = [x, beta]`` (12) and the measurement is ``y = [h, v, gamma, m, a_x, a_z, q]`` (13) with
S_ref restored (docs/method/decisions.md D1): a_x = (q S_ref C_x + T) / m, a_z = q S_ref C_z / m.

All functions take and return plain floats and small arrays; the arithmetic is done by the
compiled kernels of :mod:`guidance.core.dynamics`, and these wrappers raise the
:class:`~guidance.errors.EnvelopeError` a kernel reports. The Jacobians are analytic (chain rule
through the atmosphere and the piecewise-linear tables); ``tests/unit/test_dynamics.py``
checks them against central finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from guidance.atmosphere import EARTH_RADIUS_M
from guidance.core import dynamics as _core
from guidance.core.errors import raise_status
from guidance.vehicle import GhameModel

N_STATE = 4
N_CONTROL = 2
N_BETA = 4
N_MEAS = 7


@dataclass(slots=True)
class ForceTerms:
    """Forces and flight condition at one point, with partials when requested.

    Partials are with respect to ``(h, v, alpha, throttle)``, suffixes ``_h, _v, _a, _p``,
    and the deviations ``_drho, _dct, _dcl, _dcd`` where they are non-zero.
    """

    thrust_n: float
    lift_n: float
    drag_n: float
    mdot_kgps: float
    q_pa: float
    mach: float
    g_mps2: float
    dg_dh: float = 0.0
    t_h: float = 0.0
    t_v: float = 0.0
    t_a: float = 0.0
    t_p: float = 0.0
    t_drho: float = 0.0
    t_dct: float = 0.0
    l_h: float = 0.0
    l_v: float = 0.0
    l_a: float = 0.0
    l_drho: float = 0.0
    l_dcl: float = 0.0
    d_h: float = 0.0
    d_v: float = 0.0
    d_a: float = 0.0
    d_drho: float = 0.0
    d_dcd: float = 0.0
    md_h: float = 0.0
    md_v: float = 0.0
    md_a: float = 0.0
    md_p: float = 0.0
    md_drho: float = 0.0
    md_dct: float = 0.0
    q_h: float = 0.0
    q_v: float = 0.0
    q_drho: float = 0.0


def force_terms(
    model: GhameModel,
    h_m: float,
    v_mps: float,
    alpha_rad: float,
    throttle: float,
    beta: np.ndarray | tuple[float, ...],
    partials: bool = False,
) -> ForceTerms:
    """Thrust, lift, drag and mass flow of (2) with the deviations of (7).

    Parameters
    ----------
    model : GhameModel
        Nominal tables and constants.
    h_m, v_mps, alpha_rad, throttle : float
        Flight condition and controls.
    beta : array_like, shape (4,)
        ``[d_rho, d_CT, d_CL, d_CD]``.
    partials : bool
        Also compute the partial derivatives.

    Returns
    -------
    ForceTerms
    """
    status, bad, terms = _core.force_terms(
        model.arrays,
        float(h_m),
        float(v_mps),
        float(alpha_rad),
        float(throttle),
        float(beta[0]),
        float(beta[1]),
        float(beta[2]),
        float(beta[3]),
        bool(partials),
    )
    raise_status(status, bad, model)
    return ForceTerms(*terms)


def _vec(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def state_derivative(
    model: GhameModel, x: np.ndarray, u: np.ndarray, beta: np.ndarray
) -> np.ndarray:
    """Equations of motion f(x, u, beta) of (10).

    Parameters
    ----------
    model : GhameModel
    x : numpy.ndarray, shape (4,)
        ``[h_m, v_mps, gamma_rad, m_kg]``.
    u : numpy.ndarray, shape (2,)
        ``[alpha_rad, throttle]``.
    beta : numpy.ndarray, shape (4,)
        Deviations ``[d_rho, d_CT, d_CL, d_CD]``.

    Returns
    -------
    numpy.ndarray, shape (4,)
    """
    b = _vec(beta)
    status, bad, f = _core.rate(
        model.arrays, *(float(c) for c in x[:4]), float(u[0]), float(u[1]), *b[:4]
    )
    raise_status(status, bad, model)
    return np.array(f)


def equations_of_motion(
    ft: ForceTerms, h: float, v: float, gam: float, m: float, alpha: float
) -> tuple[float, float, float, float]:
    """Right-hand side of (1) from precomputed forces, as floats: (dh, dv, dgamma, dm)/dt."""
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    r = EARTH_RADIUS_M + h
    g = ft.g_mps2
    return (
        v * sg,
        (ft.thrust_n * ca - ft.drag_n) / m - g * sg,
        (ft.thrust_n * sa + ft.lift_n) / (m * v) - (g / v) * cg + (v / r) * cg,
        ft.mdot_kgps,
    )


def state_derivative_jacobians(
    model: GhameModel, x: np.ndarray, u: np.ndarray, beta: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """f(x, u, beta) of (10) and its Jacobians df/dx, df/du, df/dbeta.

    Returns
    -------
    f : numpy.ndarray, shape (4,)
    f_x : numpy.ndarray, shape (4, 4)
    f_u : numpy.ndarray, shape (4, 2)
    f_beta : numpy.ndarray, shape (4, 4)
    """
    f = np.empty(N_STATE)
    f_x = np.empty((N_STATE, N_STATE))
    f_u = np.empty((N_STATE, N_CONTROL))
    f_beta = np.empty((N_STATE, N_BETA))
    status, bad = _core.derivative_jacobians(
        model.arrays, _vec(x), _vec(u), _vec(beta), f, f_x, f_u, f_beta
    )
    raise_status(status, bad, model)
    return f, f_x, f_u, f_beta


def measurement(model: GhameModel, x: np.ndarray, u: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Measurement model h(x_a, u) of (13) with S_ref restored.

    Returns
    -------
    numpy.ndarray, shape (7,)
        ``[h_m, v_mps, gamma_rad, m_kg, a_x_mps2, a_z_mps2, q_pa]``; a_x, a_z are body-axis
        specific forces (a_z positive down, so lift makes it negative).
    """
    return measurement_jacobian(model, x, u, beta, jacobian=False)[0]


def measurement_jacobian(
    model: GhameModel,
    x: np.ndarray,
    u: np.ndarray,
    beta: np.ndarray,
    jacobian: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Measurement (13) and its Jacobian with respect to the augmented state (12).

    Returns
    -------
    y : numpy.ndarray, shape (7,)
    H : numpy.ndarray, shape (7, 8), or None when ``jacobian`` is False
    """
    y = np.empty(N_MEAS)
    big_h = np.empty((N_MEAS, N_STATE + N_BETA)) if jacobian else np.empty((0, 0))
    status, bad = _core.measurement_jacobian(
        model.arrays, _vec(x), _vec(u), _vec(beta), bool(jacobian), y, big_h
    )
    raise_status(status, bad, model)
    return y, (big_h if jacobian else None)
