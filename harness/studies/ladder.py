"""``harness ladder``: the fidelity ladder, from the paper's plant to the scenario as written.

The same laws, reference and noise seeds fly a sequence of plants, each adding one group of the
scenario's own truth-plant settings (``[plant]``, ``[mismatch]``, ``[sensors]``) to the step
before (:data:`STEPS`, the one table that gives every key of that catalogue its group):

====  ==========  ==================================================================
step  group       adds
====  ==========  ==================================================================
0     deviations  point mass with the scenario's four deviations (the paper's plant)
1     jsbsim      JSBSim with the GHAME3 polar on a fixed sphere: rotational dynamics,
                  the autopilot and the actuators, JSBSim's atmosphere
2     aero_deck   the scenario's aero deck (GHAME6: the 6-DoF tables)
3     earth       the scenario's Earth (rotating WGS84, J2 gravity), position, heading
4     atmosphere  winds, the gust, turbulence, density gradient, wave and drift
5     sensors     sensor biases, noise scale, lag
6     vehicle     CG, inertia, elevator effectiveness, thrust misalignment, Isp,
                  coefficient drifts
====  ==========  ==================================================================

Below its step a key has its *floor* value: its schema default, except ``plant.type``
(``point_mass``), ``plant.aero_deck`` (``ghame3``) and ``plant.earth`` (``spherical_fixed``)
(:data:`FLOOR`). Step k flies the scenario with the keys of steps k+1.. at their floors; the
last step is the scenario as written, and flies the very case ``harness run`` flies (same
scenario dict, same seed). A step whose keys the scenario leaves at their floors changes
nothing: it is marked ``no_change`` and its runs are the step before's (the engine does not fly
the same case twice). On a point-mass scenario the JSBSim-only ``[plant]`` keys never change.

Every step's scenario passes :func:`harness.config.scenario.scenario_from_dict` before the
study starts, and again in the worker that flies it (:func:`harness.run.campaign.run_case`).
The evaluations go through :class:`harness.studies.engine.Evaluator`: any executor, one
manifest line per run, ``--resume``, identical reruns.

With ``seeds`` = N each step flies N noise seeds (the scenario's ``seed``, then
:func:`harness.config.dispersions.case_seed` of it, as ``harness margin``), and the statistics
are the mean and the sample standard deviation over the finished runs.

The *error budget* is the increments of the means from each step to the next (signed terminal
errors, their absolute values, ``q_max_kpa``, the q margin ``q_limit - q_max`` and the
robustness). The increments depend on the order of the steps (a wind costs more on a vehicle
that already flies the GHAME6 deck, say); the *remove-one* view, the full scenario with one
group back at its floors, shows each group's cost given all the others, and the difference
between the two views is the interaction.

Writes ``DIR/ladder.json`` (:func:`run_ladder` returns it)::

    {"kind": "ladder", "scenario": {"name", "path"}, "plant", "bounds", "methods", "seeds",
     "steps": [{"step", "name", "plant", "adds", "added": [keys], "values": {key: value},
                "no_change", "runs": [{"method", "seed", "status", "reason", "terminal",
                "q_max_kpa", "robustness", "binding", "verdict", "within_bounds",
                "beta_estimate", "beta_truth", "beta_error", "beta_std",
                "beta_clipped_steps", "beta_nees_mean"}],
                "stats": {method: {output: {"mean", "std", "n"}}}}],
     "budget": [{"step", "name", "no_change", "increments": {method: {output: delta}}}],
     "remove_one": [{"group", "step", "removed": [keys], "runs": [...], "stats": {...},
                     "cost": {method: {output: full - removed}}}],
     "outputs", "beta_limit", "evaluations", "n_failed", "order_note"}
"""

from __future__ import annotations

import copy
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.config.scenario import Scenario, bounds_dict, scenario_from_dict
from harness.errors import ScenarioError
from harness.results.io import write_json
from harness.studies.engine import Evaluation, Evaluator, Outcome, StudyError
from harness.studies.margin import study_seeds

__all__ = [
    "CATALOGUE_TABLES",
    "FLOOR",
    "LADDER_FILE",
    "OUTPUTS",
    "STEPS",
    "Step",
    "catalogue_keys",
    "format_ladder",
    "group_of",
    "ladder_steps",
    "remove_one_values",
    "run_ladder",
    "step_values",
]

