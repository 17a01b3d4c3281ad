"""JSBSim truth plant: the GHAME 6-DoF aircraft behind the point-mass plant's interface.

The aircraft (``aircraft/ghame``) is flown through its attitude autopilot
(``aircraft/ghame/systems/autopilot.xml``, gains scheduled by ``aircraft/autopilot_design.py``
once per guidance step).

Per JSBSim step there is no Python work beyond ``run()`` (issue 10, item 4): the autopilot, the
density deviation, the drifting deviations, the measurement lag, the running statistics and the
ground-contact and departure latches are functions and components of the aircraft, set as
properties before the flight or once per guidance step, and read once per guidance step.

Boundary. JSBSim is imperial; the harness is SI. Every conversion happens here, with the
factors of :mod:`guidance.units` (each tested in ``tests/unit/test_units.py``).

Set-up (JSBSim pitfalls, issues #92 and #515 and the initial-condition order): the banner is
silenced before the executive exists (``FGJSBBase().debug_lvl = 0``), the integration step is set
before ``load_model``, whose return value is checked, the planet (``earth = "spherical_fixed"``)
is loaded before the model, and the initial condition is written latitude and longitude first,
then altitude, then airspeed and angles. After ``run_ic`` the plant reads back h, V, gamma, alpha
and m and raises :class:`~harness.errors.PlantError` if any differs from what was asked.

Initial condition and trim (every run). The point-mass start ``x0 = [h, v, gamma, m]`` and the
reference control ``u0 = [alpha, throttle]``: airspeed v, flight-path angle gamma, alpha, wings
level, beta = 0, heading and position from ``[plant]``, pitch rate = gamma' of the point-mass
equations (10) at (x0, u0) (so alpha stays put), fuel = m - empty mass, throttle u0[1]. The
elevator is solved so that JSBSim's total pitching moment about the CG is zero at that state
(it is linear in the elevator: two ``run_ic`` evaluations give it exactly, including any CG
offset, thrust misalignment or effectiveness mismatch), and the autopilot's integrator is
initialised to hold it; then the autopilot is engaged (``ghame/ap/engage``).

Sensors (``true_measurement``): h = altitude above sea level (``position/h-sl-meters``; geodetic
on WGS84); V = Earth-relative (inertial-navigation) speed; gamma = Earth-relative flight-path
angle (``flight-path/gamma-rad``); m = JSBSim's mass; a_x, a_z = body-axis specific force from
the last frame's aerodynamic and external (thrust) forces over its mass, not the lagged
accelerometer properties; q = the last frame's dynamic pressure flown (``ghame/aero/qbar-psf``,
density deviation included). Without wind V is the true airspeed. The
aero, force and qbar properties are those of the last frame (JSBSim computes them from the state
at the start of the frame: 1 dt old).

Atmosphere. JSBSim's own USSA1976 gives temperature, Mach and density; the aircraft flies its
density times ``ghame/atmosphere/density-factor`` = ``1 + drho(h, t)``, a propulsion-section
function of the frame's altitude and ``simulation/sim-time-sec`` (``aircraft/build_ghame.py``):
the thrust law multiplies by it and the aerodynamic axes use ``ghame/aero/qbar-psf`` = JSBSim's
qbar times it. The plant sets ``drho``, the drift, the reference altitude (the start's), the
gradient and the wave once, in ``ghame/deviation/*`` and ``ghame/atmosphere/*``.
``atmosphere/override/density`` is not used: JSBSim 1.3 reads it as soon as the property
exists (also during ``run_ic``) and runs its atmosphere before the systems, so an override
computed in the aircraft would be one frame old and 0 at a first ``run_ic``. Before, Python
wrote the harness's USSA1976 (:func:`guidance.atmosphere.us76_density_sound`, the guidance
model's law) times ``1 + drho`` at the previous frame's altitude into the override before every
``run()``. JSBSim's and the harness's USSA1976 differ in density by 3.9e-6 (11-25 km) to
3.5e-5 (86 km), relative (docs/method/jsbsim-plant.md, *Atmosphere*); without the frame lag
the density flown moves by up to ~4e-5 more (a 26 m/s climb: 0.26 m a frame over the 6.5 km
scale height). Terminal numbers before and after: ``docs/method/decisions.md``, D17. Above the
harness's 86 km the run ends with a :class:`~harness.errors.PlantError` (checked once per
guidance step).

Mismatch catalogue (``[mismatch]``, each off at its default):

- aero deck ``[plant] aero_deck``: ``ghame6`` (6-DoF tables, the default truth) or ``ghame3``
  (the guidance model's polar, property ``ghame/aero/ghame3-polar``);
- Earth ``[plant] earth``: ``wgs84_rotating`` (JSBSim default, J2 gravity) or
  ``spherical_fixed`` (``aircraft/planets/spherical_fixed.xml``, GM/r^2 gravity);
- wind: constant NED wind (``atmosphere/wind-*-fps``, set after ``run_ic``, which resets it;
  the initial ground velocity is the air-relative (v, gamma, heading) plus the wind, so the
  start airspeed is v; the trim is computed without the wind) and MIL-F-8785C turbulence
  (``atmosphere/turb-type`` = 3, ``severity``), seeded from the run's generator
  (``simulation/randomseed``). JSBSim's exceedance curves vanish above ~20 km for severities
  1-4 (FGWinds' POE table): at the reference's 20-23 km only 5-7 give gusts (5: 1.5 m/s,
  6: 2.4 m/s, 7: 3.3 m/s 1-sigma at 65 000 ft). The filter states are C++ statics shared by every
  JSBSim instance of a process (they decay within ~1 s);
- discrete gust: JSBSim's one-minus-cosine gust (FGWinds, ``atmosphere/cosine-gust/*``) in its
  local (NED) frame (``frame`` = 3), the direction and magnitude those of the peak vector
  ``gust_ned_mps``. The wind it adds, ``w(t) = f(t - t0) g`` with ``f`` rising as
  ``(1 - cos(pi s / rise)) / 2`` to 1, held ``hold``, falling as ``(1 + cos(pi s' / fall)) / 2``
  to 0, and 0 before and after (FGWinds::CosineGustProfile), shows in
  ``atmosphere/total-wind-*-fps``. JSBSim has no start time: ``atmosphere/cosine-gust/start``
  is set once, before the frame that ends at ``t0``, ``gust_start_s`` rounded to the JSBSim
  step (``dt_s`` at the earliest), so the wind of the state at a JSBSim step t (a frame
  computes its wind after its propagation) is ``f(t - t0)`` (JSBSim sums its elapsed time
  frame by frame, and may end the gust one frame early, at ``f = (1 - cos(pi dt / fall)) / 2``
  of the peak). ``run_ic`` stops a running gust; the plant's last ``run_ic`` comes before the
  gust is set;
- density: ``drho + gradient (h - h0) + amplitude sin(2 pi (h - h0) / wavelength)``;
- deviations drifting in time: ``d(t) = d + drift t / 100 s`` for drho, dct, dcl, dcd, with t
  the frame's ``simulation/sim-time-sec`` (``ghame/deviation/<d>-drift-per-s``);
- sensors: bias and extra noise are the sensor models' (:mod:`harness.sim.sensors`), on either
  plant. The lag runs in the aircraft at the JSBSim rate (``aircraft/ghame/systems/sensors.xml``,
  the same sampled lag as :class:`harness.sim.sensors.SensorLag`): :meth:`JsbsimPlant.sensor_lag`,
  which :meth:`harness.sim.sensors.Sensors.attach` calls, starts it and returns the
  :class:`AircraftSensorLag` the sensors read once per guidance step;
- CG offset: the aerodynamic reference point and the thrust point are moved by minus the offset
  (``metrics/aero-rp-*-in``, ``external_reactions/thrust/location-*-in``);
- inertia scale: seven zero-net-mass point masses (``aircraft/build_ghame.py``) add
  ``(k - 1) I`` to Ixx, Iyy, Izz, re-set each guidance step as the fuel burns;
- elevator effectiveness (``ghame/mismatch/elevator-effectiveness``) on cmde and clde;
- thrust misalignment: the thrust direction ``(cos e, 0, -sin e)`` in body axes;
- Isp scale (``ghame/mismatch/isp-scale``): thrust scales, the fuel flow T / (g0 Isp) does not.

Physical failures end the run (:class:`~harness.errors.PlantFailure`, reason ``plant: ...``):

- ground impact: at the first JSBSim step with a force on the airframe's belly contact points
  (``forces/fbz-gear-lbs``; they sit 3 m below the CG, so a dive touches with the CG a few
  metres up), or with h <= 0 (the time then interpolated linearly over the step); latched
  inside the aircraft (``ghame/ap/ground-contact``, its time and the altitudes then and a frame
  before; the channel runs below 2 km only),
  read once per guidance step. The flight goes on to the end of the guidance step (at most
  1 s underground); the latch is read first, before a failed ``run()`` or a non-finite state;
- departure: |alpha| > ``DEPARTURE_ALPHA_DEG`` (40 deg) or any of |p|, |q|, |r| >
  ``DEPARTURE_RATE_DPS`` (180 deg/s) at any JSBSim step (latched inside the aircraft,
  ``ghame/ap/departure-time-s``, read once per guidance step). 40 deg is about twice the
  GHAME6 decks' last alpha (21 deg, beyond which JSBSim's tables hold their edge values) and
  19 deg above Table 1's alpha bound: no controlled flight of this aircraft gets there, and a
  vehicle past it is tumbling (``jsbsim_mismatch`` with the CG 2 m aft, ``cg_offset_x_m = -2``:
  |alpha| 30 deg at 13 s, 101 deg a second later, then 180 deg). The rate limit is set above the
  roll limit cycle the lateral autopilot flies at high dynamic pressure with alpha held
  (``jsbsim_mismatch``: |p| up to 99 deg/s on the open loop above 300 kPa, 142 deg/s on the
  ``mpsp`` dive to 514 kPa, alpha within 7 deg, and the open loop settles back to 2 deg/s
  when q falls), so it flags a roll or yaw divergence, not that oscillation: 180 deg/s, half
  a turn per second (the tumble passes 280 deg/s). The point-mass plant cannot depart (alpha
  is its input);
- no trim at the start: the elevator for zero pitching moment beyond its stop, the reason
  naming the ``[mismatch]`` keys that move the trim.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path

import jsbsim
import numpy as np

from aircraft.autopilot_design import AttitudeAutopilot, FlightCondition, NominalTables
from aircraft.ghame_sensors import CHANNELS, PREVIOUS_FRAME
from guidance.atmosphere import us76_density_sound
from guidance.dynamics import state_derivative
from guidance.errors import EnvelopeError
from guidance.ghame_constants import (
    EMPTY_MASS_KG,
    GROSS_MASS_KG,
    INERTIA_ARM_M,
    SURFACE_LIMIT_DEG,
)
from guidance.tmpsp import ControlBounds
from guidance.units import (
    FT_TO_M,
    FTPS_TO_MPS,
    IN_TO_M,
    LBF_TO_N,
    LBM_TO_KG,
    PSF_TO_PA,
    SLUG_TO_KG,
    SLUGFT2_TO_KGM2,
    SLUGFT3_TO_KGM3,
)
from guidance.vehicle import GhameModel
from harness.errors import PlantError, PlantFailure
from harness.sim.effective_truth import (
    EFFECTIVE_COLUMNS,
    effective_deviations,
    sample_frames,
    weighted_means,
)
from harness.sim.plants.failures import ground_impact

log = logging.getLogger(__name__)

# ghame/ap/* properties of the aircraft's autopilot (aircraft/build_ghame.py) the plant uses
AP_PROPERTIES = (
    "engage", "alpha-target-rad", "alpha-rate-rps", "alpha-cmd-rad", "de-ff-deg", "k-alpha",
    "k-q", "k-i", "integral-init-rad-s", "integral-rad-s", "k-phi", "k-p", "k-r", "k-beta",
    "qbar-max-psf", "elevator-max-deg", "alpha-error-sq-sum", "elevator-stop-count",
    "alpha-abs-max-rad", "rate-abs-max-rps", "departure-alpha-rad", "departure-rate-rps",
    "departure-time-s", "ground-contact", "ground-time-s", "ground-h-m", "ground-h-before-m",
    "h-last2-m",
)  # fmt: skip

# the aircraft's running statistics restarted at every guidance step
_STATISTICS = ("alpha-error-sq-sum", "elevator-stop-count", "alpha-abs-max-rad", "rate-abs-max-rps")
#: Departure limits (module docstring, "Physical failures").
DEPARTURE_ALPHA_DEG = 40.0
DEPARTURE_RATE_DPS = 180.0
#: Within this of the stop the elevator counts as at its stop (the actuator clips to it).
_STOP_TOL_DEG = 1e-6

PLANET_FILE = Path("planets") / "spherical_fixed.xml"
_ISCALE_POINTS = range(4, 11)  # xp, xm, yp, ym, zp, zm, cg
_TURBULENCE_MILSPEC = 3
_GUST_FRAME_LOCAL = 3  # FGWinds::eGustFrame gfLocal: the gust direction in NED
_NOMINAL_TABLES: NominalTables | None = None


def _nominal_tables() -> NominalTables:
    global _NOMINAL_TABLES
    if _NOMINAL_TABLES is None:
        _NOMINAL_TABLES = NominalTables.load()
    return _NOMINAL_TABLES


@dataclass(frozen=True, kw_only=True)
class JsbsimPlantConfig:
    """What the JSBSim plant flies: SI, angles in radians.

    :func:`harness.sim.plants.make_plant` builds it from a scenario's ``[plant]``, ``[deviations]``
    and the non-sensor items of ``[mismatch]``; each field is the scenario key of that name
    (the module docstring says what each mismatch does).
    """

    aircraft: Path
    dt_s: float
    aero_deck: str
    earth: str
    engine_tau_s: float
    autopilot_bandwidth_radps: float
    autopilot_damping: float
    alpha_command_rate_radps: float
    latitude_rad: float
    longitude_rad: float
    heading_rad: float
    beta: tuple[float, float, float, float]
    """Truth deviations ``(d_rho, d_CT, d_CL, d_CD)`` of (7) at t = 0."""
    drift_per_100s: tuple[float, float, float, float]
    """Time drift of each deviation per 100 s."""
    wind_ned_mps: tuple[float, float, float]
    gust_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Peak velocity of the 1 - cos gust, NED [m/s]; all 0 = no gust."""
    gust_start_s: float = 0.0
    gust_rise_s: float = 1.0
    gust_hold_s: float = 0.0
    gust_fall_s: float = 1.0
    turbulence_severity: float
    density_gradient_per_km: float
    density_wave_amplitude: float
    density_wavelength_km: float
    cg_offset_x_m: float
    cg_offset_z_m: float
    inertia_scale: float
    elevator_effectiveness: float
    thrust_misalignment_rad: float
    isp_scale: float


