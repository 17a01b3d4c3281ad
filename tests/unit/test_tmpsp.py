"""Improved T-MPSP (Section 3.2): sensitivities (33), constraint rows (38)/(42), window solve.

Conventions: the window has Ny nodes and Ny-1 controls [alpha_rad, throttle]; Table 1 bounds are
alpha in [-3, 21] deg, throttle in [0, 2] and |alpha rate| <= 5 deg/s.
"""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from guidance.dynamics import state_derivative_jacobians
from guidance.tmpsp import (
    ControlBounds,
    TmpspSettings,
    constraint_rows,
    rollout,
    sensitivity_matrix,
    solve_increment,
    solve_window,
)

BOUNDS = ControlBounds()
BETA_TEST = np.array([0.1, -0.05, -0.1, 0.1])
X1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
N_CTRL = 6  # default horizon 7 -> 6 controls
# A bound "holds" when violated by no more than this: numerically zero, 1e-6 rad = 6e-5 deg
# (and 1e-6 in throttle), far below any physical effect and far above DAQP's round-off.
BOUND_TOL = 1e-6
# These tests use a 1 s window step, equal to the guidance period, so that the window's rate
# rows and the start row share one limit per node.
STEP_S = 1.0


def _settings(**kw) -> TmpspSettings:
    return TmpspSettings(**{"window_step_s": STEP_S, **kw})


def _trim_window(n=N_CTRL):
    """Controls near trim with small per-node variations (inside table segments)."""
    k = np.arange(n)
    return np.column_stack([np.radians(3.7 + 0.2 * k), 0.8 + 0.01 * k])


def _violations(u, alpha_prev_rad, period_s, step_s=1.0, bounds=BOUNDS):
    """Largest violation of the box, the in-window alpha rate and the start-of-window rate."""
    box = max(float(np.max(bounds.u_min - u)), float(np.max(u - bounds.u_max)), 0.0)
    rate = float(np.max(np.abs(np.diff(u[:, 0])) - bounds.alpha_rate_max_radps * step_s))
    start = 0.0
    if alpha_prev_rad is not None:
        start = abs(u[0, 0] - alpha_prev_rad) - bounds.alpha_rate_max_radps * period_s
    return box, max(rate, 0.0), max(start, 0.0)


def _assert_within_bounds(u, alpha_prev_rad, period_s, what):
    box, rate, start = _violations(u, alpha_prev_rad, period_s)
    assert box <= BOUND_TOL, f"{what}: expected alpha/throttle in the box, violated by {box:.3g}"
    assert rate <= BOUND_TOL, (
        f"{what}: expected |alpha rate| <= 5 deg/s, exceeded by {math.degrees(rate):.4g} deg/s"
    )
    assert start <= BOUND_TOL, (
        f"{what}: expected |u[0,0] - alpha_prev| <= 5 deg/s * period, "
        f"exceeded by {math.degrees(start):.4g} deg"
    )


def _window_qp(model, u, y_offset, settings=None):
    """Hessian and gradient of one T-MPSP iteration (35) at ``u``, as solve_window builds them.

    ``y_offset`` (3,) is the tracking error Y* - Y at every node, at X1 with beta = 0.
    """
    settings = _settings() if settings is None else settings
    n = u.shape[0]
    x, f_x, f_u = rollout(model, X1, u, np.zeros(4), settings.window_step_s)
    big_g = sensitivity_matrix(f_x, f_u)
    err = np.tile(np.asarray(y_offset, float), n)
    q_bar = np.tile(settings.q_weights, n)
    hess = big_g.T @ (q_bar[:, None] * big_g) + np.diag(np.tile(settings.r_weights, n))
    return hess, -big_g.T @ (q_bar * err), x


# ---------------------------------------------------------------- rollout and sensitivities


def test_rollout_is_euler_with_discrete_jacobians(ghame):
    u = _trim_window()
    x, f_x, f_u = rollout(ghame, X1, u, BETA_TEST, 0.5)
    assert x.shape == (N_CTRL + 1, 4) and len(f_x) == len(f_u) == N_CTRL
    np.testing.assert_array_equal(x[0], X1)
    for j in range(N_CTRL):
        f, dfdx, dfdu, _ = state_derivative_jacobians(ghame, x[j], u[j], BETA_TEST)
        np.testing.assert_allclose(x[j + 1], x[j] + 0.5 * f, rtol=1e-15, err_msg=f"Euler node {j}")
        np.testing.assert_allclose(f_x[j], np.eye(4) + 0.5 * dfdx, rtol=1e-15, err_msg="I + h f_x")
        np.testing.assert_allclose(f_u[j], 0.5 * dfdu, rtol=1e-15, err_msg="h f_u")


