"""Parameter-identification EKF (11)-(20): prediction (15)-(16), Joseph update (18), convergence."""

import math

import numpy as np
import pytest

from guidance.dynamics import measurement, measurement_jacobian
from guidance.ekf import ParameterEKF
from guidance.reference import rk4_step

BETA_TRUE = np.array([0.1, -0.05, -0.1, 0.1])  # [d_rho, d_CT, d_CL, d_CD]
X0 = np.array([20_000.0, 1475.35, 0.0, 136_077.0])
MEAS_STD = np.array([5.0, 0.1, math.radians(0.01), 100.0, 0.01, 0.01, 500.0])
P0_STD = np.array([10.0, 1.0, math.radians(0.05), 200.0, 0.15, 0.15, 0.15, 0.15])
PROC_STD = np.array([0.5, 0.05, math.radians(0.002), 1.0, 0.002, 0.002, 0.002, 0.002])
BETA_NAMES = ("d_rho", "d_CT", "d_CL", "d_CD")


def _control(t_s):
    """Near-trim control, slowly varied so that thrust and drag deviations are separable."""
    return np.array(
        [
            math.radians(3.8 + 0.3 * math.sin(2 * math.pi * t_s / 40.0)),
            0.9 + 0.1 * math.sin(2 * math.pi * t_s / 30.0),
        ]
    )


@pytest.fixture(scope="module")
def identification_run(ghame):
    """120 s of flight with beta_true, measured at 1 Hz, filtered from beta = 0."""
    rng = np.random.default_rng(2023)
    x = X0.copy()
    xa0 = np.concatenate([X0 + rng.normal(size=4) * P0_STD[:4], np.zeros(4)])
    ekf = ParameterEKF(ghame, xa0, np.diag(P0_STD**2), np.diag(PROC_STD**2), np.diag(MEAS_STD**2))
    for k in range(120):
        u = _control(float(k))
        ekf.predict(u, 1.0)
        for _ in range(10):  # truth: RK4 with 0.1 s substeps
            x = rk4_step(ghame, x, u, BETA_TRUE, 0.1)
        y = measurement(ghame, x, u, BETA_TRUE) + rng.normal(size=7) * MEAS_STD
        ekf.update_measurement(y, u)
    return ekf, x


def test_beta_converges_within_the_filters_own_covariance(identification_run):
    ekf, _ = identification_run
    err = ekf.beta - BETA_TRUE
    sigma = np.sqrt(np.diag(ekf.P)[4:])
    # measured with this seed: err = [-0.0003, +0.0001, +0.0010, -0.0003],
    # sigma = [0.0024, 0.0064, 0.0030, 0.0090]
    for i, name in enumerate(BETA_NAMES):
        assert abs(err[i]) < 4.0 * sigma[i], (
            f"{name}: expected |error| < 4 sigma = {4 * sigma[i]:.4f}, got {err[i]:+.4f}"
        )
    # absolute: the estimate is useful for guidance (true deviations are 0.05..0.1)
    np.testing.assert_allclose(err[[0, 2]], 0.0, atol=0.02, err_msg="d_rho, d_CL error")
    np.testing.assert_allclose(err[[1, 3]], 0.0, atol=0.04, err_msg="d_CT, d_CD error")
    # and the filter learnt: every parameter sigma fell from 0.15 by more than 10x
    assert np.all(sigma < 0.015), f"expected parameter sigmas < 0.015, got {sigma}"


def test_state_estimate_is_consistent(identification_run):
    ekf, x_true = identification_run
    err = ekf.x[:4] - x_true
    sigma = np.sqrt(np.diag(ekf.P)[:4])
    assert np.all(np.abs(err) < 4.0 * sigma), (
        f"expected |state error| < 4 sigma, got error {err} with sigma {sigma}"
    )
    np.testing.assert_allclose(ekf.P, ekf.P.T, rtol=0, atol=1e-12 * np.abs(ekf.P).max())


@pytest.mark.parametrize(
    "x",
    [np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0]), X0],
    ids=["climbing", "level_start"],
)
def test_second_order_prediction_is_third_order_accurate(ghame, x):
    u = np.array([math.radians(3.8), 0.9])
    xa = np.concatenate([x, BETA_TRUE])
    errors = []
    for dt in (1.0, 0.5, 0.25):
        ekf = ParameterEKF(ghame, xa, np.eye(8), np.zeros((8, 8)), np.eye(7))
        ekf.predict(u, dt)
        truth = x.copy()
        for _ in range(20):  # RK4 at dt/20: error ~1e-10 of the prediction's, i.e. exact here
            truth = rk4_step(ghame, truth, u, BETA_TRUE, dt / 20)
        np.testing.assert_array_equal(ekf.x[4:], BETA_TRUE, err_msg="constant parameters")
        errors.append(ekf.x[:4] - truth)
    errors = np.array(errors)
    # x + f dt + F f dt^2/2 is the Taylor series to dt^2: local error O(dt^3), so halving dt
    # divides it by 8 (measured 7.8..8.4 for every component)
    ratios = errors[:-1] / errors[1:]
    np.testing.assert_allclose(ratios, 8.0, rtol=0.1, err_msg="expected error ratio ~8 (O(dt^3))")
    # size at dt = 1 s: millimetres in h, 0.1 mm/s in v
    assert abs(errors[0, 0]) < 0.02 and abs(errors[0, 1]) < 1e-3, f"dt=1 errors {errors[0]}"


