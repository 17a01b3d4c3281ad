"""``harness margin``: how far each mismatch can go before a method fails Table 1.

Each axis of the scenario's ``[margin]`` table is a 1-D search from the scenario's own value
(or the axis's ``from``) toward ``toward``. A value *fails* when the method fails Table 1
(:func:`harness.results.contract.robustness` < 0, or a failed run) in at least one of the noise
seeds:
the scenario's ``seed`` and ``seeds - 1`` more derived from it
(:func:`harness.config.dispersions.case_seed`), the same at every value (common random numbers).

The search brackets, then bisects: it tests ``from`` (a failure there ends the axis), then
``from + f (toward - from)`` for f = 1/4, 1/2, 1; if even ``toward`` passes, the axis holds
(``first_fail`` null). Otherwise it bisects between the last passing and the first failing
value until they are within the axis's ``tolerance`` (default 1/100 of the range). A value is
tested on the first seed (the point that failed last first, then the others), and on the other
seeds only if that passes. The axis ``box_scale``
scales the whole ``[campaign.dispersions]`` box about its centre (its range ends, a normal's
mean -/+ 3 std): k fails when any of the 2^d corners of the scaled box fails; its ``from``
defaults to 0 (the centre point) and its tolerance to 0.05.

``DIR/margin.json``: ``kind = "margin"``, the scenario, bounds, methods, seeds and per
(axis, method) ``key, method, from, toward, tolerance, last_pass, first_fail, binding, reason,
robustness, evaluations, within_tolerance``; ``binding``, ``reason`` and ``robustness`` are
those of the worst failing evaluation at ``first_fail``. ``DIR/margin.txt`` is the table.
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from harness.config.dispersions import case_seed
from harness.config.scenario import BOX_SCALE, Scenario, bounds_dict, scenario_from_dict
from harness.errors import ScenarioError
from harness.results.io import atomic_write_text, write_json
from harness.run.campaign import case_scenario_dict
from harness.run.options import ExecutionOptions
from harness.studies.engine import Evaluation, Evaluator, Search, StudyError, box_ends

__all__ = [
    "BRACKET_FRACTIONS",
    "MAX_BOX_CORNERS",
    "format_margin",
    "margin_search",
    "run_margin",
    "study_seeds",
]

log = logging.getLogger(__name__)

#: The bracketing steps, as fractions of ``toward - from``.
BRACKET_FRACTIONS = (0.25, 0.5, 1.0)
#: Most corners of a ``box_scale`` axis (2^d): beyond it, the box has too many keys.
MAX_BOX_CORNERS = 256
DEFAULT_BOX_TOLERANCE = 0.05
DEFAULT_RANGE_FRACTION = 0.01


def study_seeds(seed: int, n: int) -> list[int]:
    """The noise seeds of a margin study: the scenario's `seed`, then ``case_seed(seed, i)``."""
    return [int(seed)] + [case_seed(int(seed), i) for i in range(1, n)]


