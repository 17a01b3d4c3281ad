"""Point-mass forces (2), (7), equations of motion (1)/(10), measurement (13)-(14), compiled.

State ``[h, v, gamma, m]``, control ``[alpha, throttle]``, deviations ``[d_rho, d_CT, d_CL,
d_CD]`` of (7)-(8). ``tab`` is the GHAME3 table array of :mod:`guidance.core.tables`. The
formulas, and the order of every floating-point operation, are those of
:mod:`guidance.dynamics` before the core, so the results agree to the last bit.
"""

from __future__ import annotations

import math

from numba import njit

from guidance.core.atmosphere import EARTH_RADIUS_M, G0_MPS2, density_sound, gravity
from guidance.core.errors import OK
from guidance.core.tables import borrow, coefficients
from guidance.ghame_constants import FUEL_AIR_RATIO

DEG_PER_RAD = 180.0 / math.pi
# Fields of the force tuple, in the order of guidance.dynamics.ForceTerms.
N_FORCE_TERMS = 33
ZERO_TERMS = (0.0,) * N_FORCE_TERMS
_ZERO_PARTIALS = (0.0,) * (N_FORCE_TERMS - 7)


@njit(cache=True)
def force_terms(tab, h_m, v_mps, alpha_rad, throttle, d_rho, d_ct, d_cl, d_cd, partials):
    """Thrust, lift, drag and mass flow of (2) with the deviations of (7), and their partials.

    Returns ``(status, bad_value, terms)``: ``terms`` is the 33-tuple of the fields of
    :class:`guidance.dynamics.ForceTerms` in their order (partials zero unless requested).
    """
    tab = borrow(tab)
    st, rho_s, rho_s_h, a, a_h = density_sound(h_m)
    if st != OK:
        return st, h_m, ZERO_TERMS
    g, g_h = gravity(h_m)
    mach = v_mps / a
    alpha_deg = alpha_rad * DEG_PER_RAD
    st, bad, c = coefficients(tab, mach, alpha_deg, throttle)
    if st != OK:
        return st, bad, ZERO_TERMS
    cd0, cd0_m, cl0, cl0_m, ckk, ckk_m, cla, cla_m = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
    cla0, cla0_m, ct, ct_ad, ct_m, isp, isp_p, isp_m = (
        c[8], c[9], c[10], c[11], c[12], c[13], c[14], c[15]
    )  # fmt: skip

    cl_star = cla0 + cla * alpha_deg
    dcl = cl_star - cl0
    cd_star = cd0 + ckk * dcl * dcl

    f_rho, f_t, f_l, f_d = 1.0 + d_rho, 1.0 + d_ct, 1.0 + d_cl, 1.0 + d_cd
    s = tab[0, 3]
    capture = tab[0, 4]
    qs = 0.5 * rho_s * v_mps * v_mps  # dynamic pressure on the nominal density
    lift0 = qs * s * cl_star
    drag0 = qs * s * cd_star
    c_thrust = FUEL_AIR_RATIO * G0_MPS2 * capture
    thrust0 = c_thrust * throttle * isp * rho_s * v_mps * ct
    # mdot = -T / (g0 Isp): Isp cancels, so the mass flow is finite (zero) at throttle 0.
    c_flow = -FUEL_AIR_RATIO * capture
    mdot0 = c_flow * throttle * rho_s * v_mps * ct

    thrust = thrust0 * f_rho * f_t
    lift = lift0 * f_rho * f_l
    drag = drag0 * f_rho * f_d
    mdot = mdot0 * f_rho * f_t
    q_pa = qs * f_rho
    if not partials:
        return (
            OK,
            0.0,
            (thrust, lift, drag, mdot, q_pa, mach, g) + _ZERO_PARTIALS,
        )

    m_h = -v_mps * a_h / (a * a)
    m_v = 1.0 / a
    cl_m = cla0_m + cla_m * alpha_deg
    cl_a = cla * DEG_PER_RAD
    cd_m = cd0_m + ckk_m * dcl * dcl + 2.0 * ckk * dcl * (cl_m - cl0_m)
    cd_a = 2.0 * ckk * dcl * cl_a
    ct_a = ct_ad * DEG_PER_RAD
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
    return (
        OK,
        0.0,
        (
            thrust, lift, drag, mdot, q_pa, mach, g, g_h,
            t0_h * k_t, t0_v * k_t, t0_a * k_t, t0_p * k_t, thrust0 * f_t, thrust0 * f_rho,
            l0_h * k_l, l0_v * k_l, l0_a * k_l, lift0 * f_l, lift0 * f_rho,
            d0_h * k_d, d0_v * k_d, d0_a * k_d, drag0 * f_d, drag0 * f_rho,
            md0_h * k_t, md0_v * k_t, md0_a * k_t, md0_p * k_t, mdot0 * f_t, mdot0 * f_rho,
            qs_h * f_rho, qs_v * f_rho, qs,
        ),
    )  # fmt: skip


