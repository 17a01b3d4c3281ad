"""Point-mass dynamics (1), (2), (7), (10) and measurements (13)-(14), with analytic Jacobians.

State ``x = [h_m, v_mps, gamma_rad, m_kg]``, control ``u = [alpha_rad, throttle]``,
deviations ``beta = [d_rho, d_CT, d_CL, d_CD]`` of (7)-(8). The EKF's augmented state is
``x_a = [x, beta]`` (12) and the measurement is ``y = [h, v, gamma, m, a_x, a_z, q]`` (13) with
S_ref restored (docs/decisions.md D1): a_x = (q S_ref C_x + T) / m, a_z = q S_ref C_z / m.

All functions take and return plain floats and small arrays. The Jacobians are analytic (chain
rule through the atmosphere and the piecewise-linear tables); ``tests/unit/test_dynamics.py``
checks them against central finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from guidance.atmosphere import EARTH_RADIUS_M, G0_MPS2, gravity, us76_density_sound
from guidance.vehicle import FUEL_AIR_RATIO, GhameModel

N_STATE = 4
N_CONTROL = 2
N_BETA = 4
N_MEAS = 7
_DEG_PER_RAD = 180.0 / math.pi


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
    d_rho, d_ct, d_cl, d_cd = float(beta[0]), float(beta[1]), float(beta[2]), float(beta[3])
    rho_s, rho_s_h, a, a_h = us76_density_sound(h_m)
    g, g_h = gravity(h_m)
    mach = v_mps / a
    alpha_deg = alpha_rad * _DEG_PER_RAD

    (cd0, cd0_m, cl0, cl0_m, ckk, ckk_m, cla, cla_m, cla0, cla0_m, ct, ct_ad, ct_m, isp, isp_p,
     isp_m) = model.coefficients(mach, alpha_deg, throttle)  # fmt: skip

    cl_star = cla0 + cla * alpha_deg
    dcl = cl_star - cl0
    cd_star = cd0 + ckk * dcl * dcl

    f_rho, f_t, f_l, f_d = 1.0 + d_rho, 1.0 + d_ct, 1.0 + d_cl, 1.0 + d_cd
    s = model.s_ref_m2
    qs = 0.5 * rho_s * v_mps * v_mps  # dynamic pressure on the nominal density
    lift0 = qs * s * cl_star
    drag0 = qs * s * cd_star
    c_thrust = FUEL_AIR_RATIO * G0_MPS2 * model.capture_area_m2
    thrust0 = c_thrust * throttle * isp * rho_s * v_mps * ct
    # mdot = -T / (g0 Isp): Isp cancels, so the mass flow is finite (zero) at throttle 0.
    c_flow = -FUEL_AIR_RATIO * model.capture_area_m2
    mdot0 = c_flow * throttle * rho_s * v_mps * ct

    ft = ForceTerms(
        thrust_n=thrust0 * f_rho * f_t,
        lift_n=lift0 * f_rho * f_l,
        drag_n=drag0 * f_rho * f_d,
        mdot_kgps=mdot0 * f_rho * f_t,
        q_pa=qs * f_rho,
        mach=mach,
        g_mps2=g,
    )
    if not partials:
        return ft

    m_h = -v_mps * a_h / (a * a)
    m_v = 1.0 / a
    cl_m = cla0_m + cla_m * alpha_deg
    cl_a = cla * _DEG_PER_RAD
    cd_m = cd0_m + ckk_m * dcl * dcl + 2.0 * ckk * dcl * (cl_m - cl0_m)
    cd_a = 2.0 * ckk * dcl * cl_a
    ct_a = ct_ad * _DEG_PER_RAD
    qs_h = 0.5 * rho_s_h * v_mps * v_mps
    qs_v = rho_s * v_mps

    t_mach = c_thrust * throttle * rho_s * v_mps * (isp_m * ct + isp * ct_m)
    t0_h = c_thrust * throttle * v_mps * rho_s_h * isp * ct + t_mach * m_h
    t0_v = c_thrust * throttle * rho_s * isp * ct + t_mach * m_v
    t0_a = c_thrust * throttle * isp * rho_s * v_mps * ct_a
    t0_p = c_thrust * rho_s * v_mps * ct * (isp + throttle * isp_p)
    md0_h = c_flow * throttle * v_mps * (rho_s_h * ct + rho_s * ct_m * m_h)
    md0_v = c_flow * throttle * rho_s * (ct + v_mps * ct_m * m_v)
    md0_a = c_flow * throttle * rho_s * v_mps * ct_a
    md0_p = c_flow * rho_s * v_mps * ct
    l0_h = s * (qs_h * cl_star + qs * cl_m * m_h)
    l0_v = s * (qs_v * cl_star + qs * cl_m * m_v)
    l0_a = s * qs * cl_a
    d0_h = s * (qs_h * cd_star + qs * cd_m * m_h)
    d0_v = s * (qs_v * cd_star + qs * cd_m * m_v)
    d0_a = s * qs * cd_a

    k_t, k_l, k_d = f_rho * f_t, f_rho * f_l, f_rho * f_d
    ft.dg_dh = g_h
    ft.t_h, ft.t_v, ft.t_a, ft.t_p = t0_h * k_t, t0_v * k_t, t0_a * k_t, t0_p * k_t
    ft.t_drho, ft.t_dct = thrust0 * f_t, thrust0 * f_rho
    ft.l_h, ft.l_v, ft.l_a = l0_h * k_l, l0_v * k_l, l0_a * k_l
    ft.l_drho, ft.l_dcl = lift0 * f_l, lift0 * f_rho
    ft.d_h, ft.d_v, ft.d_a = d0_h * k_d, d0_v * k_d, d0_a * k_d
    ft.d_drho, ft.d_dcd = drag0 * f_d, drag0 * f_rho
    ft.md_h, ft.md_v, ft.md_a, ft.md_p = md0_h * k_t, md0_v * k_t, md0_a * k_t, md0_p * k_t
    ft.md_drho, ft.md_dct = mdot0 * f_t, mdot0 * f_rho
    ft.q_h, ft.q_v, ft.q_drho = qs_h * f_rho, qs_v * f_rho, qs
    return ft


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
    h, v, gam, m = float(x[0]), float(x[1]), float(x[2]), float(x[3])
    alpha = float(u[0])
    ft = force_terms(model, h, v, alpha, float(u[1]), beta)
    return np.array(equations_of_motion(ft, h, v, gam, m, alpha))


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
    h, v, gam, m = float(x[0]), float(x[1]), float(x[2]), float(x[3])
    alpha = float(u[0])
    ft = force_terms(model, h, v, alpha, float(u[1]), beta, partials=True)
    f = equations_of_motion(ft, h, v, gam, m, alpha)
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    r = EARTH_RADIUS_M + h
    g = ft.g_mps2
    t = ft.thrust_n
    normal = t * sa + ft.lift_n
    mv = m * v

    f_x = np.array(
        [
            [0.0, sg, v * cg, 0.0],
            [
                (ft.t_h * ca - ft.d_h) / m - ft.dg_dh * sg,
                (ft.t_v * ca - ft.d_v) / m,
                -g * cg,
                -(t * ca - ft.drag_n) / (m * m),
            ],
            [
                (ft.t_h * sa + ft.l_h) / mv - (ft.dg_dh / v) * cg - (v / (r * r)) * cg,
                (ft.t_v * sa + ft.l_v) / mv - normal / (mv * v) + (g / (v * v)) * cg + cg / r,
                (g / v) * sg - (v / r) * sg,
                -normal / (mv * m),
            ],
            [ft.md_h, ft.md_v, 0.0, 0.0],
        ]
    )
    f_u = np.array(
        [
            [0.0, 0.0],
            [(ft.t_a * ca - t * sa - ft.d_a) / m, ft.t_p * ca / m],
            [(ft.t_a * sa + t * ca + ft.l_a) / mv, ft.t_p * sa / mv],
            [ft.md_a, ft.md_p],
        ]
    )
    f_beta = np.array(
        [
            [0.0, 0.0, 0.0, 0.0],
            [(ft.t_drho * ca - ft.d_drho) / m, ft.t_dct * ca / m, 0.0, -ft.d_dcd / m],
            [(ft.t_drho * sa + ft.l_drho) / mv, ft.t_dct * sa / mv, ft.l_dcl / mv, 0.0],
            [ft.md_drho, ft.md_dct, 0.0, 0.0],
        ]
    )
    return np.array(f), f_x, f_u, f_beta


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
    h, v, gam, m = float(x[0]), float(x[1]), float(x[2]), float(x[3])
    alpha = float(u[0])
    ft = force_terms(model, h, v, alpha, float(u[1]), beta, partials=jacobian)
    sa, ca = math.sin(alpha), math.cos(alpha)
    lift, drag, t = ft.lift_n, ft.drag_n, ft.thrust_n
    # q S_ref C_x = L sin(alpha) - D cos(alpha), q S_ref C_z = -L cos(alpha) - D sin(alpha), (14)
    a_x = (lift * sa - drag * ca + t) / m
    a_z = (-lift * ca - drag * sa) / m
    y = np.array([h, v, gam, m, a_x, a_z, ft.q_pa])
    if not jacobian:
        return y, None
    big_h = np.zeros((N_MEAS, N_STATE + N_BETA))
    big_h[0, 0] = big_h[1, 1] = big_h[2, 2] = big_h[3, 3] = 1.0
    big_h[4] = [
        (ft.l_h * sa - ft.d_h * ca + ft.t_h) / m,
        (ft.l_v * sa - ft.d_v * ca + ft.t_v) / m,
        0.0,
        -a_x / m,
        (ft.l_drho * sa - ft.d_drho * ca + ft.t_drho) / m,
        ft.t_dct / m,
        ft.l_dcl * sa / m,
        -ft.d_dcd * ca / m,
    ]
    big_h[5] = [
        (-ft.l_h * ca - ft.d_h * sa) / m,
        (-ft.l_v * ca - ft.d_v * sa) / m,
        0.0,
        -a_z / m,
        (-ft.l_drho * ca - ft.d_drho * sa) / m,
        0.0,
        -ft.l_dcl * ca / m,
        -ft.d_dcd * sa / m,
    ]
    big_h[6, 0], big_h[6, 1], big_h[6, 4] = ft.q_h, ft.q_v, ft.q_drho
    return y, big_h
