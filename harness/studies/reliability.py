r"""``harness reliability``: P(fail) of the law under test over its dispersions (rare events).

The scenario's ``[campaign.dispersions]`` are taken as a *probability distribution* (not a box):
independent marginals (``normal``, ``truncnorm``, ``lognormal``, ``uniform``) mapped to
OpenTURNS by :func:`harness.studies.rare_events.distribution`. P(fail) is estimated by subset
simulation or importance sampling (:func:`harness.studies.rare_events.estimate`), every
evaluation of the limit state being one case of the study engine
(:class:`harness.studies.engine.Evaluator`: executors, ``manifest.jsonl``, ``--resume``).

Limit state
-----------
The limit-state value of a run is its robustness against the *requirement set*: by default the
run row's ``robustness``, the least robustness over every fail-severity requirement
(:mod:`harness.results.verdict`); with ``requirements = (id, ...)`` the least of
``requirements.<id>.robustness`` over those ids (any severity). A point fails where the value
is < 0. A run that failed (status not "ok", or an asked requirement missing from its row) has
the value :data:`harness.results.requirements.FAILED_ROBUSTNESS` (-1000): it is a failure, and
is reported with its reason.

Noise
-----
Evaluation i flies the noise seed ``case_seed(S, i)`` (``seed`` S, default ``[campaign]
seed``), as a campaign's case i does. The sensor noise is thus one more random input, drawn
afresh at every evaluation: the estimate is P(fail) over the deviations *and* the noise. This
is exact for both methods: a Markov chain of subset simulation that proposes the noise from its
own law (an independent proposal) keeps the conditional law invariant, and importance sampling
weights only the dispersed inputs. A resumed study replays the same requests in the same order
(OpenTURNS is seeded with S, and every answer is read back from the manifest), so it ends with
the same result.

Values flown
------------
Every value passes the scenario schema before it flies (the engine checks the whole case
scenario, :class:`harness.studies.domain.Domain`; a value it refuses stops the study as a
harness error, exit 2, never a run counted as a failure). Ranges:
``uniform`` and ``truncnorm`` ranges are checked against the key's accepted range when the
scenario loads (a range outside it is refused there). A ``normal`` or ``lognormal``, whose
support is infinite, is **truncated** to the key's accepted range
(``openturns.TruncatedDistribution``): the probability is then that of the truncated law, and
``reliability.json`` names each truncation and the mass it cut off (``inputs[].truncated_mass``;
for the paper's deviations, range [-0.9, 1], at sigma = 0.1 it is below 1e-20).

Output
------
``DIR/reliability.json`` (kind ``"reliability"``): the estimate, its coefficient of variation
and confidence interval, the evaluations, the levels (subset) or proposal (IS), the inputs and
their importance, the requirement set used, every evaluated sample (for the report), and the
failing cases, worst first, each written as a runnable scenario ``DIR/failing/eval_<i>.toml``
(like falsify's ``worst.toml``; the :data:`MAX_FAILING_FILES` worst, the rest listed with
``file`` null; the worst also as ``DIR/worst.toml``). ``status`` is ``"ok"``, or
``"budget"`` when the budget ran out before the estimator reached the failure threshold (no
estimate; the failing cases found so far are still written).
"""

from __future__ import annotations

import json
import logging
import math
import queue
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.config.campaign_tables import key_range
from harness.config.dispersions import case_seed
from harness.config.scenario import Scenario, bounds_dict
from harness.config.schema import Invalid
from harness.config.toml_writer import write_toml
from harness.errors import HarnessError, ScenarioError
from harness.results.io import write_json
from harness.results.requirements import FAILED_ROBUSTNESS
from harness.results.verdict import requirement_set
from harness.run.manifest import MANIFEST, read_record, scan
from harness.run.options import ExecutionOptions
from harness.studies import rare_events
from harness.studies.engine import (
    Evaluation,
    Evaluator,
    Outcome,
    StudyError,
    check_size,
    law_under_test,
    runnable_scenario,
)

__all__ = [
    "FAILING_DIR",
    "RELIABILITY_FILE",
    "LimitState",
    "check_arguments",
    "exit_code",
    "falsify_points",
    "format_reliability",
    "input_marginals",
    "run_reliability",
]

