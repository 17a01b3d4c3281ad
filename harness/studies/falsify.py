"""``harness falsify``: search a dispersion box for the case of lowest robustness.

The box is the scenario's ``[campaign.dispersions]``, each key over its range ends (a normal:
mean -/+ 3 std), searched in unit coordinates by CMA-ES (the ``cma`` package, bounded to the
box, from its centre with step 0.3) or scipy's differential evolution (Latin-hypercube start,
deferred updating), within a budget of evaluations. Each population is one batch of the
campaign engine, so ``--workers`` and Dask apply. Evaluation i flies the seed
``case_seed(S, i)`` (``--seed S``, default ``[campaign] seed``), so the noise is part of the
search as in a campaign, and a resumed search replays exactly.

With ``lhs_baseline`` the study also flies the Latin-hypercube campaign of as many cases
(:func:`harness.run.campaign.build_cases`: the same cases and seeds as ``harness campaign
--samples BUDGET``) and records its worst robustness beside the falsifier's.

Before anything flies, the box is checked (:func:`harness.studies.domain.study_box`): a key whose
range reaches a value the scenario refuses (a ``normal`` whose mean +/- 3 std passes a physical
limit) is refused with exit 2, or with ``--clip`` cut to the values accepted (``clipped`` in
the document); every point is checked again before it flies. The evaluation count (the budget,
twice with the baseline, plus the last-digit test) is held to the campaign's limits. A seed of
any size works (the CMA-ES sampler takes it modulo 2^32 - 2), and a box of one key is searched
by CMA-ES in two dimensions, the second ignored.

``expectation_met`` is false when the law is expected within Table 1 (``[expect]``) and an
evaluation is outside it: ``harness falsify`` then exits 1. The worst case gets the last-digit
test (:mod:`harness.studies.last_digit`: its values moved toward the box centre by one unit in
the last place and by 1e-10 of the box, and two more noise seeds): ``last_digit`` and a note.

Writes ``DIR/falsify.json`` (``kind = "falsify"``, ``method``, ``optimizer``, ``budget``,
``evaluations``, ``expectation``, ``expectation_met``, ``clipped``, ``last_digit``, ``notes``,
``worst`` {``robustness``, ``binding``, ``within_bounds``, ``values``,
``seed``, ``evaluation``, ``reason``}, ``trace`` [{``evaluation``, ``robustness``,
``best``}], ``baseline``) and ``DIR/worst.toml``, a scenario of the worst case that
``harness run`` flies to the same robustness.
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from harness.config.dispersions import case_seed
from harness.config.scenario import Scenario, bounds_dict
from harness.config.toml_writer import write_toml
from harness.errors import ScenarioError
from harness.results.io import write_json
from harness.run.options import ExecutionOptions
from harness.studies.domain import Domain, study_box
from harness.studies.engine import (
    Evaluation,
    Evaluator,
    Outcome,
    Search,
    StudyError,
    box_ends,
    check_size,
    law_under_test,
    open_study,
    runnable_scenario,
)
from harness.studies.last_digit import last_digit_search, note, nudges
from harness.studies.numbers import near_bound, significant

__all__ = ["OPTIMIZERS", "cma_search", "de_search", "format_falsify", "run_falsify"]

log = logging.getLogger(__name__)

#: The optimisers of ``--optimizer``.
OPTIMIZERS = ("cma", "de")
CMA_SIGMA0 = 0.3
#: The CMA-ES sampler's seeds run over 1 .. 2^32 - 2 (numpy's legacy seeding; 0 is the clock).
_CMA_SEEDS = 2**32 - 2
#: Noise seeds of the last-digit test besides the worst case's own.
LAST_DIGIT_SEEDS = 2


def _cma_seed(seed: int, restarts: int = 0) -> int:
    """The CMA-ES sampler's seed: ``seed + 1 + restarts`` for seeds below 2^32 - 2, any seed."""
    return (int(seed) + restarts) % _CMA_SEEDS + 1


