"""Terminal MPSP over the remaining time (the comparison law of Table 2)."""

import math

import numpy as np
import pytest

from guidance.mpsp import solve_terminal, terminal_sensitivity
from guidance.tmpsp import ControlBounds, rollout, sensitivity_matrix

BOUNDS = ControlBounds()
X1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
BETA_TEST = np.array([0.1, -0.05, -0.1, 0.1])
R_WEIGHTS = (1000.0, 90000.0)
N_SEG = 6
SEGMENT_OF_STEP = np.repeat(np.arange(N_SEG), 10)  # 60 fine steps of 1 s
U_REF = np.column_stack(
    [np.radians([3.7, 3.9, 4.0, 4.1, 4.0, 3.8]), [0.8, 0.85, 0.9, 0.9, 0.85, 0.8]]
)
OFFSET = np.array([100.0, 5.0, math.radians(0.05)])


@pytest.mark.parametrize("beta", [np.zeros(4), BETA_TEST], ids=["beta0", "beta_test"])
def test_terminal_sensitivity_matches_finite_differences_of_the_last_node(ghame, beta):
    n = 10
    k = np.arange(n)
    u = np.column_stack([np.radians(3.7 + 0.1 * k), 0.8 + 0.02 * k])
    _, f_x, f_u = rollout(ghame, X1, u, beta, 1.0)
    g_n = terminal_sensitivity(f_x, f_u)
    assert g_n.shape == (3, 2 * n)
    # the last block row of the window sensitivity matrix: the same products of (33), formed
    # in another order, so equal to round-off
    np.testing.assert_allclose(
        g_n, sensitivity_matrix(f_x, f_u)[-3:], rtol=1e-12, atol=0
    )  # same products, other order
    num = np.zeros_like(g_n)
    for j in range(n):
        for c in range(2):
            up, um = u.copy(), u.copy()
            up[j, c] += 1e-6
            um[j, c] -= 1e-6
            dx = rollout(ghame, X1, up, beta, 1.0)[0][-1] - rollout(ghame, X1, um, beta, 1.0)[0][-1]
            num[:, 2 * j + c] = dx[:3] / 2e-6
    scale = np.abs(num).max(axis=1, keepdims=True)
    np.testing.assert_allclose(
        g_n / scale,
        num / scale,
        rtol=0,
        atol=1e-7,
        err_msg="B^N_j (33) vs central FD of the last Euler node",
    )


@pytest.mark.parametrize("beta", [np.zeros(4), BETA_TEST], ids=["beta0", "beta_test"])
def test_solve_terminal_reaches_the_terminal_target(ghame, beta):
    x_ref, _, _ = rollout(ghame, X1, U_REF[SEGMENT_OF_STEP], beta, 1.0)
    y_final = x_ref[-1, :3] + OFFSET
    misses = []
    for iterations in (1, 2, 3):
        u = solve_terminal(
            ghame,
            X1,
            y_final,
            U_REF,
            U_REF,
            beta,
            1.0,
            SEGMENT_OF_STEP,
            R_WEIGHTS,
            BOUNDS,
            iterations,
            1e-10,
        )
        x, _, _ = rollout(ghame, X1, u[SEGMENT_OF_STEP], beta, 1.0)
        misses.append(x[-1, :3] - y_final)
    misses = np.array(misses)
    # one linearised step leaves the curvature error (measured 8-13 m); Newton-like after that
    assert abs(misses[0, 0]) < 30.0, f"1 iteration: expected |dh| < 30 m, got {misses[0]}"
    assert abs(misses[1, 0]) < 0.01 * abs(misses[0, 0]), f"expected fast convergence: {misses}"
    dh, dv, dgam = misses[2]
    assert abs(dh) < 1.0 and abs(dv) < 0.05 and abs(dgam) < 1e-5, (
        f"after 3 iterations: expected the target to < 1 m, 0.05 m/s, 1e-5 rad, got {misses[2]}"
    )
    # minimum-effort solution: R (U - U*) lies in the row space of G (stationarity of the
    # Lagrangian of min 1/2 |U - U*|_R^2 s.t. the terminal constraint)
    _, f_x, f_u = rollout(ghame, X1, u[SEGMENT_OF_STEP], beta, 1.0)
    g = np.zeros((3, N_SEG, 2))
    np.add.at(g, (slice(None), SEGMENT_OF_STEP), terminal_sensitivity(f_x, f_u).reshape(3, -1, 2))
    g = g.reshape(3, -1)
    lhs = np.tile(R_WEIGHTS, N_SEG) * (u - U_REF).reshape(-1)
    lam, *_ = np.linalg.lstsq(g.T, lhs, rcond=None)
    np.testing.assert_allclose(
        g.T @ lam,
        lhs,
        rtol=0,
        atol=1e-4 * np.abs(lhs).max(),
        err_msg="R (U - U*) expected = G' lambda",
    )
    assert np.all(u >= BOUNDS.u_min) and np.all(u <= BOUNDS.u_max)


def test_solve_terminal_clips_warm_start_and_result_to_the_box(ghame):
    # a warm start outside the box (alpha -4 deg, throttle 2.1 in the last segment) is clipped
    # before the first rollout (the tables end at the box, so otherwise it would raise)
    u_init = U_REF.copy()
    u_init[-1] = [math.radians(-4.0), 2.1]
    x_ref, _, _ = rollout(ghame, X1, U_REF[SEGMENT_OF_STEP], np.zeros(4), 1.0)
    y_final = x_ref[-1, :3] + OFFSET
    u = solve_terminal(
        ghame,
        X1,
        y_final,
        u_init,
        U_REF,
        np.zeros(4),
        1.0,
        SEGMENT_OF_STEP,
        R_WEIGHTS,
        BOUNDS,
        5,
        1e-10,
    )
    x, _, _ = rollout(ghame, X1, u[SEGMENT_OF_STEP], np.zeros(4), 1.0)
    miss = x[-1, :3] - y_final
    # measured: 2 km off after one iteration from this start, 3e-5 m after five
    assert abs(miss[0]) < 1.0 and abs(miss[1]) < 0.05, f"expected target reached, got {miss}"
    assert np.all(u >= BOUNDS.u_min) and np.all(u <= BOUNDS.u_max), f"outside the box: {u}"
    # a target 500 m/s faster: the first linearised step asks for alpha < -3 deg and is clipped
    y_fast = x_ref[-1, :3] + np.array([0.0, 500.0, 0.0])
    u = solve_terminal(
        ghame,
        X1,
        y_fast,
        U_REF,
        U_REF,
        np.zeros(4),
        1.0,
        SEGMENT_OF_STEP,
        R_WEIGHTS,
        BOUNDS,
        1,
        1e-10,
    )
    assert u[:, 0].min() == BOUNDS.alpha_min_rad, f"expected alpha clipped at -3 deg, got {u}"
    assert np.all(u >= BOUNDS.u_min) and np.all(u <= BOUNDS.u_max), f"outside the box: {u}"
