"""``harness check``: pass/fail of a run or campaign result against terminal and path bounds.

A result row passes when :func:`harness.results.contract.judge` says so: the method finished
(``status = "ok"``), its terminal errors are within the ``dh_m``, ``dv_mps`` and ``dgamma_deg``
tolerances, ``q_max_kpa`` is within the limit, every one of these numbers is finite, and it
issued no command outside the control bounds. The bounds are those stored in
the result's ``summary.json`` (the scenario's ``[bounds]``), or a TOML file's ``[bounds]``
validated by the scenario schema (a key it leaves out keeps its Table 1 default). Control-bound
violations are the counts made during the run, against the run's own control bounds.

The gate: each method has an expectation (the scenario's ``[expect]``, recorded in the
result): ``within`` (every case within the bounds, or the probabilistic requirement of
``--max-p-fail``/``--confidence``), ``outside`` (no case within) or ``any``. A method meets it
or not. A judged number that is missing, empty, text or not finite in a row that says it
finished is a violation of its own, named with the case and the field, whatever the
expectation: the gate never passes a number it cannot read.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.errors import ResultsError
from harness.results.contract import (
    BOUND_KEYS,
    COMMANDED,
    EXPECTATIONS,
    JUDGED,
    RESULTS,
    SUMMARY,
    VIOLATION_KINDS,
    clopper_pearson_upper,
    flatten,
    judge,
    number,
    read_results_csv,
    read_summary,
    value,
)
from harness.results.verdict import VERDICTS, meets, miss_message, row_verdict

__all__ = [
    "TABLE1_IDS",
    "MethodCheck",
    "check_results",
    "format_check",
    "judge_table1",
    "judged_columns",
    "replaced_ids",
    "row_judgement",
    "verdict_json",
]

#: Failing cases and unreadable numbers kept per method (the counts are exact).
_KEEP = 1000


@dataclass
class MethodCheck:
    """The check of one method over its cases (one case for a run).

    Each row's verdict (PASS, WARN or FAIL) is decided by :mod:`harness.results.verdict`: the
    Table 1 requirements are judged again from the row's numbers against `bounds` (which
    ``--bounds`` may replace), every other requirement (health, the scenario's own) is taken
    as the run recorded it. A case is *within* when its verdict is not FAIL (``strict``: when
    it is PASS). Without a probabilistic requirement ``passed`` says every case is within;
    with ``max_p_fail`` P and
    ``confidence`` C it says the one-sided Clopper-Pearson upper bound on the failure
    probability, at confidence C, is at most P. ``meets`` says the method meets its
    expectation (``expect``), which is what the exit code of ``harness check`` follows.
    """

    method: str
    expect: str = "within"
    n: int = 0
    failed: int = 0
    within: int = 0
    commanded_violations: int = 0
    over: dict[str, int] = field(default_factory=lambda: dict.fromkeys(BOUND_KEYS, 0))
    worst: dict[str, float] = field(default_factory=lambda: dict.fromkeys(BOUND_KEYS, math.nan))
    failing_cases: list[Any] = field(default_factory=list)
    #: ``(case, field, value as read)`` of each judged number that is not a finite number in a
    #: row whose status is "ok".
    bad_numbers: list[tuple[Any, str, Any]] = field(default_factory=list)
    n_bad_numbers: int = 0
    reasons: list[tuple[Any, str]] = field(default_factory=list)
    max_p_fail: float | None = None
    confidence: float | None = None
    strict: bool = False
    #: ``(case, verdict, why)`` of the first case not within (why: the reason of a failed run,
    #: else the binding requirement).
    first_miss: tuple[Any, str, str] | None = None
    verdicts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(VERDICTS, 0))

    @property
    def n_outside(self) -> int:
        """Cases not within the bounds (failed runs included)."""
        return self.n - self.within

    @property
    def p_fail_upper(self) -> float | None:
        """The Clopper-Pearson bound at `confidence` (None without a requirement or cases)."""
        if self.confidence is None or not self.n:
            return None
        return clopper_pearson_upper(self.n_outside, self.n, self.confidence)

    @property
    def passed(self) -> bool:
        """The requirement holds (see the class docstring), every judged number readable."""
        if self.n == 0 or self.n_bad_numbers:
            return False
        if self.max_p_fail is None:
            return self.within == self.n
        return self.p_fail_upper <= self.max_p_fail

    def requirement_text(self) -> str:
        """The probabilistic requirement's result, as the bound computed (empty without one).

        ``p_fail <= 0.99 % at 95 % confidence (0 of 300 cases outside the bounds):
        requirement p_fail <= 1 % met``.
        """
        if self.max_p_fail is None or self.p_fail_upper is None:
            return ""
        return (
            f"p_fail <= {100 * self.p_fail_upper:.3g} % at {100 * self.confidence:g} % "
            f"confidence ({self.n_outside} of {self.n} cases outside the bounds): requirement "
            f"p_fail <= {100 * self.max_p_fail:.3g} % {'met' if self.passed else 'not met'}"
        )

    @property
    def meets(self) -> bool:
        """The method meets its expectation, and no finished row has an unreadable number."""
        if self.n == 0 or self.n_bad_numbers:
            return False
        if self.expect == "within":
            return self.passed
        if self.expect == "outside":
            return self.within == 0
        return True

    def result(self) -> str:
        """The verdict in words: ``PASS``, ``FAIL`` or ``FAIL (unreadable numbers)``."""
        if self.n_bad_numbers:
            return "FAIL (unreadable numbers)"
        return "PASS" if self.passed else "FAIL"

    def add(
        self,
        case: Any,
        row: Mapping[str, Any],
        bounds: Mapping[str, float],
        replaced: frozenset[str] = frozenset(),
    ) -> None:
        """Judge one row (:func:`row_judgement`) and fold it into the counts.

        `replaced` holds the Table 1 ids the scenario's ``[requirements]`` replaced: those are
        taken as recorded, not judged again against `bounds`.
        """
        self.n += 1
        ok = row.get("status") == "ok"
        if not ok:
            self.failed += 1
            if len(self.reasons) < _KEEP:
                self.reasons.append((case, str(row.get("reason") or row.get("status"))))
        for key, column in JUDGED:
            x = abs(number(value(row, column)))
            if not math.isfinite(x):
                if ok:
                    self._bad(case, column, value(row, column))
                continue
            if math.isnan(self.worst[key]) or x > self.worst[key]:
                self.worst[key] = x
            if not x <= bounds[key]:
                self.over[key] += 1
        for column in COMMANDED:
            x = number(value(row, column))
            if not math.isfinite(x):
                if ok:
                    self._bad(case, column, value(row, column))
                continue
            self.commanded_violations += int(x)
        verdict = row_judgement(row, bounds, replaced)
        self.verdicts[verdict] += 1
        within = meets(verdict, "within", strict=self.strict)
        if not within and self.first_miss is None:
            why = row.get("reason") if not ok else row.get("binding")
            if verdict == "WARN":  # name the warn-severity requirement it missed
                missed = [
                    rid
                    for rid, (sev, sat) in _recorded_requirements(row).items()
                    if sev == "warn" and _true(sat) is not True
                ]
                why = ", ".join(missed) or why
            self.first_miss = (case, verdict, str(why or verdict))
        self.within += within
        if not within and len(self.failing_cases) < _KEEP:
            self.failing_cases.append(case)

    def _bad(self, case: Any, column: str, x: Any) -> None:
        self.n_bad_numbers += 1
        if len(self.bad_numbers) < _KEEP:
            self.bad_numbers.append((case, column, x))


#: The ids of the Table 1 requirements (judged again from a row's numbers).
TABLE1_IDS = (*BOUND_KEYS, *(f"commanded.{k}" for k in VIOLATION_KINDS))


def _recorded_requirements(row: Mapping[str, Any]) -> dict[str, tuple[str, Any]]:
    """``{id: (severity, satisfied)}`` as the run recorded them (flat CSV or nested row).

    A requirement the run was not judged on (its cells empty in a campaign table, because
    another method's run had it) is left out.
    """
    nested = row.get("requirements")
    out: dict[str, tuple[str, Any]] = {}
    if isinstance(nested, Mapping):
        for rid, r in nested.items():
            if isinstance(r, Mapping):
                out[rid] = (r.get("severity"), r.get("satisfied"))
        return out
    for key in row:
        if key.startswith("requirements.") and key.endswith(".severity"):
            rid = key[len("requirements.") : -len(".severity")]
            out[rid] = (row[key], row.get(f"requirements.{rid}.satisfied"))
    # an empty cell: a requirement this run was not judged on (an EKF one on a law without EKF)
    return {k: v for k, v in out.items() if v[0] in ("fail", "warn")}


def _true(x: Any) -> bool | None:
    if x is True or x in ("True", "true"):
        return True
    if x is False or x in ("False", "false"):
        return False
    return None


def judged_columns(columns: Iterable[str]) -> list[str]:
    """The flat ``results.csv`` columns :func:`row_judgement` reads, of `columns`.

    The status, Table 1's numbers, the commanded violation counts, each recorded
    requirement's severity and satisfaction, and the row's own verdict (the judge's word for a
    row that kept no requirements): a caller judging many rows (a report of 10^5 cases) hands
    the judge these alone.
    """
    read = {"status", "verdict", *(f for _, f in JUDGED), *COMMANDED}
    return [
        c
        for c in columns
        if c in read or (c.startswith("requirements.") and c.endswith((".severity", ".satisfied")))
    ]


def row_judgement(
    row: Mapping[str, Any], bounds: Mapping[str, Any], replaced: frozenset[str] = frozenset()
) -> str:
    """The verdict of a stored row against `bounds`: Table 1 from its numbers, the rest recorded.

    Parameters
    ----------
    row : mapping
        A run row, nested or flat (a ``results.csv`` row).
    bounds : mapping
        The bounds the Table 1 requirements are judged against (file units).
    replaced : frozenset of str, optional
        Table 1 ids the scenario replaced with its own requirement: taken as recorded.

    Returns
    -------
    str
        PASS, WARN or FAIL. A requirement recorded with an unreadable ``satisfied`` counts as
        violated: a missing answer is never a pass.
    """
    if row.get("status") != "ok":
        return "FAIL"
    fail = warn = False
    if not judge_table1(row, bounds, replaced):
        fail = True
    recorded = _recorded_requirements(row)
    for rid, (severity, satisfied) in recorded.items():
        if rid in TABLE1_IDS and rid not in replaced:
            continue
        if _true(satisfied) is not True:
            if severity == "warn":
                warn = True
            else:
                fail = True
    if not recorded and row.get("verdict") not in (None, ""):
        stored = row_verdict(row)  # a row whose requirements were not kept: its own word
        fail, warn = fail or stored == "FAIL", warn or stored == "WARN"
    return "FAIL" if fail else ("WARN" if warn else "PASS")


def judge_table1(
    row: Mapping[str, Any], bounds: Mapping[str, Any], replaced: frozenset[str] = frozenset()
) -> bool:
    """Table 1 (:func:`harness.results.contract.judge`) on the ids the scenario did not replace."""
    if not replaced & set(TABLE1_IDS):
        return judge(row, bounds)
    recorded = _recorded_requirements(row)
    kept = {k: v for k, v in bounds.items()}
    for key in BOUND_KEYS:
        if key in replaced:
            kept[key] = math.inf
    ok = judge({**row, **{c: 0 for c in COMMANDED if c.split(".")[-1] in replaced}}, kept)
    return ok and all(_true(recorded.get(r, (None, None))[1]) for r in replaced & set(TABLE1_IDS))


def _rows(results_dir: Path, summary: dict[str, Any]) -> Iterator[tuple[Any, dict[str, Any]]]:
    if summary.get("kind", "run") == "run":
        runs = summary.get("runs")
        if not isinstance(runs, list):
            raise ResultsError(
                f"{results_dir / SUMMARY}: runs: expected a list of run entries, got {_type(runs)}"
            )
        for run in runs:
            yield "-", flatten(run)
        return
    n_cases = summary.get("n_cases")
    for row in read_results_csv(results_dir / RESULTS):
        case = row.get("case_id")
        if isinstance(n_cases, int) and not _case_in(case, n_cases):
            raise ResultsError(
                f"{results_dir / RESULTS}: case_id {case!r}: not a case of this campaign "
                f"(expected an integer in [0, {n_cases - 1}])"
            )
        yield case, row


def _case_in(case: Any, n_cases: int) -> bool:
    """`case` is an integer case id of a campaign of `n_cases` cases."""
    try:
        x = float(case)
    except (TypeError, ValueError):
        return False
    return x.is_integer() and 0 <= x < n_cases


def _type(x: Any) -> str:
    return {dict: "a table", list: "a list", str: "a string"}.get(type(x), type(x).__name__)


def replaced_ids(summary: Mapping[str, Any]) -> frozenset[str]:
    """The Table 1 ids the scenario's ``[requirements]`` replaced (recorded in its settings)."""
    scenario = summary.get("scenario")
    settings = scenario.get("settings") if isinstance(scenario, dict) else None
    table = settings.get("requirements") if isinstance(settings, dict) else None
    if not isinstance(table, dict):
        return frozenset()
    return frozenset(k for k in table if k in TABLE1_IDS)


def _expectations(summary: Mapping[str, Any]) -> dict[str, str]:
    """The ``[expect]`` recorded with the scenario, if any."""
    scenario = summary.get("scenario")
    settings = scenario.get("settings") if isinstance(scenario, dict) else None
    expect = settings.get("expect") if isinstance(settings, dict) else None
    if not isinstance(expect, dict):
        return {}
    return {k: v for k, v in expect.items() if v in EXPECTATIONS}


def check_results(
    results_dir: str | Path,
    bounds: Mapping[str, Any] | None = None,
    methods: Sequence[str] | None = None,
    *,
    max_p_fail: float | None = None,
    confidence: float | None = None,
    strict: bool = False,
) -> tuple[dict[str, float], list[MethodCheck], dict[str, Any]]:
    """Check every row of a run or campaign against the bounds and the expectations.

    Parameters
    ----------
    results_dir : str or pathlib.Path
        A ``harness run`` or ``harness campaign`` directory.
    bounds : mapping, optional
        Bounds (file units, as :func:`harness.config.scenario.load_bounds` reads them from a
        TOML file) that replace those stored in the summary.
    methods : sequence of str, optional
        Check only these methods (each must be in the result).
    max_p_fail, confidence : float, optional
        A probabilistic requirement: "the failure probability is at most `max_p_fail`,
        shown with `confidence`" (the Clopper-Pearson bound). Given together; without them
        every case must pass.
    strict : bool, optional
        A WARN verdict misses ``within`` too (``--strict``).

    Returns
    -------
    bounds : dict
        The bounds used, file units.
    checks : list of MethodCheck
        One per method, in the result's order (or `methods`' order).
    summary : dict
        The result's ``summary.json``.

    Raises
    ------
    ResultsError
        A directory without a readable summary, a malformed summary, a campaign without
        ``results.csv``, a summary without bounds or rows, or a method not in the result.
    """
    results_dir = Path(results_dir)
    summary = read_summary(results_dir)
    where = results_dir / SUMMARY
    if bounds is not None:
        bounds = dict(bounds)
    else:
        bounds = summary.get("bounds")
        if not isinstance(bounds, dict) or not all(k in bounds for k in BOUND_KEYS):
            raise ResultsError(f"{where}: bounds: missing or incomplete")
        for key in BOUND_KEYS:
            x = bounds[key]
            if isinstance(x, str) or not math.isfinite(number(x)):
                raise ResultsError(f"{where}: bounds: {key}: expected a number, got {x!r}")
            if number(x) < 0:  # |dh| <= -1 m judges nothing: a tampered or broken summary
                raise ResultsError(f"{where}: bounds: {key}: expected a number >= 0, got {x!r}")
    expect = _expectations(summary)
    replaced = replaced_ids(summary)
    checks: dict[str, MethodCheck] = {}
    for case, row in _rows(results_dir, summary):
        method = row.get("method") or "?"
        if methods is not None and method not in methods:
            continue
        if method not in checks:
            recorded = row.get("expect")
            chosen = recorded if recorded in EXPECTATIONS else expect.get(method, "within")
            checks[method] = MethodCheck(
                method,
                expect=chosen,
                max_p_fail=max_p_fail,
                confidence=confidence,
                strict=strict,
            )
        checks[method].add(case, row, bounds, replaced)
    if methods is not None:
        missing = [m for m in methods if m not in checks]
        if missing:
            known = sorted({m for m in checks} | set(_methods_in(results_dir, summary)))
            raise ResultsError(
                f"{results_dir}: --methods: {', '.join(missing)} not in the result "
                f"(it has {', '.join(known) or 'no methods'})"
            )
        checks = {m: checks[m] for m in methods}
    if not checks:
        raise ResultsError(f"{results_dir}: no results to check")
    return bounds, list(checks.values()), summary


def _methods_in(results_dir: Path, summary: dict[str, Any]) -> list[str]:
    return list(dict.fromkeys(str(row.get("method")) for _, row in _rows(results_dir, summary)))


def _case(case: Any, campaign: bool) -> str:
    return f"case {case}" if campaign else "run"


def gate_messages(checks: Iterable[MethodCheck], campaign: bool) -> list[str]:
    """One line per method that does not meet its expectation, in the verdict module's words.

    ``<method>: expected <expect>, got [<n> cases: ]<verdict counts>: <why>``
    (:func:`harness.results.verdict.miss_message`), the same for ``run``, ``campaign`` and
    ``check``; unreadable numbers get a line each (at most ten).
    """
    lines = []
    for c in checks:
        for case, column, x in c.bad_numbers[:10]:
            lines.append(
                f"{c.method}: {_case(case, campaign)}: {column}: not a finite number "
                f"(got {x!r}); a missing number is never a pass"
            )
        if c.n_bad_numbers > 10:
            lines.append(f"{c.method}: and {c.n_bad_numbers - 10} more unreadable numbers")
        if c.meets or c.n_bad_numbers:
            continue
        if c.max_p_fail is not None:
            why = c.requirement_text()
        elif c.first_miss is not None:
            case, verdict, reason = c.first_miss
            why = f"{_case(case, campaign)} {verdict}: {reason}"
        else:
            why = ""
        verdicts = [v for v, n in c.verdicts.items() for _ in range(n)]
        lines.append(
            miss_message(c.method, c.expect, verdicts, cases=c.n if campaign else None, why=why)
        )
    return lines


def verdict_json(
    bounds: Mapping[str, float], checks: Sequence[MethodCheck], source: str, campaign: bool
) -> dict[str, Any]:
    """The machine-readable verdict of ``harness check --json``.

    Returns
    -------
    dict
        ``passed`` (the exit-code verdict: every method meets its expectation), ``kind``,
        ``bounds``, ``bounds_source`` and per method in ``methods``: ``method``, ``expect``,
        ``meets_expectation``, ``result``, ``cases``, ``failed``, ``within_bounds``, ``over``,
        ``worst`` (null where no number), ``commanded_violations``, ``failing_cases`` and
        ``unreadable`` (case, field, value) lists (at most 1000 each), ``max_p_fail``,
        ``confidence`` and ``p_fail_upper`` (null without a requirement; ``probability`` is
        ``1 - max_p_fail``, the pass fraction, kept for older readers), and ``messages``.
    """

    def num(x: float | None) -> float | None:
        return x if x is not None and math.isfinite(x) else None

    return {
        "passed": all(c.meets for c in checks),
        "kind": "campaign" if campaign else "run",
        "bounds": dict(bounds),
        "bounds_source": source,
        "methods": [
            {
                "method": c.method,
                "expect": c.expect,
                "meets_expectation": c.meets,
                "result": "PASS" if c.passed else "FAIL",
                "cases": c.n,
                "failed": c.failed,
                "within_bounds": c.within,
                "over": dict(c.over),
                "worst": {k: num(v) for k, v in c.worst.items()},
                "commanded_violations": c.commanded_violations,
                "failing_cases": [_jsonable_case(x) for x in c.failing_cases],
                "unreadable": [
                    {"case": _jsonable_case(case), "field": col, "value": _jsonable_value(v)}
                    for case, col, v in c.bad_numbers
                ],
                "max_p_fail": c.max_p_fail,
                "probability": None if c.max_p_fail is None else 1.0 - c.max_p_fail,
                "confidence": c.confidence,
                "p_fail_upper": num(c.p_fail_upper),
            }
            for c in checks
        ],
        "messages": gate_messages(checks, campaign),
    }


def _jsonable_case(case: Any) -> Any:
    try:
        return int(case)
    except (TypeError, ValueError):
        return case


def _jsonable_value(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def format_check(
    bounds: dict[str, float], checks: Iterable[MethodCheck], source: str, campaign: bool
) -> str:
    """The pass/fail table of ``harness check``, one row per method.

    Per method: cases, failures, worst values and cases over each bound, the verdict and the
    expectation it is held to.
    """
    lines = [
        f"bounds ({source}): |dh| <= {bounds['dh_m']:g} m, |dv| <= {bounds['dv_mps']:g} m/s, "
        f"|dgamma| <= {bounds['dgamma_deg']:g} deg, q <= {bounds['q_max_kpa']:g} kPa, "
        "no commanded control violation"
    ]
    head = (
        f"{'method':24s} {'cases':>6s} {'failed':>6s} {'|dh|_m':>14s} {'|dv|_mps':>14s} "
        f"{'|dgamma|_deg':>14s} {'q_max_kpa':>14s} {'viol_cmd':>8s}  result expect  gate"
    )
    lines += [head, "-" * len(head)]
    checks = list(checks)
    for c in checks:
        cells = []
        for key in BOUND_KEYS:
            w = c.worst[key]
            text = "n/a" if math.isnan(w) else f"{w:.4g}"
            cells.append(f"{text + (f' ({c.over[key]}!)' if c.over[key] else ''):>14s}")
        lines.append(
            f"{c.method:24s} {c.n:6d} {c.failed:6d} {' '.join(cells)} "
            f"{c.commanded_violations:8d}  {'PASS' if c.passed else 'FAIL':6s} {c.expect:7s} "
            f"{'met' if c.meets else 'NOT MET'}"
        )
        if campaign and c.failing_cases:
            shown = ", ".join(str(x) for x in c.failing_cases[:10])
            more = f" and {c.n_outside - 10} more" if c.n_outside > 10 else ""
            lines.append(f"{'':24s} failing cases: {shown}{more}")
    lines.append(
        "(worst absolute values; '(n!)': n cases over the bound; gate: the method's [expect], "
        "within / outside / any)"
    )
    for c in checks:
        if c.max_p_fail is not None and c.n:
            lines.append(f"{c.method}: {c.requirement_text()}")
    return "\n".join(lines)
