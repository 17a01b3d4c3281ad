"""The fused kernels of the closed loop's hot path against the numpy code they replace.

Each fused kernel (issue 10) must give the numbers of the separate calls it stands for: the
window QP's H, g, A, b; the window's reference and warm start; the EKF's clipped estimate; the
packed table array. Tolerances: bit-equal where the arithmetic is the same element by element,
1e-12 relative where a matrix product may be summed in another order by BLAS.
"""

import math

import numpy as np

from guidance.core import ekf as core_ekf
from guidance.core import tmpsp as core_tmpsp
from guidance.laws import Tmpsp
from guidance.reference import Reference
from guidance.tmpsp import (
    ControlBounds,
    TmpspSettings,
    constraint_rows,
    rollout,
    sensitivity_matrix,
)

BOUNDS = ControlBounds()
X1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
BETA = np.array([0.1, -0.05, -0.1, 0.1])


def test_window_qp_is_the_numpy_assembly_of_h_g_a_b(ghame):
    n, step, period, alpha_prev = 6, 2.0, 1.0, math.radians(3.5)
    k = np.arange(n)
    u = np.column_stack([np.radians(3.7 + 0.2 * k), 0.8 + 0.01 * k])
    s = TmpspSettings(window_step_s=step)
    x_nom, _, _ = rollout(ghame, X1, u, np.zeros(4), step)
    y_ref = x_nom[1:, :3] + np.array([30.0, -2.0, 1e-3])  # a target off the rollout
    q_bar = np.tile(s.q_weights, n)
    r_bar = np.tile(s.r_weights, n)
    st, _, x, big_g, hess, grad, a, b = core_tmpsp.window_qp(
        ghame.arrays, X1, u, BETA, step, y_ref, q_bar, r_bar, BOUNDS.u_min, BOUNDS.u_max,
        BOUNDS.alpha_rate_max_radps, True, alpha_prev, period,
    )  # fmt: skip
    assert st == 0, f"expected status OK (0), got {st}"
    x_ref, f_x, f_u = rollout(ghame, X1, u, BETA, step)
    g_ref = sensitivity_matrix(f_x, f_u)
    err = (y_ref - x_ref[1:, :3]).reshape(-1)
    hess_ref = (g_ref.T * q_bar) @ g_ref + np.diag(r_bar)
    grad_ref = -(g_ref.T * q_bar) @ err
    a_ref, b_ref = constraint_rows(u, BOUNDS, step, alpha_prev, period)
    np.testing.assert_array_equal(x, x_ref, err_msg="rollout of window_qp vs rollout()")
    np.testing.assert_array_equal(big_g, g_ref, err_msg="G of window_qp vs sensitivity_matrix")
    np.testing.assert_allclose(hess, hess_ref, rtol=1e-12, err_msg="H = G'QG + R")
    np.testing.assert_allclose(grad, grad_ref, rtol=1e-12, err_msg="g = -G'Q dY*")
    np.testing.assert_array_equal(a, a_ref, err_msg="A of window_qp vs constraint_rows")
    np.testing.assert_array_equal(b, b_ref, err_msg="b of window_qp vs constraint_rows")


