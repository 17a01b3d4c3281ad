"""Parameter-identification EKF (11)-(20) on the augmented state x_a = [h, v, gamma, m, beta].

Built on :class:`filterpy.kalman.ExtendedKalmanFilter`. The update step is filterpy's, which is
already the Joseph form (18) with the measurement covariance written once (docs/decisions.md D2).
The predict step is the paper's and is overridden: the second-order Taylor prediction (15)
``x- = x + f dt + F f dt^2 / 2`` and ``P- = Phi P Phi' + Q`` (16) with ``Phi = I + F dt``.
The deviations are modelled as constants driven by small process noise.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from guidance.dynamics import measurement_jacobian, state_derivative_jacobians
from guidance.vehicle import GhameModel

N_AUG = 8
N_MEAS = 7


class ParameterEKF(ExtendedKalmanFilter):
    """EKF of Section 3.1 identifying beta = [d_rho, d_CT, d_CL, d_CD].

    Parameters
    ----------
    model : GhameModel
        Nominal guidance model.
    x0 : numpy.ndarray, shape (8,)
        Initial augmented estimate.
    p0 : numpy.ndarray, shape (8, 8)
        Initial covariance.
    process_cov : numpy.ndarray, shape (8, 8)
        Q_k of (16), per filter step.
    meas_cov : numpy.ndarray, shape (7, 7)
        Measurement-noise covariance (V_k = R_k of (17)-(18)).
    """

    def __init__(
        self,
        model: GhameModel,
        x0: np.ndarray,
        p0: np.ndarray,
        process_cov: np.ndarray,
        meas_cov: np.ndarray,
    ) -> None:
        super().__init__(dim_x=N_AUG, dim_z=N_MEAS)
        self.model = model
        self.x = np.array(x0, dtype=float)
        self.P = np.array(p0, dtype=float)
        self.Q = np.array(process_cov, dtype=float)
        self.R = np.array(meas_cov, dtype=float)

    def augmented_jacobian(self, xa: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f_a(x_a, u) of (11) and F = d f_a / d x_a, shapes (8,) and (8, 8)."""
        f, f_x, _, f_beta = state_derivative_jacobians(self.model, xa[:4], u, xa[4:])
        fa = np.zeros(N_AUG)
        fa[:4] = f
        big_f = np.zeros((N_AUG, N_AUG))
        big_f[:4, :4] = f_x
        big_f[:4, 4:] = f_beta
        return fa, big_f

    def predict(self, u: np.ndarray, dt_s: float) -> None:  # type: ignore[override]
        """Second-order prediction (15) and covariance propagation (16) over ``dt_s``."""
        fa, big_f = self.augmented_jacobian(self.x, u)
        self.x = self.x + fa * dt_s + (big_f @ fa) * (0.5 * dt_s * dt_s)
        phi = np.eye(N_AUG) + big_f * dt_s
        self.P = phi @ self.P @ phi.T + self.Q
        self.x_prior = self.x.copy()
        self.P_prior = self.P.copy()

    def update_measurement(self, y: np.ndarray, u: np.ndarray) -> None:
        """Gain (17), Joseph covariance update (18) and state update (19)-(20).

        Parameters
        ----------
        y : numpy.ndarray, shape (7,)
            ``[h, v, gamma, m, a_x, a_z, q]`` measured.
        u : numpy.ndarray, shape (2,)
            Control in effect when ``y`` was taken (a_x, a_z depend on it).
        """
        y_pred, big_h = measurement_jacobian(self.model, self.x[:4], u, self.x[4:])
        self.update(y, HJacobian=lambda _x: big_h, Hx=lambda _x: y_pred)

    def update_measurement_iterated(self, y: np.ndarray, u: np.ndarray, iterations: int) -> None:
        """Iterated EKF update: (17)-(20) relinearised ``iterations`` times about the new estimate.

        Gauss-Newton on the measurement (the IEKF): ``x_{i+1} = x- + K_i (y - h(x_i) -
        H_i (x- - x_i))`` with ``K_i`` from ``H_i = dh/dx_a(x_i)``, then the Joseph covariance
        (18) with the last ``K, H``. One iteration is :meth:`update_measurement`. A remedy for
        the first updates, linearised about beta = 0 far from the truth.
        """
        x_prior = self.x.copy()
        xi = x_prior
        for _ in range(max(1, iterations)):
            y_pred, big_h = measurement_jacobian(self.model, xi[:4], u, xi[4:])
            s = big_h @ self.P @ big_h.T + self.R
            gain = np.linalg.solve(s, big_h @ self.P).T
            xi = x_prior + gain @ (y - y_pred - big_h @ (x_prior - xi))
        i_kh = np.eye(N_AUG) - gain @ big_h
        self.P = i_kh @ self.P @ i_kh.T + gain @ self.R @ gain.T
        self.x = xi

    @property
    def beta(self) -> np.ndarray:
        """Current estimate of beta, shape (4,)."""
        return self.x[4:].copy()
