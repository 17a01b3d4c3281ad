"""``harness sensitivity``: which dispersed keys drive the terminal errors, q_max and robustness.

Global sensitivity indices with SALib over the ``[campaign.dispersions]`` box, each key
uniform over its range ends (a normal: mean -/+ 3 std):

- ``morris``: Morris elementary effects (``samples`` trajectories of d + 1 points, 4 levels):
  ``mu_star`` (mean |effect|, in the output's unit), ``mu``, ``sigma``, ``mu_star_conf``;
  screening for many keys.
- ``sobol``: Saltelli sampling (``samples`` base points, ``samples (d + 2)`` runs) and
  Sobol' first-order and total indices ``S1``, ``ST`` with their confidence half-widths
  ``S1_conf``, ``ST_conf``; for few keys (``samples`` a power of two).

The outputs are the summary's own: ``dh_m``, ``dv_mps``, ``dgamma_deg`` (absolute values),
``q_max_kpa`` and ``robustness``. Every evaluation flies the same noise seed (the study
seed, default the scenario's ``seed``), so the indices measure the dispersed keys, not the
sensor noise. A failed run has robustness ``FAILED_ROBUSTNESS`` and no other outputs: an
output with a failed run gets NaN indices (``n_failed`` says how many).

Before anything flies, the evaluation count (``samples (d + 1)`` for Morris, ``samples
(d + 2)`` for Sobol', plus the last-digit test) is held to the campaign's limits, and the box is
checked (:func:`harness.studies.domain.study_box`; ``--clip`` cuts a key to the values
accepted). The box centre gets the last-digit test (:mod:`harness.studies.last_digit`): a
one-ulp and a 1e-10 change there against two more noise seeds; ``last_digit`` and ``notes``
say when the indices measure last-digit chaos as much as the keys.

Writes ``DIR/sensitivity.json``: ``kind = "sensitivity"``, ``method`` (morris/sobol),
``guidance_method``, ``samples``, ``evaluations``, ``keys`` and ``outputs``
{output: {key: {index: value}}}.
"""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from harness.config.dispersions import case_seed
from harness.config.scenario import Scenario, bounds_dict
from harness.errors import ScenarioError
from harness.results.io import write_json
from harness.run.options import ExecutionOptions
from harness.studies.domain import Domain, study_box
from harness.studies.engine import (
    OUTPUTS,
    Evaluation,
    Evaluator,
    StudyError,
    box_ends,
    check_size,
    law_under_test,
    open_study,
    output_values,
)
from harness.studies.last_digit import last_digit_search, note, nudges

__all__ = ["SA_METHODS", "run_sensitivity", "sample_points", "indices", "format_sensitivity"]

log = logging.getLogger(__name__)

#: The methods of ``--method``.
SA_METHODS = ("morris", "sobol")
MORRIS_LEVELS = 4
#: The index each method ranks the keys by.
RANK_INDEX = {"morris": "mu_star", "sobol": "ST"}


def _problem(ends: dict[str, tuple[float, float]]) -> dict[str, Any]:
    return {"num_vars": len(ends), "names": list(ends), "bounds": [list(v) for v in ends.values()]}


def sample_points(method: str, ends: dict[str, tuple[float, float]], samples: int, seed: int):
    """The SALib sample over the box: shape (n, d), file units."""
    problem = _problem(ends)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Saltelli's "n should be a power of 2" is advice
        if method == "morris":
            from SALib.sample import morris

            return morris.sample(problem, samples, num_levels=MORRIS_LEVELS, seed=seed)
        from SALib.sample import sobol

        return sobol.sample(problem, samples, calc_second_order=False, seed=seed)