def margin_search(
    points: Callable[[float], list[dict[str, float]]],
    seeds: Sequence[int],
    method: str,
    start: float,
    toward: float,
    tolerance: float,
) -> Search:
    """Bracketing and bisection of one axis for one method (a :data:`Search`).

    Parameters
    ----------
    points : callable
        ``points(x)``: the scenario values to fly at axis value `x` (one dict per box corner,
        or a single dict for a plain key).
    seeds : sequence of int
        The noise seeds; a value fails when any (point, seed) fails.
    method : str
        The guidance method.
    start, toward : float
        The search goes from `start` toward `toward`.
    tolerance : float
        The bisection stops when ``|first_fail - last_pass| <= tolerance``.

    Returns
    -------
    dict
        ``last_pass``, ``first_fail`` (None when `toward` passes), ``binding``, ``reason``,
        ``robustness`` (of the worst failing evaluation at `first_fail`), ``evaluations``
        (distinct evaluations flown) and ``within_tolerance``.
    """
    flown: set[str] = set()
    first = [0]  # the point that failed last: tried first (a box fails at the same corner)

    def test(x: float):
        pts = points(x)
        lead = min(first[0], len(pts) - 1)
        rest = [p for i, p in enumerate(pts) if i != lead]
        stages = [([pts[lead]], seeds[:1]), (rest, seeds[:1]), (pts, list(seeds[1:]))]
        for group, group_seeds in stages:
            batch = [Evaluation.of(p, s, method) for p in group for s in group_seeds]
            if not batch:
                continue
            flown.update(ev.key for ev in batch)
            outcomes = yield batch
            failing = [(o, i) for i, o in enumerate(outcomes) if not o.passed]
            if failing:
                worst, i = min(failing, key=lambda oi: oi[0].robustness)
                first[0] = pts.index(group[i // len(group_seeds)])
                return worst
        return None

    result: dict[str, Any] = {"last_pass": None, "first_fail": None}
    fail = yield from test(start)
    if fail is not None:
        result.update(first_fail=start, fail=fail)
    else:
        lo, hi, hi_fail = start, None, None
        for f in BRACKET_FRACTIONS:
            x = toward if f == 1.0 else start + f * (toward - start)  # toward exactly
            fail = yield from test(x)
            if fail is None:
                lo = x
            else:
                hi, hi_fail = x, fail
                break
        while hi is not None and abs(hi - lo) > tolerance:
            mid = 0.5 * (lo + hi)
            fail = yield from test(mid)
            if fail is None:
                lo = mid
            else:
                hi, hi_fail = mid, fail
        result.update(last_pass=lo, first_fail=hi, fail=hi_fail)
    fail = result.pop("fail", None)
    lp, ff = result["last_pass"], result["first_fail"]
    result.update(
        binding=fail.binding if fail is not None else None,
        reason=fail.reason if fail is not None else "",
        robustness=fail.robustness if fail is not None else None,
        evaluations=len(flown),
        within_tolerance=ff is None or lp is None or abs(ff - lp) <= tolerance * (1 + 1e-9),
    )
    return result


def _get(data: Mapping[str, Any], dotted: str) -> Any:
    for part in dotted.split("."):
        data = data[part]
    return data


def _axes(scenario: Scenario) -> list[dict[str, Any]]:
    """The ``[margin]`` axes with ``from`` and ``tolerance`` filled in, checked."""
    if not scenario.margin:
        raise ScenarioError(
            scenario.path,
            None,
            "no [margin] table: add axes such as deviations.drho = { toward = 0.4, "
            "tolerance = 0.005 }",
            table="margin",
        )
    base = scenario.to_dict()
    axes = []
    for key, params in scenario.margin:
        p = dict(params)
        if key == BOX_SCALE:
            if not scenario.campaign.dispersions:
                raise ScenarioError(
                    scenario.path, BOX_SCALE, "needs a [campaign.dispersions] box", table="margin"
                )
            n = 2 ** len(scenario.campaign.dispersions)
            if n > MAX_BOX_CORNERS:
                raise ScenarioError(
                    scenario.path,
                    BOX_SCALE,
                    f"the box has {n} corners (more than {MAX_BOX_CORNERS}); disperse fewer "
                    "keys in this scenario",
                    table="margin",
                )
            start = p.get("from", 0.0)
            tol = p.get("tolerance", DEFAULT_BOX_TOLERANCE)
        else:
            start = p.get("from", float(_get(base, key)))
            tol = p.get("tolerance", DEFAULT_RANGE_FRACTION * abs(p["toward"] - start))
        if p["toward"] == start:
            raise ScenarioError(
                scenario.path,
                key,
                f"toward = {p['toward']:g} is the value the search starts from",
                table="margin",
            )
        axes.append({"key": key, "from": float(start), "toward": p["toward"], "tolerance": tol})
    return axes


def _box_points(scenario: Scenario) -> Callable[[float], list[dict[str, float]]]:
    ends = box_ends(scenario)
    centre = {k: 0.5 * (lo + hi) for k, (lo, hi) in ends.items()}
    keys = list(ends)

    def points(k: float) -> list[dict[str, float]]:
        out = []
        for corner in itertools.product(*(ends[key] for key in keys)):
            out.append(
                {
                    key: centre[key] + k * (c - centre[key])
                    for key, c in zip(keys, corner, strict=True)
                }
            )
        return out

    return points


def _check_box(scenario: Scenario, points: Callable, k: float) -> None:
    """The scaled box at `k` must stay inside every key's accepted range (2 checks per key)."""
    base = scenario.to_dict()
    corners = points(k)
    for key in corners[0]:
        for value in (min(c[key] for c in corners), max(c[key] for c in corners)):
            try:
                scenario_from_dict(case_scenario_dict(base, {key: value}, 0), scenario.path)
            except ScenarioError as exc:
                raise ScenarioError(
                    scenario.path,
                    BOX_SCALE,
                    f"toward = {k:g} takes {key} to {value:g}, outside its range "
                    f"({exc.message}); lower toward",
                    table="margin",
                ) from None


def run_margin(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    methods: Sequence[str] | None = None,
    seeds: int = 3,
    options: ExecutionOptions | None = None,
) -> dict[str, Any]:
    """Run the margin study of a scenario's ``[margin]`` axes and write ``DIR/margin.json``.

    Parameters
    ----------
    scenario : Scenario
        With a ``[margin]`` table.
    out_dir : str or pathlib.Path
        The study directory.
    methods : sequence of str, optional
        Default: the scenario's ``methods``.
    seeds : int
        Noise seeds per value (a value fails when any fails).
    options : ExecutionOptions, optional
        As for :class:`harness.studies.engine.Evaluator`.

    Returns
    -------
    dict
        The content of ``margin.json``.

    Raises
    ------
    HarnessError
        No ``[margin]`` table, a bad axis, ``seeds < 1``, or a study directory that cannot
        be used.
    """
    if seeds < 1:
        raise StudyError(f"--seeds: expected an integer >= 1, got {seeds}")
    methods = tuple(methods or scenario.methods)
    axes = _axes(scenario)
    seed_list = study_seeds(scenario.seed, seeds)
    box = None
    for axis in axes:
        if axis["key"] == BOX_SCALE:
            box = _box_points(scenario)
            _check_box(scenario, box, axis["toward"])
    settings = {"kind": "margin", "methods": list(methods), "seeds": seed_list, "axes": axes}
    ev = Evaluator(
        scenario,
        out_dir,
        settings,
        options=options,
    )
    searches, labels = [], []
    for axis in axes:
        if axis["key"] == BOX_SCALE:
            points = box
        else:
            points = (lambda key: lambda x: [{key: x}])(axis["key"])
        for method in methods:
            searches.append(
                margin_search(
                    points, seed_list, method, axis["from"], axis["toward"], axis["tolerance"]
                )
            )
            labels.append((axis, method))
    found = ev.drive(searches)
    rows = []
    for (axis, method), res in zip(labels, found, strict=True):
        rows.append(
            {
                "key": axis["key"],
                "method": method,
                "from": axis["from"],
                "toward": axis["toward"],
                "tolerance": axis["tolerance"],
                **res,
            }
        )
    out = Path(out_dir)
    doc = {
        "kind": "margin",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "methods": list(methods),
        "seeds": seed_list,
        "axes": rows,
        "evaluations": ev.n_evaluations,
    }
    write_json(out / "margin.json", doc)
    atomic_write_text(out / "margin.txt", format_margin(doc) + "\n")
    return doc


def _f(x: Any) -> str:
    return "-" if x is None else f"{x:.6g}"


def format_margin(doc: Mapping[str, Any]) -> str:
    """The margin table: per (axis, method) the last passing and first failing value."""
    head = (
        f"{'axis':36s} {'method':16s} {'from':>9s} {'toward':>9s} {'last_pass':>10s} "
        f"{'first_fail':>10s} {'evals':>5s}  binding / reason"
    )
    lines = [
        f"{doc['scenario']['name']}: margins to Table 1 over {len(doc['seeds'])} noise seed(s)",
        head,
        "-" * len(head),
    ]
    for r in doc["axes"]:
        why = "holds to toward" if r["first_fail"] is None else f"{r['binding']}: {r['reason']}"
        lines.append(
            f"{r['key']:36s} {r['method']:16s} {_f(r['from']):>9s} {_f(r['toward']):>9s} "
            f"{_f(r['last_pass']):>10s} {_f(r['first_fail']):>10s} {r['evaluations']:5d}  {why}"
        )
    return "\n".join(lines)