log = logging.getLogger(__name__)

#: The study's document in its directory.
LADDER_FILE = "ladder.json"
#: The scenario tables whose keys the ladder puts into groups (file units, dotted).
CATALOGUE_TABLES: tuple[str, ...] = ("deviations", "plant", "mismatch", "sensors")


@dataclass(frozen=True)
class Step:
    """One rung of the ladder: the group of catalogue keys it adds.

    Attributes
    ----------
    step : int
        Its place on the ladder (0 the paper's plant).
    name : str
        The group's name (``"deviations"``, ``"jsbsim"``, ...).
    plant : str
        The plant this step flies, in words.
    adds : str
        What the group adds, in words.
    keys : tuple of str
        The dotted keys (file units) of the group.
    """

    step: int
    name: str
    plant: str
    adds: str
    keys: tuple[str, ...]


#: The ladder and the group of every key of ``[plant]``, ``[mismatch]`` and ``[sensors]``:
#: each key is in exactly one step (tests/unit/test_ladder_steps.py checks it against the
#: schema). ``[sensors]`` is the noise the EKF assumes and the sensors fly, matched: part of the
#: paper's plant. The deviations' drift in time is the vehicle's (ablation, heating), except
#: the density's, which is the atmosphere's.
STEPS: tuple[Step, ...] = (
    Step(
        0,
        "deviations",
        "point mass",
        "the scenario's four deviations (the paper's plant), its matched sensor noise",
        (
            "deviations.drho",
            "deviations.dct",
            "deviations.dcl",
            "deviations.dcd",
            "plant.rk4_step_s",
            "sensors.enabled",
            "sensors.h_std_m",
            "sensors.v_std_mps",
            "sensors.gamma_std_deg",
            "sensors.m_std_kg",
            "sensors.ax_std_mps2",
            "sensors.az_std_mps2",
            "sensors.q_std_kpa",
        ),
    ),
    Step(
        1,
        "jsbsim",
        "JSBSim, GHAME3 polar, fixed spherical Earth",
        "rotational dynamics, the autopilot and the actuators, JSBSim's atmosphere",
        (
            "plant.type",
            "plant.aircraft",
            "plant.dt_s",
            "plant.engine_tau_s",
            "plant.autopilot_bandwidth_radps",
            "plant.autopilot_damping",
            "plant.alpha_command_rate_dps",
        ),
    ),
    Step(
        2,
        "aero_deck",
        "JSBSim, the scenario's aero deck",
        "the 6-DoF aero deck",
        ("plant.aero_deck",),
    ),
    Step(
        3,
        "earth",
        "JSBSim, + the scenario's Earth",
        "rotating Earth and its gravity, the start position and heading",
        ("plant.earth", "plant.latitude_deg", "plant.longitude_deg", "plant.heading_deg"),
    ),
    Step(
        4,
        "atmosphere",
        "JSBSim, + atmosphere and wind items",
        "winds, the gust, turbulence, density gradient, wave and drift",
        (
            "mismatch.wind_north_mps",
            "mismatch.wind_east_mps",
            "mismatch.wind_down_mps",
            "mismatch.gust_north_mps",
            "mismatch.gust_east_mps",
            "mismatch.gust_down_mps",
            "mismatch.gust_start_s",
            "mismatch.gust_rise_s",
            "mismatch.gust_hold_s",
            "mismatch.gust_fall_s",
            "mismatch.turbulence_severity",
            "mismatch.density_gradient_per_km",
            "mismatch.density_wave_amplitude",
            "mismatch.density_wavelength_km",
            "mismatch.drho_drift_per_100s",
        ),
    ),
    Step(
        5,
        "sensors",
        "JSBSim, + sensor items",
        "sensor biases, noise scale, lag",
        (
            "mismatch.sensor_bias_h_m",
            "mismatch.sensor_bias_v_mps",
            "mismatch.sensor_bias_gamma_deg",
            "mismatch.sensor_bias_m_kg",
            "mismatch.sensor_bias_ax_mps2",
            "mismatch.sensor_bias_az_mps2",
            "mismatch.sensor_bias_q_kpa",
            "mismatch.sensor_noise_scale",
            "mismatch.sensor_lag_s",
        ),
    ),
    Step(
        6,
        "vehicle",
        "JSBSim, + vehicle items (the scenario as written)",
        "CG, inertia, elevator effectiveness, thrust misalignment, Isp, coefficient drifts",
        (
            "mismatch.cg_offset_x_m",
            "mismatch.cg_offset_z_m",
            "mismatch.inertia_scale",
            "mismatch.elevator_effectiveness",
            "mismatch.thrust_misalignment_deg",
            "mismatch.isp_scale",
            "mismatch.dct_drift_per_100s",
            "mismatch.dcl_drift_per_100s",
            "mismatch.dcd_drift_per_100s",
        ),
    ),
)