@pytest.mark.parametrize("beta", [np.zeros(4), BETA_TEST], ids=["beta0", "beta_test"])
def test_sensitivity_matrix_matches_finite_differences_of_the_rollout(ghame, beta):
    u = _trim_window()
    step = 1.0
    _, f_x, f_u = rollout(ghame, X1, u, beta, step)
    big_g = sensitivity_matrix(f_x, f_u)
    assert big_g.shape == (3 * N_CTRL, 2 * N_CTRL)
    num = np.zeros_like(big_g)
    eps = (1e-6, 1e-6)  # rad, throttle
    for j in range(N_CTRL):
        for c in range(2):
            up, um = u.copy(), u.copy()
            up[j, c] += eps[c]
            um[j, c] -= eps[c]
            dx = rollout(ghame, X1, up, beta, step)[0] - rollout(ghame, X1, um, beta, step)[0]
            num[:, 2 * j + c] = (dx[1:, :3] / (2 * eps[c])).reshape(-1)
    # G is the exact derivative of the Euler map; the central difference has O(eps^2)
    # truncation and ~1e-10 relative round-off. Scale each output row by its largest entry.
    scale = np.abs(num).max(axis=1, keepdims=True)
    scale[scale == 0] = 1.0
    np.testing.assert_allclose(
        big_g / scale, num / scale, rtol=0, atol=1e-7, err_msg="G (33) vs central FD of rollout"
    )
    # causality: block (k-2, j-1) = B^k_j vanishes for j >= k, exactly, and so does the FD
    for r in range(N_CTRL):  # r = k - 2
        for c in range(r + 1, N_CTRL):  # c = j - 1 >= r + 1  <=>  j >= k
            blk = (slice(3 * r, 3 * r + 3), slice(2 * c, 2 * c + 2))
            assert np.all(big_g[blk] == 0.0), f"B^{r + 2}_{c + 1} expected exactly 0"
            assert np.all(num[blk] == 0.0), f"FD of node {r + 2} w.r.t. U_{c + 1} expected 0"
    # and h at node k+1 does not depend on U_k (h' = v sin gamma): B^k_{k-1} h-row is zero
    for r in range(N_CTRL):
        assert np.all(big_g[3 * r, 2 * r : 2 * r + 2] == 0.0)


# ---------------------------------------------------------------- constraint rows


def test_constraint_rows_encode_box_rates_and_start_row():
    u = _trim_window()
    a, b = constraint_rows(u, BOUNDS, 1.0, math.radians(2.0), 0.5)
    n = N_CTRL
    assert a.shape == (4 * n + 2 * (n - 1) + 2, 2 * n)
    rng = np.random.default_rng(3)
    lim = BOUNDS.alpha_rate_max_radps
    for _ in range(200):
        target = np.column_stack(
            [rng.uniform(math.radians(-5), math.radians(23), n), rng.uniform(-0.1, 2.1, n)]
        )
        du = (target - u).reshape(-1)
        ok_rows = bool(np.all(a @ du <= b + 1e-12))
        ok_box = bool(np.all(target >= BOUNDS.u_min) and np.all(target <= BOUNDS.u_max))
        ok_rate = bool(np.all(np.abs(np.diff(target[:, 0])) <= lim))
        ok_start = abs(target[0, 0] - math.radians(2.0)) <= 0.5 * lim
        assert ok_rows == (ok_box and ok_rate and ok_start), "A dU <= b expected iff (5)-(6)"


# ---------------------------------------------------------------- bounds are honoured


