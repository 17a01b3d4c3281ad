"""``harness check``: pass/fail of a run or campaign result against terminal and path bounds.

A result row passes when the method finished (``status = "ok"``), its terminal errors are
within the ``dh_m``, ``dv_mps`` and ``dgamma_deg`` tolerances, ``q_max_kpa`` is within the
limit, and it issued no command outside the control bounds. The bounds are those stored in
the result's ``summary.json`` (the scenario's ``[bounds]``), or a TOML file's ``[bounds]``
validated by the scenario schema (a key it leaves out keeps its Table 1 default). Control-bound
violations are the counts made during the run, against the run's own control bounds.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.campaign import flatten
from harness.errors import ResultsError
from harness.results import read_summary

__all__ = ["MethodCheck", "check_results", "format_check", "load_bounds"]

_CRITERIA = (
    ("dh_m", "terminal.dh_m"),
    ("dv_mps", "terminal.dv_mps"),
    ("dgamma_deg", "terminal.dgamma_deg"),
    ("q_max_kpa", "q_max_kpa"),
)
_COMMANDED = tuple(f"violations.commanded.{k}" for k in ("alpha", "throttle", "alpha_rate"))


@dataclass
class MethodCheck:
    """The check of one method over its cases (one case for a run)."""

    method: str
    n: int = 0
    failed: int = 0
    commanded_violations: int = 0
    over: dict[str, int] = field(default_factory=lambda: {k: 0 for k, _ in _CRITERIA})
    worst: dict[str, float] = field(default_factory=lambda: {k: math.nan for k, _ in _CRITERIA})
    failing_cases: list[Any] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.n > 0 and not self.failing_cases

    def add(self, case: Any, row: dict[str, Any], bounds: dict[str, float]) -> None:
        self.n += 1
        bad = row.get("status") != "ok"
        self.failed += bad
        for key, column in _CRITERIA:
            x = _float(row.get(column))
            if math.isnan(x):
                continue
            x = abs(x)
            if math.isnan(self.worst[key]) or x > self.worst[key]:
                self.worst[key] = x
            if x > bounds[key]:
                self.over[key] += 1
                bad = True
        counts = [_float(row.get(c)) for c in _COMMANDED]
        n_cmd = int(sum(x for x in counts if not math.isnan(x)))
        self.commanded_violations += n_cmd
        bad = bad or n_cmd > 0
        if bad:
            self.failing_cases.append(case)


def _float(x: Any) -> float:
    if x is None or x == "":
        return math.nan
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def load_bounds(path: str | Path) -> dict[str, float]:
    """The ``[bounds]`` of a TOML file (a scenario or a bounds-only file), in file units."""
    from harness.scenario import load_scenario
    from harness.study import bounds_dict

    return bounds_dict(load_scenario(path, require_reference=False).bounds)


def _rows(results_dir: Path, summary: dict[str, Any]) -> Iterator[tuple[Any, dict[str, Any]]]:
    kind = summary.get("kind", "run")
    if kind == "run":
        for run in summary.get("runs", []):
            yield "-", flatten(run)
        return
    if kind != "campaign":
        raise ResultsError(f"{results_dir / 'summary.json'}: unknown kind {kind!r}")
    path = results_dir / "results.csv"
    try:
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                yield row.get("case_id"), row
    except FileNotFoundError:
        raise ResultsError(f"{path}: missing (the campaign's per-case results)") from None


def check_results(
    results_dir: str | Path, bounds_file: str | Path | None = None
) -> tuple[dict[str, float], list[MethodCheck], dict[str, Any]]:
    """Check every row of a run or campaign against the bounds.

    Parameters
    ----------
    results_dir : str or pathlib.Path
        A ``harness run`` or ``harness campaign`` directory.
    bounds_file : str or pathlib.Path, optional
        A TOML file whose ``[bounds]`` replace those stored in the summary.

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
        if not isinstance(bounds, dict) or not all(k in bounds for k, _ in _CRITERIA):
            raise ResultsError(f"{results_dir / 'summary.json'}: bounds: missing or incomplete")
    checks: dict[str, MethodCheck] = {}
    for case, row in _rows(results_dir, summary):
        method = row.get("method") or "?"
        checks.setdefault(method, MethodCheck(method)).add(case, row, bounds)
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
    for c in checks:
        cells = []
        for key, _ in _CRITERIA:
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
    return "\n".join(lines)
