"""``harness check``: pass/fail of a run or campaign result against terminal and path bounds.

A result row passes when :func:`harness.summary.judge` says so: the method finished
(``status = "ok"``), its terminal errors are within the ``dh_m``, ``dv_mps`` and ``dgamma_deg``
tolerances, ``q_max_kpa`` is within the limit, every one of these numbers is finite, and it
issued no command outside the control bounds. The bounds are those stored in
the result's ``summary.json`` (the scenario's ``[bounds]``), or a TOML file's ``[bounds]``
validated by the scenario schema (a key it leaves out keeps its Table 1 default). Control-bound
violations are the counts made during the run, against the run's own control bounds.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.errors import ResultsError
from harness.summary import (
    BOUND_KEYS,
    COMMANDED,
    JUDGED,
    RESULTS,
    SUMMARY,
    clopper_pearson_upper,
    flatten,
    judge,
    number,
    read_results_csv,
    read_summary,
    value,
)

__all__ = ["MethodCheck", "check_results", "format_check", "load_bounds"]


@dataclass
class MethodCheck:
    """The check of one method over its cases (one case for a run).

    Each row is judged by :func:`harness.summary.judge`. Without a probabilistic requirement
    the method passes when every case is within the bounds; with ``probability`` P and
    ``confidence`` C it passes when the one-sided Clopper-Pearson upper bound on its failure
    probability, at confidence C, is at most 1 - P.
    """

    method: str
    n: int = 0
    failed: int = 0
    commanded_violations: int = 0
    over: dict[str, int] = field(default_factory=lambda: dict.fromkeys(BOUND_KEYS, 0))
    worst: dict[str, float] = field(default_factory=lambda: dict.fromkeys(BOUND_KEYS, math.nan))
    failing_cases: list[Any] = field(default_factory=list)
    probability: float | None = None
    confidence: float | None = None

    @property
    def p_fail_upper(self) -> float | None:
        """The Clopper-Pearson bound at `confidence` (None without a requirement or cases)."""
        if self.confidence is None or not self.n:
            return None
        return clopper_pearson_upper(len(self.failing_cases), self.n, self.confidence)

    @property
    def passed(self) -> bool:
        """Whether the method meets the requirement (see the class docstring)."""
        if self.n == 0:
            return False
        if self.probability is None:
            return not self.failing_cases
        return self.p_fail_upper <= 1.0 - self.probability

    def add(self, case: Any, row: dict[str, Any], bounds: dict[str, float]) -> None:
        """Judge one row and fold it into the counts and worst values."""
        self.n += 1
        self.failed += row.get("status") != "ok"
        for key, column in JUDGED:
            x = abs(number(value(row, column)))
            if math.isnan(x):
                continue
            if math.isnan(self.worst[key]) or x > self.worst[key]:
                self.worst[key] = x
            if not x <= bounds[key]:
                self.over[key] += 1
        counts = [number(value(row, c)) for c in COMMANDED]
        self.commanded_violations += int(sum(x for x in counts if math.isfinite(x)))
        if not judge(row, bounds):
            self.failing_cases.append(case)


def load_bounds(path: str | Path) -> dict[str, float]:
    """The ``[bounds]`` of a TOML file (a scenario or a bounds-only file), in file units."""
    from harness.scenario import load_scenario
    from harness.study import bounds_dict

    return bounds_dict(load_scenario(path, require_reference=False).bounds)


def _rows(results_dir: Path, summary: dict[str, Any]) -> Iterator[tuple[Any, dict[str, Any]]]:
    if summary.get("kind", "run") == "run":
        for run in summary.get("runs", []):
            yield "-", flatten(run)
        return
    for row in read_results_csv(results_dir / RESULTS):
        yield row.get("case_id"), row


def check_results(
    results_dir: str | Path,
    bounds_file: str | Path | None = None,
    *,
    probability: float | None = None,
    confidence: float | None = None,
) -> tuple[dict[str, float], list[MethodCheck], dict[str, Any]]:
    """Check every row of a run or campaign against the bounds.

    Parameters
    ----------
    results_dir : str or pathlib.Path
        A ``harness run`` or ``harness campaign`` directory.
    bounds_file : str or pathlib.Path, optional
        A TOML file whose ``[bounds]`` replace those stored in the summary.
    probability, confidence : float, optional
        A probabilistic requirement: "a fraction `probability` of cases within the bounds,
        shown with `confidence`". Given together; without them every case must pass.

    Returns
    -------
    bounds : dict
        The bounds used, file units.
    checks : list of MethodCheck
        One per method, in the result's order.
    summary : dict
        The result's ``summary.json``.

    Raises
    ------
    ResultsError
        A directory without a readable summary, a campaign without ``results.csv``, or a
        summary without bounds or rows.
    ScenarioError
        An invalid bounds file.
    """
    results_dir = Path(results_dir)
    summary = read_summary(results_dir)
    if bounds_file is not None:
        bounds = load_bounds(bounds_file)
    else:
        bounds = summary.get("bounds")
        if not isinstance(bounds, dict) or not all(
            math.isfinite(number(bounds.get(k))) for k in BOUND_KEYS
        ):
            raise ResultsError(f"{results_dir / SUMMARY}: bounds: missing or incomplete")
    checks: dict[str, MethodCheck] = {}
    for case, row in _rows(results_dir, summary):
        method = row.get("method") or "?"
        if method not in checks:
            checks[method] = MethodCheck(method, probability=probability, confidence=confidence)
        checks[method].add(case, row, bounds)
    if not checks:
        raise ResultsError(f"{results_dir}: no results to check")
    return bounds, list(checks.values()), summary


def format_check(
    bounds: dict[str, float], checks: Iterable[MethodCheck], source: str, campaign: bool
) -> str:
    """The pass/fail table: per method, cases, failures, worst values and cases over each bound."""
    lines = [
        f"bounds ({source}): |dh| <= {bounds['dh_m']:g} m, |dv| <= {bounds['dv_mps']:g} m/s, "
        f"|dgamma| <= {bounds['dgamma_deg']:g} deg, q <= {bounds['q_max_kpa']:g} kPa, "
        "no commanded control violation"
    ]
    head = (
        f"{'method':24s} {'cases':>6s} {'failed':>6s} {'|dh|_m':>14s} {'|dv|_mps':>14s} "
        f"{'|dgamma|_deg':>14s} {'q_max_kpa':>14s} {'viol_cmd':>8s}  result"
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
            f"{c.commanded_violations:8d}  {'PASS' if c.passed else 'FAIL'}"
        )
        if campaign and c.failing_cases:
            shown = ", ".join(str(x) for x in c.failing_cases[:10])
            more = f" and {len(c.failing_cases) - 10} more" if len(c.failing_cases) > 10 else ""
            lines.append(f"{'':24s} failing cases: {shown}{more}")
    lines.append("(worst absolute values; '(n!)': n cases over the bound)")
    for c in checks:
        if c.probability is not None:
            lines.append(
                f"{c.method}: {len(c.failing_cases)} of {c.n} cases outside the bounds; "
                f"p_fail <= {100 * c.p_fail_upper:.3g} % at {100 * c.confidence:g} % confidence "
                f"(requirement: <= {100 * (1 - c.probability):.3g} %) -> "
                f"{'PASS' if c.passed else 'FAIL'}"
            )
    return "\n".join(lines)