def _random_cases(model, rng, count):
    """Hard windows: targets hundreds of metres / tens of m/s off, warm starts near the box."""
    cases = []
    for _ in range(count):
        x1 = np.array(
            [
                rng.uniform(20_500.0, 24_000.0),
                rng.uniform(1500.0, 1900.0),
                math.radians(rng.uniform(-1.0, 2.0)),
                rng.uniform(110_000.0, 136_000.0),
            ]
        )
        u_ref = _trim_window() + np.column_stack(
            [
                np.radians(rng.uniform(-2, 8)) + np.radians(rng.normal(0, 1, N_CTRL)).cumsum(),
                rng.uniform(-0.3, 0.7) + rng.normal(0, 0.05, N_CTRL).cumsum(),
            ]
        )
        u_ref = np.clip(u_ref, BOUNDS.u_min, BOUNDS.u_max)
        x, _, _ = rollout(model, x1, u_ref, np.zeros(4), 1.0)
        offset = np.array(
            [rng.uniform(-800, 800), rng.uniform(-40, 40), math.radians(rng.uniform(-1, 1))]
        )
        u_init = u_ref + np.column_stack(
            [np.radians(rng.normal(0, 8, N_CTRL)), rng.normal(0, 0.6, N_CTRL)]
        )
        # about one control in seven sits exactly on the box
        u_init = np.clip(u_init, BOUNDS.u_min, BOUNDS.u_max)
        alpha_prev = float(
            np.clip(
                u_init[0, 0] + math.radians(rng.uniform(-15, 15)),
                BOUNDS.alpha_min_rad,
                BOUNDS.alpha_max_rad,
            )
        )
        beta = rng.uniform(-0.1, 0.1, 4)
        cases.append((x1, x[1:, :3] + offset, u_init, alpha_prev, beta))
    return cases


@pytest.mark.parametrize(
    "treatment",
    [
        "qp",
        "active_set",
    ],
)
def test_window_solution_never_leaves_the_bounds(ghame, treatment):
    settings = _settings(treatment=treatment, max_iterations=4)
    rng = np.random.default_rng(20230611)
    for i, (x1, y_ref, u_init, alpha_prev, beta) in enumerate(_random_cases(ghame, rng, 15)):
        for period in (1.0, 0.5):
            sol = solve_window(ghame, x1, y_ref, u_init, beta, BOUNDS, settings, alpha_prev, period)
            _assert_within_bounds(sol.u, alpha_prev, period, f"{treatment} window {i}")


@pytest.mark.parametrize(
    "treatment",
    [
        "qp",
        "active_set",
    ],
)
def test_increment_never_leaves_the_bounds_even_from_outside(ghame, treatment):
    settings = _settings(treatment=treatment)
    rng = np.random.default_rng(7)
    for i in range(60):
        # warm starts up to 3 deg / 0.2 outside the box; the QP is the window's, linearised at
        # the box-limited warm start, with a target hundreds of metres / tens of m/s away
        u = np.column_stack(
            [
                rng.uniform(math.radians(-6), math.radians(24), N_CTRL),
                rng.uniform(-0.2, 2.2, N_CTRL),
            ]
        )
        offset = [rng.uniform(-800, 800), rng.uniform(-40, 40), math.radians(rng.uniform(-1, 1))]
        hess, grad, _ = _window_qp(ghame, np.clip(u, BOUNDS.u_min, BOUNDS.u_max), offset)
        alpha_prev = rng.uniform(BOUNDS.alpha_min_rad, BOUNDS.alpha_max_rad)
        du, _ = solve_increment(hess, grad, u, BOUNDS, settings, alpha_prev, 1.0)
        _assert_within_bounds(u + du.reshape(u.shape), alpha_prev, 1.0, f"{treatment} case {i}")


def test_active_set_minimal_case_honours_the_start_row():
    # Two controls, alpha at 4 deg, last applied alpha 4 deg, tracking pulls alpha to -14 deg.
    # The QP answer is alpha = [-1, -3] deg (start row 4 - 5, then the box). A sticky active
    # set once pinned alpha_1 half-way between the box row and the start row (-2 deg).
    u = np.array([[math.radians(4.0), 0.8], [math.radians(4.0), 0.8]])
    hess = 1000.0 * np.eye(4)
    grad = -hess @ np.array([math.radians(-14.0), 0.0, math.radians(-14.0), 0.0])
    settings = _settings(treatment="active_set", horizon=3)
    du, _ = solve_increment(hess, grad, u, BOUNDS, settings, math.radians(4.0), 1.0)
    np.testing.assert_allclose(
        np.degrees(u[:, 0] + du[0::2]),
        [-1.0, -3.0],
        atol=6e-5,
        err_msg="expected the QP answer alpha = [-1, -3] deg",
    )


