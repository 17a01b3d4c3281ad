"""Parameter-identification EKF (11)-(20) on the augmented state x_a = [h, v, gamma, m, beta].

A plain class over the compiled kernels of :mod:`guidance.core.ekf`. It keeps filterpy's
attribute names (``x``, ``P``, ``Q``, ``R``, ``z``, ``x_prior``, ``P_prior``, ``x_post``,
``P_post``, ``dim_x``, ``dim_z``) but does not derive from filterpy's
``ExtendedKalmanFilter``: it overrode both of that class's steps, and the inherited methods
(``predict_x``, ``update``, ``predict_update``) would have run a linear predict with
``F = I``. filterpy is the *oracle* of the update instead
(``tests/unit/test_ekf_filterpy_oracle.py``): its ``ExtendedKalmanFilter.update``, the Joseph
form (18) with the measurement covariance written once (docs/method/decisions.md D2), gives the
compiled :func:`guidance.core.ekf.update`'s estimate and covariance to round-off.
The predict step is the paper's: the second-order Taylor prediction (15)
``x- = x + f dt + F f dt^2 / 2`` and ``P- = Phi P Phi' + Q`` (16) with ``Phi = I + F dt``; its
covariance part is filterpy's ``predict`` with ``F = Phi``. The iterated first update is
:func:`guidance.core.ekf.update_iterated`. The deviations are modelled as constants driven by
small process noise. See docs/method/estimator.md.
"""

from __future__ import annotations

import numpy as np

from guidance.core import ekf as _core
from guidance.core.errors import raise_status
from guidance.vehicle import GhameModel

N_AUG = 8
N_MEAS = 7


class ParameterEKF:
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

    Attributes
    ----------
    x, P : numpy.ndarray, shapes (8,) and (8, 8)
        Current estimate and covariance (filterpy's names; the class is not a filterpy
        filter, see the module docstring).
    x_prior, P_prior, x_post, P_post : numpy.ndarray
        Copies after the last predict and the last measurement update.
    z : numpy.ndarray or None
        Last measurement, shape (7,).
    """

    def __init__(
        self,
        model: GhameModel,
        x0: np.ndarray,
        p0: np.ndarray,
        process_cov: np.ndarray,
        meas_cov: np.ndarray,
    ) -> None:
        self.dim_x, self.dim_z = N_AUG, N_MEAS
        self.model = model
        self.x = np.array(x0, dtype=float)
        self.P = np.array(p0, dtype=float)
        self.z: np.ndarray | None = None
        self.Q = np.array(process_cov, dtype=float)
        self.R = np.array(meas_cov, dtype=float)
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()

    def augmented_jacobian(self, xa: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f_a(x_a, u) of (11) and F = d f_a / d x_a, shapes (8,) and (8, 8)."""
        status, bad, fa, big_f = _core.augmented_jacobian(
            self.model.arrays, np.ascontiguousarray(xa, dtype=float), _vec2(u)
        )
        raise_status(status, bad, self.model)
        return fa, big_f

    def predict(self, u: np.ndarray, dt_s: float) -> None:  # type: ignore[override]
        """Second-order prediction (15) and covariance propagation (16) over ``dt_s``."""
        status, bad, x, p = _core.predict(
            self.model.arrays, self.x, self.P, self.Q, _vec2(u), float(dt_s)
        )
        raise_status(status, bad, self.model)
        self.x, self.P = x, p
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
        z = np.array(y, dtype=float)
        status, bad, x, p = _core.update(self.model.arrays, self.x, self.P, self.R, z, _vec2(u))
        raise_status(status, bad, self.model)
        self._posterior(x, p, z)

    def update_measurement_clipped(
        self, y: np.ndarray, u: np.ndarray, beta_limit: float, clipped_steps: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`update_measurement`, then the estimate handed to a controller, in one call.

        Parameters
        ----------
        y, u : numpy.ndarray
            As for :meth:`update_measurement`.
        beta_limit : float
            Clip of beta.
        clipped_steps : numpy.ndarray, shape (4,), int
            Incremented in place where ``|beta| >= beta_limit``.

        Returns
        -------
        x : numpy.ndarray, shape (4,)
            State estimate [h, v, gamma, m].
        beta : numpy.ndarray, shape (4,)
            Beta clipped to ``+-beta_limit`` (NaN kept).
        beta_std : numpy.ndarray, shape (4,)
            Square roots of the diagonal of P's beta block.
        """
        z = np.array(y, dtype=float)
        status, bad, x, p, x4, beta, std = _core.update_clipped(
            self.model.arrays, self.x, self.P, self.R, z, _vec2(u), float(beta_limit),
            clipped_steps,
        )  # fmt: skip
        raise_status(status, bad, self.model)
        self._posterior(x, p, z)
        return x4, beta, std

    def _posterior(self, x: np.ndarray, p: np.ndarray, z: np.ndarray) -> None:
        """Store a measurement update's estimate and covariance (filterpy's attribute names)."""
        self.x, self.P, self.z = x, p, z
        self.x_post = self.x.copy()
        self.P_post = self.P.copy()

    def update_measurement_iterated(self, y: np.ndarray, u: np.ndarray, iterations: int) -> None:
        """Iterated EKF update: (17)-(20) relinearised ``iterations`` times about the new estimate.

        Gauss-Newton on the measurement (the IEKF): ``x_{i+1} = x- + K_i (y - h(x_i) -
        H_i (x- - x_i))`` with ``K_i`` from ``H_i = dh/dx_a(x_i)``, then the Joseph covariance
        (18) with the last ``K, H``. One iteration is :meth:`update_measurement`. A remedy for
        the first updates, linearised about beta = 0 far from the truth.
        """
        z = np.array(y, dtype=float)
        status, bad, x, p = _core.update_iterated(
            self.model.arrays, self.x, self.P, self.R, z, _vec2(u), int(iterations)
        )
        raise_status(status, bad, self.model)
        self._posterior(x, p, z)

    @property
    def beta(self) -> np.ndarray:
        """Current estimate of beta, shape (4,)."""
        return self.x[4:].copy()


def _vec2(u) -> np.ndarray:
    return np.ascontiguousarray(u, dtype=float)
