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

Before anything flies, every axis is checked over its whole range
(:func:`harness.studies.domain.axis_end`: the whole substituted scenario on a grid from
``from`` to ``toward``, cross-key checks included). An axis that reaches a value the scenario
refuses is refused (exit 2, naming the key, the values accepted and the value refused), unless
the axis has ``clip = true`` (or the study ``--clip``): then its search ends at the end of the
values accepted (``end``; ``clipped`` true), and an axis that holds there *holds to the end of
the valid range*, never fails for it. A ``tolerance`` below what a float resolves between
``from`` and ``toward`` (4 units in the last place of the larger) is refused, and the
bisection is capped at the steps that tolerance needs. The study's evaluations are counted
before it starts (:func:`planned_evaluations`) and held to the campaign's limits.

Each row then gets the last-digit test (:mod:`harness.studies.last_digit`): ``last_pass``
and ``first_fail`` flown again, each moved toward the other by one unit in the last place and
by 1e-10 of the range, on the first seed, against the spread of the seeds at ``last_pass``;
``last_digit`` in the row, and a note under the table when it is sensitive.

``DIR/margin.json``: ``kind = "margin"``, the scenario, bounds, methods, seeds and per
(axis, method) ``key, method, from, toward, end, clipped, tolerance, last_pass, first_fail,
binding, reason, robustness, evaluations, within_tolerance, last_digit``; ``binding``,
``reason`` and ``robustness`` are those of the worst failing evaluation at ``first_fail``.
``DIR/margin.txt`` is the table.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from harness.config.campaign_tables import key_range
from harness.config.dispersions import case_seed
from harness.config.scenario import BOX_SCALE, Scenario, bounds_dict
from harness.errors import ScenarioError
from harness.results.io import atomic_write_text, write_json
from harness.run.options import ExecutionOptions
from harness.studies.domain import Domain, axis_end
from harness.studies.engine import (
    Evaluation,
    Evaluator,
    Search,
    StudyError,
    box_ends,
    check_size,
    open_study,
)
from harness.studies.last_digit import last_digit_search, note, nudges
from harness.studies.numbers import pair, significant

__all__ = [
    "BRACKET_FRACTIONS",
    "MAX_BOX_CORNERS",
    "MIN_TOLERANCE_ULPS",
    "bisection_steps",
    "format_margin",
    "margin_axes",
    "margin_search",
    "planned_evaluations",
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
#: Least tolerance, in units in the last place of the larger of ``from`` and ``toward``.
MIN_TOLERANCE_ULPS = 4


def bisection_steps(width: float, tolerance: float) -> int:
    """Bisection steps that take a bracket of `width` to `tolerance`: ceil(log2(w / tol))."""
    if not width > tolerance:
        return 0
    return int(math.ceil(math.log2(width / tolerance)))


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
        # The cap: the steps the tolerance needs from the widest bracket (half the range), plus
        # two; a midpoint equal to an end (adjacent floats) stops the loop as well.
        cap = bisection_steps(0.5 * abs(toward - start), tolerance) + 2
        steps = 0
        while hi is not None and abs(hi - lo) > tolerance and steps < cap:
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            steps += 1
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
        corner=first[0],
    )
    return result


def _get(data: Mapping[str, Any], dotted: str) -> Any:
    for part in dotted.split("."):
        data = data[part]
    return data


def _check_tolerance(scenario: Scenario, key: str, start: float, toward: float, tol: float):
    scale = max(abs(start), abs(toward))
    least = MIN_TOLERANCE_ULPS * math.ulp(scale)
    if not tol >= least:
        raise ScenarioError(
            scenario.path,
            key,
            f"tolerance = {tol:g} is below what a float resolves between from = {start:g} and "
            f"toward = {toward:g} ({math.ulp(scale):.3g} near {scale:g}); use at least "
            f"{least:.3g}",
            table="margin",
        )


