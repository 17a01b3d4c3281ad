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

Writes ``DIR/falsify.json`` (``kind = "falsify"``, ``method``, ``optimizer``, ``budget``,
``evaluations``, ``worst`` {``robustness``, ``binding``, ``within_bounds``, ``values``,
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
from harness.studies.engine import (
    Evaluation,
    Evaluator,
    Outcome,
    Search,
    StudyError,
    box_ends,
    law_under_test,
    runnable_scenario,
)

__all__ = ["OPTIMIZERS", "cma_search", "de_search", "run_falsify"]

log = logging.getLogger(__name__)

#: The optimisers of ``--optimizer``.
OPTIMIZERS = ("cma", "de")
CMA_SIGMA0 = 0.3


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
    """
    import cma

    opts = {
        "bounds": [0.0, 1.0],
        "seed": seed + 1,  # cma reads 0 as "seed from the clock"
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
        "tolx": 1e-6,
    }
    es = cma.CMAEvolutionStrategy(np.full(d, 0.5), CMA_SIGMA0, opts)
    done: list[Outcome] = []
    restarts = 0
    while len(done) < budget:
        xs = es.ask()
        take = xs[: budget - len(done)]
        outcomes = yield [evaluation(np.asarray(x), len(done) + j) for j, x in enumerate(take)]
        done.extend(outcomes)
        if len(take) < len(xs):
            break
        es.tell(xs, [o.robustness for o in outcomes])
        if es.stop():  # converged before the budget: restart from the best, fresh step
            restarts += 1
            xbest = np.clip(es.result.xbest, 0.0, 1.0)
            es = cma.CMAEvolutionStrategy(xbest, CMA_SIGMA0, {**opts, "seed": seed + 1 + restarts})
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


def run_falsify(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    method: str | None = None,
    budget: int = 200,
    optimizer: str = "cma",
    seed: int | None = None,
    lhs_baseline: bool = False,
    options: ExecutionOptions | None = None,
) -> dict[str, Any]:
    """Falsify one method over the scenario's dispersion box (see the module docstring).

    Returns
    -------
    dict
        The content of ``falsify.json``.

    Raises
    ------
    HarnessError
        No ``[campaign.dispersions]``, ``budget < 2``, an unknown optimiser, or a study
        directory that cannot be used.
    """
    if optimizer not in OPTIMIZERS:
        raise StudyError(f"--optimizer: expected one of {', '.join(OPTIMIZERS)}, got {optimizer!r}")
    if budget < 2:
        raise StudyError(f"--budget: expected an integer >= 2, got {budget}")
    ends = box_ends(scenario)
    if not ends:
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
    keys = list(ends)
    lo = np.array([ends[k][0] for k in keys])
    hi = np.array([ends[k][1] for k in keys])

    def evaluation(u: np.ndarray, i: int) -> Evaluation:
        x = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        return Evaluation.of(dict(zip(keys, x.tolist(), strict=True)), case_seed(seed, i), method)

    settings = {
        "kind": "falsify",
        "method": method,
        "optimizer": optimizer,
        "budget": budget,
        "seed": seed,
        "lhs_baseline": lhs_baseline,
        "box": {k: list(v) for k, v in ends.items()},
    }
    ev = Evaluator(
        scenario,
        out_dir,
        settings,
        options=options,
    )
    search = (cma_search if optimizer == "cma" else de_search)(len(keys), budget, seed, evaluation)
    searches: list[Search] = [search]
    if lhs_baseline:
        searches.append(_lhs(scenario, budget, method))
    found = ev.drive(searches)
    outcomes: list[Outcome] = found[0]
    trace, best = [], float("inf")
    for i, o in enumerate(outcomes):
        best = min(best, o.robustness)
        trace.append({"evaluation": i, "robustness": o.robustness, "best": best})
    i_worst = int(np.argmin([o.robustness for o in outcomes]))
    worst = _summary(outcomes[i_worst], i_worst, keys)
    doc: dict[str, Any] = {
        "kind": "falsify",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "method": method,
        "optimizer": optimizer,
        "budget": budget,
        "seed": seed,
        "box": settings["box"],
        "evaluations": len(outcomes),
        "n_outside": sum(not o.passed for o in outcomes),
        "worst": worst,
        "trace": trace,
        "baseline": None,
    }
    if lhs_baseline:
        base: list[Outcome] = found[1]
        j = int(np.argmin([o.robustness for o in base]))
        doc["baseline"] = {
            "sampler": "lhs",
            "cases": len(base),
            "n_outside": sum(not o.passed for o in base),
            "worst": _summary(base[j], j, keys),
            "best_so_far": np.minimum.accumulate([o.robustness for o in base]).tolist(),
        }
    out = Path(out_dir)
    write_json(out / "falsify.json", doc)
    data = runnable_scenario(scenario, worst["values"], worst["seed"], [method])
    data["description"] = f"worst case of harness falsify ({optimizer}, {budget} evaluations)"
    write_toml(
        out / "worst.toml",
        data,
        header=(
            f"The worst case found by `harness falsify` on {scenario.path} for {method}:\n"
            f"robustness {worst['robustness']:.6g} ({worst['binding']}), evaluation "
            f"{worst['evaluation']} of {len(outcomes)}. `harness run` on this file flies it again."
        ),
    )
    return doc


def format_falsify(doc: dict[str, Any]) -> str:
    """A few lines: the worst case found, and the LHS baseline when there is one."""
    w = doc["worst"]
    lines = [
        f"{doc['scenario']['name']}: {doc['optimizer']} over {len(w['values'])} keys, "
        f"{doc['evaluations']}/{doc['budget']} evaluations of {doc['method']}",
        f"worst robustness {w['robustness']:.6g} ({w['binding']}), "
        f"{'within' if w['within_bounds'] else 'OUTSIDE'} Table 1; q_max "
        f"{w['q_max_kpa'] if w['q_max_kpa'] is not None else float('nan'):.4g} kPa; "
        f"{doc['n_outside']} evaluations outside",
    ]
    for k, v in w["values"].items():
        lines.append(f"  {k:40s} {v: .6g}")
    if doc.get("baseline"):
        b = doc["baseline"]["worst"]
        verdict = "no higher" if w["robustness"] <= b["robustness"] else "HIGHER"
        lines.append(
            f"LHS baseline of {doc['baseline']['cases']} cases: worst robustness "
            f"{b['robustness']:.6g} ({b['binding']}); the falsifier's is {verdict}"
        )
    return "\n".join(lines)