@njit(cache=True)
def equations_of_motion(ft, h, v, gam, m, alpha):
    """Right-hand side of (1) from the force tuple: ``(dh, dv, dgamma, dm)/dt``."""
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    r = EARTH_RADIUS_M + h
    g = ft[6]
    thrust, lift, drag = ft[0], ft[1], ft[2]
    return (
        v * sg,
        (thrust * ca - drag) / m - g * sg,
        (thrust * sa + lift) / (m * v) - (g / v) * cg + (v / r) * cg,
        ft[3],
    )


@njit(cache=True)
def rate(tab, h, v, gam, m, alpha, throttle, d_rho, d_ct, d_cl, d_cd):
    """Right-hand side f(x, u, beta) of (10) on floats.

    Returns ``(status, bad_value, (dh, dv, dgamma, dm)/dt)``.
    """
    tab = borrow(tab)
    st, bad, ft = force_terms(tab, h, v, alpha, throttle, d_rho, d_ct, d_cl, d_cd, False)
    if st != OK:
        return st, bad, (0.0, 0.0, 0.0, 0.0)
    return OK, 0.0, equations_of_motion(ft, h, v, gam, m, alpha)


@njit(cache=True)
def derivative_jacobians(tab, x, u, beta, f, f_x, f_u, f_beta):
    """Right-hand side f of (10) and its Jacobians df/dx, df/du, df/dbeta, into given arrays.

    ``x`` (4,), ``u`` (2,), ``beta`` (4,) in; ``f`` (4,), ``f_x`` (4, 4), ``f_u`` (4, 2),
    ``f_beta`` (4, 4) out. Returns ``(status, bad_value)``.
    """
    tab, x, u, beta = borrow(tab), borrow(x), borrow(u), borrow(beta)
    f, f_x, f_u, f_beta = borrow(f), borrow(f_x), borrow(f_u), borrow(f_beta)
    h, v, gam, m = x[0], x[1], x[2], x[3]
    alpha = u[0]
    st, bad, ft = force_terms(tab, h, v, alpha, u[1], beta[0], beta[1], beta[2], beta[3], True)
    if st != OK:
        return st, bad
    e = equations_of_motion(ft, h, v, gam, m, alpha)
    f[0], f[1], f[2], f[3] = e[0], e[1], e[2], e[3]
    (thrust, lift, drag, _mdot, _q, _mach, g, dg_dh, t_h, t_v, t_a, t_p, t_drho, t_dct,
     l_h, l_v, l_a, l_drho, l_dcl, d_h, d_v, d_a, d_drho, d_dcd,
     md_h, md_v, md_a, md_p, md_drho, md_dct, _q_h, _q_v, _q_drho) = ft  # fmt: skip
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    r = EARTH_RADIUS_M + h
    t = thrust
    normal = t * sa + lift
    mv = m * v

    f_x[0, 0], f_x[0, 1], f_x[0, 2], f_x[0, 3] = 0.0, sg, v * cg, 0.0
    f_x[1, 0] = (t_h * ca - d_h) / m - dg_dh * sg
    f_x[1, 1] = (t_v * ca - d_v) / m
    f_x[1, 2] = -g * cg
    f_x[1, 3] = -(t * ca - drag) / (m * m)
    f_x[2, 0] = (t_h * sa + l_h) / mv - (dg_dh / v) * cg - (v / (r * r)) * cg
    f_x[2, 1] = (t_v * sa + l_v) / mv - normal / (mv * v) + (g / (v * v)) * cg + cg / r
    f_x[2, 2] = (g / v) * sg - (v / r) * sg
    f_x[2, 3] = -normal / (mv * m)
    f_x[3, 0], f_x[3, 1], f_x[3, 2], f_x[3, 3] = md_h, md_v, 0.0, 0.0

    f_u[0, 0], f_u[0, 1] = 0.0, 0.0
    f_u[1, 0] = (t_a * ca - t * sa - d_a) / m
    f_u[1, 1] = t_p * ca / m
    f_u[2, 0] = (t_a * sa + t * ca + l_a) / mv
    f_u[2, 1] = t_p * sa / mv
    f_u[3, 0], f_u[3, 1] = md_a, md_p

    f_beta[0, 0], f_beta[0, 1], f_beta[0, 2], f_beta[0, 3] = 0.0, 0.0, 0.0, 0.0
    f_beta[1, 0] = (t_drho * ca - d_drho) / m
    f_beta[1, 1] = t_dct * ca / m
    f_beta[1, 2] = 0.0
    f_beta[1, 3] = -d_dcd / m
    f_beta[2, 0] = (t_drho * sa + l_drho) / mv
    f_beta[2, 1] = t_dct * sa / mv
    f_beta[2, 2] = l_dcl / mv
    f_beta[2, 3] = 0.0
    f_beta[3, 0], f_beta[3, 1], f_beta[3, 2], f_beta[3, 3] = md_drho, md_dct, 0.0, 0.0
    return OK, 0.0