def margin_axes(
    scenario: Scenario, domain: Domain | None = None, *, clip: bool = False
) -> list[dict[str, Any]]:
    """The ``[margin]`` axes with ``from``, ``tolerance`` and ``end`` filled in, checked.

    Parameters
    ----------
    scenario : Scenario
        With a ``[margin]`` table.
    domain : Domain, optional
        The check of the values flown (default: built from `scenario`, reading its reference).
    clip : bool
        Cut every axis to the values accepted (as ``clip = true`` on each axis).

    Returns
    -------
    list of dict
        Per axis ``key, from, toward, tolerance, end, clipped`` and ``notice`` (the one-line
        notice of a cut axis, or None).

    Raises
    ------
    ScenarioError
        No ``[margin]`` table, ``toward`` equal to ``from``, a tolerance below the float
        resolution, a box of too many corners, or an axis that reaches refused values (see
        :func:`harness.studies.domain.axis_end`).
    """
    if not scenario.margin:
        raise ScenarioError(
            scenario.path,
            None,
            "no [margin] table: add axes such as deviations.drho = { toward = 0.4, "
            "tolerance = 0.005 }",
            table="margin",
        )
    domain = domain if domain is not None else Domain(scenario)
    base = scenario.to_dict()
    axes = []
    for key, params in scenario.margin:
        p = dict(params)
        cut = bool(p.get("clip", False)) or clip
        limit = None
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
            check = _box_check(domain, _box_points(scenario))
            grid = 9
        else:
            start = p.get("from", float(_get(base, key)))
            tol = p.get("tolerance", DEFAULT_RANGE_FRACTION * abs(p["toward"] - start))
            low, high = key_range(key)
            limit = high if p["toward"] > start else low

            def check(x: float, key: str = key) -> str | None:
                return domain.check({key: x})

            grid = 33
        if p["toward"] == start:
            raise ScenarioError(
                scenario.path,
                key,
                f"toward = {p['toward']:g} is the value the search starts from",
                table="margin",
            )
        _check_tolerance(scenario, key, float(start), float(p["toward"]), float(tol))
        end, notice = axis_end(
            scenario,
            key,
            check,
            float(start),
            float(p["toward"]),
            clip=cut,
            tolerance=float(tol),
            limit=limit,
            grid_points=grid,
        )
        axes.append(
            {
                "key": key,
                "from": float(start),
                "toward": p["toward"],
                "tolerance": tol,
                "end": end,
                "clipped": notice is not None,
                "notice": notice,
            }
        )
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


def _box_check(domain: Domain, points: Callable[[float], list[dict[str, float]]]):
    """``check(k)``: why the box scaled by k is refused, or None.

    Each key at its two extreme values over the corners (the other keys at the scenario's
    values), then every corner (at most :data:`MAX_BOX_CORNERS`) together.
    """

    def check(k: float) -> str | None:
        corners = points(k)
        for key in corners[0]:
            for value in (min(c[key] for c in corners), max(c[key] for c in corners)):
                why = domain.check({key: value})
                if why is not None:
                    return f"{key} = {value:g}: {why}"
        for corner in corners:
            why = domain.check(corner)
            if why is not None:
                return f"the corner {corner}: {why}"
        return None

    return check


def planned_evaluations(
    axes: Sequence[Mapping[str, Any]], n_methods: int, seeds: int, corners: int
) -> tuple[int, str]:
    """The most evaluations a margin study can fly, and how that count is made up.

    Per (axis, method): ``1 + len(BRACKET_FRACTIONS) + bisection_steps(range / 2, tolerance)``
    values, each on every point (``corners`` for ``box_scale``, else 1) and every seed, plus
    the 4 runs of the last-digit test.
    """
    total = 0
    most = 0
    for axis in axes:
        values = 1 + len(BRACKET_FRACTIONS) + 2
        values += bisection_steps(0.5 * abs(axis["end"] - axis["from"]), axis["tolerance"])
        points = corners if axis["key"] == BOX_SCALE else 1
        total += n_methods * (values * points * seeds + 4)
        most = max(most, values)
    how = f"{len(axes)} axes x {n_methods} methods x {seeds} seeds x at most {most} values" + (
        f" x {corners} corners" if any(a["key"] == BOX_SCALE for a in axes) else ""
    )
    return total, how


