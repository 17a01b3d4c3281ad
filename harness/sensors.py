"""Sensor models: seeded white noise on the measurement vector (13)."""

from __future__ import annotations

import numpy as np

from harness.scenario import SensorConfig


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


class Sensors:
    """Adds independent Gaussian noise to each measurement.

    Parameters
    ----------
    cfg : SensorConfig
    rng : numpy.random.Generator
        The run's generator; never global state.
    """

    def __init__(self, cfg: SensorConfig, rng: np.random.Generator) -> None:
        self.std = sensor_std(cfg)
        self.enabled = cfg.enabled
        self.rng = rng

    def measure(self, y_true: np.ndarray) -> np.ndarray:
        """Return a noisy copy of ``y_true``."""
        if not self.enabled:
            return np.array(y_true, dtype=float)
        return y_true + self.std * self.rng.standard_normal(len(y_true))