def test_qp_minimal_case_is_the_exact_answer():
    u = np.array([[math.radians(4.0), 0.8], [math.radians(4.0), 0.8]])
    hess = 1000.0 * np.eye(4)
    grad = -hess @ np.array([math.radians(-14.0), 0.0, math.radians(-14.0), 0.0])
    settings = _settings(treatment="qp", horizon=3)
    du, passes = solve_increment(hess, grad, u, BOUNDS, settings, math.radians(4.0), 1.0)
    assert passes == 1
    np.testing.assert_allclose(
        np.degrees(u[:, 0] + du[0::2]),
        [-1.0, -3.0],
        rtol=0,
        atol=1e-9,
        err_msg="expected alpha = [-1, -3] deg (start row, then box)",
    )
    np.testing.assert_allclose(du[1::2], 0.0, atol=1e-12, err_msg="throttle not pulled")


@pytest.mark.parametrize(
    "treatment",
    [t for t in ("qp", "active_set")],
)
def test_window_from_a_warm_start_outside_the_box(ghame, treatment):
    u_init = _trim_window()
    u_init[2, 0] = math.radians(22.0)
    u_init[3, 1] = 2.05
    x, _, _ = rollout(ghame, X1, _trim_window(), np.zeros(4), 1.0)
    sol = solve_window(
        ghame, X1, x[1:, :3], u_init, np.zeros(4), BOUNDS, _settings(treatment=treatment)
    )
    _assert_within_bounds(sol.u, None, 1.0, f"{treatment} from outside")


# ---------------------------------------------------------------- qp is the exact optimum


def test_qp_matches_slsqp_on_a_window_with_active_constraints(ghame):
    u = _trim_window()
    hess, grad, _ = _window_qp(ghame, u, [300.0, 10.0, 0.0])
    settings = _settings(treatment="qp")
    alpha_prev = u[0, 0]
    du, _ = solve_increment(hess, grad, u, BOUNDS, settings, alpha_prev, 1.0)
    a, b = constraint_rows(u, BOUNDS, 1.0, alpha_prev, 1.0)
    n_active = int(np.sum(a @ du - b > -1e-9))
    assert n_active >= 3, f"expected a case with active constraints, got {n_active}"
    sc = float(np.max(np.diag(hess)))
    res = minimize(
        lambda z: (0.5 * z @ hess @ z + grad @ z) / sc,
        np.zeros(2 * N_CTRL),
        jac=lambda z: (hess @ z + grad) / sc,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda z: b - a @ z, "jac": lambda z: -a}],
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert res.success, res.message
    # SLSQP stops at ~3e-7; 2e-6 rad is 1e-4 deg (and 2e-6 in throttle)
    np.testing.assert_allclose(du, res.x, rtol=0, atol=2e-6, err_msg="qp dU vs SLSQP dU")
    obj_qp = 0.5 * du @ hess @ du + grad @ du
    assert obj_qp <= res.fun * sc + 1e-9 * abs(obj_qp), "qp objective expected <= SLSQP's"
    assert np.max(a @ du - b) <= 1e-10, "qp dU expected feasible"


def test_treatments_agree_when_no_constraint_is_active(ghame):
    u = _trim_window()
    hess, grad, _ = _window_qp(ghame, u, [1.0, 0.05, 0.0])
    du_free = np.linalg.solve(hess, -grad)
    a, b = constraint_rows(u, BOUNDS, 1.0, u[0, 0], 1.0)
    assert np.max(a @ du_free - b) < -1e-3, "expected a case with every row inactive"
    for treatment in ("qp", "active_set", "none"):
        du, _ = solve_increment(hess, grad, u, BOUNDS, _settings(treatment=treatment), u[0, 0], 1.0)
        np.testing.assert_allclose(
            du,
            du_free,
            rtol=1e-9,
            atol=1e-12,
            err_msg=f"{treatment}: expected the unconstrained solve",
        )


# ---------------------------------------------------------------- the paper's penalties (point 5)