def indices(
    method: str, ends: dict[str, tuple[float, float]], x: np.ndarray, y: np.ndarray, seed: int
) -> dict[str, dict[str, float]]:
    """SALib's indices of one output `y` (shape (n,)) at the sample `x`: {key: {index: v}}."""
    problem = _problem(ends)
    keys = problem["names"]
    if not np.all(np.isfinite(y)):
        names = (
            ("mu_star", "mu", "sigma", "mu_star_conf")
            if method == "morris"
            else ("S1", "ST", "S1_conf", "ST_conf")
        )
        return {k: dict.fromkeys(names, float("nan")) for k in keys}
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        if method == "morris":
            from SALib.analyze import morris

            res = morris.analyze(
                problem, x, y, num_levels=MORRIS_LEVELS, num_resamples=200, seed=seed
            )
            names = ("mu_star", "mu", "sigma", "mu_star_conf")
        else:
            from SALib.analyze import sobol

            res = sobol.analyze(problem, y, calc_second_order=False, num_resamples=200, seed=seed)
            names = ("S1", "ST", "S1_conf", "ST_conf")
    return {k: {n: float(res[n][j]) for n in names} for j, k in enumerate(keys)}


def _checked_inputs(
    scenario: Scenario,
    method: str,
    samples: int | None,
    guidance_method: str | None,
    seed: int | None,
    last_digit: bool,
) -> tuple[int, dict[str, tuple[float, float]], str, str, int]:
    """Check the arguments and the evaluation count before anything is sampled.

    Returns the sample count, the raw box ends, the count line to announce, the law flown
    and the seed.
    """
    if method not in SA_METHODS:
        raise StudyError(f"--method: expected one of {', '.join(SA_METHODS)}, got {method!r}")
    samples = samples if samples is not None else (10 if method == "morris" else 64)
    if samples < 2:
        raise StudyError(f"--samples: expected an integer >= 2, got {samples}")
    raw = box_ends(scenario)
    if len(raw) < 2:
        raise ScenarioError(
            scenario.path,
            None,
            f"sensitivity needs at least 2 dispersed keys, got {len(raw)}",
            table="campaign.dispersions",
        )
    d = len(raw)
    per = d + 1 if method == "morris" else d + 2
    probe_runs = 5 if last_digit else 0
    how = f"{samples} samples x {per} ({method}, {d} keys)"
    how += f" + {probe_runs} (last digit)" if probe_runs else ""
    count = check_size(scenario, "sensitivity", samples * per + probe_runs, how)  # before sampling
    law = law_under_test(scenario, guidance_method)
    seed = scenario.seed if seed is None else int(seed)
    if seed < 0:
        raise StudyError(f"--seed: expected an integer >= 0, got {seed}")
    return samples, raw, count, law, seed


def _centre_probe(
    ev: Evaluator, ends: dict[str, tuple[float, float]], seed: int, law: str
) -> dict[str, Any]:
    """The last-digit test at the box centre: nudged toward the upper ends, and two more seeds."""
    keys = list(ends)
    centre = {k: 0.5 * (lo + hi) for k, (lo, hi) in ends.items()}
    moved = {k: nudges(v, ends[k][1] - ends[k][0], ends[k][1]) for k, v in centre.items()}
    pairs = [
        (centre, {k: (moved[k][j] if j < len(moved[k]) else centre[k]) for k in keys})
        for j in range(max(len(m) for m in moved.values()))
    ]
    spread = [case_seed(seed, j) for j in (1, 2)]
    (probe,) = ev.drive([last_digit_search(pairs, seed, law, spread)])
    return probe


def _indices_of_outputs(
    method: str,
    ends: dict[str, tuple[float, float]],
    x: np.ndarray,
    outcomes: Sequence[Any],
    seed: int,
) -> dict[str, Any]:
    """Per output of :data:`OUTPUTS`, the sensitivity indices of the outcomes at `x`."""
    table = [output_values(o) for o in outcomes]
    outputs = {}
    for name in OUTPUTS:
        y = np.array([t[name] for t in table], dtype=float)
        outputs[name] = indices(method, ends, x, y, seed % 2**32)
    return outputs


