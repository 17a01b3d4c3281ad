"""Shared pieces of the report content: number formats, judged cells, reasons, figures.

Every cell is judged by :mod:`harness.results.contract` (``within``), so the run, campaign and
header
content agree on what passes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from typing import Any

from harness.results.contract import RUN_FIELDS, number, within
from reports.document import Cell, Figure
from reports.load import CampaignResults, RunResults

__all__ = ["MAX_LISTED", "clean_reason", "fmt"]

Results = RunResults | CampaignResults

#: At most this many failures are listed (the rest are counted).
MAX_LISTED = 40

# Fields of a run entry the Table 2 analogue shows; any other scalar field (a plant's extras,
# e.g. JSBSim's alpha-tracking RMS) goes into the "plant-specific results" table.
KNOWN_RUN_FIELDS = {
    *RUN_FIELDS,
    "beta_estimate",
    "beta_error",
    "beta_std",
    "beta_truth",
    "beta_limit",
    "beta_clipped_steps",
    "beta_nees_mean",
    "beta_nees_band_95",
    "expect",
    "meets_expectation",
}
BOUND_ROWS = (
    ("dh_m", "terminal |Δh|", "m", "≤"),
    ("dv_mps", "terminal |ΔV|", "m/s", "≤"),
    ("dgamma_deg", "terminal |Δγ|", "deg", "≤"),
    ("q_max_kpa", "dynamic pressure q", "kPa", "≤"),
    ("alpha_min_deg", "angle of attack α, min", "deg", "≥"),
    ("alpha_max_deg", "angle of attack α, max", "deg", "≤"),
    ("throttle_min", "throttle φ, min", "-", "≥"),
    ("throttle_max", "throttle φ, max", "-", "≤"),
    ("alpha_rate_max_dps", "|α rate|", "deg/s", "≤"),
)
WORST_NAMES = {"dh_m": "|Δh|", "dv_mps": "|ΔV|", "dgamma_deg": "|Δγ|", "q_max_kpa": "q_max"}
TERMINAL_DIGITS = {"dh_m": 3, "dv_mps": 3, "dgamma_deg": 4, "q_max_kpa": 3}


def fmt(value: Any, digits: int = 3) -> str:
    """A number as the report prints it: fixed `digits`, "n/a" for missing or non-finite."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}f}" if math.isfinite(value) else "n/a"
    if value is None:
        return "n/a"
    return str(value)


num = number


def judged_cell(value: Any, limit: float, digits: int) -> Cell:
    """A number judged by :func:`harness.results.contract.within`: pass, fail or unjudged."""
    ok = within(value, limit)
    if ok is None:
        return Cell("n/a", None, numeric=True)
    return Cell(fmt(number(value), digits), "pass" if ok else "fail", numeric=True)


def plain(value: Any, digits: int = 3) -> Cell:
    return Cell(fmt(value, digits), None, numeric=isinstance(value, int | float))


def verdict_cell(ok: bool) -> Cell:
    return Cell("PASS" if ok else "FAIL", "pass" if ok else "fail")


def value_text(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "[" + ", ".join(value_text(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return fmt(v)


def dispersed_specs(res: Results) -> dict[str, dict]:
    """A campaign's dispersed keys (dotted) and their specs; empty for a run."""
    if not isinstance(res, CampaignResults):
        return {}
    disp = res.summary.get("campaign", {}).get("dispersions", {})
    if not isinstance(disp, dict):
        return {}
    return {k: (v if isinstance(v, dict) else {"dist": v}) for k, v in disp.items()}


def spec_text(spec: dict) -> str:
    params = ", ".join(f"{k} {value_text(v)}" for k, v in spec.items() if k != "dist")
    return f"{spec.get('dist', '?')}" + (f" ({params})" if params else "")


def run_rows(results: Sequence[RunResults]):
    """(result, run entry) pairs ordered by method, then result."""
    methods = list(dict.fromkeys(m for r in results for m in r.methods))
    for method in methods:
        for res in results:
            for run in res.runs:
                if run["method"] == method:
                    yield res, run


_FLOAT = re.compile(r"-?\d+\.\d{4,}(?:[eE][-+]?\d+)?")


def clean_reason(text: Any) -> str:
    """A failure reason as the report prints it.

    Long floats are rounded to 6 significant digits (``86820.84846447305 m`` -> ``86820.8 m``).
    """
    if not isinstance(text, str) or not text.strip():
        return "no reason recorded"
    return _FLOAT.sub(lambda m: f"{float(m.group()):.6g}", text.strip())


def expect_cells(entry: dict) -> tuple[Cell, Cell]:
    """The expectation and whether it is met; dashes where the result records none."""
    expect = entry.get("expect")
    meets = entry.get("meets_expectation")
    e = Cell(str(expect) if expect else "—")
    if isinstance(meets, bool):
        return e, Cell("yes" if meets else "NO", "pass" if meets else "fail")
    return e, Cell("—")


def report_figure(make: Callable, title: str, caption: str, *args) -> Figure | None:
    """The figure `make(*args)` with its phone version, or None.

    The phone version is stacked and narrower, and drawn only when the HTML needs it.
    """
    fig = make(*args)
    if fig is None:
        return None
    return Figure(title, fig, caption, make_narrow=lambda: make(*args, narrow=True))
