"""Point-mass truth plant: the paper's equations (10) with the truth deviations, RK4 (Step 5)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from guidance.core import plant as _core
from guidance.core.errors import GROUND, NOT_FINITE, OK, raise_status
from guidance.dynamics import measurement
from guidance.tmpsp import ControlBounds
from guidance.vehicle import GhameModel
from harness.errors import PlantFailure
from harness.sim.plants.failures import ground_impact


@dataclass(frozen=True, kw_only=True)
class PointMassPlantConfig:
    """What the point-mass plant flies (built from a scenario by ``make_plant``)."""

    beta: tuple[float, float, float, float]
    """Truth deviations ``(d_rho, d_CT, d_CL, d_CD)`` of (7)."""
    rk4_step_s: float
    """Integration step, finer than the guidance period [s]."""


class PointMassPlant:
    """The GHAME point-mass vehicle flying the truth deviations ``beta``.

    It cannot depart (alpha is its input); it fails on ground impact (h <= 0 after an RK4
    step, :class:`~harness.errors.PlantFailure`, at the time interpolated over the step).

    Parameters
    ----------
    config : PointMassPlantConfig
        Truth deviations and the RK4 step.
    model : GhameModel
        Nominal tables; the truth deviations scale them as in (7).
    x0 : numpy.ndarray, shape (4,)
        Initial state ``[h_m, v_mps, gamma_rad, m_kg]``.
    u0 : numpy.ndarray, shape (2,)
        Control in effect at the start (the trim control of the reference).
    limits : ControlBounds
        Physical limits the plant imposes on commands: alpha and throttle range, alpha rate.

    Attributes
    ----------
    step_hook : callable or None
        Called with ``dt_s`` after every RK4 step (the sensor lag of
        :class:`harness.sim.sensors.Sensors`); None: nothing.
    """

    name = "point_mass"

    def __init__(
        self,
        config: PointMassPlantConfig,
        model: GhameModel,
        x0: np.ndarray,
        u0: np.ndarray,
        limits: ControlBounds,
    ) -> None:
        self.model = model
        self.beta = np.array(config.beta, dtype=float)
        self.x = np.array(x0, dtype=float)
        self.u = np.clip(np.array(u0, dtype=float), limits.u_min, limits.u_max)
        self.limits = limits
        self.rk4_step_s = config.rk4_step_s
        self.t_s = 0.0
        self.step_hook: Callable[[float], None] | None = None
        # What the last integration found at the state it reached (the compiled call returns
        # them with it), the next ones asked for: (x, q) valid while ``x`` is that object,
        # (x, u, y, status, bad value) while ``x`` and ``u`` are. The plant replaces ``x`` and
        # ``u``, never changes them in place.
        self._q_at: tuple = (None, 0.0)
        self._y_at: tuple = (None, None, None, OK, 0.0)

    @property
    def state(self) -> np.ndarray:
        """Truth state, shape (4,)."""
        return self.x.copy()

    def dynamic_pressure_pa(self) -> float:
        """Truth dynamic pressure at the current state, on the truth density (7)."""
        x, q = self._q_at
        if x is self.x:
            return q
        status, q = _core.dynamic_pressure(float(self.x[0]), float(self.x[1]), float(self.beta[0]))
        raise_status(status, float(self.x[0]))
        return q

    def effective_beta(self) -> np.ndarray:
        """The effective deviations over any step, shape (4,): the constant truth ``beta``.

        The guidance model with ``beta`` is this plant, so the effective deviations of
        :mod:`harness.sim.effective_truth` are ``beta`` itself, at every step.
        """
        return self.beta.copy()

    def true_measurement(self) -> np.ndarray:
        """Noise-free measurement (13) of the truth vehicle, shape (7,)."""
        x, u, y, status, bad = self._y_at
        if x is not self.x or u is not self.u:
            return measurement(self.model, self.x, self.u, self.beta)
        if status != OK:  # it left a table at the state reached: fail now, as measurement does
            raise_status(status, bad, self.model)
        return y.copy()

    def command(self, u_cmd: np.ndarray, hold_s: float) -> np.ndarray:
        """Apply a command for the next ``hold_s``: clip to the box and the alpha rate."""
        u = self.limits.limit(u_cmd, self.u, hold_s)
        self.u = u
        return u.copy()

    def advance(self, duration_s: float) -> float:
        """Integrate with RK4 for ``duration_s``; return the largest q met on the way [Pa]."""
        n = max(1, round(duration_s / self.rk4_step_s))
        dt = duration_s / n
        # The RK4 loop is one compiled call (guidance.core.plant), or one call per step when a
        # sensor model must see every step (the sensor lag). The call also returns the q and
        # the measurement at the state reached: the next ones asked for.
        per_call = 1 if self.step_hook is not None else n
        q_max = self.dynamic_pressure_pa()
        done = 0
        u = self.u
        while done < n:
            x, y = np.empty(4), np.empty(7)
            status, bad, q_max, steps, q, y_status, y_bad = _core.advance_measure(
                self.model.arrays, self.x, u, self.beta, per_call, dt, q_max, x, y
            )
            self.x = x
            done += steps
            if status != OK:
                if status == NOT_FINITE:
                    raise FloatingPointError(f"plant state is not finite at t = {self.t_s:.1f} s")
                if status == GROUND:
                    raise PlantFailure(ground_impact(self.t_s + done * dt, dt, bad, x[0]))
                raise_status(status, bad, self.model)
            self._q_at = (x, q)
            self._y_at = (x, u, y, y_status, y_bad)
            if self.step_hook is not None:
                self.step_hook(dt)
        self.t_s += duration_s
        return q_max

    def physical_failure(self) -> str | None:
        """Why the vehicle has failed physically by now (ground impact), or None."""
        if self.x[0] <= 0.0:
            return f"ground impact at t = {self.t_s:.2f} s"
        return None