def _margin_searches(
    stored: Sequence[dict[str, Any]],
    box: Callable[[float], list[dict[str, float]]] | None,
    methods: Sequence[str],
    seed_list: list[int],
) -> tuple[list[Search], list[tuple[dict[str, Any], str]], list[Callable]]:
    """One bisection per (axis, method): the searches, their labels and their point makers."""
    searches, labels, pointers = [], [], []
    for axis in stored:
        if axis["key"] == BOX_SCALE:
            points = box
        else:
            points = (lambda key: lambda x: [{key: x}])(axis["key"])
        for method in methods:
            searches.append(
                margin_search(
                    points, seed_list, method, axis["from"], axis["end"], axis["tolerance"]
                )
            )
            labels.append((axis, method))
            pointers.append(points)
    return searches, labels, pointers


def _last_digit_probes(
    ev: Evaluator,
    labels: Sequence[tuple[dict[str, Any], str]],
    found: Sequence[dict[str, Any]],
    pointers: Sequence[Callable],
    seed_list: list[int],
) -> list[dict[str, Any] | None]:
    """The last-digit test of each row that has anchors (None for the others)."""
    probes: list[dict[str, Any] | None] = [None] * len(found)
    jobs, where = [], []
    for i, ((axis, method), res) in enumerate(zip(labels, found, strict=True)):
        anchors = _anchors(axis, res, pointers[i])
        if anchors:
            spread = seed_list[1:] if res["last_pass"] is not None else []
            jobs.append(last_digit_search(anchors, seed_list[0], method, spread))
            where.append(i)
    for i, probe in zip(where, ev.drive(jobs), strict=True):
        probes[i] = probe
    return probes


def _margin_rows(
    labels: Sequence[tuple[dict[str, Any], str]],
    found: Sequence[dict[str, Any]],
    probes: Sequence[dict[str, Any] | None],
) -> list[dict[str, Any]]:
    """The rows of ``margin.json``: each axis and method with its search result and probe."""
    rows = []
    for (axis, method), res, probe in zip(labels, found, probes, strict=True):
        res = dict(res)
        res.pop("corner", None)
        rows.append(
            {
                "key": axis["key"],
                "method": method,
                "from": axis["from"],
                "toward": axis["toward"],
                "end": axis["end"],
                "clipped": axis["clipped"],
                "tolerance": axis["tolerance"],
                **res,
                "last_digit": probe,
            }
        )
    return rows