def test_window_inputs_are_the_reference_lookups_and_the_shifted_warm_start():
    t = np.linspace(0.0, 40.0, 81)
    x = np.column_stack([20_000 + 10 * t, 1500 + t, 1e-3 * t, 130_000 - 5 * t])
    u = np.column_stack([0.06 + 1e-3 * np.sin(t), 0.8 + 1e-2 * np.cos(t)])
    ref = Reference(t_s=t, x=x, u=u, t_final_s=40.0)
    s = TmpspSettings(window_step_s=2.0)
    law = Tmpsp(None, ref, BOUNDS, s, period_s=1.0)
    offsets = law._node_offsets
    prev_du = np.column_stack([np.linspace(0.01, 0.02, 6), np.linspace(-0.1, 0.1, 6)])
    law._prev_t, law._prev_du = 3.0, prev_du
    t_s = 4.25
    u_ref, y_ref, u_init = core_tmpsp.window_inputs(t_s, offsets, 1.0, t, x, u, True, 3.0, prev_du)
    nodes = t_s + offsets
    np.testing.assert_array_equal(u_ref, ref.control_at(nodes[:-1] + 1.0), err_msg="u_ref")
    np.testing.assert_array_equal(y_ref, ref.state_at(nodes[1:])[:, :3], err_msg="y_ref")
    np.testing.assert_array_equal(u_init, law._warm_start(t_s, u_ref), err_msg="warm start")
    _, _, cold = core_tmpsp.window_inputs(t_s, offsets, 1.0, t, x, u, False, 0.0, prev_du[:0])
    np.testing.assert_array_equal(cold, u_ref, err_msg="no previous window: the reference")


def test_clipped_estimate_is_np_clip_and_counts_the_clip():
    xa = np.array([1.0, 2.0, 3.0, 4.0, 0.7, -0.5, np.nan, 0.1])
    p = np.diag(np.arange(1.0, 9.0))
    counts = np.zeros(4, dtype=int)
    x, beta, std = core_ekf.clipped_estimate(xa, p, 0.5, counts)
    np.testing.assert_array_equal(x, xa[:4], err_msg="state estimate")
    np.testing.assert_array_equal(beta, np.clip(xa[4:], -0.5, 0.5), err_msg="beta like np.clip")
    np.testing.assert_array_equal(std, np.sqrt(np.arange(5.0, 9.0)), err_msg="beta std")
    # |0.7| and |-0.5| are at the clip; NaN is not (np.abs(nan) >= 0.5 is False)
    np.testing.assert_array_equal(counts, [1, 1, 0, 0], err_msg="steps at the clip")


def test_beta_nees_is_the_quadratic_form():
    xa = np.array([0, 0, 0, 0, 0.1, -0.2, 0.05, 0.0])
    p = np.eye(8)
    p[4:, 4:] = np.array([[4.0, 1, 0, 0], [1, 3, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]])
    truth = np.array([0.0, 0.0, 0.0, 0.1])
    err = xa[4:] - truth
    want = err @ np.linalg.inv(p[4:, 4:]) @ err
    np.testing.assert_allclose(
        core_ekf.beta_nees(xa, p, truth), want, rtol=1e-13, err_msg="e' P^-1 e"
    )


def test_packed_tables_hold_each_table_where_the_layout_says(ghame):
    tab = ghame.arrays
    n_m, n_a, n_t = (int(v) for v in tab[0, :3])
    np.testing.assert_array_equal(tab[1, :n_m], ghame.cd0.x, err_msg="Mach breakpoints")
    np.testing.assert_array_equal(tab[2, :n_m], ghame.cd0.y, err_msg="cd0 row")
    np.testing.assert_array_equal(tab[6, :n_m], ghame.cla0.y, err_msg="cla0 row")
    np.testing.assert_array_equal(tab[7, :n_a], ghame.ca.x1, err_msg="ca alpha breakpoints")
    np.testing.assert_array_equal(tab[8 : 8 + n_a, :n_m], ghame.ca.z, err_msg="ca table")
    np.testing.assert_array_equal(tab[8 + n_a, :n_t], ghame.spi.x1, err_msg="spi throttles")
    np.testing.assert_array_equal(tab[9 + n_a :, :n_m], ghame.spi.z, err_msg="spi table")
    np.testing.assert_array_equal(
        tab[0, 3:5], [ghame.s_ref_m2, ghame.capture_area_m2], err_msg="S_ref, capture area"
    )
    # a lookup through the packed array is the tables' own bilinear interpolation
    c = ghame.coefficients(4.5, 5.0, 1.0)
    np.testing.assert_allclose(c[0], np.interp(4.5, ghame.cd0.x, ghame.cd0.y), rtol=1e-15)