#: The floor of the keys whose floor is not their schema default.
FLOOR: dict[str, Any] = {
    "plant.type": "point_mass",
    "plant.aero_deck": "ghame3",
    "plant.earth": "spherical_fixed",
}

#: The outputs the ladder averages per step and method, and budgets from step to step.
OUTPUTS: tuple[str, ...] = (
    "dh_m",
    "dv_mps",
    "dgamma_deg",
    "abs_dh_m",
    "abs_dv_mps",
    "abs_dgamma_deg",
    "q_max_kpa",
    "q_margin_kpa",
    "robustness",
)
BETA_NAMES: tuple[str, ...] = ("drho", "dct", "dcl", "dcd")

ORDER_NOTE = (
    "The increments depend on the order of the steps: each is the cost of a group on top of "
    "the groups below it. The remove-one view (the full scenario with one group back at its "
    "floor) is each group's cost given all the others; where the two differ, groups interact."
)


def group_of(key: str) -> Step:
    """The step whose group holds dotted key `key` (file units).

    Raises
    ------
    KeyError
        A key in no group.
    """
    for step in STEPS:
        if key in step.keys:
            return step
    raise KeyError(key)


def _get(data: Mapping[str, Any], dotted: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        node = node[part]
    return node


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    *tables, last = dotted.split(".")
    for t in tables:
        data = data.setdefault(t, {})
    data[last] = value


def catalogue_keys(data: Mapping[str, Any]) -> list[str]:
    """The dotted keys of :data:`CATALOGUE_TABLES` in a scenario dict (file units)."""
    return [f"{t}.{k}" for t in CATALOGUE_TABLES for k in data[t]]


def _defaults(scenario: Scenario) -> dict[str, Any]:
    """Every key at its schema default (file units), anchored where `scenario` is."""
    return scenario_from_dict({}, scenario.path, require_reference=False).to_dict()


def _floors(scenario: Scenario, base: Mapping[str, Any]) -> dict[str, Any]:
    """The floor of every ladder key; a point-mass scenario's ``[plant]`` keys stay put."""
    defaults = _defaults(scenario)
    point_mass = base["plant"]["type"] == "point_mass"
    floors = {}
    for step in STEPS:
        for key in step.keys:
            if point_mass and key.startswith("plant.") and key != "plant.rk4_step_s":
                floors[key] = _get(base, key)  # not flown by the point-mass plant
            else:
                floors[key] = FLOOR.get(key, _get(defaults, key))
    return floors


def step_values(scenario: Scenario, k: int) -> dict[str, Any]:
    """The keys step `k` sets away from the scenario: those of the steps above it, at floor.

    Only the keys whose floor differs from the scenario's value are returned, so the last step
    returns ``{}`` (the scenario as written).
    """
    base = scenario.to_dict()
    floors = _floors(scenario, base)
    return {
        key: floors[key]
        for step in STEPS[k + 1 :]
        for key in step.keys
        if floors[key] != _get(base, key)
    }


def remove_one_values(scenario: Scenario, group: str) -> dict[str, Any]:
    """The keys the remove-one view of `group` sets: the group's keys, at floor."""
    base = scenario.to_dict()
    floors = _floors(scenario, base)
    step = next(s for s in STEPS if s.name == group)
    return {key: floors[key] for key in step.keys if floors[key] != _get(base, key)}


def _validated(scenario: Scenario, values: Mapping[str, Any], what: str) -> None:
    """Pass a step's scenario through the user's schema; a refusal names the step."""
    data = copy.deepcopy(scenario.to_dict())
    for key, value in values.items():
        _set(data, key, value)
    try:
        scenario_from_dict(data, scenario.path)
    except ScenarioError as exc:
        raise ScenarioError(
            scenario.path, None, f"the ladder's {what} is not a valid scenario: {exc.message}"
        ) from None


def ladder_steps(scenario: Scenario) -> list[dict[str, Any]]:
    """The steps of `scenario`'s ladder: what each sets, adds, and whether it changes anything.

    Returns
    -------
    list of dict
        Per step: ``step``, ``name``, ``plant``, ``adds``, ``values`` (the keys set away from
        the scenario, file units), ``added`` (the keys whose value differs from the step
        before; at step 0, those away from their floor) and ``no_change``.

    Raises
    ------
    ScenarioError
        A step whose scenario the schema refuses.
    """
    base = scenario.to_dict()
    floors = _floors(scenario, base)
    out = []
    prev: dict[str, Any] | None = None
    for step in STEPS:
        values = step_values(scenario, step.step)
        _validated(scenario, values, f"step {step.step} ({step.name})")
        if prev is None:
            added = [k for k in step.keys if floors[k] != _get(base, k)]
        else:
            added = [k for k in prev if k not in values]
        out.append(
            {
                "step": step.step,
                "name": step.name,
                "plant": step.plant,
                "adds": step.adds,
                "values": values,
                "added": added,
                "no_change": step.step > 0 and not added,
            }
        )
        prev = values
    return out


# --------------------------------------------------------------------------------------------
# Statistics
# --------------------------------------------------------------------------------------------


def _run_entry(outcome: Outcome, bounds: Mapping[str, float]) -> dict[str, Any]:
    row = outcome.row
    ok = row.get("status") == "ok"
    verdict = row.get("verdict") or ("PASS" if row.get("within_bounds") else "FAIL")
    return {
        "method": outcome.evaluation.method,
        "seed": outcome.evaluation.seed,
        "status": row.get("status"),
        "reason": row.get("reason", ""),
        "terminal": dict(row.get("terminal") or {}),
        "q_max_kpa": row.get("q_max_kpa"),
        "robustness": outcome.robustness,
        "binding": outcome.binding,
        "verdict": verdict if ok else "FAIL",
        "within_bounds": bool(row.get("within_bounds")),
        "beta_estimate": row.get("beta_estimate"),
        "beta_truth": row.get("beta_truth"),
        "beta_error": row.get("beta_error"),
        "beta_std": row.get("beta_std"),
        "beta_clipped_steps": row.get("beta_clipped_steps"),
        "beta_nees_mean": row.get("beta_nees_mean"),
    }


def _outputs(run: Mapping[str, Any], q_limit_kpa: float) -> dict[str, float]:
    nan = float("nan")
    if run["status"] != "ok":
        return dict.fromkeys(OUTPUTS, nan)
    t = run["terminal"]
    out = {k: float(t[k]) for k in ("dh_m", "dv_mps", "dgamma_deg")}
    out.update({f"abs_{k}": abs(out[k]) for k in ("dh_m", "dv_mps", "dgamma_deg")})
    out["q_max_kpa"] = float(run["q_max_kpa"])
    out["q_margin_kpa"] = q_limit_kpa - out["q_max_kpa"]
    out["robustness"] = float(run["robustness"])
    est, err = run.get("beta_estimate"), run.get("beta_error")
    for name in BETA_NAMES:
        e = est.get(name) if isinstance(est, dict) else None
        d = err.get(name) if isinstance(err, dict) else None
        out[f"beta_estimate.{name}"] = nan if e is None else float(e)
        out[f"beta_error.{name}"] = nan if d is None else float(d)
        out[f"beta_truth.{name}"] = nan if e is None or d is None else float(e) - float(d)
        for field in ("beta_std", "beta_clipped_steps"):
            v = run.get(field)
            v = v.get(name) if isinstance(v, dict) else None
            out[f"{field}.{name}"] = nan if v is None else float(v)
    nees = run.get("beta_nees_mean")
    out["beta_nees_mean"] = nan if nees is None else float(nees)
    return out


def _mean_std(x: Sequence[float]) -> dict[str, float | int]:
    a = np.asarray([v for v in x if math.isfinite(v)], dtype=float)
    if not len(a):
        return {"mean": float("nan"), "std": float("nan"), "n": 0}
    std = float(np.std(a, ddof=1)) if len(a) > 1 else 0.0
    return {"mean": float(np.mean(a)), "std": std, "n": int(len(a))}


def _stats(
    runs: Sequence[Mapping[str, Any]], methods: Sequence[str], q_limit_kpa: float
) -> dict[str, dict[str, Any]]:
    """Per method, the mean, standard deviation and count of each output over finished runs."""
    out: dict[str, dict[str, Any]] = {}
    for method in methods:
        mine = [_outputs(r, q_limit_kpa) for r in runs if r["method"] == method]
        names = list(dict.fromkeys(k for m in mine for k in m))
        per = {name: _mean_std([m[name] for m in mine]) for name in names}
        per["n_runs"] = len(mine)
        per["n_failed"] = sum(1 for r in runs if r["method"] == method and r["status"] != "ok")
        out[method] = per
    return out


def _delta(
    a: Mapping[str, Any], b: Mapping[str, Any], methods: Sequence[str]
) -> dict[str, dict[str, float]]:
    """Per method and output (:data:`OUTPUTS`), mean(a) - mean(b)."""
    return {m: {name: a[m][name]["mean"] - b[m][name]["mean"] for name in OUTPUTS} for m in methods}


# --------------------------------------------------------------------------------------------
# The study
# --------------------------------------------------------------------------------------------


def run_ladder(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    methods: Sequence[str] | None = None,
    seeds: int = 1,
    remove_one: bool = True,
    executor: str = "process",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Fly the fidelity ladder of `scenario`; write and return ``DIR/ladder.json``.

    Parameters
    ----------
    scenario : Scenario
        The scenario; its last step flies it as written.
    out_dir : str or pathlib.Path
        The study directory (``manifest.jsonl``, ``study.json``, ``ladder.json``).
    methods : sequence of str, optional
        The laws flown (default: the scenario's methods).
    seeds : int
        Noise seeds per step (default 1: the scenario's ``seed``).
    remove_one : bool
        Also fly the remove-one view (default True).
    executor, workers, scheduler, resume, progress
        As for :class:`harness.studies.engine.Evaluator`.

    Returns
    -------
    dict
        The content of ``ladder.json`` (module docstring).

    Raises
    ------
    StudyError
        Bad arguments, a study already in `out_dir` without `resume`, changed settings.
    ScenarioError
        A step's scenario the schema refuses.
    """
    methods = list(methods or scenario.methods)
    if seeds < 1:
        raise StudyError(f"--seeds: expected an integer >= 1, got {seeds}")
    seed_list = study_seeds(scenario.seed, seeds)
    steps = ladder_steps(scenario)
    bounds = bounds_dict(scenario.bounds)
    q_limit = float(bounds["q_max_kpa"])
    groups = []
    if remove_one:
        for step in STEPS:
            if step.name == "jsbsim":
                continue  # without the JSBSim plant the rest is not flown at all
            values = remove_one_values(scenario, step.name)
            if not values:
                continue
            _validated(scenario, values, f"remove-one view of {step.name}")
            groups.append((step, values))
    settings = {
        "kind": "ladder",
        "methods": methods,
        "seeds": seed_list,
        "remove_one": bool(remove_one),
    }
    ev = Evaluator(
        scenario,
        out_dir,
        settings,
        executor=executor,
        workers=workers,
        scheduler=scheduler,
        resume=resume,
        progress=progress,
    )
    # The scenario as written first: the workers start on the longest runs.
    points = [s["values"] for s in reversed(steps)] + [v for _, v in groups]
    batch = [Evaluation.of(p, seed, m) for p in points for m in methods for seed in seed_list]
    outcomes = {o.evaluation: o for o in ev.evaluate(batch)}

    def runs_of(values: Mapping[str, Any]) -> list[dict[str, Any]]:
        return [
            _run_entry(outcomes[Evaluation.of(values, seed, m)], bounds)
            for m in methods
            for seed in seed_list
        ]

    step_docs = []
    for info in steps:
        runs = runs_of(info["values"])
        step_docs.append({**info, "runs": runs, "stats": _stats(runs, methods, q_limit)})
    budget = []
    for prev, cur in zip(step_docs, step_docs[1:], strict=False):
        budget.append(
            {
                "step": cur["step"],
                "name": cur["name"],
                "no_change": cur["no_change"],
                "increments": _delta(cur["stats"], prev["stats"], methods),
            }
        )
    full = step_docs[-1]["stats"]
    removed = []
    for step, values in groups:
        runs = runs_of(values)
        stats = _stats(runs, methods, q_limit)
        removed.append(
            {
                "group": step.name,
                "step": step.step,
                "removed": sorted(values),
                "values": values,
                "runs": runs,
                "stats": stats,
                "cost": _delta(full, stats, methods),
            }
        )
    all_runs = [r for s in step_docs for r in s["runs"]] + [r for g in removed for r in g["runs"]]
    doc = {
        "kind": "ladder",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds,
        "methods": methods,
        "seeds": seed_list,
        "outputs": list(OUTPUTS),
        "beta_limit": float(scenario.ekf.beta_limit),
        "steps": step_docs,
        "budget": budget,
        "remove_one": removed,
        "evaluations": ev.n_evaluations,
        "n_failed": sum(r["status"] != "ok" for r in all_runs),
        "order_note": ORDER_NOTE,
    }
    write_json(Path(out_dir) / LADDER_FILE, doc)
    return doc


def _fmt(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}f}" if isinstance(x, float) and math.isfinite(x) else "n/a"


def format_ladder(doc: Mapping[str, Any]) -> str:
    """The ladder as text: per method and step, mean terminal errors, q_max, robustness."""
    n = len(doc["seeds"])
    lines = [
        f"{doc['scenario']['name']}: fidelity ladder, {n} noise seed(s), "
        f"{doc['evaluations']} runs ({doc['n_failed']} failed); means"
        + (" +- std" if n > 1 else "")
    ]
    head = (
        f"{'':2s}{'step':<15s} {'dh_m':>16s} {'dv_mps':>14s} {'dgamma_deg':>14s} "
        f"{'q_max_kpa':>14s} {'robustness':>14s}"
    )

    def cell(stats: Mapping[str, Any], name: str, digits: int) -> str:
        s = stats[name]
        text = _fmt(s["mean"], digits)
        return text + (f" +-{_fmt(s['std'], digits)}" if n > 1 else "")

    for method in doc["methods"]:
        lines += ["", f"{method}:", head]
        for s in doc["steps"]:
            st = s["stats"][method]
            mark = "*" if s["no_change"] else " "
            lines.append(
                f"  {s['step']} {s['name']:<12s}{mark} {cell(st, 'dh_m', 2):>16s} "
                f"{cell(st, 'dv_mps', 3):>14s} {cell(st, 'dgamma_deg', 4):>14s} "
                f"{cell(st, 'q_max_kpa', 2):>14s} {cell(st, 'robustness', 3):>14s}"
                + (f"  failed {st['n_failed']}" if st["n_failed"] else "")
            )
        if any(s["no_change"] for s in doc["steps"]):
            lines.append("  * no change: the scenario sets nothing of this group")
        if doc["remove_one"]:
            lines.append("  remove-one (full minus the group: the group's cost given the others):")
            for g in doc["remove_one"]:
                c = g["cost"][method]
                lines.append(
                    f"    {g['group']:<12s} d|dh| {_fmt(c['abs_dh_m'], 2):>8s} m  "
                    f"d|dv| {_fmt(c['abs_dv_mps'], 3):>7s} m/s  "
                    f"d|dgamma| {_fmt(c['abs_dgamma_deg'], 4):>7s} deg  "
                    f"dq_max {_fmt(c['q_max_kpa'], 2):>6s} kPa  "
                    f"drobustness {_fmt(c['robustness'], 3):>6s}"
                )
    return "\n".join(lines)