def test_covariance_propagation_is_phi_p_phi_plus_q(ghame):
    rng = np.random.default_rng(11)
    a = rng.normal(size=(8, 8))
    p = a @ a.T * np.outer(P0_STD, P0_STD) / 8 + np.diag(P0_STD**2)
    xa = np.concatenate([X0, BETA_TRUE])
    q = np.diag(PROC_STD**2)
    ekf = ParameterEKF(ghame, xa, p, q, np.diag(MEAS_STD**2))
    u = _control(0.0)
    fa, big_f = ekf.augmented_jacobian(xa, u)
    np.testing.assert_array_equal(fa[4:], 0.0, err_msg="beta is modelled constant")
    np.testing.assert_array_equal(big_f[4:], 0.0, err_msg="beta rows of F are zero")
    dt = 0.7
    ekf.predict(u, dt)
    phi = np.eye(8) + big_f * dt
    np.testing.assert_allclose(
        ekf.P,
        phi @ p @ phi.T + q,
        rtol=1e-12,
        atol=1e-12,
        err_msg="P- expected Phi P Phi' + Q (16)",
    )
    np.testing.assert_allclose(
        ekf.x, xa + fa * dt + big_f @ fa * dt**2 / 2, rtol=1e-14, err_msg="x- expected (15)"
    )
    np.testing.assert_array_equal(ekf.x_prior, ekf.x)
    np.testing.assert_array_equal(ekf.P_prior, ekf.P)


def test_update_is_the_joseph_form_and_keeps_p_symmetric_positive_definite(ghame):
    rng = np.random.default_rng(12)
    a = rng.normal(size=(8, 8))
    p = a @ a.T * np.outer(P0_STD, P0_STD) / 8 + np.diag(P0_STD**2)
    xa = np.concatenate([X0 + rng.normal(size=4) * P0_STD[:4], np.zeros(4)])
    r = np.diag(MEAS_STD**2)
    ekf = ParameterEKF(ghame, xa, p, np.zeros((8, 8)), r)
    u = _control(3.0)
    y = measurement(ghame, X0, u, BETA_TRUE) + rng.normal(size=7) * MEAS_STD
    ekf.update_measurement(y, u)

    # by hand: (17) gain, (18) Joseph covariance, (19)-(20) state
    y_pred, big_h = measurement_jacobian(ghame, xa[:4], u, xa[4:])
    s = big_h @ p @ big_h.T + r
    k = p @ big_h.T @ np.linalg.inv(s)
    ikh = np.eye(8) - k @ big_h
    p_joseph = ikh @ p @ ikh.T + k @ r @ k.T
    x_post = xa + k @ (y - y_pred)
    scale = np.sqrt(np.outer(np.diag(p_joseph), np.diag(p_joseph)))
    np.testing.assert_allclose(
        ekf.P / scale,
        p_joseph / scale,
        rtol=0,
        atol=1e-9,
        err_msg="P+ expected (I-KH)P(I-KH)' + KRK'",
    )
    np.testing.assert_allclose(
        ekf.x,
        x_post,
        rtol=1e-10,
        atol=1e-12 * np.abs(x_post).max(),
        err_msg="x+ expected x + K (y - h(x))",
    )
    # also the short form (I - KH) P for the optimal gain, up to round-off
    np.testing.assert_allclose(ekf.P / scale, ikh @ p / scale, rtol=0, atol=1e-7)
    # symmetric, positive definite, and no larger than the prior in any direction
    np.testing.assert_allclose(
        ekf.P, ekf.P.T, rtol=0, atol=1e-12 * np.abs(ekf.P).max(), err_msg="P+ expected symmetric"
    )
    np.linalg.cholesky(ekf.P)  # raises LinAlgError unless positive definite
    assert np.all(np.linalg.eigvalsh(p - ekf.P) > -1e-9 * np.abs(p).max()), "P+ <= P- expected"
    assert np.all(np.diag(ekf.P) > 0)


def test_beta_property_returns_a_copy(ghame):
    xa = np.concatenate([X0, BETA_TRUE])
    ekf = ParameterEKF(ghame, xa, np.eye(8), np.zeros((8, 8)), np.eye(7))
    b = ekf.beta
    np.testing.assert_array_equal(b, BETA_TRUE)
    b[:] = 0.0
    np.testing.assert_array_equal(ekf.beta, BETA_TRUE, err_msg="beta must not alias the state")