@njit(cache=True)
def measurement_jacobian(tab, x, u, beta, jacobian, y, big_h):
    """Measurement (13)-(14) with S_ref restored, and its Jacobian on the augmented state (12).

    ``y`` (7,) ``[h, v, gamma, m, a_x, a_z, q]`` and, when ``jacobian``, ``big_h`` (7, 8) are
    written. Returns ``(status, bad_value)``.
    """
    tab, x, u, beta = borrow(tab), borrow(x), borrow(u), borrow(beta)
    y, big_h = borrow(y), borrow(big_h)
    h, v, gam, m = x[0], x[1], x[2], x[3]
    alpha = u[0]
    st, bad, ft = force_terms(tab, h, v, alpha, u[1], beta[0], beta[1], beta[2], beta[3], jacobian)
    if st != OK:
        return st, bad
    sa, ca = math.sin(alpha), math.cos(alpha)
    lift, drag, t = ft[1], ft[2], ft[0]
    # q S_ref C_x = L sin(alpha) - D cos(alpha), q S_ref C_z = -L cos(alpha) - D sin(alpha), (14)
    a_x = (lift * sa - drag * ca + t) / m
    a_z = (-lift * ca - drag * sa) / m
    y[0], y[1], y[2], y[3], y[4], y[5], y[6] = h, v, gam, m, a_x, a_z, ft[4]
    if not jacobian:
        return OK, 0.0
    (_t, _l, _d, _md, _q, _mach, _g, _dg, t_h, t_v, _t_a, _t_p, t_drho, t_dct,
     l_h, l_v, _l_a, l_drho, l_dcl, d_h, d_v, _d_a, d_drho, d_dcd,
     _md_h, _md_v, _md_a, _md_p, _md_drho, _md_dct, q_h, q_v, q_drho) = ft  # fmt: skip
    big_h[:, :] = 0.0
    big_h[0, 0] = big_h[1, 1] = big_h[2, 2] = big_h[3, 3] = 1.0
    big_h[4, 0] = (l_h * sa - d_h * ca + t_h) / m
    big_h[4, 1] = (l_v * sa - d_v * ca + t_v) / m
    big_h[4, 3] = -a_x / m
    big_h[4, 4] = (l_drho * sa - d_drho * ca + t_drho) / m
    big_h[4, 5] = t_dct / m
    big_h[4, 6] = l_dcl * sa / m
    big_h[4, 7] = -d_dcd * ca / m
    big_h[5, 0] = (-l_h * ca - d_h * sa) / m
    big_h[5, 1] = (-l_v * ca - d_v * sa) / m
    big_h[5, 3] = -a_z / m
    big_h[5, 4] = (-l_drho * ca - d_drho * sa) / m
    big_h[5, 6] = -l_dcl * ca / m
    big_h[5, 7] = -d_dcd * sa / m
    big_h[6, 0], big_h[6, 1], big_h[6, 4] = q_h, q_v, q_drho
    return OK, 0.0