def cma_search(d: int, budget: int, seed: int, evaluation: Callable[[np.ndarray, int], Any]):
    """CMA-ES over the unit box [0, 1]^d (a :data:`~harness.studies.engine.Search`).

    Parameters
    ----------
    d : int
        Dimensions.
    budget : int
        Most evaluations.
    seed : int
        Seed of the CMA-ES sampler.
    evaluation : callable
        ``evaluation(u, i)``: the evaluation of unit point `u` (shape (d,)) as the i-th.

    Returns
    -------
    list of Outcome
        Every outcome, in evaluation order.

    Notes
    -----
    CMA-ES needs two dimensions at least: a box of one key is searched in two, the second
    coordinate ignored.
    """
    import cma

    dim = max(d, 2)
    opts = {
        "bounds": [0.0, 1.0],
        "seed": _cma_seed(seed),  # cma reads 0 as "seed from the clock"
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
        "tolx": 1e-6,
    }
    es = cma.CMAEvolutionStrategy(np.full(dim, 0.5), CMA_SIGMA0, opts)
    done: list[Outcome] = []
    restarts = 0
    while len(done) < budget:
        xs = es.ask()
        take = xs[: budget - len(done)]
        outcomes = yield [evaluation(np.asarray(x)[:d], len(done) + j) for j, x in enumerate(take)]
        done.extend(outcomes)
        if len(take) < len(xs):
            break
        es.tell(xs, [o.robustness for o in outcomes])
        if es.stop():  # converged before the budget: restart from the best, fresh step
            restarts += 1
            xbest = np.clip(es.result.xbest, 0.0, 1.0)
            es = cma.CMAEvolutionStrategy(
                xbest, CMA_SIGMA0, {**opts, "seed": _cma_seed(seed, restarts)}
            )
    return done


class _BudgetSpent(Exception):
    pass


