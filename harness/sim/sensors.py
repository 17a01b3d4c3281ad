"""Sensor models: the measurement vector (13) as the guidance sees it, on either plant.

Two parts, applied in this order to the plant's noise-free measurement
``[h, v, gamma, m, a_x, a_z, q]``:

1. the sensor mismatch (``[mismatch] sensor_*``), what the EKF does not know: a first-order
   lag on every channel, fed at the plant's integration rate (``sensor_lag_s``), a bias per
   channel (``sensor_bias_*``) and extra white noise, so that the total noise is
   ``sensor_noise_scale`` times the modelled noise;
2. the modelled noise (``[sensors]``): independent Gaussian noise per channel, the noise the
   EKF's measurement covariance assumes.

The two noises come from two generators: the modelled noise from the run's, the extra noise
from the mismatch stream (the plant's child of the run's generator), so switching the mismatch
on or off does not change the modelled noise sequence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from harness.config.scenario import MismatchConfig, SensorConfig


def sensor_std(cfg: SensorConfig) -> np.ndarray:
    """1-sigma of ``[h, v, gamma, m, a_x, a_z, q]`` in SI, shape (7,)."""
    return np.array(
        [
            cfg.h_std_m,
            cfg.v_std_mps,
            cfg.gamma_std_rad,
            cfg.m_std_kg,
            cfg.ax_std_mps2,
            cfg.az_std_mps2,
            cfg.q_std_pa,
        ]
    )


@dataclass(frozen=True)
class SensorMismatch:
    """The sensor errors the EKF does not model (``[mismatch] sensor_*``), SI.

    Parameters
    ----------
    bias : tuple of float
        Bias of ``[h_m, v_mps, gamma_rad, m_kg, a_x_mps2, a_z_mps2, q_pa]``, length 7.
    noise_scale : float
        True noise over the modelled (``[sensors]``) noise, >= 1; the extra noise has std
        ``sqrt(noise_scale^2 - 1)`` times the modelled std (none when the sensors are off).
    lag_s : float
        Time constant of the first-order lag on every channel (0: none).
    """

    bias: tuple[float, ...]
    noise_scale: float
    lag_s: float

    @classmethod
    def from_mismatch(cls, mis: MismatchConfig) -> SensorMismatch:
        """The sensor items of a scenario's ``[mismatch]`` table."""
        return cls(
            bias=(
                mis.sensor_bias_h_m,
                mis.sensor_bias_v_mps,
                mis.sensor_bias_gamma_rad,
                mis.sensor_bias_m_kg,
                mis.sensor_bias_ax_mps2,
                mis.sensor_bias_az_mps2,
                mis.sensor_bias_q_pa,
            ),
            noise_scale=mis.sensor_noise_scale,
            lag_s=mis.sensor_lag_s,
        )


class _Sampled(Protocol):
    step_hook: object

    def true_measurement(self) -> np.ndarray: ...


class SensorLag:
    """First-order lag ``y_lag' = (y - y_lag) / tau`` on the measurement vector.

    Exact for a measurement held over each step: ``y_lag += (1 - exp(-dt / tau)) (y -
    y_lag)``, so the lag is the same whatever the plant's step.

    Parameters
    ----------
    tau_s : float
        Time constant, > 0.
    y0 : numpy.ndarray, shape (7,)
        Output at the start (the measurement then: the lag starts settled).
    """

    def __init__(self, tau_s: float, y0: np.ndarray) -> None:
        self.tau_s = tau_s
        self.y = np.array(y0, dtype=float)
        self._dt_s = math.nan
        self._k = 0.0

    def update(self, y: np.ndarray, dt_s: float) -> None:
        """Advance by one plant step ``dt_s`` with the measurement ``y`` at its end."""
        if dt_s != self._dt_s:
            self._dt_s, self._k = dt_s, 1.0 - math.exp(-dt_s / self.tau_s)
        self.y += self._k * (y - self.y)


