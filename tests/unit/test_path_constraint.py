"""The dynamic-pressure rows of ``proposed_q`` (guidance/path_constraint.py)."""

import math

import numpy as np
import pytest

from guidance.atmosphere import us76_density_sound
from guidance.path_constraint import DynamicPressureLimit, node_dynamic_pressure
from guidance.tmpsp import ControlBounds, TmpspSettings, rollout, solve_window
from harness.config.vehicle_data import load_ghame3

BOUNDS = ControlBounds()
BETA = np.array([0.25, -0.05, -0.1, 0.1])
# A shallow descent at Mach ~5.4 near 21 km: q rises along the window.
X1 = np.array([21_000.0, 1600.0, math.radians(-0.5), 130_000.0])
N_CTRL = 6
# The law's 3 iterations per window (51).
SETTINGS = TmpspSettings(window_step_s=2.0, max_iterations=3, tolerance=1e-9)


@pytest.fixture(scope="module")
def ghame():
    return load_ghame3()


def _u_hold(n=N_CTRL):
    return np.tile([math.radians(3.0), 0.8], (n, 1))


def test_node_dynamic_pressure_and_its_partials():
    x = np.array([[21_000.0, 1600.0, 0.0, 1e5], [23_500.0, 2000.0, 0.0, 1e5]])
    q, q_h, q_v = node_dynamic_pressure(x, 0.25)
    # US76 density at 21 km geometric: 7.5715e-2 kg/m^3 (the standard's table), times 1.25
    np.testing.assert_allclose(q[0], 0.5 * 7.5715e-2 * 1.25 * 1600.0**2, rtol=2e-5)
    for k in range(2):
        h, v = x[k, :2]
        rho = lambda hh: us76_density_sound(hh)[0]  # noqa: E731
        num_h = 0.5 * 1.25 * v * v * (rho(h + 1.0) - rho(h - 1.0)) / 2.0
        np.testing.assert_allclose(q_h[k], num_h, rtol=1e-6, err_msg="dq/dh vs central FD")
        np.testing.assert_allclose(q_v[k], 1.25 * rho(h) * v, rtol=1e-12, err_msg="dq/dv")


def _window(ghame, q_limit_pa, alpha_prev_rad=None):
    """A window whose reference asks to keep descending (where q would exceed the limit)."""
    x_hold, _, _ = rollout(ghame, X1, _u_hold(), BETA, 2.0)
    y_ref = x_hold[1:, :3] - np.array([200.0, 0.0, 0.0])  # 200 m lower still
    path = DynamicPressureLimit(q_limit_pa)
    path.begin_step()
    kw = {"alpha_prev_rad": alpha_prev_rad, "period_s": 1.0}
    sol = solve_window(ghame, X1, y_ref, _u_hold(), BETA, BOUNDS, SETTINGS, path=path, **kw)
    path.end_step()
    plain = solve_window(ghame, X1, y_ref, _u_hold(), BETA, BOUNDS, SETTINGS, **kw)
    return sol, plain, path


def test_q_rows_hold_the_window_nodes_at_the_limit(ghame):
    x_free, _, _ = rollout(ghame, X1, _u_hold(), BETA, 2.0)
    q_free = node_dynamic_pressure(x_free[1:], BETA[0])[0]
    limit = 0.5 * (q_free[0] + q_free.max())  # binding on the later nodes only
    sol, plain, path = _window(ghame, limit)
    x, _, _ = rollout(ghame, X1, sol.u, BETA, 2.0)
    q = node_dynamic_pressure(x[1:], BETA[0])[0]
    q_plain = node_dynamic_pressure(rollout(ghame, X1, plain.u, BETA, 2.0)[0][1:], BETA[0])[0]
    assert q_plain.max() > limit + 1000.0, (
        f"the tracking solution should break the limit: {q_plain}"
    )
    # after 3 linearisations the nonlinear q at the nodes meets the limit to the curvature
    # residual (measured 5.6 Pa), far inside the 2 kPa margin the law keeps for it
    assert q.max() <= limit + 10.0, f"expected q <= {limit:.0f} Pa at every node, got {q}"
    assert np.isclose(q.max(), limit, rtol=0, atol=10.0), "the limit should be active"
    assert path.slack_steps == 0 and path.last_slack_kpa <= 1e-6


def test_an_unreachable_limit_is_softened_not_infeasible(ghame):
    # 50 % below the current q, with alpha rate-limited from 3 deg: the next node (2 s on)
    # cannot get there even in the linearised model, only the slack satisfies its row
    q1 = node_dynamic_pressure(X1[None, :], BETA[0])[0][0]
    sol, _, path = _window(ghame, 0.5 * q1, alpha_prev_rad=math.radians(3.0))
    assert np.all(np.isfinite(sol.u))
    assert path.slack_steps == 1 and path.last_slack_kpa > 1.0, (path.slack_steps, path)
    assert np.all(sol.u >= BOUNDS.u_min - 1e-9) and np.all(sol.u <= BOUNDS.u_max + 1e-9)