def test_paper_penalty_with_r_only_is_the_closed_form_pull_to_the_centre():
    # hess = R, grad = 0: minimise 1/2 dU'R dU + sum of sigma (dU - C)^2 / 2 terms, U constant
    # so the rate terms are zero: dU_i = 2 sigma (centre_i - U_i) / (R_i + 2 sigma).
    settings = _settings(treatment="paper")
    u = np.tile([math.radians(3.7), 0.8], (N_CTRL, 1))
    r = np.tile(settings.r_weights, N_CTRL)
    du, _ = solve_increment(np.diag(r), np.zeros(2 * N_CTRL), u, BOUNDS, settings, None, 1.0)
    centre = np.tile([math.radians(9.0), 1.0], N_CTRL)
    expected = 2000.0 * (centre - u.reshape(-1)) / (r + 2000.0)
    np.testing.assert_allclose(
        du, expected, rtol=1e-10, err_msg="paper dU expected 2 sigma (c - U) / (R + 2 sigma)"
    )
    # alpha moves 2/3 of the way to 9 deg with sigma = R_alpha = 1000
    np.testing.assert_allclose(np.degrees(u[0, 0] + du[0]), 3.7 + 2 / 3 * 5.3, rtol=1e-10)


def test_paper_penalty_with_large_sigma_goes_to_the_box_centre():
    settings = _settings(treatment="paper", sigma=(1e9, 1e9, 1e9, 1e9))
    rng = np.random.default_rng(5)
    u = np.column_stack(
        [rng.uniform(math.radians(-3), math.radians(21), N_CTRL), rng.uniform(0, 2, N_CTRL)]
    )
    r = np.tile(settings.r_weights, N_CTRL)
    du, _ = solve_increment(np.diag(r), np.zeros(2 * N_CTRL), u, BOUNDS, settings, None, 1.0)
    new = u + du.reshape(u.shape)
    # residual of order R / sigma = 1e-4 of the distance (at most 12 deg, 1)
    np.testing.assert_allclose(
        np.degrees(new[:, 0]), 9.0, atol=2e-3, err_msg="alpha expected at the box centre 9 deg"
    )
    np.testing.assert_allclose(
        new[:, 1], 1.0, atol=2e-4, err_msg="throttle expected at the box centre 1"
    )


def test_paper_rate_penalties_pull_alpha_differences_to_zero():
    u = np.column_stack([np.radians([3.0, 5.0, 3.0, 5.0, 3.0, 5.0]), np.full(N_CTRL, 0.8)])
    old_diff = np.diff(u[:, 0])
    r = np.tile(_settings().r_weights, N_CTRL)
    # rate terms only: dU keeps the mean alpha (the rate rows do not see a common shift) and
    # flattens the zigzag, to a residual of R / (2 sigma lambda_min(P'P)) ~ 4e-4
    s_rate = _settings(treatment="paper", sigma=(0.0, 0.0, 1e7, 1e7))
    du, _ = solve_increment(np.diag(r), np.zeros(2 * N_CTRL), u, BOUNDS, s_rate, None, 1.0)
    new = u + du.reshape(u.shape)
    np.testing.assert_allclose(
        np.diff(new[:, 0]),
        0.0,
        atol=1e-3 * np.abs(old_diff).max(),
        err_msg="alpha differences expected ~0",
    )
    np.testing.assert_allclose(
        new[:, 0].mean(),
        u[:, 0].mean(),
        rtol=1e-12,
        err_msg="mean alpha expected unchanged by the rate terms",
    )
    np.testing.assert_allclose(du[1::2], 0.0, atol=1e-15, err_msg="throttle untouched")
    # with the default sigma every difference still shrinks
    du, _ = solve_increment(
        np.diag(r), np.zeros(2 * N_CTRL), u, BOUNDS, _settings(treatment="paper"), None, 1.0
    )
    new_diff = np.diff(u[:, 0] + du[0::2])
    assert np.all(np.abs(new_diff) < np.abs(old_diff)), (
        f"expected smaller alpha steps, got {np.degrees(new_diff)} deg from "
        f"{np.degrees(old_diff)} deg"
    )


def test_paper_pulls_alpha_away_from_a_target_that_none_reaches(ghame):
    u = _trim_window()
    hess, _, _ = _window_qp(ghame, u, np.zeros(3), _settings(q_weights=(1e-3, 1e-3, 1.0)))
    # target alpha 2 deg (below U, away from the 9 deg centre), throttle unchanged
    target = np.column_stack([np.full(N_CTRL, math.radians(2.0)), u[:, 1]])
    grad = -hess @ (target - u).reshape(-1)
    du_none, _ = solve_increment(hess, grad, u, BOUNDS, _settings(treatment="none"), None, 1.0)
    np.testing.assert_allclose(
        u + du_none.reshape(u.shape),
        target,
        rtol=0,
        atol=1e-12,
        err_msg="none expected to reach the in-box target",
    )
    du_pap, _ = solve_increment(hess, grad, u, BOUNDS, _settings(treatment="paper"), None, 1.0)
    alpha_pap = np.degrees(u[:, 0] + du_pap[0::2])
    # tiny Q: the Hessian is R-dominated, so sigma = 1000 pulls every alpha off the target,
    # towards the 9 deg centre (measured 2.16 .. 6.32 deg, mean 4.3 deg)
    assert np.all(alpha_pap > 2.1), f"paper alpha expected pulled off 2 deg, got {alpha_pap}"
    assert alpha_pap.mean() > 3.5, f"paper mean alpha expected > 3.5 deg, got {alpha_pap}"


