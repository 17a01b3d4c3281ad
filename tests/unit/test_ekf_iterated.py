"""The iterated first update of the EKF (an [ekf] remedy): one iteration is the paper's update;
more converge to the MAP estimate of the prior plus one measurement."""

import math

import numpy as np
import pytest

from guidance.dynamics import measurement, measurement_jacobian
from guidance.ekf import ParameterEKF
from harness.config.vehicle_data import load_ghame3

BETA_TRUE = np.array([0.1, -0.05, -0.1, 0.3])
X0 = np.array([20_000.0, 1475.35, 0.0, 136_077.0])
U = np.array([math.radians(3.8), 0.9])
MEAS_STD = np.array([5.0, 0.1, math.radians(0.01), 100.0, 0.01, 0.01, 500.0])
P0_STD = np.array([10.0, 1.0, math.radians(0.05), 200.0, 0.15, 0.15, 0.15, 0.15])


@pytest.fixture(scope="module")
def ghame():
    return load_ghame3()


def _filter(ghame):
    xa0 = np.concatenate([X0, np.zeros(4)])
    return ParameterEKF(ghame, xa0, np.diag(P0_STD**2), np.diag(np.zeros(8)), np.diag(MEAS_STD**2))


def test_one_iteration_is_the_paper_update(ghame):
    y = measurement(ghame, X0, U, BETA_TRUE)
    a, b = _filter(ghame), _filter(ghame)
    a.update_measurement(y, U)
    b.update_measurement_iterated(y, U, 1)
    np.testing.assert_allclose(b.x, a.x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b.P, a.P, rtol=1e-9, atol=1e-15)


def test_iterations_reach_the_map_estimate(ghame):
    y = measurement(ghame, X0, U, BETA_TRUE)
    ekf = _filter(ghame)
    x_prior, p_prior = ekf.x.copy(), ekf.P.copy()
    ekf.update_measurement_iterated(y, U, 20)
    x = ekf.x
    # stationarity of -log posterior: P^-1 (x - x-) - H' R^-1 (y - h(x)) = 0 at x
    y_x, big_h = measurement_jacobian(ghame, x[:4], U, x[4:])
    grad = np.linalg.solve(p_prior, x - x_prior) - big_h.T @ ((y - y_x) / MEAS_STD**2)
    scale = np.abs(np.linalg.solve(p_prior, x - x_prior)).max()
    assert np.abs(grad).max() < 1e-6 * scale, f"not stationary: {grad}"
    # the single linearised update is not there: its gradient is much larger
    one = _filter(ghame)
    one.update_measurement(y, U)
    y1, h1 = measurement_jacobian(ghame, one.x[:4], U, one.x[4:])
    g1 = np.linalg.solve(p_prior, one.x - x_prior) - h1.T @ ((y - y1) / MEAS_STD**2)
    assert np.abs(g1).max() > 1e3 * np.abs(grad).max()


def test_compiled_one_iteration_is_the_compiled_update_bit_for_bit(ghame):
    """The kernels share the gain and Joseph arithmetic: one iteration has the same bits."""
    y = measurement(ghame, X0, U, BETA_TRUE)
    a, b = _filter(ghame), _filter(ghame)
    a.update_measurement(y, U)
    b.update_measurement_iterated(y, U, 1)
    np.testing.assert_array_equal(b.x, a.x, err_msg="x: iterated(1) vs update")
    np.testing.assert_array_equal(b.P, a.P, err_msg="P: iterated(1) vs update")


def test_compiled_iterations_match_the_numpy_iekf(ghame):
    """The compiled IEKF against the Gauss-Newton recursion written with numpy (LAPACK solve)."""
    y = measurement(ghame, X0, U, BETA_TRUE)
    ekf = _filter(ghame)
    x_prior, p, r = ekf.x.copy(), ekf.P.copy(), ekf.R.copy()
    xi = x_prior
    for _ in range(3):
        y_pred, big_h = measurement_jacobian(ghame, xi[:4], U, xi[4:])
        gain = np.linalg.solve(big_h @ p @ big_h.T + r, big_h @ p).T
        xi = x_prior + gain @ (y - y_pred - big_h @ (x_prior - xi))
    i_kh = np.eye(8) - gain @ big_h
    p_want = i_kh @ p @ i_kh.T + gain @ r @ gain.T
    ekf.update_measurement_iterated(y, U, 3)
    np.testing.assert_allclose(ekf.x, xi, rtol=1e-10, atol=1e-12, err_msg="x after 3 iterations")
    np.testing.assert_allclose(ekf.P, p_want, rtol=1e-7, atol=1e-15, err_msg="P after 3 iterations")