class Sensors:
    """The measurement the guidance gets: sensor mismatch, then the modelled noise.

    Parameters
    ----------
    cfg : SensorConfig
        The modelled noise (``[sensors]``).
    rng : numpy.random.Generator
        The run's generator, for the modelled noise; never global state.
    mismatch : SensorMismatch, optional
        The errors the EKF does not model (default: none).
    mismatch_rng : numpy.random.Generator, optional
        Generator of the extra noise of ``mismatch.noise_scale`` (needed only then).
    """

    def __init__(
        self,
        cfg: SensorConfig,
        rng: np.random.Generator,
        mismatch: SensorMismatch | None = None,
        mismatch_rng: np.random.Generator | None = None,
    ) -> None:
        self.std = sensor_std(cfg)
        self.enabled = cfg.enabled
        self.rng = rng
        self.mismatch = mismatch
        self._bias = None
        self._extra_std = None
        self.lag: SensorLag | None = None
        if mismatch is not None:
            if any(mismatch.bias):
                self._bias = np.array(mismatch.bias, dtype=float)
            if mismatch.noise_scale > 1.0 and self.enabled:
                if mismatch_rng is None:
                    raise ValueError("sensor_noise_scale > 1 needs a mismatch generator")
                s = mismatch.noise_scale
                self._extra_std = math.sqrt(s * s - 1.0) * self.std
        self.mismatch_rng = mismatch_rng
        self._ahead: _NoiseAhead | None = None

    def attach(self, plant: _Sampled) -> None:
        """Sample ``plant`` at its integration rate, for the lag (nothing to do without one).

        The lag starts at the plant's current measurement. A plant with a ``sensor_lag(tau_s)``
        method runs the lag itself (the JSBSim aircraft, at its own rate) and returns an object
        whose ``y`` is the lagged measurement; otherwise the plant calls ``step_hook(dt_s)``
        after each of its integration steps.
        """
        if self.mismatch is None or self.mismatch.lag_s <= 0.0:
            return
        own_lag = getattr(plant, "sensor_lag", None)
        if own_lag is not None:
            self.lag = own_lag(self.mismatch.lag_s)
            return
        lag = SensorLag(self.mismatch.lag_s, plant.true_measurement())
        self.lag = lag
        measure = plant.true_measurement

        def step_hook(dt_s: float) -> None:
            lag.update(measure(), dt_s)

        plant.step_hook = step_hook

    def measure(self, y_true: np.ndarray) -> np.ndarray:
        """The measurement now, from the plant's noise-free ``y_true``, shape (7,).

        With a lag the lagged measurement replaces ``y_true`` (the plant fed it up to now).
        """
        y = y_true if self.lag is None else self.lag.y
        ahead = self._ahead
        if ahead is not None and ahead.used == ahead.n:
            ahead = None  # all drawn ahead are used: draw as they come, the streams go on
        if self._bias is not None:
            y = y + self._bias
        if self._extra_std is not None:
            if ahead is not None:
                y = y + ahead.extra[ahead.used]
            else:
                y = y + self._extra_std * self.mismatch_rng.standard_normal(7)
        if not self.enabled:
            return np.array(y, dtype=float)
        if ahead is not None:
            noise = ahead.noise[ahead.used]
            ahead.used += 1
            return y + noise
        return y + self.std * self.rng.standard_normal(len(y))

    def draw_ahead(self, n: int) -> None:
        """Draw the noise of the next ``n`` measurements now, in one call per generator.

        The same numbers, in the same order, as ``n`` calls of :meth:`measure` draw: a
        generator's ``standard_normal((n, 7))`` is its next ``n`` draws of 7, row by row
        (``tests/unit/test_sensors.py``), and the scaling by the std is elementwise. So
        nothing else may draw from the two generators until :meth:`release`. Measurements
        past the ``n`` draw as they come.
        """
        extra = noise = None
        states = (self.rng.bit_generator.state, None)
        if self._extra_std is not None:
            states = (states[0], self.mismatch_rng.bit_generator.state)
            extra = self._extra_std * self.mismatch_rng.standard_normal((n, 7))
        if self.enabled:
            noise = self.std * self.rng.standard_normal((n, 7))
        self._ahead = _NoiseAhead(n, extra, noise, states)

    def release(self) -> None:
        """Give back the draws ahead that no measurement used.

        The generators end where :meth:`measure` alone would have left them, as if only the
        used draws had been made (they are made again from the saved states).
        """
        ahead, self._ahead = self._ahead, None
        if ahead is None or ahead.used == ahead.n:
            return
        state, extra_state = ahead.states
        if ahead.noise is not None:
            self.rng.bit_generator.state = state
            self.rng.standard_normal((ahead.used, 7))
        if ahead.extra is not None:
            self.mismatch_rng.bit_generator.state = extra_state
            self.mismatch_rng.standard_normal((ahead.used, 7))


@dataclass
class _NoiseAhead:
    """Noise drawn ahead by :meth:`Sensors.draw_ahead`, and the generators' states before it.

    ``extra`` and ``noise`` are the scaled rows of the extra and the modelled noise (None where
    there is none); ``used`` counts the rows the measurements took.
    """

    n: int
    extra: np.ndarray | None
    noise: np.ndarray | None
    states: tuple[dict, dict | None]
    used: int = 0
