"""The closed-loop runner (Steps 1-6): sensors -> guidance law -> plant, per method.

Each guidance instant ``t_k``: the plant's noise-free measurement gets seeded sensor noise, the
law updates its estimator and computes a command, the plant limits the command to its physical
range and integrates with RK4 to ``t_k + period``. The law never sees the plant's beta or state.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from threadpoolctl import ThreadpoolController

from guidance.core import ekf as _core_ekf
from guidance.errors import EnvelopeError
from guidance.laws import (
    BETA_NAMES,
    EkfEstimator,
    GuidanceLaw,
    MeasuredState,
    Mpsp,
    OpenLoop,
    Tmpsp,
    tmpsp_settings_for,
)
from guidance.path_constraint import DynamicPressureLimit
from guidance.reference import Reference
from guidance.tmpsp import ControlBounds
from guidance.vehicle import GhameModel
from harness.config.scenario import Bounds, Scenario, bounds_dict
from harness.errors import HarnessError, MissingExtraError, PlantFailure
from harness.results.contract import VIOLATION_KINDS, judged_by_requirements, run_row
from harness.results.requirements import evaluate_default, requirement_signals
from harness.results.verdict import Judgement, judge_results, requirement_set
from harness.sim.effective_truth import EFFECTIVE_COLUMNS
from harness.sim.plants import make_plant
from harness.sim.sensors import SensorMismatch, Sensors, sensor_std

log = logging.getLogger(__name__)

# The 95 % two-sided chi-square band of a 4-dof NEES (one run, one instant):
# scipy.stats.chi2.ppf([0.025, 0.975], 4).
NEES_BAND_95 = (0.4844, 11.1433)

# Tolerance on counting a constraint violation: well below any physical significance
# (1e-6 rad = 6e-5 deg), above the round-off of the QP and active-set solutions.
VIOLATION_TOL = 1e-6


def build_law(method: str, scenario: Scenario, model: GhameModel, ref: Reference) -> GuidanceLaw:
    """The guidance law named ``method``, configured from the scenario.

    The scenario's ``bounds`` is a :class:`~guidance.tmpsp.ControlBounds` and its ``guidance``
    a :class:`~guidance.tmpsp.TmpspSettings`, so both go to the law as they are.
    """
    bounds = scenario.bounds
    period = scenario.guidance.period_s
    g = scenario.guidance
    if method == "open_loop":
        return GuidanceLaw(method, MeasuredState(), OpenLoop(ref, period), bounds, period)
    if method == "mpsp":
        ctrl = Mpsp(
            model,
            ref,
            bounds,
            g.mpsp_nodes,
            tuple(g.r_weights),
            g.max_iterations,
            g.tolerance,
            period,
            trust_fraction=g.mpsp_trust_fraction or None,
        )
        return GuidanceLaw(method, MeasuredState(), ctrl, bounds, period)
    settings = tmpsp_settings_for(method, scenario.guidance)
    if method == "nmpc":
        ctrl = _nmpc_controller(model, ref, bounds, settings, period)
        return GuidanceLaw(method, _ekf_estimator(scenario, model), ctrl, bounds, period)
    path = None
    if method == "proposed_q":
        path = DynamicPressureLimit(scenario.bounds.q_max_pa - g.q_margin_pa)
    ctrl = Tmpsp(model, ref, bounds, settings, period, path=path)
    if method == "tmpsp_classic":
        return GuidanceLaw(method, MeasuredState(), ctrl, bounds, period)
    est = _ekf_estimator(scenario, model)
    return GuidanceLaw(method, est, ctrl, bounds, period)


def _ekf_estimator(scenario: Scenario, model: GhameModel) -> EkfEstimator:
    """The EKF of the adaptive laws, tuned from ``[ekf]`` and the sensor model."""
    e = scenario.ekf
    p0 = np.diag(np.array([e.p0_h_m, e.p0_v_mps, e.p0_gamma_rad, e.p0_m_kg] + [e.p0_beta] * 4) ** 2)
    qc = np.diag(
        np.array(
            [e.process_std_h_m, e.process_std_v_mps, e.process_std_gamma_rad, e.process_std_m_kg]
            + [e.process_std_beta] * 4
        )
        ** 2
    )
    # The filter's R is the sensor model's; floor it so S stays invertible with noise off.
    rc = np.diag(np.maximum(sensor_std(scenario.sensors), 1e-6) ** 2)
    return EkfEstimator(
        model,
        p0,
        qc,
        rc,
        beta_limit=e.beta_limit,
        first_update_iterations=e.first_update_iterations,
    )


def _nmpc_controller(model, ref, bounds, settings, period):
    """The ``nmpc`` controller; CasADi is the optional ``[nmpc]`` extra."""
    try:
        from guidance.nmpc import NmpcController
    except ImportError as exc:
        raise MissingExtraError(
            f"method nmpc needs CasADi ({exc}): pip install 'tmpsp-harness[nmpc]'"
        ) from None
    return NmpcController(model, ref, bounds, settings, period)


def initial_truth_state(scenario: Scenario, ref: Reference) -> np.ndarray:
    """Truth initial state: the reference's at t = 0 plus the scenario's ``[initial]`` offsets.

    Returns ``[h_m, v_mps, gamma_rad, m_kg]``, shape (4,).
    """
    o = scenario.initial
    return ref.state_at(0.0) + np.array([o.dh_m, o.dv_mps, o.dgamma_rad, o.dm_kg])


@dataclass
class RunResult:
    """One closed-loop run of one method.

    Histories are indexed by guidance step; ``x`` has one extra final row (the state at the
    final time).
    """

    method: str
    status: str = "ok"
    reason: str = ""
    t_s: list = field(default_factory=list)
    x: list = field(default_factory=list)
    x_hat: list = field(default_factory=list)
    beta_hat: list = field(default_factory=list)
    beta_std: list = field(default_factory=list)
    u_cmd: list = field(default_factory=list)
    u_applied: list = field(default_factory=list)
    q_pa: list = field(default_factory=list)
    q_step_max_pa: list = field(default_factory=list)
    step_ms: list = field(default_factory=list)
    x_ref: list = field(default_factory=list)
    terminal: dict = field(default_factory=dict)
    q_max_pa: float = float("nan")
    violations: dict = field(default_factory=dict)
    wall_s: float = 0.0
    beta_true: np.ndarray | None = None
    beta_truth: str = "scenario"
    beta_nees: list = field(default_factory=list)
    plant_summary: dict = field(default_factory=dict)
    law_summary: dict = field(default_factory=dict)
    plant_history: list = field(default_factory=list)
    #: What the run is judged against (harness.results.verdict.requirement_set), the plant it
    #: flew and the EKF's clip (for the ``<d>_at_clip`` signals).
    requirement_set: tuple = ()
    plant_type: str = "point_mass"
    beta_limit: float = float("nan")
    beta_eff: list = field(default_factory=list)
    step_history: list = field(default_factory=list)
    alpha_start_rad: float = float("nan")
    x_ref_final: np.ndarray | None = None
    plant_final: dict = field(default_factory=dict)

    def to_pandas(self) -> pd.DataFrame:
        """Time history, one row per guidance step, SI columns with angles in degrees."""
        return pd.DataFrame(self._columns())

    def _columns(self) -> dict:
        """The :meth:`to_pandas` columns, by name (empty before the first step)."""
        n = len(self.t_s)
        if n == 0:
            return {}
        x = np.array(self.x[:n])
        xr = np.array(self.x_ref[:n])
        uc = np.array(self.u_cmd)
        ua = np.array(self.u_applied)
        data = {
            "t_s": self.t_s,
            "h_m": x[:, 0],
            "v_mps": x[:, 1],
            "gamma_deg": np.degrees(x[:, 2]),
            "m_kg": x[:, 3],
            "h_ref_m": xr[:, 0],
            "v_ref_mps": xr[:, 1],
            "gamma_ref_deg": np.degrees(xr[:, 2]),
            "alpha_cmd_deg": np.degrees(uc[:, 0]),
            "throttle_cmd": uc[:, 1],
            "alpha_deg": np.degrees(ua[:, 0]),
            "throttle": ua[:, 1],
            "q_kpa": np.array(self.q_pa) / 1000.0,
            # NaN for a step whose integration failed (the run ends in it)
            "q_step_max_kpa": np.r_[
                self.q_step_max_pa[:n], [np.nan] * (n - len(self.q_step_max_pa))
            ]
            / 1000.0,
            "guidance_step_ms": self.step_ms,
        }
        if self.x_hat:
            xh = np.array(self.x_hat)
            bh = np.array(self.beta_hat)
            bs = np.array(self.beta_std)
            data.update(
                {
                    "h_est_m": xh[:, 0],
                    "v_est_mps": xh[:, 1],
                    "gamma_est_deg": np.degrees(xh[:, 2]),
                    "m_est_kg": xh[:, 3],
                    "drho_est": bh[:, 0],
                    "dct_est": bh[:, 1],
                    "dcl_est": bh[:, 2],
                    "dcd_est": bh[:, 3],
                    "drho_std": bs[:, 0],
                    "dct_std": bs[:, 1],
                    "dcl_std": bs[:, 2],
                    "dcd_std": bs[:, 3],
                }
            )
        if self.beta_nees:
            nees = self.beta_nees[:n]
            data["beta_nees"] = nees + [math.nan] * (n - len(nees))  # a step not flown (JSBSim)
        if self.plant_history:
            for key in self.plant_history[0]:
                data[key] = [row[key] for row in self.plant_history[:n]]
        # the effective deviations of each step flown (NaN for a step not flown to its end)
        if self.beta_eff:
            eff = np.full((n, 4), np.nan)
            eff[: len(self.beta_eff)] = np.array(self.beta_eff[:n])
            data.update(zip(EFFECTIVE_COLUMNS, eff.T, strict=True))
        if self.step_history:
            for key in self.step_history[0]:
                col = [row[key] for row in self.step_history[:n]]
                data[key] = col + [np.nan] * (n - len(col))
        return data

    def signal_history(self) -> dict[str, np.ndarray]:
        """The histories requirements judge (:mod:`harness.results.requirements`), by column.

        The :meth:`to_pandas` columns at the N guidance steps, then (a finished run) one more
        sample at the final instant ``t_N = N period``: the final state, the reference's final
        state and the plant's own columns there, every other per-step column (commands,
        controls, q, EKF) holding its last value. Two columns more: ``alpha_prev_deg``, the
        applied alpha in effect before each step (the plant's at the start for step 0; the
        commanded rate is judged from it), and ``step_flown``, 1 at the guidance steps and 0
        at the final instant.

        Returns
        -------
        dict of str to numpy.ndarray
            Each of shape (N + 1,), or (N,) for a run that did not finish.
        """
        out = {k: np.asarray(v, dtype=float) for k, v in self._columns().items()}
        n = len(self.t_s)
        if n == 0:
            return out
        alpha = out["alpha_deg"]
        out["alpha_prev_deg"] = np.concatenate(([math.degrees(self.alpha_start_rad)], alpha[:-1]))
        out["step_flown"] = np.ones(n)
        if self.status != "ok" or len(self.x) <= n or self.x_ref_final is None:
            return out
        out = {k: np.append(v, v[-1]) for k, v in out.items()}
        x_f, r_f = np.asarray(self.x[n], dtype=float), np.asarray(self.x_ref_final, dtype=float)
        out["t_s"][-1] = self.t_s[-1] + (self.t_s[-1] - self.t_s[-2] if n > 1 else 0.0)
        for key, value in (
            ("h_m", x_f[0]),
            ("v_mps", x_f[1]),
            ("gamma_deg", math.degrees(x_f[2])),
            ("m_kg", x_f[3]),
            ("h_ref_m", r_f[0]),
            ("v_ref_mps", r_f[1]),
            ("gamma_ref_deg", math.degrees(r_f[2])),
        ):
            out[key][-1] = value
        for key, value in self.plant_final.items():
            out[key][-1] = value
        out["alpha_prev_deg"][-1] = alpha[-1]
        out["step_flown"][-1] = 0.0
        return out

    def summary(self, bounds: Bounds) -> dict:
        """The per-method entry of ``summary.json`` (file units: degrees, kPa)."""
        extra = dict(self.plant_summary)
        extra.update(self.law_summary)
        if self.beta_hat:
            final = np.array(self.beta_hat[-1])
            extra["beta_estimate"] = dict(
                zip(("drho", "dct", "dcl", "dcd"), final.tolist(), strict=True)
            )
            # Against the effective deviations of the last step (harness.sim.effective_truth:
            # on the point mass its own), or null where no four numbers describe the plant
            # (beta_truth "none").
            extra["beta_truth"] = self.beta_truth
            extra["beta_error"] = (
                None
                if self.beta_true is None
                else dict(zip(BETA_NAMES, (final - self.beta_true).tolist(), strict=True))
            )
            extra["beta_std"] = dict(
                zip(
                    ("drho", "dct", "dcl", "dcd"),
                    np.asarray(self.beta_std[-1]).tolist(),
                    strict=True,
                )
            )
        if self.beta_nees:
            nees = np.array(self.beta_nees)
            # NaN at a step whose effective truth is undefined (JSBSim): the mean of the rest
            extra["beta_nees_mean"] = float(
                np.mean(nees) if np.all(np.isfinite(nees)) else np.nanmean(nees)
            )
            extra["beta_nees_band_95"] = list(NEES_BAND_95)
        b = bounds_dict(bounds)
        row = run_row(
            self.method,
            self.status,
            self.reason,
            self.terminal,
            self.q_max_pa / 1000.0,
            self.violations,
            self.wall_s,
            self.step_ms,
            b,
            extra,
        )
        # A result without a history (built by hand) is judged on its row by Table 1 alone.
        return judged_by_requirements(row, self.judge(b) if self.t_s else None)

    def judge(self, bounds: dict) -> Judgement:
        """The run against its requirement set (:mod:`harness.results.verdict`)."""
        reqs = self.requirement_set or requirement_set(bounds, self.plant_type)
        results = []
        if self.t_s:
            sig = requirement_signals(
                self.signal_history(), beta_limit=self.beta_limit, bounds=bounds
            )
            results = evaluate_default(
                reqs, sig, t_s=sig["t_s"], bounds=bounds, plant=self.plant_type
            )
        judgement = judge_results(results, status=self.status)
        if self.t_s:
            self._clip_causes(judgement, sig)
        return judgement

    def _clip_causes(self, judgement: Judgement, sig: dict) -> None:
        """Say, for each EKF clip requirement, whether the truth was beyond the clip too.

        At a step where the estimate sits at ``beta_limit`` the effective truth (the step's
        ``<d>_eff``) is either beyond the clip as well (the law's limit: no estimate inside the
        clip could be right) or inside it (the filter's fault). The counts go into the
        requirement's entry as ``clip_truth_beyond_steps`` and ``clip_estimate_only_steps``.
        """
        for name in BETA_NAMES:
            entry = judgement.requirements.get(f"ekf_{name}_clip")
            at_clip, eff = sig.get(f"{name}_at_clip"), sig.get(f"{name}_eff")
            if entry is None or at_clip is None or eff is None:
                continue
            flown = np.asarray(sig["step_flown"], dtype=bool)
            clip = (np.asarray(at_clip) > 0) & flown
            beyond = np.abs(np.asarray(eff, dtype=float)) >= self.beta_limit
            entry["clip_truth_beyond_steps"] = int(np.count_nonzero(clip & beyond))
            entry["clip_estimate_only_steps"] = int(np.count_nonzero(clip & ~beyond))


def violation_counts(
    u: np.ndarray, alpha_prev_rad: np.ndarray, b: ControlBounds, dt: float
) -> dict[str, int]:
    """Guidance steps whose control ``u`` breaks the alpha box, the throttle box, the alpha rate.

    Parameters
    ----------
    u : numpy.ndarray, shape (n, 2)
        Controls ``[alpha_rad, throttle]``, one row per guidance step.
    alpha_prev_rad : numpy.ndarray, shape (n,)
        The alpha in effect before each step (the rate is judged from it over ``dt``).
    b : ControlBounds
    dt : float
        Guidance period [s].

    Returns
    -------
    dict
        ``{"alpha": n, "throttle": n, "alpha_rate": n}``, each within :data:`VIOLATION_TOL`.
    """
    alpha, throttle = u[:, 0], u[:, 1]
    bad = (
        (alpha < b.alpha_min_rad - VIOLATION_TOL) | (alpha > b.alpha_max_rad + VIOLATION_TOL),
        (throttle < b.throttle_min - VIOLATION_TOL) | (throttle > b.throttle_max + VIOLATION_TOL),
        np.abs(alpha - alpha_prev_rad) > b.alpha_rate_max_radps * dt + VIOLATION_TOL,
    )
    return {k: int(np.count_nonzero(v)) for k, v in zip(VIOLATION_KINDS, bad, strict=True)}


def _beta_nees(est: EkfEstimator, beta_true: np.ndarray) -> float:
    """NEES of the filter's (unclipped) beta against the truth ``beta_true``, own covariance.

    ``beta_true``: contiguous floats, shape (4,).
    """
    return float(_core_ekf.beta_nees(est.ekf.x, est.ekf.P, beta_true))


def failure_reason(stage: str, exc: Exception, plant) -> str:
    """The reason of a failed run: the plant's physical failure first, then the numerics'.

    ``plant: <message>`` for a :class:`~harness.errors.PlantFailure`; otherwise ``<stage>:
    <type>: <message>``, preceded by ``plant: <failure>; `` when the guidance failed on a
    vehicle that had failed physically in the same step (it then fails on what it measures).
    """
    if isinstance(exc, PlantFailure):
        return f"plant: {exc}"
    reason = f"{stage}: {type(exc).__name__}: {exc}"
    probe = getattr(plant, "physical_failure", None)
    physical = probe() if stage == "guidance" and probe is not None else None
    return f"plant: {physical}; {reason}" if physical else reason


def run_method(
    method: str,
    scenario: Scenario,
    model: GhameModel,
    ref: Reference,
    rng: np.random.Generator,
    *,
    warn_clip: bool = True,
) -> RunResult:
    """Fly one method closed-loop on the scenario's plant.

    ``warn_clip=False`` logs the EKF clip warning at debug level only: campaigns record it per
    run (``beta_clipped_steps``), and a line per run would flood a study of thousands of runs.

    A failure of the numerics (leaving a table or the atmosphere, NaN, a singular solve) or of
    the vehicle (ground impact, departure, no trim: :class:`~harness.errors.PlantFailure`)
    ends the run with ``status = "failed"`` and the reason (:func:`failure_reason`); it does
    not raise.

    BLAS runs single-threaded inside: OpenBLAS's result for the window's small products
    depends on its thread count (in the last bits, which the closed loop amplifies), and
    results must not depend on what runs them (a Dask worker has one BLAS thread, a serial
    run as many as cores). For matrices this small one thread is also the fastest.
    """
    with _threadpools().limit(limits=1, user_api="blas"):
        return _run_method(method, scenario, model, ref, rng, warn_clip)


_CONTROLLER: list[ThreadpoolController] = []


def _threadpools() -> ThreadpoolController:
    """The process's BLAS/OpenMP pools, found once (a search reads /proc: ~3 ms a run)."""
    if not _CONTROLLER:
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


def _run_method(
    method: str,
    scenario: Scenario,
    model: GhameModel,
    ref: Reference,
    rng: np.random.Generator,
    warn_clip: bool = True,
) -> RunResult:
    """Set up the flight, fly its guidance steps, finish its result."""
    flight = _set_up_flight(method, scenario, model, ref, rng)
    if isinstance(flight, RunResult):  # no trim: a failed run
        return flight
    _fly(flight)
    return _finish_flight(flight, warn_clip)


@dataclass
class _Flight:
    """One closed-loop run between its set-up and its finish (see :func:`_run_method`)."""

    method: str
    res: RunResult
    plant: Any
    sensors: Sensors
    law: Any
    ref: Reference
    period: float
    n_steps: int
    bounds: Bounds
    counts: dict[str, dict[str, int]]
    u_law_prev: np.ndarray
    q_max: float
    x_refs: np.ndarray
    ekf_est: EkfEstimator | None
    beta_flown: np.ndarray | None  # the truth the NEES is taken against (None: no NEES)
    alpha_start: float
    start: float = 0.0


def _set_up_flight(
    method: str,
    scenario: Scenario,
    model: GhameModel,
    ref: Reference,
    rng: np.random.Generator,
) -> _Flight | RunResult:
    """Build the plant, the sensors and the law; a plant that cannot trim is a failed result."""
    period = scenario.guidance.period_s
    n_steps = round(ref.t_final_s / period)
    bounds = scenario.bounds
    beta_true = scenario.deviations.as_array()
    u0 = ref.control_at(0.5 * period)
    res = RunResult(method=method, beta_true=beta_true)
    res.plant_type = scenario.plant.type
    res.beta_limit = scenario.ekf.beta_limit
    res.requirement_set = requirement_set(
        bounds_dict(scenario.bounds), scenario.plant.type, scenario.requirements
    )
    no_steps = dict.fromkeys(VIOLATION_KINDS, 0)
    counts = {"commanded": no_steps, "applied": dict(no_steps)}
    plant_rng = rng.spawn(1)[0]  # the plant's and the sensor mismatch's stream
    try:
        x0 = initial_truth_state(scenario, ref)
        plant = make_plant(scenario, model, ref, x0, u0, bounds, plant_rng)
    except PlantFailure as exc:  # no trim: a failed run, not a bad input
        res.status, res.reason = "failed", f"plant: {exc}"
        res.terminal = dict.fromkeys(("dh_m", "dv_mps", "dgamma_deg"), float("nan"))
        res.violations = counts
        return res
    mismatch = SensorMismatch.from_mismatch(scenario.mismatch)
    sensors = Sensors(scenario.sensors, rng, mismatch, plant_rng)
    sensors.attach(plant)
    law = build_law(method, scenario, model, ref)
    # Per-step constants, found once: the reference states (the same numbers as state_at(t)
    # per step), whether an EKF is to be logged, the violation counters.
    x_refs = ref.state_at(np.arange(n_steps) * period) if n_steps else np.empty((0, 4))
    ekf_est = law.estimator if isinstance(law.estimator, EkfEstimator) else None
    nees = ekf_est is not None and plant.name == "point_mass"  # truth known: consistency
    return _Flight(
        method=method,
        res=res,
        plant=plant,
        sensors=sensors,
        law=law,
        ref=ref,
        period=period,
        n_steps=n_steps,
        bounds=bounds,
        counts=counts,
        u_law_prev=u0.copy(),
        q_max=plant.dynamic_pressure_pa(),
        x_refs=x_refs,
        ekf_est=ekf_est,
        # the point-mass plant flies constant deviations
        beta_flown=np.ascontiguousarray(plant.effective_beta(), dtype=float) if nees else None,
        alpha_start=float(plant.u[0]),  # the alpha rate of the first step is judged from it
    )


def _fly(f: _Flight) -> None:
    """The guidance steps: measure, command, advance; a failure ends the run with its reason."""
    res, plant, sensors, law, period = f.res, f.plant, f.sensors, f.law, f.period
    n_steps, ekf_est, beta_flown = f.n_steps, f.ekf_est, f.beta_flown
    nees = beta_flown is not None
    q_max, u_law_prev = f.q_max, f.u_law_prev
    history_row = getattr(plant, "history_row", None)
    # The effective deviations of each step (harness.sim.effective_truth), known once it is
    # flown: the truth of the estimate made at its start (the beta the law predicts the step
    # with). The 6-DoF plant's NEES is judged against them, the point mass's as before.
    effective = getattr(plant, "effective_beta", None)
    step_row = getattr(plant, "step_row", None)
    nees_flown = ekf_est is not None and not nees and effective is not None
    res.alpha_start_rad = f.alpha_start
    res.x_ref_final = f.ref.final_state
    perf = time.perf_counter
    # The per-step lists, bound once (the loop is the run's own cost beside the law's)
    t_hist, x_hist, u_cmd_hist, u_app_hist = res.t_s, res.x, res.u_cmd, res.u_applied
    q_hist, step_ms = res.q_pa, res.step_ms
    f.start = perf()
    stage = "plant"  # which part failed, for the reason: the law's model or the truth plant
    sensors.draw_ahead(n_steps)  # the run's noise in one draw, the numbers of one per step
    try:
        for k in range(n_steps):
            t = k * period
            stage = "plant"
            y = sensors.measure(plant.true_measurement())
            x_truth = plant.state
            if history_row is not None:  # before the new command: how the last one was flown
                res.plant_history.append(history_row())
            stage = "guidance"
            tic = perf()
            u_cmd = law.step(t, y, u_law_prev)
            step_ms.append((perf() - tic) * 1000.0)
            if not (math.isfinite(u_cmd[0]) and math.isfinite(u_cmd[1])):
                raise FloatingPointError(f"guidance command is not finite at t = {t:.1f} s")
            stage = "plant"
            u_app = plant.command(u_cmd, period)
            t_hist.append(t)
            x_hist.append(x_truth)
            u_cmd_hist.append(u_cmd)
            u_app_hist.append(u_app)
            q_hist.append(plant.dynamic_pressure_pa())
            if ekf_est is not None:
                res.x_hat.append(law.x_hat)
                res.beta_hat.append(law.beta_hat)
                res.beta_std.append(ekf_est.beta_std)
                if nees:
                    res.beta_nees.append(_beta_nees(ekf_est, beta_flown))
            q_step = plant.advance(period)
            res.q_step_max_pa.append(q_step)
            q_max = max(q_max, q_step)
            if effective is not None:
                eff = np.ascontiguousarray(effective(), dtype=float)
                res.beta_eff.append(eff)
                if nees_flown:
                    ok = bool(np.all(np.isfinite(eff)))
                    res.beta_nees.append(_beta_nees(ekf_est, eff) if ok else math.nan)
            if step_row is not None:
                res.step_history.append(step_row())
            u_law_prev = law.u_expected
        x_f = plant.state
        res.x.append(x_f)
        if history_row is not None:  # the plant's columns at the final instant
            res.plant_final = history_row()
        dx = x_f - f.ref.final_state
        res.terminal = {
            "dh_m": float(dx[0]),
            "dv_mps": float(dx[1]),
            "dgamma_deg": float(np.degrees(dx[2])),
        }
    except (EnvelopeError, FloatingPointError, np.linalg.LinAlgError, HarnessError) as exc:
        res.status, res.reason = "failed", failure_reason(stage, exc, plant)
        res.terminal = dict.fromkeys(("dh_m", "dv_mps", "dgamma_deg"), float("nan"))
        log.info("%s failed: %s", f.method, res.reason)
    finally:
        sensors.release()
        f.q_max = q_max


def _finish_flight(f: _Flight, warn_clip: bool) -> RunResult:
    """Count the violations, gather the plant's and the law's summaries, time the run."""
    res, plant, law, counts = f.res, f.plant, f.law, f.counts
    res.x_ref = list(f.x_refs[: len(res.t_s)])
    if res.t_s:  # every step flown: the plant's u changes only by command (plant interface)
        u_app = np.array(res.u_applied)
        alpha_prev = np.concatenate(([f.alpha_start], u_app[:-1, 0]))
        counts["commanded"] = violation_counts(np.array(res.u_cmd), alpha_prev, f.bounds, f.period)
        counts["applied"] = violation_counts(u_app, alpha_prev, f.bounds, f.period)
    res.q_max_pa = f.q_max
    res.violations = counts
    extra = getattr(plant, "extra_summary", None)
    res.plant_summary = extra() if extra is not None else {}
    for part in (law.estimator, law.controller):
        extra = getattr(part, "extra_summary", None)
        if extra is not None:
            res.law_summary.update(extra())
    clipped = res.law_summary.get("beta_clipped_steps", {})
    if any(clipped.values()):
        log.log(
            logging.WARNING if warn_clip else logging.DEBUG,
            "%s: EKF beta at the clip +-%g (the guidance flew the clip, not an estimate) for %s "
            "of %d guidance steps",
            f.method,
            res.law_summary["beta_limit"],
            ", ".join(f"{k} {n}" for k, n in clipped.items() if n),
            len(res.t_s),
        )
    effective = getattr(plant, "effective_beta", None)
    # The truth of the final estimate: the effective deviations of the last step. "none" where
    # no four numbers reproduce it (a component undefined: a zero nominal force, the model
    # outside its envelope) and on a failed 6-DoF run (its last step was not flown to its end).
    if effective is not None and res.status == "ok":
        res.beta_true = effective()
        defined = res.beta_true is not None and bool(np.all(np.isfinite(res.beta_true)))
        res.beta_truth = "effective" if defined else "none"
        if not defined:
            res.beta_true = None
    elif plant.name != "point_mass":
        res.beta_true, res.beta_truth = None, "none"
    res.wall_s = time.perf_counter() - f.start
    return res
