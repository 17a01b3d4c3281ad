"""Point-mass truth plant: the paper's equations (10) with the truth deviations, RK4 (Step 5)."""

from __future__ import annotations

import numpy as np

from guidance.atmosphere import us76_density_sound
from guidance.dynamics import measurement
from guidance.reference import rk4_step
from guidance.tmpsp import ControlBounds
from guidance.vehicle import GhameModel


class PointMassPlant:
    """The GHAME point-mass vehicle flying the truth deviations ``beta``.

    Parameters
    ----------
    model : GhameModel
        Nominal tables; the truth deviations scale them as in (7).
    beta : numpy.ndarray, shape (4,)
        Truth deviations ``[d_rho, d_CT, d_CL, d_CD]``.
    x0 : numpy.ndarray, shape (4,)
        Initial state ``[h_m, v_mps, gamma_rad, m_kg]``.
    u0 : numpy.ndarray, shape (2,)
        Control in effect at the start (the trim control of the reference).
    limits : ControlBounds
        Physical limits the plant imposes on commands: alpha and throttle range, alpha rate.
    rk4_step_s : float
        Integration step, finer than the guidance period.
    """

    name = "point_mass"

    def __init__(
        self,
        model: GhameModel,
        beta: np.ndarray,
        x0: np.ndarray,
        u0: np.ndarray,
        limits: ControlBounds,
        rk4_step_s: float,
    ) -> None:
        self.model = model
        self.beta = np.array(beta, dtype=float)
        self.x = np.array(x0, dtype=float)
        self.u = np.clip(np.array(u0, dtype=float), limits.u_min, limits.u_max)
        self.limits = limits
        self.rk4_step_s = rk4_step_s
        self.t_s = 0.0

    @property
    def state(self) -> np.ndarray:
        """Truth state, shape (4,)."""
        return self.x.copy()

    def dynamic_pressure_pa(self) -> float:
        """Truth dynamic pressure at the current state, on the truth density (7)."""
        rho = us76_density_sound(float(self.x[0]))[0] * (1.0 + self.beta[0])
        return 0.5 * rho * float(self.x[1]) ** 2

    def effective_beta(self) -> np.ndarray:
        """The deviations the vehicle flies now, shape (4,): the constant truth ``beta``."""
        return self.beta.copy()

    def true_measurement(self) -> np.ndarray:
        """Noise-free measurement (13) of the truth vehicle, shape (7,)."""
        return measurement(self.model, self.x, self.u, self.beta)

    def command(self, u_cmd: np.ndarray, hold_s: float) -> np.ndarray:
        """Apply a command for the next ``hold_s``: clip to the box and the alpha rate."""
        u = self.limits.limit(u_cmd, self.u, hold_s)
        self.u = u
        return u.copy()

    def advance(self, duration_s: float) -> float:
        """Integrate with RK4 for ``duration_s``; return the largest q met on the way [Pa]."""
        n = max(1, round(duration_s / self.rk4_step_s))
        dt = duration_s / n
        q_max = self.dynamic_pressure_pa()
        for _ in range(n):
            self.x = rk4_step(self.model, self.x, self.u, self.beta, dt)
            if not np.all(np.isfinite(self.x)):
                raise FloatingPointError(f"plant state is not finite at t = {self.t_s:.1f} s")
            q_max = max(q_max, self.dynamic_pressure_pa())
        self.t_s += duration_s
        return q_max
