"""Analytic Jacobians of the dynamics (10) and measurements (13) vs central differences."""

import math

import numpy as np
import pytest

from guidance.dynamics import (
    force_terms,
    measurement,
    measurement_jacobian,
    state_derivative,
    state_derivative_jacobians,
)
from guidance.errors import EnvelopeError

# Points inside table segments (breakpoints are kinks of the linear tables, where one-sided
# slopes differ and a central difference would straddle them).
CASES = [
    (
        np.array([21_000.0, 1500.0, math.radians(1.0), 130_000.0]),
        np.array([math.radians(4.3), 1.1]),
        np.array([0.0, 0.0, 0.0, 0.0]),
    ),
    (
        np.array([23_500.0, 1850.0, math.radians(-0.7), 120_000.0]),
        np.array([math.radians(7.7), 1.6]),
        np.array([0.1, -0.05, -0.1, 0.1]),
    ),
    (
        np.array([26_100.0, 2050.0, math.radians(2.2), 110_000.0]),
        np.array([math.radians(1.4), 0.6]),
        np.array([-0.08, 0.04, 0.07, -0.06]),
    ),
]


def central_jacobian(fun, z0, steps):
    cols = []
    for i, step in enumerate(steps):
        zp, zm = z0.copy(), z0.copy()
        zp[i] += step
        zm[i] -= step
        cols.append((fun(zp) - fun(zm)) / (2.0 * step))
    return np.column_stack(cols)


X_STEPS = np.array([0.5, 0.05, 1e-6, 1.0])
U_STEPS = np.array([1e-6, 1e-5])
B_STEPS = np.array([1e-6] * 4)


@pytest.mark.parametrize("x,u,beta", CASES)
def test_state_jacobians_match_central_differences(ghame, x, u, beta):
    f, f_x, f_u, f_b = state_derivative_jacobians(ghame, x, u, beta)
    np.testing.assert_allclose(f, state_derivative(ghame, x, u, beta), rtol=1e-14)
    num_x = central_jacobian(lambda z: state_derivative(ghame, z, u, beta), x, X_STEPS)
    num_u = central_jacobian(lambda z: state_derivative(ghame, x, z, beta), u, U_STEPS)
    num_b = central_jacobian(lambda z: state_derivative(ghame, x, u, z), beta, B_STEPS)
    for name, ana, num in (("df/dx", f_x, num_x), ("df/du", f_u, num_u), ("df/dbeta", f_b, num_b)):
        scale = np.abs(num).max(axis=1, keepdims=True) + 1e-12
        np.testing.assert_allclose(
            ana / scale, num / scale, atol=2e-6, err_msg=f"{name}: analytic vs central FD"
        )


@pytest.mark.parametrize("x,u,beta", CASES)
def test_measurement_jacobian_matches_central_differences(ghame, x, u, beta):
    y, big_h = measurement_jacobian(ghame, x, u, beta)
    xa = np.concatenate([x, beta])
    num = central_jacobian(
        lambda z: measurement(ghame, z[:4], u, z[4:]), xa, np.concatenate([X_STEPS, B_STEPS])
    )
    scale = np.abs(num).max(axis=1, keepdims=True) + 1e-12
    np.testing.assert_allclose(
        big_h / scale, num / scale, atol=2e-6, err_msg="dy/dx_a analytic vs FD"
    )
    np.testing.assert_allclose(y, measurement(ghame, x, u, beta), rtol=1e-14)


def test_deviations_scale_forces_as_in_eq7(ghame):
    x, u = CASES[0][0], CASES[0][1]
    nominal = force_terms(ghame, x[0], x[1], u[0], u[1], (0.0, 0.0, 0.0, 0.0))
    dev = force_terms(ghame, x[0], x[1], u[0], u[1], (0.1, -0.05, -0.1, 0.1))
    np.testing.assert_allclose(dev.thrust_n, nominal.thrust_n * 1.1 * 0.95, rtol=1e-13)
    np.testing.assert_allclose(dev.lift_n, nominal.lift_n * 1.1 * 0.9, rtol=1e-13)
    np.testing.assert_allclose(dev.drag_n, nominal.drag_n * 1.1 * 1.1, rtol=1e-13)
    np.testing.assert_allclose(dev.q_pa, nominal.q_pa * 1.1, rtol=1e-13)


def test_mass_flow_is_thrust_over_g0_isp(ghame):
    h, v, alpha, throttle = 22_000.0, 1600.0, math.radians(5.0), 1.3
    ft = force_terms(ghame, h, v, alpha, throttle, (0.0, 0.0, 0.0, 0.0))
    isp = ghame.spi(throttle, ft.mach)
    np.testing.assert_allclose(ft.mdot_kgps, -ft.thrust_n / (9.80665 * isp), rtol=1e-13)
    zero = force_terms(ghame, h, v, alpha, 0.0, (0.0, 0.0, 0.0, 0.0))
    assert zero.thrust_n == 0.0 and zero.mdot_kgps == 0.0


def test_level_flight_balance_is_physical(ghame):
    """At Mach 5, 20 km, the lift needed for level flight is reached at a few degrees of alpha."""
    x = np.array([20_000.0, 1475.0, 0.0, 136_077.0])
    gamma_dot = [
        state_derivative(ghame, x, np.array([math.radians(a), 1.0]), np.zeros(4))[2]
        for a in (0.0, 8.0)
    ]
    assert gamma_dot[0] < 0.0 < gamma_dot[1], f"expected gamma_dot to change sign, got {gamma_dot}"


def test_leaving_the_table_is_detected(ghame):
    x = np.array([20_000.0, 1475.0, 0.0, 136_077.0])
    with pytest.raises(EnvelopeError, match="alpha_deg"):
        state_derivative(ghame, x, np.array([math.radians(25.0), 1.0]), np.zeros(4))
    with pytest.raises(EnvelopeError, match="throttle"):
        state_derivative(ghame, x, np.array([0.05, 2.5]), np.zeros(4))


def test_shared_mach_lookup_equals_the_tables_one_by_one(ghame):
    """GhameModel.coefficients locates Mach once for all tables; it must equal each table."""
    rng = np.random.default_rng(5)
    for mach, alpha_deg, throttle in zip(
        rng.uniform(0.4, 24.0, 200),
        rng.uniform(-3.0, 21.0, 200),
        rng.uniform(0.0, 2.0, 200),
        strict=True,
    ):
        one_by_one = (
            *ghame.cd0.value_slope(mach),
            *ghame.cl0.value_slope(mach),
            *ghame.ckk.value_slope(mach),
            *ghame.cla.value_slope(mach),
            *ghame.cla0.value_slope(mach),
            *ghame.ca.value_gradient(alpha_deg, mach),
            *ghame.spi.value_gradient(throttle, mach),
        )
        np.testing.assert_allclose(
            ghame.coefficients(mach, alpha_deg, throttle), one_by_one, rtol=1e-13, atol=1e-15
        )
