"""Truth plants behind one interface. A plant sees only commands; the runner reads its state
and noise-free measurement for the sensors and the records, never the guidance law.

A plant provides:

``state``                    truth ``[h_m, v_mps, gamma_rad, m_kg]``, shape (4,)
``u``                        control in effect ``[alpha_rad, throttle]``, shape (2,)
``true_measurement()``       noise-free measurement (13), shape (7,)
``dynamic_pressure_pa()``    truth q now
``command(u_cmd, hold_s)``   limit and apply a command for the next ``hold_s``; returns it
``advance(duration_s)``      integrate; returns the largest q met on the way
``extra_summary()``          optional: plant-specific summary fields (dict)
``history_row()``            optional: plant-specific time-history columns now (dict)
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from guidance.reference import Reference
from guidance.tmpsp import ControlBounds
from guidance.vehicle import GhameModel


class Plant(Protocol):
    u: np.ndarray

    @property
    def state(self) -> np.ndarray: ...

    def true_measurement(self) -> np.ndarray: ...

    def dynamic_pressure_pa(self) -> float: ...

    def command(self, u_cmd: np.ndarray, hold_s: float) -> np.ndarray: ...

    def advance(self, duration_s: float) -> float: ...


def make_plant(
    scenario,
    model: GhameModel,
    ref: Reference,
    x0: np.ndarray,
    u0: np.ndarray,
    limits: ControlBounds,
    rng: np.random.Generator | None = None,
) -> Plant:
    """Build the truth plant named by ``scenario.plant.type``, inside the calling process.

    ``rng`` is the plant's own generator (turbulence seed, sensor-mismatch noise); the runner
    passes a child of the run's generator, so the sensors' noise sequence does not depend on
    the plant. Without one, the plant gets ``default_rng(scenario.seed)``.
    """
    kind = scenario.plant.type
    if kind == "point_mass":
        from harness.plants.point_mass import PointMassPlant

        return PointMassPlant(
            model, scenario.deviations.as_array(), x0, u0, limits, scenario.plant.rk4_step_s
        )
    if kind == "jsbsim":
        from harness.plants.jsbsim_plant import JsbsimPlant

        if rng is None:
            rng = np.random.default_rng(scenario.seed)
        return JsbsimPlant(scenario, model, x0, u0, limits, rng)
    raise ValueError(f"unknown plant type {kind!r}")  # the scenario loader rejects it first
