"""Settings of the T-MPSP window, the control bounds and the reference generator.

Light on purpose (numpy and the constant modules only): the scenario schema
(:mod:`harness.config.scenario`) builds these from a TOML file without loading the compiled core, so
``harness validate`` needs no numba, DAQP or filterpy. :mod:`guidance.tmpsp` and
:mod:`guidance.reference` re-export them.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from guidance.ghame_constants import GROSS_MASS_KG
from guidance.names import TREATMENTS

# The EKF's beta is clipped before it enters the guidance model: a transient estimate of, say,
# -100 % density would put the model outside any meaningful range. Default of [ekf] beta_limit.
BETA_LIMIT = 0.5

__all__ = ["ControlBounds", "ReferenceSettings", "TmpspSettings"]


@dataclass(frozen=True)
class ControlBounds:
    """Control constraints (5)-(6), SI (Table 1 defaults)."""

    alpha_min_rad: float = np.radians(-3.0)
    alpha_max_rad: float = np.radians(21.0)
    throttle_min: float = 0.0
    throttle_max: float = 2.0
    alpha_rate_max_radps: float = np.radians(5.0)

    @property
    def u_min(self) -> np.ndarray:
        """Lower corner of the box (5), ``[alpha_min_rad, throttle_min]``."""
        return np.array([self.alpha_min_rad, self.throttle_min])

    @property
    def u_max(self) -> np.ndarray:
        """Upper corner of the box (5), ``[alpha_max_rad, throttle_max]``."""
        return np.array([self.alpha_max_rad, self.throttle_max])

    def limit(self, u: np.ndarray, u_prev: np.ndarray, hold_s: float) -> np.ndarray:
        """``u`` clipped to the box (5) and to the alpha rate (6) from ``u_prev`` over ``hold_s``.

        Returns a new array, shape (2,).
        """
        # min(max(x, lo), hi) (np.clip's numbers, NaN kept) spelled out as the comparisons
        # the builtins make, on Python floats: this runs twice per guidance step.
        a_min, a_max, p_min, p_max, rate = self._limits
        alpha, throttle = float(u[0]), float(u[1])
        if a_min > alpha:
            alpha = a_min
        if a_max < alpha:
            alpha = a_max
        if p_min > throttle:
            throttle = p_min
        if p_max < throttle:
            throttle = p_max
        step = rate * hold_s
        a_prev = float(u_prev[0])
        if a_prev - step > alpha:
            alpha = a_prev - step
        if a_prev + step < alpha:
            alpha = a_prev + step
        return np.array([alpha, throttle])

    @functools.cached_property
    def _limits(self) -> tuple[float, float, float, float, float]:
        # Not a field: kept in the instance dict, out of eq, repr, replace and the schema.
        return (
            float(self.alpha_min_rad),
            float(self.alpha_max_rad),
            float(self.throttle_min),
            float(self.throttle_max),
            float(self.alpha_rate_max_radps),
        )


@dataclass(frozen=True)
class TmpspSettings:
    """Settings of one T-MPSP window solve; defaults from (51) in SI with radians."""

    horizon: int = 7
    # h is not given in the paper. 2 s (a 12 s window) rather than 1 s: with 1 s the
    # alpha -> gamma -> h chain is only two Euler steps deep and the law turns sensor noise
    # into period-2 alpha chatter (+-0.1 deg of gamma at the final time).
    window_step_s: float = 2.0
    q_weights: tuple[float, float, float] = (1.11, 1.96, 5000.0)
    r_weights: tuple[float, float] = (1000.0, 90000.0)
    max_iterations: int = 3
    tolerance: float = 1e-4
    treatment: str = "qp"
    sigma: tuple[float, float, float, float] = (1000.0, 1000.0, 1000.0, 1000.0)
    active_set_sigma: float = 1e8
    active_set_max_passes: int = 10

    def __post_init__(self) -> None:
        if self.treatment not in TREATMENTS:
            raise ValueError(f"treatment must be one of {TREATMENTS}, got {self.treatment!r}")
        if self.horizon < 2:
            raise ValueError(f"horizon must be >= 2, got {self.horizon}")


@dataclass(frozen=True)
class ReferenceSettings:
    """Settings of the reference generator (SI, radians).

    Defaults give a GHAME ascent from Mach 5, 20 km, lasting 250 s. The last two fields are
    read by :func:`guidance.reference.check_reference` only: ``mach_overshoot_max`` is how far
    above the larger of the start and target Mach the ascent may fly before it is reported,
    ``monotonic_altitude`` asks for an altitude that never falls (beyond 1 m) along the ascent.
    """

    h0_m: float = 20_000.0
    mach0: float = 5.0
    gamma0_rad: float = 0.0
    m0_kg: float = GROSS_MASS_KG
    duration_s: float = 250.0
    dt_s: float = 0.1
    n_knots: int = 8
    target_dh_m: float = 3100.0
    target_dmach: float = 2.0
    target_gamma_f_rad: float = 0.0
    q_peak_pa: float = 125_000.0
    alpha_rate_limit_radps: float = math.radians(2.5)
    alpha_init_rad: float = math.radians(3.7)
    throttle_init: float = 0.8
    alpha_bounds_rad: tuple[float, float] = (math.radians(0.0), math.radians(15.0))
    throttle_bounds: tuple[float, float] = (0.2, 1.8)
    gamma_max_rad: float = math.radians(2.0)
    pad_s: float = 15.0
    optimiser_dt_s: float = 1.0
    max_optimiser_iterations: int = 200
    mach_overshoot_max: float = 0.5
    monotonic_altitude: bool = False