class JsbsimPlant:
    """The GHAME 6-DoF aircraft in JSBSim, commanded in alpha and throttle.

    Parameters
    ----------
    config : JsbsimPlantConfig
        The aircraft, its integration and autopilot, the truth deviations and the mismatch.
    model : GhameModel
        Nominal point-mass model: for the pitch rate of the initial condition and the
        effective deviations of each step.
    x0 : numpy.ndarray, shape (4,)
        Initial state ``[h_m, v_mps, gamma_rad, m_kg]``.
    u0 : numpy.ndarray, shape (2,)
        Control at the start ``[alpha_rad, throttle]`` (trimmed for).
    limits : ControlBounds
        Physical limits the plant imposes on commands (as the point-mass plant).
    rng : numpy.random.Generator
        The plant's generator, for the turbulence seed.
    """

    name = "jsbsim"

    def __init__(
        self,
        config: JsbsimPlantConfig,
        model: GhameModel,
        x0: np.ndarray,
        u0: np.ndarray,
        limits: ControlBounds,
        rng: np.random.Generator,
    ) -> None:
        cfg = config
        self.cfg = cfg
        self.limits = limits
        self.rng = rng
        self.beta = np.array(cfg.beta, dtype=float)
        self.drift = np.array(cfg.drift_per_100s, dtype=float) / 100.0
        self.dt_s = cfg.dt_s
        self.t_s = 0.0
        self.x0 = np.array(x0, dtype=float)
        self.u = np.clip(np.array(u0, dtype=float), limits.u_min, limits.u_max)
        self._iscale_w = np.zeros(3)  # inertia-scale point-mass weights w_x, w_y, w_z [kg]
        self._wind_ned = np.array(cfg.wind_ned_mps, dtype=float)
        self._gust_frame = -1  # the frame (from t = 0) before which the gust starts; -1: none
        self._model = model
        self._effective = np.full(4, math.nan)  # effective deviations of the last step flown
        self._flown = (math.nan,) * 5  # its q-weighted alpha, Mach, elevator, throttle, spread
        self.fdm = self._load(cfg)
        self._bind()
        self._configure()
        self.autopilot = AttitudeAutopilot(
            _nominal_tables(), cfg.autopilot_bandwidth_radps, cfg.autopilot_damping, self.dt_s
        )
        # alpha command shaping (in the aircraft's autopilot): each guidance command is
        # approached at this rate
        self.alpha_command_rate_radps = cfg.alpha_command_rate_radps
        self._initial_condition(model)
        # statistics for the summary
        self._n_steps = 0
        self._alpha_err_sq = 0.0
        self._de_max_deg = abs(self._de_pos.get_double_value())
        self._de_stop_count = 0

    # ---------------------------------------------------------------------------------------
    # set-up
    # ---------------------------------------------------------------------------------------

    def _load(self, cfg) -> jsbsim.FGFDMExec:
        xml = Path(cfg.aircraft)
        model_name = xml.stem
        if xml.parent.name != model_name:
            raise PlantError(
                f"[plant] aircraft: expected <aircraft dir>/<name>/<name>.xml, got {xml}"
            )
        root = xml.parent.parent
        jsbsim.FGJSBBase().debug_lvl = 0  # before the executive exists: no banner
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        fdm.set_aircraft_path(".")
        fdm.set_dt(self.dt_s)  # before load_model
        if cfg.earth == "spherical_fixed":
            planet = root / PLANET_FILE
            if not planet.is_file():
                raise PlantError(f"[plant] earth: planet file not found: {planet}")
            if not fdm.load_planet(str(planet), False):
                raise PlantError(f"[plant] earth: JSBSim could not load the planet {planet}")
        if not fdm.load_model(model_name):
            raise PlantError(f"[plant] aircraft: JSBSim could not load {xml}")
        if cfg.earth == "spherical_fixed":
            fdm["simulation/gravity-model"] = 0  # GM / r^2
        return fdm

    def _bind(self) -> None:
        pm = self.fdm.get_property_manager()

        def node(name: str, create: bool = False):
            n = pm.get_node(name, create)
            if n is None:
                raise PlantError(f"[plant] aircraft: JSBSim property {name} not found")
            return n

        self._node = node
        self._h = node("position/h-sl-meters")
        self._alpha = node("aero/alpha-rad")
        self._beta = node("aero/beta-rad")
        self._p = node("velocities/p-rad_sec")
        self._q = node("velocities/q-rad_sec")
        self._r = node("velocities/r-rad_sec")
        self._phi = node("attitude/phi-rad")
        self._qbar = node("ghame/aero/qbar-psf")  # the dynamic pressure flown (drho included)
        self._rho_jsbsim = node("atmosphere/rho-slugs_ft3")
        self._factor = node("ghame/atmosphere/density-factor")
        self._mach = node("velocities/mach")
        self._vt = node("velocities/vt-fps")
        self._mass = node("inertia/mass-slugs")
        self._thrust = node("ghame/propulsion/thrust-lbf")
        # the aerodynamic force in wind axes (drag positive aft, lift positive up), for the
        # effective deviations (harness.sim.effective_truth)
        self._drag_w = node("forces/fwx-aero-lbs")
        self._lift_w = node("forces/fwz-aero-lbs")
        self._throttle_pos = node("ghame/throttle-pos")  # the lagged throttle the engine flies
        self._inertia = [node(f"inertia/i{a}{a}-slugs_ft2") for a in "xyz"]
        self._gear = node("forces/fbz-gear-lbs")
        self._de_cmd = node("fcs/elevator-cmd-deg")
        self._da_cmd = node("fcs/aileron-cmd-deg")
        self._dr_cmd = node("fcs/rudder-cmd-deg")
        self._de_pos = node("fcs/elevator-pos-deg")
        self._throttle = node("ghame/throttle-cmd")
        self._ap = {name: node(f"ghame/ap/{name}") for name in AP_PROPERTIES}
        self._reads = [
            node(k)
            for k in (
                "position/h-sl-meters",
                "velocities/ned-velocity-mag-fps",
                "flight-path/gamma-rad",
                "inertia/mass-slugs",
                "forces/fbx-aero-lbs",
                "forces/fbx-external-lbs",
                "forces/fbz-aero-lbs",
                "forces/fbz-external-lbs",
                "ghame/aero/qbar-psf",
            )
        ]

    def _configure(self) -> None:
        fdm, cfg = self.fdm, self.cfg
        mis = cfg
        fdm["ghame/aero/ghame3-polar"] = 1.0 if cfg.aero_deck == "ghame3" else 0.0
        fdm["ghame/engine-tau-s"] = cfg.engine_tau_s
        self._ap["departure-alpha-rad"].set_double_value(math.radians(DEPARTURE_ALPHA_DEG))
        self._ap["departure-rate-rps"].set_double_value(math.radians(DEPARTURE_RATE_DPS))
        fdm["ghame/mismatch/elevator-effectiveness"] = mis.elevator_effectiveness
        fdm["ghame/mismatch/isp-scale"] = mis.isp_scale
        e = mis.thrust_misalignment_rad
        fdm["external_reactions/thrust/x"] = math.cos(e)
        fdm["external_reactions/thrust/y"] = 0.0
        fdm["external_reactions/thrust/z"] = -math.sin(e)
        # CG ahead of / below the reference point = reference point aft of / above the CG
        # (JSBSim structural frame: x aft, z up, inches).
        for axis, offset in (("x", mis.cg_offset_x_m), ("z", mis.cg_offset_z_m)):
            fdm[f"metrics/aero-rp-{axis}-in"] = offset / IN_TO_M
            fdm[f"external_reactions/thrust/location-{axis}-in"] = offset / IN_TO_M
        severity = round(mis.turbulence_severity)
        if severity > 0:
            fdm["simulation/randomseed"] = int(self.rng.integers(1, 2**31 - 1))
            fdm["atmosphere/turb-type"] = _TURBULENCE_MILSPEC
            fdm["atmosphere/turbulence/milspec/severity"] = severity
        # the truth deviations (7), their drift and the density law: functions of the
        # aircraft's altitude and sim-time-sec (module docstring, "Atmosphere")
        for name, d, drift in zip(("drho", "dct", "dcl", "dcd"), self.beta, self.drift,
                                  strict=True):  # fmt: skip
            fdm[f"ghame/deviation/{name}"] = float(d)
            fdm[f"ghame/deviation/{name}-drift-per-s"] = float(drift)
        for name, value in (
            ("reference-altitude-m", float(self.x0[0])),
            ("density-gradient-per-km", mis.density_gradient_per_km),
            ("density-wave-amplitude", mis.density_wave_amplitude),
            ("density-wavelength-km", mis.density_wavelength_km),
        ):
            fdm[f"ghame/atmosphere/{name}"] = value

    def _set_ic(self, alpha: float, q: float, de_deg: float) -> None:
        fdm, cfg = self.fdm, self.cfg
        h, v, gam, m = self.x0
        # Order matters: position first (lat, lon, then altitude), then speed and angles.
        fdm["ic/lat-geod-rad"] = cfg.latitude_rad
        fdm["ic/long-gc-rad"] = cfg.longitude_rad
        fdm["ic/h-sl-ft"] = h / FT_TO_M
        fdm["ic/psi-true-rad"] = cfg.heading_rad
        if self._wind_ned.any():
            # JSBSim's run_ic resets the wind to the IC's (none): fly the air-relative velocity
            # (v, gamma, heading) plus the wind as the ground velocity; the wind itself is set
            # after run_ic (see _initial_condition).
            psi = cfg.heading_rad
            air = v * np.array(
                [math.cos(gam) * math.cos(psi), math.cos(gam) * math.sin(psi), -math.sin(gam)]
            )
            ground = (air + self._wind_ned) / FTPS_TO_MPS
            for axis, value in zip("ned", ground, strict=True):
                fdm[f"ic/v{axis}-fps"] = value
            fdm["ic/alpha-rad"] = alpha
        else:
            fdm["ic/vt-fps"] = v / FTPS_TO_MPS
            fdm["ic/alpha-rad"] = alpha
            fdm["ic/gamma-rad"] = gam
        fdm["ic/beta-rad"] = 0.0
        fdm["ic/phi-rad"] = 0.0
        fdm["ic/p-rad_sec"] = 0.0
        fdm["ic/q-rad_sec"] = q
        fdm["ic/r-rad_sec"] = 0.0
        fdm["propulsion/tank[0]/contents-lbs"] = (m - EMPTY_MASS_KG) / LBM_TO_KG
        fdm["ghame/throttle-cmd"] = float(self.u[1])
        self._de_cmd.set_double_value(de_deg)
        self._da_cmd.set_double_value(0.0)
        self._dr_cmd.set_double_value(0.0)
        self._ap["engage"].set_double_value(0.0)  # the trim sets the elevator itself
        if not fdm.run_ic():
            raise PlantError("JSBSim run_ic failed")

    def _initial_condition(self, model: GhameModel) -> None:
        h, v, gam, m = self.x0
        if not EMPTY_MASS_KG <= m <= GROSS_MASS_KG:
            raise PlantError(
                f"[initial] dm_kg: initial mass {m:.0f} kg outside the aircraft's "
                f"[{EMPTY_MASS_KG:.0f}, {GROSS_MASS_KG:.0f}] kg"
            )
        alpha = float(self.u[0])
        try:
            q0 = float(state_derivative(model, self.x0, self.u, self.beta)[2])
        except EnvelopeError as exc:
            raise PlantError(f"initial condition outside the model envelope: {exc}") from None
        # The total pitching moment about the CG (aero, transferred from the reference point,
        # plus thrust) is linear in the elevator: two evaluations give the trim exactly.
        moment = []
        for de in (0.0, 1.0):
            self._set_ic(alpha, q0, de)
            moment.append(self.fdm["moments/m-total-lbsft"])
        slope = moment[1] - moment[0]
        de_trim = -moment[0] / slope if slope else float("nan")
        if not abs(de_trim) <= SURFACE_LIMIT_DEG:
            raise PlantFailure(
                f"cannot trim: elevator {de_trim:.1f} deg for zero pitching moment at alpha "
                f"{math.degrees(alpha):.2f} deg (limit {SURFACE_LIMIT_DEG:g} deg)"
                + self._trim_keys()
            )
        self._update_inertia_scale()
        self._set_ic(alpha, q0, de_trim)  # run_ic also updates the mass properties
        for axis, value in zip(("north", "east", "down"), self._wind_ned, strict=True):
            self.fdm[f"atmosphere/wind-{axis}-fps"] = value / FTPS_TO_MPS
        self._arm_gust()
        self._schedule()
        self._engage_autopilot(de_trim, q0)
        self.de_trim_deg = de_trim
        got = self.state
        wind = float(np.abs(self._wind_ned).sum())  # with wind, V and gamma are the ground's
        checks = (
            ("h", got[0], h, 0.01, "m"),
            ("V", got[1], v, 0.01 + wind, "m/s"),
            ("gamma", math.degrees(got[2]), math.degrees(gam), 1e-6 + math.degrees(wind / v),
             "deg"),
            ("alpha", math.degrees(self._alpha.get_double_value()), math.degrees(alpha), 1e-6,
             "deg"),
            ("m", got[3], m, 0.5, "kg"),
        )  # fmt: skip
        for name, value, want, tol, unit in checks:
            if not abs(value - want) <= tol:
                raise PlantError(
                    f"JSBSim initial condition: expected {name} = {want:.6g} {unit}, "
                    f"got {value:.6g} {unit}"
                )

    def _arm_gust(self) -> None:
        """Set JSBSim's 1 - cos gust (module docstring) and the frame that starts it."""
        cfg = self.cfg
        gust = np.array(cfg.gust_ned_mps, dtype=float)
        magnitude = float(np.linalg.norm(gust))
        if magnitude == 0.0:
            return
        fdm = self.fdm
        for name, value in (
            ("startup-duration-sec", cfg.gust_rise_s),
            ("steady-duration-sec", cfg.gust_hold_s),
            ("end-duration-sec", cfg.gust_fall_s),
            ("magnitude-ft_sec", magnitude / FTPS_TO_MPS),
            ("frame", _GUST_FRAME_LOCAL),
        ):
            fdm[f"atmosphere/cosine-gust/{name}"] = value
        for axis, value in zip("XYZ", gust / magnitude, strict=True):
            fdm[f"atmosphere/cosine-gust/{axis}-velocity-ft_sec"] = float(value)
        self._gust_start = self._node("atmosphere/cosine-gust/start")
        self._gust_frame = max(round(cfg.gust_start_s / self.dt_s) - 1, 0)

    def _run_frames(self, k: int, j: int, gust: int) -> int:
        """Run the step's JSBSim frames k .. j - 1, starting the gust before frame ``gust``.

        Returns the index of the next frame (less than ``j`` when ``run()`` failed).
        """
        run = self.fdm.run
        if k <= gust < j:
            while k < gust and run():
                k += 1
            if k < gust:
                return k
            self._gust_start.set_double_value(1.0)
        while k < j and run():
            k += 1
        return k

    def _trim_keys(self) -> str:
        """The scenario keys off their neutral value that move the pitch trim, for the reason."""
        c = self.cfg
        moved = [
            f"[mismatch] {key} = {value:g}"
            for key, value, neutral in (
                ("elevator_effectiveness", c.elevator_effectiveness, 1.0),
                ("cg_offset_x_m", c.cg_offset_x_m, 0.0),
                ("cg_offset_z_m", c.cg_offset_z_m, 0.0),
                ("thrust_misalignment_deg", math.degrees(c.thrust_misalignment_rad), 0.0),
            )
            if value != neutral
        ]
        if not moved:
            return f"; no trim-moving key is set ([plant] aero_deck = {c.aero_deck})"
        return "; set by " + ", ".join(moved)

    def _nominal_inertia(self) -> np.ndarray:
        """Ixx, Iyy, Izz [kg m^2] without the inertia-scale point masses now in effect."""
        w = self._iscale_w
        added = 2.0 * INERTIA_ARM_M**2 * np.array([w[1] + w[2], w[0] + w[2], w[0] + w[1]])
        inertia = np.array([n.get_double_value() for n in self._inertia]) * SLUGFT2_TO_KGM2
        return inertia - added

    def _update_inertia_scale(self) -> None:
        """Point-mass weights adding (k - 1) I to Ixx, Iyy, Izz (I without the weights).

        JSBSim applies new weights at its next frame (or ``run_ic``); the weights in effect are
        those of the previous call, which :meth:`_nominal_inertia` removes.
        """
        k = self.cfg.inertia_scale
        if k == 1.0:
            return
        fdm = self.fdm
        a2 = INERTIA_ARM_M**2
        delta = (k - 1.0) * self._nominal_inertia()
        total = delta.sum() / (4.0 * a2)
        w = total - delta / (2.0 * a2)
        self._iscale_w = w
        weights_kg = [w[0], w[0], w[1], w[1], w[2], w[2], -2.0 * total]
        for i, wk in zip(_ISCALE_POINTS, weights_kg, strict=True):
            fdm[f"inertia/pointmass-weight-lbs[{i}]"] = wk / LBM_TO_KG

    def _schedule(self) -> None:
        """Re-compute the autopilot gains at the current flight condition and command."""
        ixx, iyy, izz = self._nominal_inertia()  # the autopilot designs on the nominal vehicle
        fc = FlightCondition(
            alpha_rad=float(self.u[0]),
            mach=self._mach.get_double_value(),
            qbar_pa=self._qbar.get_double_value() * PSF_TO_PA,
            v_mps=self._vt.get_double_value() * FTPS_TO_MPS,
            mass_kg=self._mass.get_double_value() * SLUG_TO_KG,
            ixx_kgm2=ixx,
            iyy_kgm2=iyy,
            izz_kgm2=izz,
            thrust_n=self._thrust.get_double_value() * LBF_TO_N,
        )
        g = self.autopilot.schedule(float(self.u[0]), fc)
        ap = self._ap
        ap["alpha-target-rad"].set_double_value(float(self.u[0]))
        for name, value in (
            ("de-ff-deg", g.de_ff_deg),
            ("k-alpha", g.k_alpha),
            ("k-q", g.k_q),
            ("k-i", g.k_i),
            ("k-phi", g.k_phi),
            ("k-p", g.k_p),
            ("k-r", g.k_r),
            ("k-beta", g.k_beta),
        ):
            ap[name].set_double_value(value)

    def _engage_autopilot(self, de_trim_deg: float, q0_radps: float) -> None:
        """Hand the surfaces to the aircraft's autopilot, in equilibrium.

        The alpha command is the trimmed alpha, the integrator holds ``de_trim`` (pitch-rate
        term included).
        """
        ap, g = self._ap, self.autopilot.gains
        i0 = (de_trim_deg - g.de_ff_deg + g.k_q * q0_radps) / g.k_i if g.k_i else 0.0
        ap["integral-init-rad-s"].set_double_value(i0)
        ap["integral-rad-s"].set_double_value(i0)
        ap["alpha-cmd-rad"].set_double_value(float(self.u[0]))
        ap["alpha-rate-rps"].set_double_value(self.alpha_command_rate_radps)
        ap["engage"].set_double_value(1.0)

    # ---------------------------------------------------------------------------------------
    # the plant interface
    # ---------------------------------------------------------------------------------------

    def _raw_measurement(self) -> np.ndarray:
        h, v, gam, m_slug, fxa, fxe, fza, fze, qbar = (n.get_double_value() for n in self._reads)
        m = m_slug * SLUG_TO_KG
        return np.array(
            [
                h,
                v * FTPS_TO_MPS,
                gam,
                m,
                (fxa + fxe) * LBF_TO_N / m,
                (fza + fze) * LBF_TO_N / m,
                qbar * PSF_TO_PA,
            ]
        )

    @property
    def state(self) -> np.ndarray:
        """Truth state ``[h_m, v_mps, gamma_rad, m_kg]`` (module docstring), shape (4,)."""
        return self._raw_measurement()[:4]

    def dynamic_pressure_pa(self) -> float:
        """Truth dynamic pressure of the last frame [Pa]."""
        return self._qbar.get_double_value() * PSF_TO_PA

    def true_measurement(self) -> np.ndarray:
        """Noise-free measurement (13) of the aircraft now (module docstring), shape (7,)."""
        return self._raw_measurement()

    def command(self, u_cmd: np.ndarray, hold_s: float) -> np.ndarray:
        """Apply a command for the next ``hold_s``: clip to the box and the alpha rate."""
        u = self.limits.limit(u_cmd, self.u, hold_s)
        self.u = u
        self._throttle.set_double_value(float(u[1]))
        self._update_inertia_scale()
        self._schedule()
        return u.copy()

    def advance(self, duration_s: float) -> float:
        """Fly ``duration_s`` at the JSBSim rate; return the largest q [Pa].

        Per JSBSim step Python only calls ``run()``: the autopilot, the density law, the
        drifting deviations, the sensor lag, the statistics and the ground and departure
        latches run inside the aircraft, read here once per call.

        Raises
        ------
        PlantFailure
            Ground impact or departure (module docstring, "Physical failures").
        PlantError
            ``run()`` failed, or the aircraft left the atmosphere's 86 km.
        """
        n = max(1, round(duration_s / self.dt_s))
        ap, a_node, qbar = self._ap, self._alpha, self._qbar
        alpha_target = float(self.u[0])
        q0 = qbar.get_double_value()
        e0 = alpha_target - a_node.get_double_value()
        stop0 = abs(self._de_pos.get_double_value()) >= SURFACE_LIMIT_DEG - _STOP_TOL_DEG
        for name in _STATISTICS:
            ap[name].set_double_value(0.0)
        ap["qbar-max-psf"].set_double_value(q0)
        ap["elevator-max-deg"].set_double_value(self._de_max_deg)
        dt, t0 = self.dt_s, self.t_s
        gust = self._gust_frame - self._n_steps  # this step's frame that starts the gust
        k = 0
        samples = []  # the forces flown at a few frames, for the effective deviations
        for j in sample_frames(n):
            k = self._run_frames(k, j, gust)
            if k < j:
                break
            samples.append(self._force_sample())
        k = self._run_frames(k, n, gust)
        self._step_effective(samples)
        self._ground_check(t0 + k * dt, k)  # before anything an impact may have caused
        if k < n:
            raise PlantError(f"JSBSim run() failed at t = {t0 + k * dt:.2f} s")
        x = self.state
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"JSBSim state is not valid at t = {t0 + duration_s:.1f} s")
        self.t_s = t0 + n * dt
        try:
            us76_density_sound(x[0])  # the atmosphere the harness knows (0 .. 86 km)
        except EnvelopeError as exc:
            raise PlantError(f"t = {self.t_s:.2f} s: {exc}") from None
        self._n_steps += n
        # The aircraft's statistics see the previous frame's values (frames 0 .. n-1): add
        # frame n, and drop frame 0 (counted by the previous advance).
        e_n = alpha_target - a_node.get_double_value()
        self._alpha_err_sq += ap["alpha-error-sq-sum"].get_double_value() - e0 * e0 + e_n * e_n
        de_n = abs(self._de_pos.get_double_value())
        self._de_max_deg = max(ap["elevator-max-deg"].get_double_value(), de_n)
        self._de_stop_count += (
            round(ap["elevator-stop-count"].get_double_value())
            - stop0
            + (de_n >= SURFACE_LIMIT_DEG - _STOP_TOL_DEG)
        )
        failure = self.physical_failure()
        if failure is not None:
            raise PlantFailure(failure)
        return max(ap["qbar-max-psf"].get_double_value(), qbar.get_double_value()) * PSF_TO_PA

    def _ground_check(self, t_s: float, frames: int) -> None:
        """Raise the ground impact latched in the aircraft, or seen at the last frame's end.

        The latch dates a belly-contact force one frame back (the aircraft sees the previous
        frame's gear force); the gear force of the last frame is checked here.
        """
        ap, dt = self._ap, self.dt_s
        if ap["ground-contact"].get_double_value() == 1.0:
            t_hit = ap["ground-time-s"].get_double_value()
            h_hit = ap["ground-h-m"].get_double_value()
            raise PlantFailure(
                ground_impact(t_hit, dt, ap["ground-h-before-m"].get_double_value(), h_hit)
            )
        if frames and self._gear.get_double_value() != 0.0:
            h_prev = ap["h-last2-m"].get_double_value()
            raise PlantFailure(ground_impact(t_s, dt, h_prev, self._h.get_double_value()))

    def physical_failure(self) -> str | None:
        """Why the aircraft has failed physically by now (ground impact, departure), or None.

        Departure looks at every JSBSim step of the last :meth:`advance` (the aircraft's latch
        and running maxima) and at the state now.
        """
        if self._h.get_double_value() <= 0.0 or self._gear.get_double_value() != 0.0:
            return f"ground impact at t = {self.t_s:.2f} s"
        ap = self._ap
        alpha_now = abs(self._alpha.get_double_value())
        rate_now = max(abs(n.get_double_value()) for n in (self._p, self._q, self._r))
        t_departed = ap["departure-time-s"].get_double_value()
        alpha_lim, rate_lim = math.radians(DEPARTURE_ALPHA_DEG), math.radians(DEPARTURE_RATE_DPS)
        if t_departed <= 0.0 and alpha_now <= alpha_lim and rate_now <= rate_lim:
            return None
        alpha_max = max(alpha_now, ap["alpha-abs-max-rad"].get_double_value())
        rate_max = max(rate_now, ap["rate-abs-max-rps"].get_double_value())
        t = t_departed if t_departed > 0.0 else self.t_s
        return (
            f"departure at t = {t:.2f} s: |alpha| > {DEPARTURE_ALPHA_DEG:g} deg or a body rate > "
            f"{DEPARTURE_RATE_DPS:g} deg/s (by t = {self.t_s:.2f} s |alpha| reached "
            f"{math.degrees(alpha_max):.1f} deg, the body rates {math.degrees(rate_max):.1f} deg/s)"
        )

    def sensor_lag(self, tau_s: float) -> AircraftSensorLag:
        """Start the aircraft's own measurement lag (``systems/sensors.xml``), settled now.

        :meth:`harness.sim.sensors.Sensors.attach` uses it instead of feeding a
        :class:`~harness.sim.sensors.SensorLag` from Python after every JSBSim step.
        """
        return AircraftSensorLag(self, tau_s)

    def history_row(self) -> dict:
        """Plant columns of the time history at this instant.

        The alpha the vehicle flies, its error against the command in effect, the elevator
        deflection and the fraction of the JSBSim steps so far that ended at its stop.
        """
        alpha = self._alpha.get_double_value()
        return {
            "alpha_true_deg": math.degrees(alpha),
            "alpha_error_deg": math.degrees(float(self.u[0]) - alpha),
            "elevator_deg": self._de_pos.get_double_value(),
            # the extra_summary's elevator_saturation_fraction over the JSBSim steps so far
            "elevator_stop_fraction": self._de_stop_count / n if (n := self._n_steps) else 0.0,
        }

    def _force_sample(self) -> tuple[float, ...]:
        """The state, density and forces of the frame now (SI): one sample of the step.

        ``(h, V, rho, T, L, D, q, alpha, Mach, elevator_deg, throttle)``; JSBSim computes the
        forces, the density and the air data of a frame from the state it has just propagated
        to (its propagation runs first in a frame).
        """
        rho = self._rho_jsbsim.get_double_value() * self._factor.get_double_value()
        return (
            self._h.get_double_value(),
            self._reads[1].get_double_value() * FTPS_TO_MPS,  # the state's Earth-relative V
            rho * SLUGFT3_TO_KGM3,
            self._thrust.get_double_value() * LBF_TO_N,
            self._lift_w.get_double_value() * LBF_TO_N,
            self._drag_w.get_double_value() * LBF_TO_N,
            self._qbar.get_double_value() * PSF_TO_PA,
            self._alpha.get_double_value(),
            self._mach.get_double_value(),
            self._de_pos.get_double_value(),
            self._throttle_pos.get_double_value(),
        )

    def _step_effective(self, samples: list) -> None:
        """The effective deviations and the flown air data of the step from its samples."""
        a = np.array(samples, dtype=float).reshape(-1, 11).T
        self._effective = effective_deviations(self._model, self.u, *a[:6])
        alpha, mach, de, throttle, alpha_sq = weighted_means(
            a[6], a[7], a[8], a[9], a[10], a[7] ** 2
        )
        spread = math.sqrt(max(alpha_sq - alpha * alpha, 0.0)) if len(a[7]) else math.nan
        self._flown = (alpha, mach, de, throttle, spread)

    def effective_beta(self) -> np.ndarray:
        """The effective deviations of (7) over the last step flown, shape (4,).

        The four numbers with which the guidance model, at the step's state and command,
        reproduces the mean density and the impulse of thrust, lift and drag the aircraft
        flew over the step (:mod:`harness.sim.effective_truth`), from the frames of
        :func:`~harness.sim.effective_truth.sample_frames`: the density flown (JSBSim's times
        the aircraft's density factor), the thrust of the propulsion section, and JSBSim's
        aerodynamic force in wind axes. Every deck, Earth and mismatch has them; a component is
        NaN where the model's nominal force is zero over the step, or the model cannot be
        evaluated (all four NaN before the first step).
        """
        return self._effective.copy()

    def step_row(self) -> dict:
        """Plant columns of the time history about the step just flown.

        The effective deviations (:meth:`effective_beta`) and the dynamic-pressure-weighted
        means of alpha, Mach, the elevator and the (lagged) throttle over the step's samples,
        with the weighted standard deviation of alpha: what the deviations see (a coefficient
        linear in alpha and the elevator at one Mach, weighted by q, is the coefficient at
        these means; a quadratic one adds its curvature times the variance).
        """
        alpha, mach, de, throttle, spread = self._flown
        row = dict(zip(EFFECTIVE_COLUMNS, self._effective.tolist(), strict=True))
        row.update(
            {
                "alpha_flown_deg": math.degrees(alpha),
                "alpha_flown_std_deg": math.degrees(spread),
                "mach_flown": mach,
                "elevator_flown_deg": de,
                "throttle_flown": throttle,
            }
        )
        return row

    def extra_summary(self) -> dict:
        """Plant fields of the run summary.

        Alpha-tracking RMS, the largest elevator, the trim and the fraction of JSBSim steps
        that ended with the elevator at its stop.
        """
        n = self._n_steps
        rms = math.sqrt(self._alpha_err_sq / n) if n else 0.0
        return {
            "alpha_tracking_rms_deg": math.degrees(rms),
            "elevator_max_deg": self._de_max_deg,
            "elevator_trim_deg": self.de_trim_deg,
            "elevator_saturation_fraction": self._de_stop_count / n if n else 0.0,
        }