log = logging.getLogger(__name__)

#: The study's document in its directory.
RELIABILITY_FILE = "reliability.json"
#: The folder of the failing cases' runnable scenarios.
FAILING_DIR = "failing"
#: Most failing cases written as scenarios (the worst first); the rest are listed only.
MAX_FAILING_FILES = 200


# ---------------------------------------------------------------------------------------------
# The limit state


@dataclass(frozen=True)
class LimitState:
    """The limit-state value of a run row: its robustness against a requirement set.

    Attributes
    ----------
    ids : tuple of str or None
        The requirement ids whose least robustness is the value; None for the row's own
        ``robustness`` (every fail-severity requirement).
    """

    ids: tuple[str, ...] | None = None

    def __call__(self, row: Mapping[str, Any]) -> tuple[float, str, str]:
        """``(value, binding, reason)`` of one run row; value < 0 is a failure.

        A failed run is ``(FAILED_ROBUSTNESS, "failed", its reason)``.
        """
        if row.get("status") != "ok":
            return FAILED_ROBUSTNESS, "failed", str(row.get("reason") or "failed")
        if self.ids is None:
            r = row.get("robustness")
            if not isinstance(r, int | float) or not math.isfinite(r):
                return FAILED_ROBUSTNESS, "failed", f"robustness not a finite number: {r!r}"
            binding = str(row.get("binding", ""))
        else:
            table = row.get("requirements") or {}
            values = []
            for rid in self.ids:
                entry = table.get(rid)
                v = entry.get("robustness") if isinstance(entry, Mapping) else None
                if not isinstance(v, int | float) or not math.isfinite(v):
                    return FAILED_ROBUSTNESS, "failed", f"requirement {rid}: no finite robustness"
                values.append((float(v), rid))
            r, binding = min(values, key=lambda t: t[0])
        r = float(r)
        reason = f"{binding} robustness {r:.6g}" if r < 0 else ""
        return r, binding, reason


