"""Truth plants behind one interface.

A plant sees only commands; the runner reads its state and noise-free measurement for the
sensors and the records, never the guidance law.

A plant provides:

``state``                    truth ``[h_m, v_mps, gamma_rad, m_kg]``, shape (4,)
``u``                        control in effect ``[alpha_rad, throttle]``, shape (2,); only
                             ``command`` changes it (the runner judges the alpha rate of a
                             step from the previous step's applied control)
``true_measurement()``       noise-free measurement (13), shape (7,)
``dynamic_pressure_pa()``    truth q now
``command(u_cmd, hold_s)``   limit and apply a command for the next ``hold_s``; returns it
``advance(duration_s)``      integrate; returns the largest q met on the way
``physical_failure()``      why the vehicle has failed physically by now (str), or None
``step_hook``                None, or a callable the plant calls with ``dt_s`` after every
                             integration step (the sensor lag of :mod:`harness.sim.sensors`)
``extra_summary()``          optional: plant-specific summary fields (dict)
``history_row()``            optional: plant-specific time-history columns now (dict)
``effective_beta()``         optional: the effective deviations of the last step flown, shape
                             (4,), NaN where undefined (:mod:`harness.sim.effective_truth`)
``step_row()``               optional: plant-specific columns about the step just flown (dict)

Each plant is built from its own frozen config (:class:`~harness.sim.plants.point_mass.
PointMassPlantConfig`, :class:`~harness.sim.plants.jsbsim_plant.JsbsimPlantConfig`); this module's
:func:`make_plant` is the one place that reads a scenario to make them. ``advance`` raises
:class:`~harness.errors.PlantFailure` on ground impact (both plants) and departure (JSBSim).
The sensor models, mismatch included, are not the plants' (:mod:`harness.sim.sensors`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol

import numpy as np

from guidance.reference import Reference
from guidance.tmpsp import ControlBounds
from guidance.vehicle import GhameModel


class Plant(Protocol):
    """The interface of a truth plant (the table in the module docstring)."""

    u: np.ndarray
    step_hook: Callable[[float], None] | None

    @property
    def state(self) -> np.ndarray:
        """Truth ``[h_m, v_mps, gamma_rad, m_kg]``, shape (4,)."""

    def true_measurement(self) -> np.ndarray:
        """Noise-free measurement (13), shape (7,)."""

    def dynamic_pressure_pa(self) -> float:
        """Truth dynamic pressure now, Pa."""

    def command(self, u_cmd: np.ndarray, hold_s: float) -> np.ndarray:
        """Limit ``u_cmd`` (shape (2,)) and apply it for the next ``hold_s``; returns it applied."""

    def advance(self, duration_s: float) -> float:
        """Integrate over ``duration_s``; returns the largest dynamic pressure met, Pa."""

    def physical_failure(self) -> str | None:
        """Why the vehicle has failed physically by now, or None."""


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

    ``rng`` is the plant's own generator (the turbulence seed); the runner passes a child of
    the run's generator, so the sensors' noise sequence does not depend on the plant. Without
    one, the plant gets ``default_rng(scenario.seed)``.

    Raises
    ------
    PlantFailure
        The JSBSim aircraft cannot be trimmed at the start.
    PlantError
        The plant cannot be built (aircraft files, initial mass).
    """
    kind = scenario.plant.type
    if kind == "point_mass":
        from harness.sim.plants.point_mass import PointMassPlant, PointMassPlantConfig

        config = PointMassPlantConfig(
            beta=tuple(scenario.deviations.as_array().tolist()),
            rk4_step_s=scenario.plant.rk4_step_s,
        )
        return PointMassPlant(config, model, x0, u0, limits)
    if kind == "jsbsim":
        from harness.sim.plants.jsbsim_plant import JsbsimPlant

        if rng is None:
            rng = np.random.default_rng(scenario.seed)
        return JsbsimPlant(jsbsim_config(scenario), model, x0, u0, limits, rng)
    raise ValueError(f"unknown plant type {kind!r}")  # the scenario loader rejects it first


def jsbsim_config(scenario):
    """The :class:`~harness.sim.plants.jsbsim_plant.JsbsimPlantConfig` of a scenario.

    ``[plant]``, ``[deviations]`` and the ``[mismatch]`` items other than the sensors' (those
    are :class:`harness.sim.sensors.SensorMismatch`).
    """
    from harness.sim.plants.jsbsim_plant import JsbsimPlantConfig

    p, m = scenario.plant, scenario.mismatch
    return JsbsimPlantConfig(
        aircraft=Path(p.aircraft),
        dt_s=p.dt_s,
        aero_deck=p.aero_deck,
        earth=p.earth,
        engine_tau_s=p.engine_tau_s,
        autopilot_bandwidth_radps=p.autopilot_bandwidth_radps,
        autopilot_damping=p.autopilot_damping,
        alpha_command_rate_radps=p.alpha_command_rate_radps,
        latitude_rad=p.latitude_rad,
        longitude_rad=p.longitude_rad,
        heading_rad=p.heading_rad,
        beta=tuple(scenario.deviations.as_array().tolist()),
        drift_per_100s=(
            m.drho_drift_per_100s,
            m.dct_drift_per_100s,
            m.dcl_drift_per_100s,
            m.dcd_drift_per_100s,
        ),
        wind_ned_mps=(m.wind_north_mps, m.wind_east_mps, m.wind_down_mps),
        gust_ned_mps=(m.gust_north_mps, m.gust_east_mps, m.gust_down_mps),
        gust_start_s=m.gust_start_s,
        gust_rise_s=m.gust_rise_s,
        gust_hold_s=m.gust_hold_s,
        gust_fall_s=m.gust_fall_s,
        turbulence_severity=m.turbulence_severity,
        density_gradient_per_km=m.density_gradient_per_km,
        density_wave_amplitude=m.density_wave_amplitude,
        density_wavelength_km=m.density_wavelength_km,
        cg_offset_x_m=m.cg_offset_x_m,
        cg_offset_z_m=m.cg_offset_z_m,
        inertia_scale=m.inertia_scale,
        elevator_effectiveness=m.elevator_effectiveness,
        thrust_misalignment_rad=m.thrust_misalignment_rad,
        isp_scale=m.isp_scale,
    )