class AircraftSensorLag:
    """The first-order measurement lag run by the aircraft at the JSBSim rate, read on demand.

    The same sampled lag as :class:`harness.sim.sensors.SensorLag` fed with
    :meth:`JsbsimPlant.true_measurement` after every JSBSim step. In a frame the aircraft sees
    h and V of the frame's end but gamma, m, a_x, a_z and q of the previous frame's
    (``aircraft/ghame_sensors.py``): :attr:`y` completes their last update with the sample now.

    Parameters
    ----------
    plant : JsbsimPlant
        The aircraft; its lag starts settled at its measurement now.
    tau_s : float
        Time constant, > 0.
    """

    def __init__(self, plant: JsbsimPlant, tau_s: float) -> None:
        self.tau_s = tau_s
        self._plant = plant
        self._k = 1.0 - math.exp(-plant.dt_s / tau_s)
        self._nodes = [plant._node(f"ghame/sensor/{c}-lag") for c in CHANNELS]
        self._behind = np.array(PREVIOUS_FRAME)
        for node, value in zip(self._nodes, plant.true_measurement(), strict=True):
            node.set_double_value(float(value))
        plant.fdm["ghame/sensor/lag-s"] = tau_s
        plant.fdm["ghame/sensor/lag-on"] = 1.0

    @property
    def y(self) -> np.ndarray:
        """The lagged measurement ``[h, v, gamma, m, a_x, a_z, q]`` now, shape (7,)."""
        y = np.array([n.get_double_value() for n in self._nodes])
        b = self._behind
        y[b] += self._k * (self._plant.true_measurement()[b] - y[b])
        return y