def requirement_ids(scenario: Scenario, requested: Sequence[str] | None) -> tuple[list[str], bool]:
    """The requirement set of the study: (ids, restricted).

    Without `requested`, every fail-severity requirement of the scenario's set; with it, those
    ids, each checked to be in the set.

    Raises
    ------
    StudyError
        An id not in the scenario's requirement set (with "did you mean").
    """
    reqs = requirement_set(bounds_dict(scenario.bounds), scenario.plant.type, scenario.requirements)
    known = [r.id for r in reqs]
    if not requested:
        return [r.id for r in reqs if getattr(r, "enabled", True) and r.severity == "fail"], False
    out: list[str] = []
    for rid in requested:
        if rid not in known:
            import difflib

            close = difflib.get_close_matches(rid, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; one of {', '.join(known)}"
            raise StudyError(f"--requirement: {rid!r} is not in {scenario.path}'s set{hint}")
        if rid in out:
            raise StudyError(f"--requirement: {rid!r} is named twice")
        out.append(rid)
    return out, True


# ---------------------------------------------------------------------------------------------
# The inputs


def input_marginals(scenario: Scenario) -> tuple[list[Any], list[dict[str, Any]]]:
    """The OpenTURNS marginal of every dispersion, truncated to its key's accepted range.

    Returns
    -------
    marginals : list of openturns.Distribution
        In ``[campaign.dispersions]`` order.
    inputs : list of dict
        Per input: ``key``, the dispersion as written (``dist`` and parameters),
        ``valid_range`` [low, high], ``truncated_to`` ([low, high] or None) and
        ``truncated_mass`` (the probability the truncation cut off, 0 without one).

    Raises
    ------
    ScenarioError
        No ``[campaign.dispersions]``, or a dispersion the estimator cannot take.
    """
    import openturns as ot

    disps = scenario.campaign.dispersions
    if not disps:
        raise ScenarioError(
            scenario.path,
            None,
            "no dispersed keys: reliability takes their distribution",
            table="campaign.dispersions",
        )
    marginals, inputs = [], []
    for d in disps:
        try:
            base = rare_events.distribution(d)
            lo, hi = key_range(d.key)
        except (HarnessError, Invalid) as exc:
            raise ScenarioError(
                scenario.path, "dispersions", f"{d.key}: {exc}", table="campaign"
            ) from None
        entry: dict[str, Any] = {
            "key": d.key,
            **d.to_file(),
            "valid_range": [lo, hi],
            "truncated_to": None,
            "truncated_mass": 0.0,
        }
        a = base.getRange().getLowerBound()[0]
        b = base.getRange().getUpperBound()[0]
        finite_support = (
            base.getRange().getFiniteLowerBound()[0] and (base.getRange().getFiniteUpperBound()[0])
        )
        if d.dist in ("normal", "lognormal") and not finite_support:
            low = lo  # key_range: an open end already moved to the next float inside
            cut_lo = base.computeCDF(low) if math.isfinite(low) and low > a else 0.0
            cut_hi = base.computeComplementaryCDF(hi) if math.isfinite(hi) and hi < b else 0.0
            if cut_lo > 0.0 or cut_hi > 0.0:
                t_lo = max(low, a) if math.isfinite(low) else a
                t_hi = min(hi, b) if math.isfinite(hi) else b
                if cut_lo > 0.0 and cut_hi > 0.0:
                    base = ot.TruncatedDistribution(base, t_lo, t_hi)
                elif cut_lo > 0.0:
                    base = ot.TruncatedDistribution(base, t_lo, ot.TruncatedDistribution.LOWER)
                else:
                    base = ot.TruncatedDistribution(base, t_hi, ot.TruncatedDistribution.UPPER)
                entry["truncated_to"] = [
                    t_lo if cut_lo > 0.0 else None,
                    t_hi if cut_hi > 0.0 else None,
                ]
                entry["truncated_mass"] = float(cut_lo + cut_hi)
                log.info(
                    "%s: %s truncated to the key's range (mass cut off %.3g)",
                    d.key,
                    d.dist,
                    cut_lo + cut_hi,
                )
        marginals.append(base)
        inputs.append(entry)
    return marginals, inputs


# ---------------------------------------------------------------------------------------------
# Starting points from a falsify study


def _values_of_key(key: str) -> tuple[str, dict[str, float]]:
    """(method, values) of a study engine record key ``method|seed|k=v,...``."""
    method, _seed, vals = key.split("|", 2)
    out: dict[str, float] = {}
    for item in vals.split(",") if vals else ():
        k, _, v = item.partition("=")
        try:
            out[k] = float(v)
        except ValueError:
            continue  # a choice key: not a dispersion
    return method, out


def falsify_points(
    directory: str | Path, scenario: Scenario, law: str, limit: LimitState
) -> np.ndarray:
    """The failing points of a falsify study, in the scenario's dispersion order.

    Every evaluation of `law` recorded in ``DIR/manifest.jsonl`` whose run fails `limit`;
    keys a record leaves out take the base scenario's value.

    Returns
    -------
    numpy.ndarray
        Shape (m, d), file units.

    Raises
    ------
    StudyError
        Not a falsify study, other dispersed keys, or no failing point.
    """
    directory = Path(directory)
    doc_path = directory / "falsify.json"
    try:
        doc = json.loads(doc_path.read_text())
    except (OSError, ValueError) as exc:
        raise StudyError(
            f"--from-falsify: {doc_path}: not a readable falsify study: {exc}"
        ) from None
    keys = [d.key for d in scenario.campaign.dispersions]
    if not isinstance(doc, dict) or doc.get("kind") != "falsify":
        raise StudyError(f"--from-falsify: {doc_path}: not a falsify document")
    if sorted(doc.get("box", {})) != sorted(keys):
        raise StudyError(
            f"--from-falsify: {doc_path}: it searched {', '.join(sorted(doc.get('box', {})))}, "
            f"this scenario disperses {', '.join(sorted(keys))}"
        )
    base = scenario.to_dict()

    def base_value(dotted: str) -> float:
        data: Any = base
        for part in dotted.split("."):
            data = data[part]
        return float(data)

    manifest = directory / MANIFEST
    index = scan(manifest)
    points = []
    with open(manifest, "rb") if index else open(doc_path, "rb") as fh:  # no manifest: no points
        for case_id in sorted(index):
            rec = read_record(fh, index[case_id])
            method, values = _values_of_key(str(rec.get("key", "||")))
            if method != law or limit(rec["rows"][0])[0] >= 0.0:
                continue
            points.append([values.get(k, base_value(k)) for k in keys])
    if not points:
        raise StudyError(
            f"--from-falsify: {directory}: no evaluation of {law} fails the requirement set "
            "there; importance sampling needs failing points to start from"
        )
    return np.array(points, dtype=float)


# ---------------------------------------------------------------------------------------------
# The search: OpenTURNS drives, the study engine flies


class _Stop(Exception):
    """The study stopped: the estimator's thread must end."""


def _estimator_search(
    scenario: Scenario,
    keys: list[str],
    law: str,
    seed: int,
    limit: LimitState,
    kwargs: dict[str, Any],
    samples: dict[str, list],
):
    """A :data:`~harness.studies.engine.Search` around :func:`rare_events.estimate`.

    The estimator runs in a thread; its batch limit state hands each batch of points to this
    generator, which yields them as evaluations and returns the limit-state values. Returns
    ``("ok", ReliabilityEstimate)`` or ``("budget", BudgetError)``; another error of the
    estimator is raised.
    """
    asks: queue.Queue = queue.Queue()
    answers: queue.Queue = queue.Queue()

    def g(x: np.ndarray) -> np.ndarray:
        asks.put(("ask", np.array(x, dtype=float)))
        y = answers.get()
        if y is None:
            raise _Stop
        return y

    def worker() -> None:
        try:
            result = rare_events.estimate(g, **kwargs)
        except rare_events.BudgetError as exc:
            asks.put(("budget", exc))
        except BaseException as exc:  # noqa: BLE001 - handed to the generator
            asks.put(("error", exc))
        else:
            asks.put(("ok", result))

    thread = threading.Thread(target=worker, daemon=True, name="reliability-estimator")
    thread.start()
    n = 0
    try:
        while True:
            kind, item = asks.get()
            if kind == "error":
                raise item
            if kind != "ask":
                return kind, item
            batch = []
            for j, row in enumerate(item):
                values = dict(zip(keys, (float(v) for v in row), strict=True))
                batch.append(Evaluation.of(values, case_seed(seed, n + j), law))
            outcomes: list[Outcome] = yield batch
            y = np.empty(len(outcomes))
            for j, o in enumerate(outcomes):
                value, binding, reason = limit(o.row)
                y[j] = value
                samples["x"].append([float(v) for v in item[j]])
                samples["g"].append(value)
                samples["seed"].append(o.evaluation.seed)
                samples["status"].append(str(o.row.get("status")))
                samples["binding"].append(binding)
                samples["reason"].append(reason)
            n += len(outcomes)
            answers.put(y)
    finally:
        if thread.is_alive():
            answers.put(None)
            thread.join(timeout=10)


def _levels_of_samples(n: int, per: int) -> list[int]:
    """The level (subset) or iteration (IS) of every evaluation: ``i // per``.

    OpenTURNS evaluates `per` = ``samples_per_level`` new points at every level of subset
    simulation (the first: the Monte Carlo level; each later one grows its chains from the
    p0 `per` seeds of the level before, which are not evaluated again) and at every iteration
    of importance sampling.
    """
    return [i // max(1, per) for i in range(n)]


def _importance(u: np.ndarray, g: np.ndarray, keys: list[str]) -> dict[str, float]:
    """Importance of each input: the squared standard-space mean of the failing points.

    FORM's importance factors alpha_j^2 with the failure-conditional mean standing in for the
    design point, normalised to sum 1. Without failures, the 10 % of the points of lowest g.
    """
    if len(g) == 0:
        return dict.fromkeys(keys, float("nan"))
    sel = g < 0.0
    if not sel.any():
        sel = g <= np.quantile(g, 0.1)
    m = u[sel].mean(axis=0)
    w = m * m
    total = float(w.sum())
    if total <= 0.0 or not math.isfinite(total):
        return dict.fromkeys(keys, float("nan"))
    return {k: float(v / total) for k, v in zip(keys, w, strict=True)}


def run_reliability(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    method: str = "subset",
    budget: int = 1000,
    requirements: Sequence[str] | None = None,
    law: str | None = None,
    seed: int | None = None,
    samples_per_level: int | None = None,
    conditional_probability: float = 0.1,
    from_falsify: str | Path | None = None,
    options: ExecutionOptions | None = None,
    clip: bool = False,
    announce: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Estimate P(fail) of one law over the scenario's dispersions (module docstring).

    Parameters
    ----------
    scenario : Scenario
        With ``[campaign.dispersions]``.
    out_dir : str or pathlib.Path
        The study directory.
    method : {"subset", "is"}
        Subset simulation or importance sampling (NAIS; cross-entropy IS with `from_falsify`).
    budget : int
        Most evaluations (runs).
    requirements : sequence of str, optional
        The requirement ids of the limit state (default: every fail-severity requirement).
    law : str, optional
        The guidance method (default :func:`~harness.studies.engine.law_under_test`).
    seed : int, optional
        OpenTURNS seed and root of the evaluations' noise seeds (default ``[campaign] seed``).
    samples_per_level : int, optional
        Points per level or iteration (default: :func:`rare_events.estimate`'s).
    conditional_probability : float
        Subset simulation's p0 (0.1, 0.2, 0.25 or 0.5).
    from_falsify : str or pathlib.Path, optional
        A falsify study directory whose failing points start importance sampling.
    options : ExecutionOptions, optional
        Executor, workers, resume, progress.
    clip : bool
        Refused when True: a reliability study never clips a range (a ``uniform`` or
        ``truncnorm`` outside the key's range is refused when the scenario loads; a ``normal``
        or ``lognormal`` is truncated to it, see the module docstring).
    announce : callable, optional
        Called with the one-line statement of the study's size before it starts.

    Returns
    -------
    dict
        The content of ``reliability.json``.

    Raises
    ------
    HarnessError
        Bad arguments or scenario (exit 2), a value the schema refuses, a study directory that
        cannot be used.
    """
    per = check_arguments(
        method=method,
        budget=budget,
        samples_per_level=samples_per_level,
        conditional_probability=conditional_probability,
        from_falsify=from_falsify,
        clip=clip,
    )
    law = law_under_test(scenario, law)
    seed = scenario.campaign.seed if seed is None else int(seed)
    if seed < 0:
        raise StudyError(f"--seed: expected an integer >= 0, got {seed}")
    marginals, inputs = input_marginals(scenario)
    keys = [e["key"] for e in inputs]
    ids, restricted = requirement_ids(scenario, requirements)
    limit = LimitState(tuple(ids) if restricted else None)
    start = None
    if from_falsify is not None:
        start = falsify_points(from_falsify, scenario, law, limit)
    kwargs: dict[str, Any] = {
        "marginals": marginals,
        "method": method,
        "budget": budget,
        "seed": seed,
        "samples_per_level": samples_per_level,
        "conditional_probability": conditional_probability,
        "from_points": start,
    }
    settings = {
        "kind": "reliability",
        "law": law,
        "method": method,
        "budget": budget,
        "seed": seed,
        "requirements": ids if restricted else None,
        "samples_per_level": samples_per_level,
        "conditional_probability": conditional_probability,
        "from_falsify": None if start is None else start.tolist(),
    }
    text = check_size(scenario, "reliability", budget, f"{method} within a budget of {budget}")
    if announce is not None:
        announce(text)
    ev = Evaluator(scenario, out_dir, settings, options=options)
    samples: dict[str, list] = {k: [] for k in ("x", "g", "seed", "status", "binding", "reason")}
    search = _estimator_search(scenario, keys, law, seed, limit, kwargs, samples)
    status, result = ev.drive([search])[0]
    doc = _document(
        scenario,
        law,
        method,
        budget,
        seed,
        ids,
        restricted,
        inputs,
        samples,
        status,
        result,
        marginals,
        from_falsify,
        start,
        per,
    )
    out = Path(out_dir)
    _write_failing(scenario, out, law, doc)
    write_json(out / RELIABILITY_FILE, doc)
    return doc


def check_arguments(
    *,
    method: str,
    budget: int,
    samples_per_level: int | None,
    conditional_probability: float,
    from_falsify: Any = None,
    clip: bool = False,
) -> int:
    """Refuse the settings :func:`run_reliability` would refuse, before anything is loaded.

    Returns
    -------
    int
        The points per level (subset) or iteration (IS) the estimator will use.

    Raises
    ------
    StudyError
        An unknown method, a budget below one level, a bad p0 or level size, ``clip``, or
        `from_falsify` without ``method = "is"``.
    """
    if method not in rare_events.METHODS:
        raise StudyError(
            f"--method: expected one of {', '.join(rare_events.METHODS)}, got {method!r}"
        )
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise StudyError(f"--budget: expected an integer >= 1, got {budget}")
    if clip:
        raise StudyError(
            "--clip: reliability does not clip; a normal or lognormal is truncated to its "
            "key's range and a uniform or truncnorm range outside it is refused"
        )
    if from_falsify is not None and method != "is":
        raise StudyError("--from-falsify: only with --method is (it starts the IS proposal)")
    n, p0 = samples_per_level, conditional_probability
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
        raise StudyError(f"--samples-per-level: expected an integer >= 1, got {n}")
    if method == "subset":
        chains = 1.0 / p0 if p0 > 0 else 0.0
        if not 0.0 < p0 < 1.0 or abs(chains - round(chains)) > 1e-9:
            raise StudyError(
                f"--conditional-probability: expected p0 in (0, 1) with 1/p0 an integer, got {p0}"
            )
        chains = round(1.0 / p0)
        per = n if n is not None else budget // 6
        least = chains * 10
    else:
        per = n if n is not None else budget // 5
        least = 10
    if per < least or per > budget:
        what = "--samples-per-level" if n is not None else f"--budget {budget}"
        raise StudyError(
            f"{what}: a level of {per} points; {method} needs {least} to the budget per level "
            f"(raise --budget{' or lower --samples-per-level' if n is not None else ''})"
        )
    if method == "subset":
        per -= per % chains  # as rare_events rounds it: whole chains
    return per


def _document(
    scenario: Scenario,
    law: str,
    method: str,
    budget: int,
    seed: int,
    ids: list[str],
    restricted: bool,
    inputs: list[dict],
    samples: dict[str, list],
    status: str,
    result: Any,
    marginals: list,
    from_falsify: Any,
    start: np.ndarray | None,
    per: int,
) -> dict[str, Any]:
    import openturns as ot

    x = np.array(samples["x"], dtype=float).reshape(len(samples["x"]), len(inputs))
    g = np.array(samples["g"], dtype=float)
    keys = [e["key"] for e in inputs]
    if len(x):
        joint = ot.JointDistribution(marginals)
        u = np.asarray(joint.getIsoProbabilisticTransformation()(x), dtype=float)
    else:
        u = np.zeros((0, len(keys)))
    importance = _importance(u, g, keys)
    est = result if status == "ok" else None
    estimate_doc = est.to_dict() if est is not None else None
    settings = estimate_doc["settings"] if estimate_doc else {"samples_per_level": per}
    levels = _levels_of_samples(len(g), int(settings["samples_per_level"]))
    order = np.argsort(g, kind="stable")
    failing = []
    for i in order:
        if g[i] >= 0.0:
            break
        failing.append(
            {
                "evaluation": int(i),
                "values": dict(zip(keys, x[i].tolist(), strict=True)),
                "seed": int(samples["seed"][i]),
                "robustness": float(g[i]),
                "binding": samples["binding"][i],
                "status": samples["status"][i],
                "reason": samples["reason"][i],
                "file": None,
            }
        )
    n_failed_runs = sum(s != "ok" for s in samples["status"])
    doc: dict[str, Any] = {
        "kind": "reliability",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "law": law,
        "method": method,
        "budget": budget,
        "seed": seed,
        "requirements": {
            "ids": ids,
            "rule": (
                "least robustness over these requirements (requirements.<id>.robustness)"
                if restricted
                else "the run's robustness: least over every fail-severity requirement"
            ),
        },
        "inputs": [{**e, "importance": importance[e["key"]]} for e in inputs],
        "status": status,
        "message": "" if est is not None else str(result),
        "probability": est.probability if est else None,
        "coefficient_of_variation": est.coefficient_of_variation if est else None,
        "confidence_level": est.confidence_level if est else None,
        "confidence_interval": list(est.confidence_interval) if est else None,
        "evaluations": len(g),
        "n_failing": len(failing),
        "n_failed_runs": int(n_failed_runs),
        "algorithm": settings.get("algorithm"),
        "settings": settings,
        "levels": estimate_doc["levels"] if estimate_doc else [],
        "proposal": estimate_doc["proposal"] if estimate_doc else None,
        "batch_sizes": estimate_doc["batch_sizes"] if estimate_doc else [],
        "from_falsify": (
            None if start is None else {"directory": str(from_falsify), "points": len(start)}
        ),
        "worst": failing[0] if failing else None,
        "failing": failing,
        "samples": {
            "keys": keys,
            "x": x.tolist(),
            "g": g.tolist(),
            "level": levels,
            "status": samples["status"],
        },
    }
    return doc


def _write_failing(scenario: Scenario, out: Path, law: str, doc: dict[str, Any]) -> None:
    """Write each failing case (the worst :data:`MAX_FAILING_FILES`) as a runnable scenario."""
    folder = out / FAILING_DIR
    for k, case in enumerate(doc["failing"]):
        if k >= MAX_FAILING_FILES:
            break
        data = runnable_scenario(scenario, case["values"], case["seed"], [law])
        data["name"] = f"{scenario.name}_eval_{case['evaluation']}"
        data["description"] = (
            f"failing case of harness reliability (evaluation {case['evaluation']}): "
            f"{case['reason']}"
        )
        folder.mkdir(parents=True, exist_ok=True)
        name = f"eval_{case['evaluation']:06d}.toml"
        header = (
            f"A failing case found by `harness reliability` on {scenario.path} for {law}:\n"
            f"limit-state value {case['robustness']:.6g} ({case['binding']}), evaluation "
            f"{case['evaluation']}. `harness run` on this file flies it again."
        )
        write_toml(folder / name, data, header=header)
        case["file"] = f"{FAILING_DIR}/{name}"
        if k == 0:
            write_toml(out / "worst.toml", data, header=header)


def exit_code(doc: Mapping[str, Any], max_p_fail: float | None) -> int:
    """0: an estimate, and its upper confidence bound <= `max_p_fail` if given; else 1."""
    if doc.get("status") != "ok":
        return 1
    if max_p_fail is None:
        return 0
    return 0 if float(doc["confidence_interval"][1]) <= max_p_fail else 1


def format_reliability(doc: Mapping[str, Any], max_p_fail: float | None = None) -> str:
    """A few lines: the estimate, its interval, the evaluations, the failing cases."""
    name = doc["scenario"]["name"]
    lines = [
        f"{name}: {doc['method']} ({doc['algorithm'] or 'n/a'}) for {doc['law']}, "
        f"{doc['evaluations']}/{doc['budget']} evaluations, requirements "
        f"{', '.join(doc['requirements']['ids'])}",
    ]
    if doc["status"] == "ok":
        lo, hi = doc["confidence_interval"]
        lines.append(
            f"P(fail) = {doc['probability']:.4g}  (CoV {doc['coefficient_of_variation']:.3g}; "
            f"{100 * doc['confidence_level']:.0f} % interval [{lo:.3g}, {hi:.3g}])"
        )
        for k, lv in enumerate(doc["levels"]):
            lines.append(
                f"  level {k}: threshold {lv['threshold']: .4g}  P {lv['probability']:.4g}  "
                f"CoV {lv['coefficient_of_variation']:.3g}"
            )
    else:
        lines.append(f"no estimate: {doc['message']}")
    lines.append(
        f"{doc['n_failing']} failing evaluations ({doc['n_failed_runs']} failed runs)"
        + (
            f"; worst {doc['worst']['robustness']:.4g}: {doc['worst']['reason']}"
            if doc["worst"]
            else ""
        )
    )
    for e in doc["inputs"]:
        trunc = f", truncated to {e['truncated_to']}" if e["truncated_to"] else ""
        lines.append(f"  {e['key']:28s} {e['dist']:9s} importance {e['importance']:.3f}{trunc}")
    if max_p_fail is not None:
        ok = exit_code(doc, max_p_fail) == 0
        lines.append(
            f"--max-p-fail {max_p_fail:g}: {'met' if ok else 'NOT met'} "
            "(by the upper bound of the interval)"
        )
    return "\n".join(lines)
