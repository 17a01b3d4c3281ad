"""Classical RK4 of the equations of motion (10), for the truth plant and the reference, compiled.

``tab`` is the GHAME3 table array of :mod:`guidance.core.tables`. The stage arithmetic is that of
:func:`guidance.reference.rk4_step` before the core, operation for operation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from guidance.core.atmosphere import density_sound
from guidance.core.dynamics import measurement_jacobian, rate
from guidance.core.errors import GROUND, NOT_FINITE, OK


@njit(cache=True)
def rk4_step(tab, h, v, g, m, alpha, throttle, d_rho, d_ct, d_cl, d_cd, dt):
    """One RK4 step of (10) with the control held: ``(status, bad_value, (h, v, gamma, m))``."""
    st, bad, k1 = rate(tab, h, v, g, m, alpha, throttle, d_rho, d_ct, d_cl, d_cd)
    if st != OK:
        return st, bad, (h, v, g, m)
    hd = 0.5 * dt
    st, bad, k2 = rate(
        tab, h + hd * k1[0], v + hd * k1[1], g + hd * k1[2], m + hd * k1[3],
        alpha, throttle, d_rho, d_ct, d_cl, d_cd,
    )  # fmt: skip
    if st != OK:
        return st, bad, (h, v, g, m)
    st, bad, k3 = rate(
        tab, h + hd * k2[0], v + hd * k2[1], g + hd * k2[2], m + hd * k2[3],
        alpha, throttle, d_rho, d_ct, d_cl, d_cd,
    )  # fmt: skip
    if st != OK:
        return st, bad, (h, v, g, m)
    st, bad, k4 = rate(
        tab, h + dt * k3[0], v + dt * k3[1], g + dt * k3[2], m + dt * k3[3],
        alpha, throttle, d_rho, d_ct, d_cl, d_cd,
    )  # fmt: skip
    if st != OK:
        return st, bad, (h, v, g, m)
    w = dt / 6.0
    return (
        OK,
        0.0,
        (
            h + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            v + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            g + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
            m + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        ),
    )


@njit(cache=True)
def dynamic_pressure(h, v, d_rho):
    """Truth dynamic pressure ``0.5 rho_US76(h) (1 + d_rho) v^2`` of (7): ``(status, q_Pa)``."""
    st, rho, _drho, _a, _da = density_sound(h)
    if st != OK:
        return st, np.nan
    rho = rho * (1.0 + d_rho)
    return OK, 0.5 * rho * v**2


@njit(cache=True)
def advance(tab, x, u, beta, n_steps, dt, q_max):
    """``n_steps`` RK4 steps of ``dt`` from ``x`` with ``u`` held, tracking the largest q.

    Returns ``(status, bad_value, x, q_max, steps_done)``: ``x`` is the last state reached (on
    a table or atmosphere status the one before the failing step; on ``NOT_FINITE`` the
    non-finite one; on ``GROUND`` the first at or below h = 0, with ``bad_value`` the altitude
    one step before). ``q_max`` starts from the given value and takes the truth q after every
    step; ``steps_done`` counts the steps integrated.
    """
    h, v, g, m = x[0], x[1], x[2], x[3]
    out = x.copy()
    for i in range(n_steps):
        h_prev = h
        st, bad, s = rk4_step(tab, h, v, g, m, u[0], u[1], beta[0], beta[1], beta[2], beta[3], dt)
        if st != OK:
            return st, bad, out, q_max, i
        h, v, g, m = s
        out[0], out[1], out[2], out[3] = h, v, g, m
        if not (math.isfinite(h) and math.isfinite(v) and math.isfinite(g) and math.isfinite(m)):
            return NOT_FINITE, 0.0, out, q_max, i + 1
        if h <= 0.0:
            return GROUND, h_prev, out, q_max, i + 1
        st, q = dynamic_pressure(h, v, beta[0])
        if st != OK:
            return st, h, out, q_max, i + 1
        if q > q_max:
            q_max = q
    return OK, 0.0, out, q_max, n_steps


@njit(cache=True)
def advance_measure(tab, x, u, beta, n_steps, dt, q_max, x_out, y_out):
    """:func:`advance`, then the truth q and the noise-free measurement (13) at the state reached.

    One call per guidance period of the truth plant: what the plant reports next (its q, and
    the measurement with ``u`` still in effect) comes with the integration. The state reached
    goes into ``x_out`` (4,), the measurement into ``y_out`` (7,) (given, not returned: a
    returned array costs more than the call). Returns ``(status, bad_value, q_max, steps_done,
    q_pa, y_status, y_bad)``: status, bad value, q_max and steps are :func:`advance`'s;
    ``q_pa`` (:func:`dynamic_pressure`) and ``y_out`` are at ``x_out`` when ``status`` is ``OK``
    (else NaN). The measurement's own status comes apart (``y_status``, ``y_bad``), as it can
    leave a table where the integration did not: it is the next measurement's failure, not this
    integration's.
    """
    y_out[:] = np.nan
    st, bad, out, q_max, steps = advance(tab, x, u, beta, n_steps, dt, q_max)
    x_out[:] = out
    if st != OK:
        return st, bad, q_max, steps, np.nan, OK, 0.0
    st, q = dynamic_pressure(out[0], out[1], beta[0])  # OK after a step: advance took it
    if st != OK:
        return st, out[0], q_max, steps, np.nan, OK, 0.0
    y_st, y_bad = measurement_jacobian(tab, out, u, beta, False, y_out, np.empty((0, 0)))
    return st, bad, q_max, steps, q, y_st, y_bad


@njit(cache=True)
def simulate(tab, x0, t, u, beta):
    """RK4 on the grid ``t`` with ``u[k]`` held over [t[k], t[k+1]]: ``(status, bad, x (N, 4))``."""
    n = t.shape[0]
    xs = np.empty((n, 4))
    xs[0] = x0
    for k in range(n - 1):
        st, bad, s = rk4_step(
            tab, xs[k, 0], xs[k, 1], xs[k, 2], xs[k, 3], u[k, 0], u[k, 1],
            beta[0], beta[1], beta[2], beta[3], t[k + 1] - t[k],
        )  # fmt: skip
        if st != OK:
            return st, bad, xs
        xs[k + 1, 0], xs[k + 1, 1], xs[k + 1, 2], xs[k + 1, 3] = s
    return OK, 0.0, xs
