"""Scenario files: strict TOML loading, validation and conversion to SI.

A scenario file is TOML with the tables ``[reference]`` (and ``[reference.generator]``),
``[initial]``, ``[deviations]``, ``[sensors]``, ``[ekf]``, ``[guidance]``, ``[plant]``,
``[bounds]`` and ``[campaign]`` (with ``[campaign.dispersions]``), plus a few top-level keys.
Every key has a default, so an empty file is a valid scenario. Keys carry their file unit as a
suffix (``alpha_max_deg``, ``q_max_kpa``); the loader converts to SI with radians, once, and the
dataclasses below hold SI values whose field names carry the SI unit (``alpha_max_rad``,
``q_max_pa``).

The schema is declarative (the engine is :mod:`harness.config.schema`): each dataclass field is
declared with :func:`~harness.config.schema.key`, which records the file default, the accepted type
and range, and the unit. Adding a key is one line in the dataclass; adding a table is one
dataclass plus one :func:`~harness.config.schema.table` line in :class:`Scenario`. The guidance
settings and the control bounds are the algorithm's own dataclasses
(:class:`~guidance.settings.TmpspSettings`, :class:`~guidance.settings.ControlBounds`):
:class:`GuidanceConfig` and :class:`Bounds` subclass them and give their fields kinds and units
only, so each setting and its default is written once. Checks that involve several keys are
listed in a ``_checks`` class variable of the table that holds them. This module holds the
scenario's tables, its cross-key checks and the loader; the tables that name other scenario keys
(``[campaign]``, ``[campaign.dispersions]``, ``[margin]``) are in
:mod:`harness.config.campaign_tables`
and re-exported here.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from guidance.names import DEFAULT_METHODS
from guidance.names import METHODS as LAW_NAMES
from guidance.names import TREATMENTS as TMPSP_TREATMENTS
from guidance.settings import BETA_LIMIT, ControlBounds, ReferenceSettings, TmpspSettings

# [campaign], [campaign.dispersions] and [margin] (re-exported: import them from here).
from harness.config.campaign_tables import (
    BOX_SCALE,
    CampaignConfig,
    MarginAxes,
    bind_scenario,
    no_margin,
)
from harness.config.requirements_table import (
    RequirementsTable,
    check_requirement_signals,
    no_requirements,
)

# The engine under the private names this module has always used, so that tables written
# against them (here and in parallel branches) read unchanged.
from harness.config.schema import DEG as _DEG
from harness.config.schema import DPS as _DPS
from harness.config.schema import KPA as _KPA
from harness.config.schema import Bool as _Bool
from harness.config.schema import Choice as _Choice
from harness.config.schema import ChoiceList as _ChoiceList
from harness.config.schema import Context as _Context
from harness.config.schema import FilePath as _FilePath
from harness.config.schema import Integer as _Integer
from harness.config.schema import Invalid as _Invalid
from harness.config.schema import Key as _Key
from harness.config.schema import Number as _Number
from harness.config.schema import NumberList as _NumberList
from harness.config.schema import String as _String
from harness.config.schema import fmt_num as num
from harness.config.schema import inherited_keys
from harness.config.schema import key as _key
from harness.config.schema import parse_table as _parse_table
from harness.config.schema import schema_of as _schema
from harness.config.schema import schema_table as _schema_table
from harness.config.schema import show as _show
from harness.config.schema import table as _table
from harness.config.schema import to_file as _to_file
from harness.errors import ScenarioError
from harness.results.contract import EXPECTATIONS
from harness.results.verdict import RequirementSpec

_REF = ReferenceSettings()

__all__ = [
    "BOX_SCALE",
    "METHODS",
    "PLANT_TYPES",
    "TREATMENTS",
    "Bounds",
    "CampaignConfig",
    "Deviations",
    "EkfConfig",
    "ExpectConfig",
    "GuidanceConfig",
    "InitialOffsets",
    "MismatchConfig",
    "PlantConfig",
    "ReferenceConfig",
    "ReferenceGeneratorConfig",
    "Scenario",
    "SensorConfig",
    "load_scenario",
    "read_toml",
    "scenario_from_dict",
]

#: Guidance methods a scenario can run, in the default order (the laws' own names).
METHODS: tuple[str, ...] = LAW_NAMES
#: Constraint treatments of the improved T-MPSP that ``proposed`` can use ("none" is the
#: classic law's, not a choice for ``proposed``).
TREATMENTS: tuple[str, ...] = tuple(t for t in TMPSP_TREATMENTS if t != "none")
#: Truth-plant types.
PLANT_TYPES: tuple[str, ...] = ("point_mass", "jsbsim")
#: Aerodynamic decks of the JSBSim plant and its Earth models.
AERO_DECKS: tuple[str, ...] = ("ghame6", "ghame3")
EARTH_MODELS: tuple[str, ...] = ("wgs84_rotating", "spherical_fixed")


# --------------------------------------------------------------------------------------------
# Cross-key checks (each gets the table's validated values in file units)
# --------------------------------------------------------------------------------------------


def _check_min_below_max(low: str, high: str) -> Callable[[Mapping[str, Any]], None]:
    def check(values: Mapping[str, Any]) -> None:
        if not values[low] < values[high]:
            raise _Invalid(
                f"must be < {high} = {num(values[high])}, got {num(values[low])}", key=low
            )

    return check


def _check_rk4_divides_period(values: Mapping[str, Any]) -> None:
    step = values["plant"]["rk4_step_s"]
    period = values["guidance"]["period_s"]
    ratio = period / step
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise _Invalid(
            f"must divide [guidance] period_s = {num(period)} into an integer number of "
            f"steps, got {num(step)} ({ratio:.6g} steps)",
            key="plant.rk4_step_s",
        )


def _check_jsbsim_step_divides_period(values: Mapping[str, Any]) -> None:
    if values["plant"]["type"] != "jsbsim":
        return
    step, period = values["plant"]["dt_s"], values["guidance"]["period_s"]
    ratio = period / step
    if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        raise _Invalid(
            f"must divide [guidance] period_s = {num(period)} into an integer number of "
            f"steps, got {num(step)} ({ratio:.6g} steps)",
            key="plant.dt_s",
        )


#: Keys of ``[mismatch]`` that the sensor models fly on either plant.
SENSOR_MISMATCH_PREFIX = "sensor_"


def _check_mismatch_needs_jsbsim(values: Mapping[str, Any]) -> None:
    if values["plant"]["type"] == "jsbsim":
        return
    for key, (_, spec) in _schema(MismatchConfig).items():
        if key.startswith(SENSOR_MISMATCH_PREFIX):
            continue  # the sensor models (harness/sim/sensors.py) fly on every plant
        if values["mismatch"][key] != spec.default:
            raise _Invalid(
                f"is only flown by the JSBSim plant; [plant] type is "
                f"{_show(values['plant']['type'])}",
                key=f"mismatch.{key}",
            )


#: The [mismatch] keys of the gust's peak velocity; all 0 = no gust.
GUST_VELOCITY_KEYS = ("gust_north_mps", "gust_east_mps", "gust_down_mps")


def _check_gust_within_flight(values: Mapping[str, Any]) -> None:
    mis = values["mismatch"]
    if not any(mis[k] for k in GUST_VELOCITY_KEYS):
        return
    start, duration = mis["gust_start_s"], values["reference"]["generator"]["duration_s"]
    if start >= duration:
        raise _Invalid(
            f"the gust must start inside the flight ([reference.generator] duration_s = "
            f"{num(duration)}), got {num(start)}",
            key="mismatch.gust_start_s",
        )


def _default_aircraft(ctx: _Context) -> str:
    """The shipped GHAME aircraft (``aircraft/ghame/ghame.xml``, package data), absolute."""
    return str(resources.files("aircraft").joinpath("ghame", "ghame.xml"))


# --------------------------------------------------------------------------------------------
# The scenario dataclasses (SI, radians)
# --------------------------------------------------------------------------------------------


@_schema_table
@dataclass(frozen=True, kw_only=True)
class ReferenceGeneratorConfig:
    """Settings of the reference-trajectory generator (file table ``[reference.generator]``)."""

    # Defaults come from the generator itself, so there is one place that sets them.
    h0_m: float = _key(_REF.h0_m, _Number(ge=0.0, le=80000.0), doc="Initial altitude.")
    mach0: float = _key(_REF.mach0, _Number(ge=0.5, le=20.0), doc="Initial Mach number.")
    gamma0_rad: float = _key(
        math.degrees(_REF.gamma0_rad),
        _Number(ge=-10.0, le=10.0),
        _DEG,
        doc="Initial flight-path angle.",
    )
    m0_kg: float = _key(_REF.m0_kg, _Number(gt=0.0), doc="Initial mass.")
    duration_s: float = _key(
        _REF.duration_s, _Number(ge=10.0, le=2000.0), doc="Duration of the ascent."
    )
    dt_s: float = _key(_REF.dt_s, _Number(gt=0.0), doc="Output step of the reference.")
    n_knots: int = _key(_REF.n_knots, _Integer(ge=3), doc="Number of control knots.")
    target_dh_m: float = _key(_REF.target_dh_m, _Number(), doc="Altitude gain to reach.")
    target_dmach: float = _key(_REF.target_dmach, _Number(), doc="Mach gain to reach.")
    target_gamma_f_rad: float = _key(
        math.degrees(_REF.target_gamma_f_rad), _Number(), _DEG, doc="Final flight-path angle."
    )
    q_peak_pa: float = _key(
        _REF.q_peak_pa / 1000.0, _Number(gt=0.0), _KPA, doc="Design (peak) dynamic pressure."
    )
    alpha_rate_limit_radps: float = _key(
        math.degrees(_REF.alpha_rate_limit_radps),
        _Number(gt=0.0),
        _DPS,
        doc="Angle-of-attack rate limit.",
    )
    gamma_max_rad: float = _key(
        math.degrees(_REF.gamma_max_rad), _Number(gt=0.0), _DEG, doc="Flight-path angle limit."
    )
    alpha_init_rad: float = _key(
        math.degrees(_REF.alpha_init_rad), _Number(), _DEG, doc="Initial guess of angle of attack."
    )
    throttle_init: float = _key(_REF.throttle_init, _Number(), doc="Initial guess of throttle.")
    pad_s: float = _key(
        _REF.pad_s, _Number(ge=0.0), doc="Hold-control extension past the final time."
    )
    optimiser_dt_s: float = _key(
        _REF.optimiser_dt_s, _Number(gt=0.0), doc="RK4 step inside the optimiser."
    )
    max_optimiser_iterations: int = _key(
        _REF.max_optimiser_iterations, _Integer(ge=1), doc="SLSQP iteration limit."
    )
    mach_overshoot_max: float = _key(
        _REF.mach_overshoot_max,
        _Number(ge=0.0),
        doc="Mach above the larger of start and target the reference may reach without a warning.",
    )
    monotonic_altitude: bool = _key(
        _REF.monotonic_altitude, _Bool(), doc="Warn when the reference's altitude falls."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class ReferenceConfig:
    """The reference trajectory (file table ``[reference]``)."""

    file: Path = _key(
        "paper_reference.csv",
        _FilePath(reference=True),
        doc="Reference CSV, absolute (relative to the scenario file in the file).",
    )
    generator: ReferenceGeneratorConfig = _table(
        ReferenceGeneratorConfig, doc="Settings of the reference generator."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class InitialOffsets:
    """Offsets of the initial truth state from the reference start (file table ``[initial]``)."""

    # Ranges: offsets a navigation hand-over can give, well inside the 0-86 km atmosphere
    # around the 20 km start and the 136 t vehicle (the scenario is the law's problem, not a
    # different flight).
    dh_m: float = _key(0.0, _Number(ge=-10000.0, le=10000.0), doc="Altitude offset.")
    dv_mps: float = _key(0.0, _Number(ge=-500.0, le=500.0), doc="Speed offset.")
    dgamma_rad: float = _key(0.0, _Number(ge=-10.0, le=10.0), _DEG, doc="Flight-path-angle offset.")
    dm_kg: float = _key(0.0, _Number(ge=-30000.0, le=30000.0), doc="Mass offset.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Deviations:
    """Truth-plant parameter deviations beta of (7), as fractions (file table ``[deviations]``)."""

    drho: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Air-density deviation.")
    dct: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Thrust-coefficient deviation.")
    dcl: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Lift-coefficient deviation.")
    dcd: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Drag-coefficient deviation.")

    def as_array(self) -> np.ndarray:
        """Return beta of (7) as an array.

        Returns
        -------
        numpy.ndarray
            Shape (4,): ``[drho, dct, dcl, dcd]``.
        """
        return np.array([self.drho, self.dct, self.dcl, self.dcd], dtype=float)


@_schema_table
@dataclass(frozen=True, kw_only=True)
class SensorConfig:
    """1-sigma white noise of each measurement (file table ``[sensors]``)."""

    enabled: bool = _key(True, _Bool(), doc="Add measurement noise at all.")
    h_std_m: float = _key(5.0, _Number(ge=0.0), doc="Altitude noise.")
    v_std_mps: float = _key(0.1, _Number(ge=0.0), doc="Speed noise.")
    gamma_std_rad: float = _key(0.01, _Number(ge=0.0), _DEG, doc="Flight-path-angle noise.")
    m_std_kg: float = _key(100.0, _Number(ge=0.0), doc="Mass noise.")
    ax_std_mps2: float = _key(0.01, _Number(ge=0.0), doc="Axial-acceleration noise.")
    az_std_mps2: float = _key(0.01, _Number(ge=0.0), doc="Normal-acceleration noise.")
    q_std_pa: float = _key(0.5, _Number(ge=0.0), _KPA, doc="Dynamic-pressure noise.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class EkfConfig:
    """Adaptive EKF tuning: initial and process-noise 1-sigma (file table ``[ekf]``)."""

    p0_h_m: float = _key(10.0, _Number(gt=0.0), doc="Initial altitude 1-sigma.")
    p0_v_mps: float = _key(1.0, _Number(gt=0.0), doc="Initial speed 1-sigma.")
    p0_gamma_rad: float = _key(0.05, _Number(gt=0.0), _DEG, doc="Initial gamma 1-sigma.")
    p0_m_kg: float = _key(200.0, _Number(gt=0.0), doc="Initial mass 1-sigma.")
    p0_beta: float = _key(0.15, _Number(gt=0.0), doc="Initial 1-sigma of each beta.")
    process_std_h_m: float = _key(0.5, _Number(ge=0.0), doc="Altitude process noise per step.")
    process_std_v_mps: float = _key(0.05, _Number(ge=0.0), doc="Speed process noise per step.")
    process_std_gamma_rad: float = _key(
        0.002, _Number(ge=0.0), _DEG, doc="Gamma process noise per step."
    )
    process_std_m_kg: float = _key(1.0, _Number(ge=0.0), doc="Mass process noise per step.")
    process_std_beta: float = _key(0.002, _Number(ge=0.0), doc="Beta process noise per step.")
    first_update_iterations: int = _key(
        1,
        _Integer(ge=1),
        doc="Iterations of the first measurement update (1: the paper's EKF; more: IEKF).",
    )
    beta_limit: float = _key(
        BETA_LIMIT,
        _Number(gt=0.0, le=0.9),
        doc="Clip of the beta estimate before it enters the guidance model.",
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class GuidanceConfig(TmpspSettings):
    """Guidance settings of the T-MPSP family (file table ``[guidance]``).

    The T-MPSP keys are the fields of :class:`~guidance.settings.TmpspSettings` with its defaults;
    this table adds the guidance period and the MPSP node count.
    """

    # Upper limits: a period or window longer than a minute, or a horizon of hundreds of
    # windows, is not this law on this flight (and a huge horizon only allocates memory).
    period_s: float = _key(
        1.0, _Number(gt=0.0, le=60.0), doc="Guidance update period (shorter than the flight)."
    )

    _inherited_keys: ClassVar[dict[str, _Key]] = inherited_keys(
        TmpspSettings,
        horizon=_Key(_Integer(ge=2, le=100), doc="Prediction horizon N_y of (51)."),
        window_step_s=_Key(
            _Number(gt=0.0, le=60.0), doc="Sampling step h inside the prediction window."
        ),
        q_weights=_Key(
            _NumberList(3, gt=0.0), doc="Q of (51) on h [m], v [m/s], gamma [rad] (no conversion)."
        ),
        r_weights=_Key(_NumberList(2, gt=0.0), doc="R of (51) on alpha [rad], throttle."),
        max_iterations=_Key(_Integer(ge=1, le=100), doc="Iterations per guidance update."),
        tolerance=_Key(_Number(gt=0.0), doc="Convergence tolerance."),
        treatment=_Key(_Choice(TREATMENTS), doc="Constraint treatment used by ``proposed``."),
        sigma=_Key(_NumberList(4, ge=0.0), doc="Penalty factors sigma1..sigma4 of (44)."),
        active_set_sigma=_Key(_Number(gt=0.0), doc="Active-set penalty factor."),
        active_set_max_passes=_Key(_Integer(ge=1), doc="Active-set passes at most."),
    )
    mpsp_nodes: int = _key(
        25, _Integer(ge=2, le=1000), doc="Nodes of Padhi's terminal MPSP over the remaining time."
    )
    q_margin_pa: float = _key(
        2.0,
        _Number(ge=0.0),
        _KPA,
        doc="proposed_q: window nodes are held to q <= q_max - margin.",
    )
    mpsp_trust_fraction: float = _key(
        0.1,
        _Number(ge=0.0, le=1.0),
        doc="MPSP trust region: largest control change per iteration, fraction of its range "
        "(0: Padhi's full step).",
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class PlantConfig:
    """Truth plant (file table ``[plant]``)."""

    type: str = _key("point_mass", _Choice(PLANT_TYPES), doc="Plant model.")
    # 0.1 s: RK4 at 0.1 s and at 0.05 s agree to 0.1 mm in h after the 250 s ascent.
    rk4_step_s: float = _key(
        0.1, _Number(gt=0.0), doc="RK4 step; divides the guidance period into whole steps."
    )
    # JSBSim plant (type = "jsbsim"); ignored by the point-mass plant.
    aircraft: Path = _key(
        _default_aircraft, _FilePath(), doc="JSBSim aircraft file <dir>/<name>/<name>.xml."
    )
    dt_s: float = _key(
        0.01,
        _Number(ge=0.005, le=0.01),
        doc="JSBSim integration step (1/200 to 1/100 s); divides the guidance period.",
    )
    aero_deck: str = _key(
        "ghame6", _Choice(AERO_DECKS), doc="Lift/drag: GHAME6 6-DoF tables or GHAME3 polar."
    )
    earth: str = _key(
        "wgs84_rotating", _Choice(EARTH_MODELS), doc="JSBSim Earth: WGS84 rotating or sphere."
    )
    engine_tau_s: float = _key(0.1, _Number(ge=0.0), doc="Engine lag time constant (0: none).")
    autopilot_bandwidth_radps: float = _key(
        4.0, _Number(gt=0.0, le=20.0), doc="Alpha autopilot closed-loop natural frequency."
    )
    autopilot_damping: float = _key(
        0.8, _Number(gt=0.0, le=2.0), doc="Alpha autopilot closed-loop damping ratio."
    )
    alpha_command_rate_radps: float = _key(
        5.0,
        _Number(ge=0.0, le=100.0),
        _DPS,
        doc="Slew rate of the autopilot's alpha command towards each new guidance command "
        "(0: a step). The default is Table 1's alpha-rate bound.",
    )
    latitude_rad: float = _key(0.0, _Number(ge=-89.0, le=89.0), _DEG, doc="Start latitude.")
    longitude_rad: float = _key(0.0, _Number(ge=-180.0, le=180.0), _DEG, doc="Start longitude.")
    heading_rad: float = _key(90.0, _Number(ge=0.0, le=360.0), _DEG, doc="True heading.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class MismatchConfig:
    """Extra truth-plant mismatch (file table ``[mismatch]``).

    Every item is off at its default (0, or 1 for a scale) and is a number, so campaigns can
    disperse it. The sensor items (``sensor_*``, :mod:`harness.sim.sensors`) fly on both plants;
    the others only on the JSBSim plant, and ``harness/sim/plants/jsbsim_plant.py`` says how.
    """

    # +-300 m/s: above the strongest stratospheric jets (~100-150 m/s) with margin; a wind of
    # thousands of m/s is a typo, not a mismatch.
    wind_north_mps: float = _key(
        0.0, _Number(ge=-300.0, le=300.0), doc="Constant wind towards north."
    )
    wind_east_mps: float = _key(
        0.0, _Number(ge=-300.0, le=300.0), doc="Constant wind towards east."
    )
    wind_down_mps: float = _key(0.0, _Number(ge=-100.0, le=100.0), doc="Constant wind downwards.")
    # The discrete gust: JSBSim's 1 - cos gust (FGWinds, atmosphere/cosine-gust/*), fixed in
    # NED. Its peak is the vector (gust_north_mps, gust_east_mps, gust_down_mps), reached after
    # gust_rise_s, held gust_hold_s, gone after gust_fall_s more; all three 0 = no gust. +-100
    # m/s per axis: a design gust at 20-30 km is ~30-70 m/s true airspeed (FAR 25.341's 26 ft/s
    # EAS at 60 000 ft over the density ratio's root), so 100 m/s leaves room for margin studies.
    gust_north_mps: float = _key(
        0.0, _Number(ge=-100.0, le=100.0), doc="Peak 1-cos gust velocity towards north."
    )
    gust_east_mps: float = _key(
        0.0, _Number(ge=-100.0, le=100.0), doc="Peak 1-cos gust velocity towards east."
    )
    gust_down_mps: float = _key(
        0.0, _Number(ge=-100.0, le=100.0), doc="Peak 1-cos gust velocity downwards."
    )
    gust_start_s: float = _key(
        0.0, _Number(ge=0.0, le=2000.0), doc="Time the gust begins to rise (inside the flight)."
    )
    gust_rise_s: float = _key(
        1.0, _Number(gt=0.0, le=2000.0), doc="Gust rise time, 0 to peak as (1 - cos)/2."
    )
    gust_hold_s: float = _key(0.0, _Number(ge=0.0, le=2000.0), doc="Time the gust holds its peak.")
    gust_fall_s: float = _key(
        1.0, _Number(gt=0.0, le=2000.0), doc="Gust fall time, peak to 0 as (1 + cos)/2."
    )
    turbulence_severity: float = _key(
        0.0,
        _Number(ge=0.0, le=7.0),
        doc="JSBSim MIL-F-8785C turbulence exceedance index (rounded; 0 off, 3 moderate).",
    )
    density_gradient_per_km: float = _key(
        0.0, _Number(ge=-0.2, le=0.2), doc="Density deviation added per km above the start."
    )
    density_wave_amplitude: float = _key(
        0.0, _Number(ge=0.0, le=0.3), doc="Amplitude of a density deviation sine in altitude."
    )
    density_wavelength_km: float = _key(
        5.0, _Number(gt=0.0), doc="Altitude wavelength of the density sine."
    )
    drho_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of drho per 100 s.")
    dct_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dct per 100 s.")
    dcl_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dcl per 100 s.")
    dcd_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dcd per 100 s.")
    sensor_bias_h_m: float = _key(0.0, _Number(), doc="Altitude sensor bias.")
    sensor_bias_v_mps: float = _key(0.0, _Number(), doc="Speed sensor bias.")
    sensor_bias_gamma_rad: float = _key(0.0, _Number(), _DEG, doc="Flight-path sensor bias.")
    sensor_bias_m_kg: float = _key(0.0, _Number(), doc="Mass estimate bias.")
    sensor_bias_ax_mps2: float = _key(0.0, _Number(), doc="Axial accelerometer bias.")
    sensor_bias_az_mps2: float = _key(0.0, _Number(), doc="Normal accelerometer bias.")
    sensor_bias_q_pa: float = _key(0.0, _Number(), _KPA, doc="Dynamic-pressure sensor bias.")
    sensor_noise_scale: float = _key(
        1.0, _Number(ge=1.0, le=10.0), doc="True noise / the [sensors] noise the EKF assumes."
    )
    sensor_lag_s: float = _key(0.0, _Number(ge=0.0, le=2.0), doc="First-order sensor lag.")
    cg_offset_x_m: float = _key(
        0.0, _Number(ge=-2.0, le=2.0), doc="CG ahead of the aero/thrust reference point."
    )
    cg_offset_z_m: float = _key(
        0.0, _Number(ge=-2.0, le=2.0), doc="CG below the aero/thrust reference point."
    )
    inertia_scale: float = _key(
        1.0, _Number(ge=0.5, le=2.0), doc="Factor on Ixx, Iyy, Izz (Ixz unchanged)."
    )
    elevator_effectiveness: float = _key(
        1.0, _Number(ge=0.2, le=2.0), doc="Factor on the elevator's moment and lift."
    )
    thrust_misalignment_rad: float = _key(
        0.0, _Number(ge=-5.0, le=5.0), _DEG, doc="Thrust line pitched nose-up from body x."
    )
    isp_scale: float = _key(
        1.0, _Number(ge=0.5, le=1.5), doc="Factor on Isp (thrust; not the fuel flow)."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Bounds(ControlBounds):
    """Terminal tolerances, path and control constraints of Table 1 (file table ``[bounds]``).

    The control bounds (5)-(6) are the fields of :class:`~guidance.settings.ControlBounds` with
    its defaults, so a scenario's bounds are the guidance's and the plants' control bounds.
    """

    dh_m: float = _key(500.0, _Number(gt=0.0), doc="Terminal altitude tolerance.")
    dv_mps: float = _key(50.0, _Number(gt=0.0), doc="Terminal speed tolerance.")
    dgamma_rad: float = _key(0.5, _Number(gt=0.0), _DEG, doc="Terminal gamma tolerance.")
    q_max_pa: float = _key(150.0, _Number(gt=0.0), _KPA, doc="Dynamic-pressure limit.")

    _inherited_keys: ClassVar[dict[str, _Key]] = inherited_keys(
        ControlBounds,
        alpha_min_rad=_Key(_Number(), unit=_DEG, doc="Lower angle-of-attack limit."),
        alpha_max_rad=_Key(_Number(gt=0.0), unit=_DEG, doc="Upper angle-of-attack limit."),
        throttle_min=_Key(_Number(), doc="Lower throttle limit."),
        throttle_max=_Key(_Number(gt=0.0), doc="Upper throttle limit."),
        alpha_rate_max_radps=_Key(_Number(gt=0.0), unit=_DPS, doc="Angle-of-attack rate limit."),
    )
    _checks: ClassVar[tuple[Callable[[Mapping[str, Any]], None], ...]] = (
        _check_min_below_max("alpha_min_deg", "alpha_max_deg"),
        _check_min_below_max("throttle_min", "throttle_max"),
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class ExpectConfig:
    """What the gate expects of each method (file table ``[expect]``).

    ``within`` (default): inside the bounds; ``outside``: misses them (a law flown to show
    what happens without adaptation); ``any``: flown for comparison, never fails the gate.
    ``harness run`` and ``harness check`` exit 0 when every method meets its expectation.
    """

    open_loop: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of open_loop.")
    tmpsp_classic: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of tmpsp_classic.")
    mpsp: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of mpsp.")
    proposed: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of proposed.")
    proposed_paper_penalty: str = _key(
        "within", _Choice(EXPECTATIONS), doc="Expectation of proposed_paper_penalty."
    )
    proposed_q: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of proposed_q.")
    nmpc: str = _key("within", _Choice(EXPECTATIONS), doc="Expectation of nmpc.")

    def of(self, method: str) -> str:
        """The expectation of `method` (``within`` for a name this table does not know)."""
        return getattr(self, method, "within")


def _check_period_within_flight(values: Mapping[str, Any]) -> None:
    period = values["guidance"]["period_s"]
    duration = values["reference"]["generator"]["duration_s"]
    if period >= duration:
        raise _Invalid(
            f"must be shorter than the flight ([reference.generator] duration_s = "
            f"{num(duration)}), got {num(period)}",
            key="guidance.period_s",
        )


def _stem(ctx: _Context) -> str:
    """The file's name without its suffix (``x.toml``: ``x``)."""
    return Path(ctx.path).stem


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A validated scenario, in SI with radians.

    Build one with :func:`load_scenario`. ``path`` is the file as the user gave it (for
    messages and reports); ``directory`` is its absolute directory, against which the file's
    relative paths were resolved.
    """

    name: str = _key(_stem, _String(nonempty=True), doc="Scenario name.")
    description: str = _key("", _String(), doc="Free text.")
    seed: int = _key(0, _Integer(ge=0), doc="Seed of the run's random generator.")
    methods: tuple[str, ...] = _key(
        DEFAULT_METHODS,
        _ChoiceList(METHODS, what="method"),
        doc="Guidance methods to run, in order (default: all but nmpc).",
    )
    reference: ReferenceConfig = _table(ReferenceConfig, doc="Reference trajectory.")
    initial: InitialOffsets = _table(InitialOffsets, doc="Initial-state offsets.")
    deviations: Deviations = _table(Deviations, doc="Truth-plant deviations beta.")
    sensors: SensorConfig = _table(SensorConfig, doc="Measurement noise.")
    ekf: EkfConfig = _table(EkfConfig, doc="EKF tuning.")
    guidance: GuidanceConfig = _table(GuidanceConfig, doc="Guidance settings.")
    plant: PlantConfig = _table(PlantConfig, doc="Truth plant.")
    mismatch: MismatchConfig = _table(MismatchConfig, doc="Truth-plant mismatch catalogue.")
    bounds: Bounds = _table(Bounds, doc="Table 1 bounds.")
    campaign: CampaignConfig = _table(CampaignConfig, doc="Monte Carlo campaign.")
    expect: ExpectConfig = _table(ExpectConfig, doc="Per-method expectations of the gate.")
    margin: tuple = _key(
        no_margin,
        MarginAxes(),
        doc="Axes of ``harness margin``: ``deviations.drho = { toward = 0.4, tolerance = "
        "0.005 }``, or ``box_scale = { toward = 3 }`` for the dispersion box.",
    )
    requirements: RequirementSpec = _key(
        no_requirements,
        RequirementsTable(),
        doc='STL requirements: ``[requirements.<id>] formula = "always[30:250] (alpha_deg <= '
        '12)"``, ``scale``, ``severity``, ``final``, ``doc``; ``disable = [ids]`` switches '
        "defaults off (docs/guide/requirements.md).",
    )
    path: Path
    directory: Path

    _checks: ClassVar[tuple[Callable[[Mapping[str, Any]], None], ...]] = (
        check_requirement_signals,
        _check_rk4_divides_period,
        _check_jsbsim_step_divides_period,
        _check_mismatch_needs_jsbsim,
        _check_period_within_flight,
        _check_gust_within_flight,
    )

    def to_dict(self) -> dict[str, Any]:
        """Return the scenario in file units, as a user would write it.

        Every key is present (defaults included), angles in degrees, pressures in kPa, the
        reference file relative to the scenario's directory when it lies inside it. Feeding
        the result back to :func:`scenario_from_dict` with the same path gives an equal
        scenario.

        Returns
        -------
        dict
            Nested plain dict of str, int, float, bool and lists (TOML- and JSON-ready).
        """
        ctx = _Context(path=str(self.path), directory=self.directory, require_reference=False)
        return _to_file(self, ctx)


bind_scenario(Scenario)


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------


def scenario_from_dict(
    data: Mapping[str, Any], path: str | Path, *, require_reference: bool = True
) -> Scenario:
    """Validate a parsed scenario (file units) and convert it to SI.

    Parameters
    ----------
    data : Mapping
        The TOML document as a nested dict, in file units (as from ``tomllib`` or
        :meth:`Scenario.to_dict`).
    path : str or pathlib.Path
        The scenario file it came from (need not exist): names the scenario by default, anchors
        relative paths, and starts every error message.
    require_reference : bool, optional
        Require ``[reference] file`` to exist (default True). Pass False to validate a
        scenario whose reference has not been generated yet.

    Returns
    -------
    Scenario
        The validated scenario, SI with radians.

    Raises
    ------
    ScenarioError
        On an unknown table or key, a value of the wrong type or out of range, a failed
        cross-key check, or a missing referenced file.
    """
    given = Path(path)
    ctx = _Context(
        path=str(path),
        directory=given.expanduser().resolve().parent,
        require_reference=require_reference,
    )
    scenario, _ = _parse_table(Scenario, data, "", ctx, path=given, directory=ctx.directory)
    return scenario


def read_toml(path: str | Path, what: str = "scenario file") -> dict[str, Any]:
    """Read a TOML file (a UTF-8 byte-order mark is skipped); every failure is one line.

    Parameters
    ----------
    path : str or pathlib.Path
        The file; messages start with it as given.
    what : str
        What the file is, for messages (``"scenario file"``, ``"bounds file (--bounds)"``).

    Raises
    ------
    ScenarioError
        If the file is missing, a directory, unreadable, not UTF-8 or not valid TOML.
    """
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
        # A UTF-8 byte-order mark (Windows editors) is not TOML; read the text after it.
        return tomllib.loads(raw.removeprefix(b"\xef\xbb\xbf").decode("utf-8"))
    except FileNotFoundError:
        raise ScenarioError(path, None, f"{what} not found") from None
    except IsADirectoryError:
        raise ScenarioError(path, None, f"is a directory, not a {what}") from None
    except tomllib.TOMLDecodeError as exc:
        text = " ".join(str(exc).split())  # one line, whatever the parser put in its message
        raise ScenarioError(path, None, f"invalid TOML: {text}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, None, f"not valid UTF-8 text: {exc.reason}") from None
    except OSError as exc:
        raise ScenarioError(path, None, f"cannot read: {exc.strerror or exc}") from None


def load_scenario(path: str | Path, *, require_reference: bool = True) -> Scenario:
    """Load, validate and convert a scenario TOML file to SI.

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file. Error messages start with it as given.
    require_reference : bool, optional
        Require the ``[reference] file`` CSV to exist (default True).

    Returns
    -------
    Scenario
        The validated scenario, SI with radians.

    Raises
    ------
    ScenarioError
        If the file is missing or unreadable, is not valid TOML, or fails validation (see
        :func:`scenario_from_dict`).
    """
    data = read_toml(path)
    return scenario_from_dict(data, path, require_reference=require_reference)


def bounds_dict(b: Bounds) -> dict:
    """Table 1 bounds in file units."""
    return {
        "dh_m": b.dh_m,
        "dv_mps": b.dv_mps,
        "dgamma_deg": math.degrees(b.dgamma_rad),
        "q_max_kpa": b.q_max_pa / 1000.0,
        "alpha_min_deg": math.degrees(b.alpha_min_rad),
        "alpha_max_deg": math.degrees(b.alpha_max_rad),
        "throttle_min": b.throttle_min,
        "throttle_max": b.throttle_max,
        "alpha_rate_max_dps": math.degrees(b.alpha_rate_max_radps),
    }


def load_bounds(path: str | Path) -> dict[str, float]:
    """The ``[bounds]`` of a TOML file (a scenario or a bounds-only file), in file units.

    Raises
    ------
    ScenarioError
        A missing or unreadable file, invalid TOML, a file without a ``[bounds]`` table, or an
        invalid bound.
    """
    data = read_toml(path, "bounds file (--bounds)")
    if not isinstance(data.get("bounds"), dict):
        raise ScenarioError(
            path, None, "no [bounds] table (--bounds takes a file with a [bounds] table)"
        )
    return bounds_dict(scenario_from_dict(data, path, require_reference=False).bounds)