def run_sensitivity(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    method: str = "morris",
    samples: int | None = None,
    guidance_method: str | None = None,
    seed: int | None = None,
    clip: bool = False,
    last_digit: bool = True,
    options: ExecutionOptions | None = None,
    announce: Callable[[str], None] | None = None,
    requirements: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Global sensitivity of one method over the dispersion box; writes ``sensitivity.json``.

    Parameters
    ----------
    method : str
        ``"morris"`` or ``"sobol"``.
    samples : int, optional
        Morris trajectories (default 10) or Saltelli base points (default 64).
    guidance_method : str, optional
        The law flown (default ``proposed`` if the scenario runs it, else its first method).
    seed : int, optional
        Sampler seed and the noise seed of every run (default: the scenario's ``seed``).
    clip : bool
        Cut a box key that reaches refused values to the values accepted (``--clip``).
    last_digit : bool
        Run the last-digit test at the box centre (5 runs).
    announce : callable, optional
        ``announce(line)`` for the lines to show before the study starts; default: the log.
    requirements : sequence of str, optional
        The requirement ids a value must hold (``--requirement``); default every
        fail-severity requirement of the scenario's set.

    Returns
    -------
    dict
        The content of ``sensitivity.json``.
    """
    samples, raw, count, law, seed = _checked_inputs(
        scenario, method, samples, guidance_method, seed, last_digit
    )
    domain = Domain(scenario)
    box = study_box(scenario, domain, raw, clip=clip)
    ends = box.ends
    x = sample_points(method, ends, samples, seed % 2**32)  # SALib seeds numpy's legacy way
    keys = list(ends)
    settings = {
        "kind": "sensitivity",
        "method": method,
        "guidance_method": law,
        "samples": samples,
        "seed": seed,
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
    outcomes = ev.evaluate(
        [Evaluation.of(dict(zip(keys, row.tolist(), strict=True)), seed, law) for row in x]
    )
    probe = _centre_probe(ev, ends, seed, law) if last_digit else None
    n_failed = sum(o.row.get("status") != "ok" for o in outcomes)
    outputs = _indices_of_outputs(method, ends, x, outcomes, seed)
    doc = {
        "kind": "sensitivity",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "requirement_set": ev.settings["requirement_set"],
        "method": method,
        "guidance_method": law,
        "samples": samples,
        "seed": seed,
        "evaluations": len(outcomes),
        "n_failed": n_failed,
        "keys": keys,
        "box": settings["box"],
        "clipped": box.clipped,
        "rank_index": RANK_INDEX[method],
        "outputs": outputs,
        "last_digit": probe,
        "notes": [t for t in [note(f"{law} at the box centre", probe)] if t],
    }
    write_json(Path(out_dir) / "sensitivity.json", doc)
    return doc


def format_sensitivity(doc: dict[str, Any], top: int = 5) -> str:
    """Per output, the keys ranked by ``mu_star`` (Morris) or ``ST`` (Sobol')."""
    idx = doc["rank_index"]
    lines = [
        f"{doc['scenario']['name']}: {doc['method']} indices of {doc['guidance_method']}, "
        f"{doc['evaluations']} evaluations ({doc['n_failed']} failed), ranked by {idx}"
    ]
    for name, per_key in doc["outputs"].items():
        ranked = sorted(
            per_key.items(),
            key=lambda kv: -kv[1][idx] if math.isfinite(kv[1][idx]) else math.inf,
        )
        shown = ", ".join(f"{k} {v[idx]:.3g}" for k, v in ranked[:top])
        lines.append(f"  {name:12s} {shown}")
    for key, c in (doc.get("clipped") or {}).items():
        lines.append(f"note: {key}: sampled over [{c['to'][0]:.10g}, {c['to'][1]:.10g}] (--clip)")
    for text in doc.get("notes") or ():
        lines.append(f"note: {text}")
    return "\n".join(lines)
