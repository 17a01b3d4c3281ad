"""The nmpc method: CasADi's guidance model against guidance.dynamics, the window NLP against
T-MPSP on the same window, and the one-line error without the optional extra."""

import math
import sys

import numpy as np
import pytest

from guidance.dynamics import state_derivative
from guidance.tmpsp import ControlBounds, TmpspSettings, rollout, solve_window
from harness.config.vehicle_data import load_ghame3

ca = pytest.importorskip("casadi")
from guidance.nmpc import WindowNmpc, casadi_dynamics  # noqa: E402

BOUNDS = ControlBounds()
SETTINGS = TmpspSettings()  # N_y = 7, h = 2 s, the (51) weights
BETA = np.array([0.1, -0.05, -0.1, 0.1])
STATES = [
    # (x, u, beta): the reference's start, its end, a low dense point, a high fast one
    ([20000.0, 1491.0, 0.0, 136077.0], [math.radians(3.7), 0.8], np.zeros(4)),
    ([23100.0, 2140.0, math.radians(0.3), 90000.0], [math.radians(5.5), 1.3], BETA),
    ([10500.0, 900.0, math.radians(2.0), 100000.0], [math.radians(11.0), 0.3], -BETA),
    ([48000.0, 2500.0, math.radians(-1.0), 70000.0], [math.radians(0.5), 1.9], BETA),
]


@pytest.fixture(scope="module")
def ghame():
    return load_ghame3()


@pytest.mark.parametrize("x, u, beta", STATES)
def test_casadi_model_is_the_guidance_model(ghame, x, u, beta):
    f = casadi_dynamics(ghame)
    got = np.array(f(x, u, beta)).ravel()
    want = state_derivative(ghame, np.array(x), np.array(u), beta)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=0, err_msg="CasADi f vs (10)")


def _window(ghame):
    x1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
    u0 = np.tile([math.radians(3.7), 0.8], (6, 1))
    x_free, _, _ = rollout(ghame, x1, u0, BETA, 2.0)
    # a reference 150 m higher and 5 m/s faster than the hold flies: a real transient
    y_ref = x_free[1:, :3] + np.array([150.0, 5.0, 0.0])
    return x1, y_ref, u0


def test_nlp_optimum_is_feasible_and_no_worse_than_tmpsp(ghame):
    x1, y_ref, u0 = _window(ghame)
    alpha_prev = float(u0[0, 0])
    nlp = WindowNmpc(ghame, BOUNDS, SETTINGS, 1.0)
    sol = nlp.solve(x1, y_ref, u0, BETA, alpha_prev)
    assert sol.success, sol.status
    u = sol.u
    tol = 1e-7
    assert np.all(u >= BOUNDS.u_min - tol) and np.all(u <= BOUNDS.u_max + tol), u
    rate = BOUNDS.alpha_rate_max_radps
    assert np.all(np.abs(np.diff(u[:, 0])) <= 2.0 * rate + tol), "window alpha rate (42)"
    assert abs(u[0, 0] - alpha_prev) <= 1.0 * rate + tol, "start row"
    # the cost IPOPT reports is J recomputed from the Python Euler rollout (50)
    x, _, _ = rollout(ghame, x1, u, BETA, 2.0)
    e = y_ref - x[1:, :3]
    j = 0.5 * np.sum(np.array(SETTINGS.q_weights) * e**2) + 0.5 * np.sum(
        np.array(SETTINGS.r_weights) * (u - u0) ** 2
    )
    np.testing.assert_allclose(sol.cost, j, rtol=1e-9, err_msg="J from CasADi vs numpy rollout")
    # T-MPSP on the same window is a feasible point of the same NLP: it cannot beat the optimum
    tm = solve_window(ghame, x1, y_ref, u0, BETA, BOUNDS, SETTINGS, alpha_prev, 1.0)
    j_tm = nlp.cost(tm.u, x1, y_ref, u0, BETA)
    assert sol.cost <= j_tm * (1 + 1e-9), f"optimum {sol.cost:.6g} > T-MPSP {j_tm:.6g}"


def test_nmpc_without_casadi_is_a_one_line_error_naming_the_extra(monkeypatch, ghame):
    from pathlib import Path

    from harness.errors import HarnessError
    from harness.run.single import prepare
    from harness.sim.closed_loop import build_law

    scenario, model, ref = prepare(
        Path(__file__).resolve().parents[2] / "scenarios" / "paper_comparison.toml"
    )
    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi -> ImportError
    monkeypatch.delitem(sys.modules, "guidance.nmpc", raising=False)
    with pytest.raises(HarnessError, match=r"nmpc needs CasADi.*\[nmpc\]"):
        build_law("nmpc", scenario, model, ref)