def de_search(d: int, budget: int, seed: int, evaluation: Callable[[np.ndarray, int], Any]):
    """Differential evolution (scipy) over the unit box (a :data:`~harness.studies.engine.Search`).

    scipy drives the loop, so it runs in a thread whose vectorised objective hands each
    population to this generator and waits for the outcomes. Same parameters and return as
    :func:`cma_search`.
    """
    from scipy.optimize import differential_evolution

    asks: queue.Queue = queue.Queue()
    answers: queue.Queue = queue.Queue()
    done: list[Outcome] = []
    count = [0]

    def objective(x: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(x.T) if x.ndim == 2 else x[None, :]
        left = budget - count[0]
        if left <= 0:
            raise _BudgetSpent
        take = pts[:left]
        asks.put(take)
        values = answers.get()
        if values is None:
            raise _BudgetSpent
        count[0] += len(take)
        if len(take) < len(pts):
            raise _BudgetSpent
        return np.asarray(values)

    def worker() -> None:
        try:
            differential_evolution(
                objective,
                [(0.0, 1.0)] * d,
                popsize=max(2, int(np.ceil(16 / d))),
                maxiter=10**6,
                tol=0.0,
                atol=0.0,
                init="latinhypercube",
                polish=False,
                updating="deferred",
                vectorized=True,
                rng=seed,
            )
        except _BudgetSpent:
            pass
        except BaseException as exc:  # noqa: BLE001 - handed to the generator
            asks.put(exc)
            return
        asks.put(None)

    thread = threading.Thread(target=worker, daemon=True)
    thread.start()
    try:
        while True:
            pts = asks.get()
            if pts is None:
                break
            if isinstance(pts, BaseException):
                raise pts
            outcomes = yield [evaluation(p, len(done) + j) for j, p in enumerate(pts)]
            done.extend(outcomes)
            answers.put([o.robustness for o in outcomes])
    finally:
        if thread.is_alive():
            answers.put(None)
            thread.join(timeout=5)
    return done


def _lhs(scenario: Scenario, budget: int, method: str):
    from harness.run.campaign import build_cases

    cases = build_cases(scenario, budget)
    batch = [Evaluation.of(cases.row(i), int(cases.seeds[i]), method) for i in range(len(cases))]
    return (yield batch)


def _summary(o: Outcome, index: int, keys: Sequence[str]) -> dict[str, Any]:
    values = dict(o.evaluation.values)
    return {
        "robustness": o.robustness,
        "binding": o.binding,
        "within_bounds": o.passed,
        "values": {k: values[k] for k in keys},
        "seed": o.evaluation.seed,
        "evaluation": index,
        "reason": o.reason,
        "q_max_kpa": o.row.get("q_max_kpa"),
        "terminal": o.row.get("terminal"),
    }


def _checked_inputs(
    scenario: Scenario,
    method: str | None,
    budget: int,
    optimizer: str,
    seed: int | None,
    lhs_baseline: bool,
    last_digit: bool,
) -> tuple[str, int, dict[str, tuple[float, float]], str]:
    """Check the arguments and the evaluation count before anything is drawn.

    Returns the method, the seed, the raw box ends and the count line to announce.
    """
    if optimizer not in OPTIMIZERS:
        raise StudyError(f"--optimizer: expected one of {', '.join(OPTIMIZERS)}, got {optimizer!r}")
    if budget < 2:
        raise StudyError(f"--budget: expected an integer >= 2, got {budget}")
    raw = box_ends(scenario)
    if not raw:
        raise ScenarioError(
            scenario.path,
            None,
            "no dispersed keys: falsify searches this box",
            table="campaign.dispersions",
        )
    method = law_under_test(scenario, method)
    seed = scenario.campaign.seed if seed is None else int(seed)
    if seed < 0:
        raise StudyError(f"--seed: expected an integer >= 0, got {seed}")
    probe_runs = (2 + LAST_DIGIT_SEEDS) if last_digit else 0
    n = budget * (2 if lhs_baseline else 1) + probe_runs
    how = f"budget {budget}" + (" x 2 (LHS baseline)" if lhs_baseline else "")
    how += f" + {probe_runs} (last digit)" if probe_runs else ""
    count = check_size(scenario, "falsify", n, how)  # before anything is drawn
    return method, seed, raw, count


def _unit_evaluation(
    ends: dict[str, tuple[float, float]], seed: int, method: str
) -> Callable[[np.ndarray, int], Evaluation]:
    """``evaluation(u, i)``: the point of unit coordinates `u` in the box, flying seed i."""
    keys = list(ends)
    lo = np.array([ends[k][0] for k in keys])
    hi = np.array([ends[k][1] for k in keys])

    def evaluation(u: np.ndarray, i: int) -> Evaluation:
        x = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        return Evaluation.of(dict(zip(keys, x.tolist(), strict=True)), case_seed(seed, i), method)

    return evaluation


def _last_digit_probe(
    ev: Evaluator,
    worst: dict[str, Any],
    ends: dict[str, tuple[float, float]],
    seed: int,
    budget: int,
    method: str,
) -> dict[str, Any]:
    """The last-digit test of the worst case: nudged toward the box centre, and more seeds."""
    keys = list(ends)
    values = worst["values"]
    moved = {
        k: nudges(values[k], ends[k][1] - ends[k][0], 0.5 * (ends[k][0] + ends[k][1])) for k in keys
    }
    pairs = [
        (values, {k: (moved[k][j] if j < len(moved[k]) else values[k]) for k in keys})
        for j in range(max(len(m) for m in moved.values()))
    ]
    spread = [case_seed(seed, budget + j) for j in range(LAST_DIGIT_SEEDS)]
    (probe,) = ev.drive([last_digit_search(pairs, worst["seed"], method, spread)])
    return probe


def _falsify_document(
    scenario: Scenario,
    settings: dict[str, Any],
    requirement_set: Any,
    outcomes: list[Outcome],
    worst: dict[str, Any],
    probe: dict[str, Any] | None,
    base: list[Outcome] | None,
) -> dict[str, Any]:
    """The content of ``falsify.json`` from the settings and the outcomes flown."""
    method = settings["method"]
    keys = list(settings["box"])
    trace, best = [], float("inf")
    for i, o in enumerate(outcomes):
        best = min(best, o.robustness)
        trace.append({"evaluation": i, "robustness": o.robustness, "best": best})
    expectation = scenario.expect.of(method)
    n_outside = sum(not o.passed for o in outcomes)
    met = {
        "within": n_outside == 0,
        "outside": not worst["within_bounds"],
        "any": True,
    }.get(expectation, n_outside == 0)
    doc: dict[str, Any] = {
        "kind": "falsify",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "requirement_set": requirement_set,
        "method": method,
        "optimizer": settings["optimizer"],
        "budget": settings["budget"],
        "seed": settings["seed"],
        "box": settings["box"],
        "clipped": settings["clipped"],
        "evaluations": len(outcomes),
        "n_outside": n_outside,
        "expectation": expectation,
        "expectation_met": met,
        "worst": worst,
        "trace": trace,
        "baseline": None,
        "last_digit": probe,
        "notes": [t for t in [note(f"the worst case of {method}", probe)] if t],
    }
    if base is not None:
        j = int(np.argmin([o.robustness for o in base]))
        doc["baseline"] = {
            "sampler": "lhs",
            "cases": len(base),
            "n_outside": sum(not o.passed for o in base),
            "worst": _summary(base[j], j, keys),
            "best_so_far": np.minimum.accumulate([o.robustness for o in base]).tolist(),
        }
    return doc


def _write_falsify(scenario: Scenario, out: Path, doc: dict[str, Any]) -> None:
    """Write ``falsify.json`` and ``worst.toml``, a scenario of the worst case."""
    worst, method = doc["worst"], doc["method"]
    write_json(out / "falsify.json", doc)
    data = runnable_scenario(scenario, worst["values"], worst["seed"], [method])
    data["description"] = (
        f"worst case of harness falsify ({doc['optimizer']}, {doc['budget']} evaluations)"
    )
    write_toml(
        out / "worst.toml",
        data,
        header=(
            f"The worst case found by `harness falsify` on {scenario.path} for {method}:\n"
            f"robustness {worst['robustness']:.6g} ({worst['binding']}), evaluation "
            f"{worst['evaluation']} of {doc['evaluations']}. `harness run` on this file flies it "
            "again."
        ),
    )


def run_falsify(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    method: str | None = None,
    budget: int = 200,
    optimizer: str = "cma",
    seed: int | None = None,
    lhs_baseline: bool = False,
    clip: bool = False,
    last_digit: bool = True,
    options: ExecutionOptions | None = None,
    announce: Callable[[str], None] | None = None,
    requirements: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Falsify one method over the scenario's dispersion box (see the module docstring).

    Parameters
    ----------
    clip : bool
        Cut a box key that reaches refused values to the values accepted (``--clip``).
    last_digit : bool
        Run the last-digit test of the worst case (2 + ``LAST_DIGIT_SEEDS`` runs).
    announce : callable, optional
        ``announce(line)`` for the lines to show before the study starts; default: the log.
    requirements : sequence of str, optional
        The requirement ids a value must hold (``--requirement``); default every
        fail-severity requirement of the scenario's set.

    Returns
    -------
    dict
        The content of ``falsify.json``.

    Raises
    ------
    HarnessError
        No ``[campaign.dispersions]``, ``budget < 2``, an unknown optimiser, a box reaching
        refused values, more evaluations than a study accepts, or a study directory that
        cannot be used.
    """
    method, seed, raw, count = _checked_inputs(
        scenario, method, budget, optimizer, seed, lhs_baseline, last_digit
    )
    domain = Domain(scenario)
    box = study_box(scenario, domain, raw, clip=clip)
    ends = box.ends
    settings = {
        "kind": "falsify",
        "method": method,
        "optimizer": optimizer,
        "budget": budget,
        "seed": seed,
        "lhs_baseline": lhs_baseline,
        "box": {k: list(v) for k, v in ends.items()},
        "clipped": box.clipped,
    }
    ev = open_study(
        scenario,
        out_dir,
        settings,
        domain=domain,
        options=options,
        count=count,
        notices=box.notices,
        last_digit=last_digit,
        requirements=requirements,
        announce=announce,
        logger=log,
    )
    evaluation = _unit_evaluation(ends, seed, method)
    search = (cma_search if optimizer == "cma" else de_search)(len(ends), budget, seed, evaluation)
    searches: list[Search] = [search]
    if lhs_baseline:
        searches.append(_lhs(scenario, budget, method))
    found = ev.drive(searches)
    outcomes: list[Outcome] = found[0]
    i_worst = int(np.argmin([o.robustness for o in outcomes]))
    worst = _summary(outcomes[i_worst], i_worst, list(ends))
    probe = _last_digit_probe(ev, worst, ends, seed, budget, method) if last_digit else None
    base: list[Outcome] | None = found[1] if lhs_baseline else None
    doc = _falsify_document(
        scenario, settings, ev.settings["requirement_set"], outcomes, worst, probe, base
    )
    _write_falsify(scenario, Path(out_dir), doc)
    return doc


def _against_bounds(w: dict[str, Any], bounds: dict[str, float]) -> str:
    """The worst case's judged numbers, each next to its bound with the digits that matter."""
    if w.get("q_max_kpa") is None or not w.get("terminal"):
        return "the run failed"
    q_limit = bounds["q_max_kpa"]
    parts = [f"q_max {near_bound(w['q_max_kpa'], q_limit, 'kPa')} (<= {q_limit:g})"]
    terms = (("dh_m", "dh", "m"), ("dv_mps", "dv", "m/s"), ("dgamma_deg", "dgamma", "deg"))
    for key, name, unit in terms:
        x = w["terminal"].get(key)
        if isinstance(x, int | float):
            parts.append(f"|{name}| {near_bound(abs(x), bounds[key], unit)} (<= {bounds[key]:g})")
    return ", ".join(parts)


def format_falsify(doc: dict[str, Any]) -> str:
    """A few lines: the worst case found, and the LHS baseline when there is one.

    Numbers next to their bound are printed with the digits that show which side they are on
    (:func:`harness.studies.numbers.near_bound`).
    """
    w = doc["worst"]
    found = not doc.get("expectation_met", True)
    lines = [
        f"{doc['scenario']['name']}: {doc['optimizer']} over {len(w['values'])} keys, "
        f"{doc['evaluations']}/{doc['budget']} evaluations of {doc['method']}",
        f"worst robustness {near_bound(w['robustness'], 0.0)} ({w['binding']}), "
        f"{'within' if w['within_bounds'] else 'OUTSIDE'} Table 1; "
        f"{doc['n_outside']} evaluations outside",
        f"  {_against_bounds(w, doc['bounds'])}",
    ]
    for k, v in w["values"].items():
        lines.append(f"  {k:40s} {v: .10g}")
    if doc.get("baseline"):
        b = doc["baseline"]["worst"]
        verdict = "no higher" if w["robustness"] <= b["robustness"] else "HIGHER"
        lines.append(
            f"LHS baseline of {doc['baseline']['cases']} cases: worst robustness "
            f"{significant(b['robustness'])} ({b['binding']}); the falsifier's is {verdict}"
        )
    for key, c in (doc.get("clipped") or {}).items():
        lines.append(f"note: {key}: searched over [{c['to'][0]:.10g}, {c['to'][1]:.10g}] (--clip)")
    for text in doc.get("notes") or ():
        lines.append(f"note: {text}")
    if found:
        lines.append(
            f"FALSIFIED: {doc['method']} is expected {doc.get('expectation', 'within')} Table 1; "
            f"{doc['n_outside']} of {doc['evaluations']} evaluations are outside it (exit 1)"
        )
    return "\n".join(lines)