def test_paper_leaves_the_box_and_rate_limit_where_qp_does_not(ghame):
    u0 = np.tile([math.radians(3.7), 0.8], (N_CTRL, 1))
    x, _, _ = rollout(ghame, X1, u0, np.zeros(4), 1.0)
    y_ref = x[1:, :3] + np.array([300.0, 0.0, 0.0])  # 300 m above the trim rollout
    sols = {
        t: solve_window(
            ghame,
            X1,
            y_ref,
            u0,
            np.zeros(4),
            BOUNDS,
            _settings(treatment=t),
            alpha_prev_rad=u0[0, 0],
            period_s=1.0,
        )
        for t in ("paper", "qp")
    }
    box, rate, start = _violations(sols["paper"].u, u0[0, 0], 1.0)
    # measured: alpha up to 61 deg (box 21 deg), alpha steps of 74 deg/s (limit 5 deg/s)
    assert math.degrees(box) > 10.0, f"paper expected far outside the box, got {box}"
    assert math.degrees(max(rate, start)) > 10.0, f"paper expected > 15 deg/s, got {rate}"
    _assert_within_bounds(sols["qp"].u, u0[0, 0], 1.0, "qp on the same window")


# ---------------------------------------------------------------- start-of-window row (point 7)


@pytest.mark.parametrize("period", [1.0, 0.5])
def test_start_row_limits_the_first_alpha_against_the_last_applied(ghame, period):
    u0 = _trim_window()
    x, _, _ = rollout(ghame, X1, u0, np.zeros(4), 1.0)
    settings = _settings(treatment="qp")
    free = solve_window(ghame, X1, x[1:, :3], u0, np.zeros(4), BOUNDS, settings)
    assert abs(math.degrees(free.u[0, 0]) - 3.7) < 0.1, "without alpha_prev alpha stays at 3.7"
    alpha_prev = math.radians(12.0)
    sol = solve_window(
        ghame,
        X1,
        x[1:, :3],
        u0,
        np.zeros(4),
        BOUNDS,
        settings,
        alpha_prev_rad=alpha_prev,
        period_s=period,
    )
    lim = math.degrees(BOUNDS.alpha_rate_max_radps) * period
    first = math.degrees(sol.u[0, 0])
    assert 12.0 - lim - 6e-5 <= first <= 12.0 + lim + 6e-5, (
        f"expected u[0,0] in 12 +- {lim} deg, got {first} deg"
    )
    # it is the start row that binds: alpha is held at its edge, nearest the tracking optimum
    np.testing.assert_allclose(first, 12.0 - lim, atol=6e-5, err_msg="start row expected active")
    _assert_within_bounds(sol.u, alpha_prev, period, "qp with alpha_prev")


def test_qp_with_an_unreachable_start_row_reports_infeasible():
    u = _trim_window()
    hess = np.eye(2 * N_CTRL)
    with pytest.raises(FloatingPointError, match="infeasible"):
        solve_increment(hess, np.zeros(2 * N_CTRL), u, BOUNDS, _settings(), math.radians(30.0), 1.0)


# ---------------------------------------------------------------- settings


def test_settings_validation():
    with pytest.raises(ValueError, match=r"treatment must be one of .*got 'exact'"):
        _settings(treatment="exact")
    with pytest.raises(ValueError, match="horizon must be >= 2, got 1"):
        _settings(horizon=1)
    np.testing.assert_allclose(np.degrees(BOUNDS.u_min), [-3.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(BOUNDS.u_max, [math.radians(21.0), 2.0], rtol=1e-15)
    np.testing.assert_allclose(math.degrees(BOUNDS.alpha_rate_max_radps), 5.0, rtol=1e-15)