def run_margin(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    methods: Sequence[str] | None = None,
    seeds: int = 3,
    clip: bool = False,
    last_digit: bool = True,
    options: ExecutionOptions | None = None,
    announce: Callable[[str], None] | None = None,
    requirements: Sequence[str] | None = None,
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
    clip : bool
        Cut every axis to the values the scenario accepts (``--clip``), as ``clip = true`` on
        an axis does for that axis.
    last_digit : bool
        Run the last-digit test of each row (4 runs per row).
    options : ExecutionOptions, optional
        As for :class:`harness.studies.engine.Evaluator`.
    announce : callable, optional
        ``announce(line)`` for the lines to show before the study starts (its evaluation
        count, each axis cut); default: the log.
    requirements : sequence of str, optional
        The requirement ids a value must hold (``--requirement``); default every
        fail-severity requirement of the scenario's set.

    Returns
    -------
    dict
        The content of ``margin.json``.

    Raises
    ------
    HarnessError
        No ``[margin]`` table, a bad axis (refused values, a tolerance below the float
        resolution), ``seeds < 1``, more evaluations than a study accepts, a value refused
        as it flies, or a study directory that cannot be used.
    """
    if seeds < 1:
        raise StudyError(f"--seeds: expected an integer >= 1, got {seeds}")
    methods = tuple(methods or scenario.methods)
    domain = Domain(scenario)
    axes = margin_axes(scenario, domain, clip=clip)
    corners = 2 ** len(scenario.campaign.dispersions)
    n, how = planned_evaluations(axes, len(methods), seeds, corners)
    count = check_size(scenario, "margin", n, how)  # before the seeds are drawn
    seed_list = study_seeds(scenario.seed, seeds)
    box = _box_points(scenario) if any(a["key"] == BOX_SCALE for a in axes) else None
    stored = [{k: v for k, v in a.items() if k != "notice"} for a in axes]
    settings = {
        "kind": "margin",
        "methods": list(methods),
        "seeds": seed_list,
        "axes": stored,
    }
    ev = open_study(
        scenario,
        out_dir,
        settings,
        domain=domain,
        options=options,
        count=count,
        notices=[a["notice"] for a in axes if a["notice"]],
        last_digit=last_digit,
        requirements=requirements,
        announce=announce,
        logger=log,
    )
    searches, labels, pointers = _margin_searches(stored, box, methods, seed_list)
    found = ev.drive(searches)
    probes: list[dict[str, Any] | None] = [None] * len(found)
    if last_digit:
        probes = _last_digit_probes(ev, labels, found, pointers, seed_list)
    rows = _margin_rows(labels, found, probes)
    doc = {
        "kind": "margin",
        "scenario": {"name": scenario.name, "path": str(scenario.path)},
        "plant": scenario.plant.type,
        "bounds": bounds_dict(scenario.bounds),
        "requirement_set": ev.settings["requirement_set"],
        "methods": list(methods),
        "seeds": seed_list,
        "axes": rows,
        "evaluations": ev.n_evaluations,
        "notes": [
            t
            for r in rows
            if (t := note(f"{r['key']} / {r['method']}", r["last_digit"])) is not None
        ],
    }
    out = Path(out_dir)
    write_json(out / "margin.json", doc)
    atomic_write_text(out / "margin.txt", format_margin(doc) + "\n")
    return doc


def _anchors(axis: Mapping[str, Any], res: Mapping[str, Any], points: Callable) -> list:
    """The last-digit test's anchors of one row: last_pass and first_fail, each nudged inward.

    Each by one unit in the last place and by ``DIGIT`` of the searched range, on the corner
    that failed last (``box_scale``).
    """
    lp, ff = res["last_pass"], res["first_fail"]
    scale = abs(axis["end"] - axis["from"])
    corner = res.get("corner", 0)
    pairs = []
    for x, other in ((lp, ff), (ff, lp)):
        if x is None:
            continue
        if other is None:  # holds (toward the start) or fails at the start (toward the end)
            other = axis["from"] if x == lp else axis["end"]
        pts_x = points(x)
        c = min(corner, len(pts_x) - 1)
        for y in nudges(x, scale, other):
            pairs.append((pts_x[c], points(y)[c]))
    return pairs


def format_margin(doc: Mapping[str, Any]) -> str:
    """The margin table: per (axis, method) the last passing and first failing value.

    The two values are printed with the digits that tell them apart
    (:func:`harness.studies.numbers.pair`); a row whose axis was cut to the values accepted
    and held there says so; the last-digit notes follow the table.
    """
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
        if r["first_fail"] is not None:
            why = f"{r['binding']}: {r['reason']}"
        elif r.get("clipped"):
            why = (
                f"holds to the end of the valid range ({significant(r['end'], 10)}; toward "
                f"{significant(r['toward'])} is refused by the scenario)"
            )
        else:
            why = "holds to toward"
        lp, ff = pair(r["last_pass"], r["first_fail"])
        lines.append(
            f"{r['key']:36s} {r['method']:16s} {significant(r['from']):>9s} "
            f"{significant(r['toward']):>9s} {lp:>10s} {ff:>10s} {r['evaluations']:5d}  {why}"
        )
    for text in doc.get("notes") or ():
        lines.append(f"note: {text}")
    return "\n".join(lines)
