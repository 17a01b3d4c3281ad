"""The results contract: run rows, "within bounds", robustness, campaign statistics, file I/O.

Every writer and reader of ``summary.json`` and ``results.csv`` (the runner and ``harness run``,
campaigns, ``harness check``, the reports) goes through this module, so they agree on what a
row holds and on whether it passes. It imports only numpy, the standard library and the
harness's own light modules (errors, atomic writes).

A run row (``summary.json`` ``runs[i]``; flattened, a ``results.csv`` row) holds
:data:`RUN_FIELDS`. Rows are judged against the summary's ``bounds`` dict (file units:
``dh_m``, ``dv_mps``, ``dgamma_deg``, ``q_max_kpa``). A row may be nested (``row["terminal"]
["dh_m"]``) or flat (``row["terminal.dh_m"]``, values possibly CSV strings); every function
here accepts both.

A scenario's ``[expect]`` table says, per method, what the gate expects of it
(:data:`EXPECTATIONS`):

- ``within`` (default): the method finishes inside the bounds (every case of a campaign);
- ``outside``: the method misses the bounds (e.g. ``open_loop``, which replays the reference
  controls on a perturbed plant and misses Table 1 by design);
- ``any``: the method is flown for comparison only; its verdict, and a failed run, never fail
  the gate.
"""

from __future__ import annotations

import csv
import json
import math
from array import array
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from harness.errors import ResultsError
from harness.results.io import atomic_writer, write_json
from harness.results.verdict import meets

__all__ = [
    "BOUND_KEYS",
    "COMMANDED",
    "EXPECTATIONS",
    "FAILED_ROBUSTNESS",
    "JUDGED",
    "PAPER_TABLE2",
    "PERCENTILES",
    "REQUIRED_RUN_FIELDS",
    "RESULTS",
    "ROBUSTNESS_FLOOR",
    "RUN_FIELDS",
    "SUMMARY",
    "TERMINAL",
    "VIOLATION_KINDS",
    "MethodStats",
    "SummaryError",
    "clopper_pearson_upper",
    "confidence_text",
    "csv_cell",
    "failed_row",
    "flatten",
    "judge",
    "judged_by_requirements",
    "judged_row",
    "meets_expectation",
    "number",
    "order_statistic_bound",
    "percentile",
    "read_results_csv",
    "read_summary",
    "record_expectation",
    "robustness",
    "run_row",
    "samples_needed",
    "value",
    "within",
    "write_results_csv",
    "write_summary",
]

SUMMARY = "summary.json"
RESULTS = "results.csv"

#: Terminal errors of a run, keys of ``terminal`` (signed; judged by magnitude).
TERMINAL = ("dh_m", "dv_mps", "dgamma_deg")
#: Kinds of control-bound violation counted per run.
VIOLATION_KINDS = ("alpha", "throttle", "alpha_rate")
#: (bounds key, row field) of each judged number.
JUDGED = (
    ("dh_m", "terminal.dh_m"),
    ("dv_mps", "terminal.dv_mps"),
    ("dgamma_deg", "terminal.dgamma_deg"),
    ("q_max_kpa", "q_max_kpa"),
)
#: The bounds a row is judged against (the rest of ``bounds`` describes the control limits).
BOUND_KEYS = tuple(k for k, _ in JUDGED)
#: Row fields of the commanded violation counts (any count > 0 is outside the bounds).
COMMANDED = tuple(f"violations.commanded.{k}" for k in VIOLATION_KINDS)
#: Fields every run row has (nested names; plants and the EKF add their own).
RUN_FIELDS = (
    "method",
    "status",
    "reason",
    "terminal",
    "q_max_kpa",
    "within_bounds",
    "robustness",
    "binding",
    "verdict",
    "requirements",
    "violations",
    "wall_s",
    "guidance_step_ms",
)
#: The fields a reader requires of a run row (rows written before robustness existed qualify).
REQUIRED_RUN_FIELDS = ("method", "status", "terminal", "q_max_kpa", "within_bounds", "violations")
#: Percentiles of the campaign statistics.
PERCENTILES = (50, 95, 99)

#: Lowest robustness of a finished run (a far-off run is "very bad", not unboundedly so).
ROBUSTNESS_FLOOR = -100.0
#: Robustness of a failed run (status "failed" or a judged number not finite): below any other.
FAILED_ROBUSTNESS = -1000.0
#: Values of an ``[expect]`` key, the default first.
EXPECTATIONS: tuple[str, ...] = ("within", "outside", "any")

#: The paper's Table 2 (Ou et al. 2023; another vehicle and scenario), for display only:
#: method -> (dh_m, dv_mps, dgamma_deg).
PAPER_TABLE2 = {
    "proposed": (32.95, -12.53, 0.279),
    "open_loop": (-444.49, 272.40, 1.124),
    "tmpsp_classic": (-242.36, -15.48, 0.025),
}


class SummaryError(ResultsError):
    """A ``summary.json`` or ``results.csv`` that does not hold what the contract says."""


# --------------------------------------------------------------------------------------------
# Values of a row
# --------------------------------------------------------------------------------------------


def number(x: Any) -> float:
    """`x` as a float; NaN for anything that is not a number (None, "", text, a bool, a dict).

    Strings are parsed, so CSV cells and JSON values coerce alike.
    """
    if isinstance(x, bool):
        return math.nan
    if isinstance(x, int | float | np.integer | np.floating):
        return float(x)
    if isinstance(x, str) and x.strip():
        try:
            return float(x)
        except ValueError:
            return math.nan
    return math.nan


def flatten(row: Any, prefix: str = "") -> dict[str, Any]:
    """Flatten nested dicts to dotted keys (``{"terminal": {"dh_m": 1}}`` -> ``terminal.dh_m``).

    A non-dict `row` is one entry named by `prefix` (without its trailing dot).
    """
    if not isinstance(row, Mapping):
        return {prefix.rstrip("."): row}
    out: dict[str, Any] = {}
    for key, v in row.items():
        if isinstance(v, Mapping):
            out.update(flatten(v, f"{prefix}{key}."))
        else:
            out[prefix + key] = v
    return out


def value(row: Mapping[str, Any], dotted: str) -> Any:
    """The field `dotted` of a flat or nested row; None when absent."""
    if dotted in row:
        return row[dotted]
    node: Any = row
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def within(x: Any, limit: Any) -> bool | None:
    """``|x| <= limit``; None when either is not a finite number (unjudgeable, never a pass)."""
    v, lim = number(x), number(limit)
    if not (math.isfinite(v) and math.isfinite(lim)):
        return None
    return abs(v) <= lim


# --------------------------------------------------------------------------------------------
# Judging a row
# --------------------------------------------------------------------------------------------


def _bound(bounds: Mapping[str, Any], key: str) -> float:
    try:
        return number(bounds[key])
    except (KeyError, TypeError):
        raise SummaryError(f"bounds: no {key!r} (expected {', '.join(BOUND_KEYS)})") from None


def judge(row: Mapping[str, Any], bounds: Mapping[str, Any]) -> bool:
    """Whether a run row is within the bounds: the one definition every tool uses.

    Within means: status "ok", every judged number (:data:`JUDGED` and the commanded violation
    counts) finite, ``|dh|``, ``|dv|``, ``|dgamma|`` and ``q_max`` at most their bounds, and no
    commanded control violation. It is :func:`robustness` >= 0, decided by direct comparison
    (so a value one ulp over a bound is outside even where ``1 - x/limit`` rounds to 0).

    Parameters
    ----------
    row : mapping
        A run row, nested or flat.
    bounds : mapping
        The summary's ``bounds`` (file units).

    Returns
    -------
    bool
    """
    if row.get("status") != "ok":
        return False
    for key, field in JUDGED:
        if within(value(row, field), _bound(bounds, key)) is not True:
            return False
    for field in COMMANDED:
        n = number(value(row, field))
        if not math.isfinite(n) or n != 0:
            return False
    return True


def robustness(row: Mapping[str, Any], bounds: Mapping[str, Any]) -> tuple[float, str]:
    """The signed, normalised distance of a run row to the bounds, and the term that sets it.

    Terms: ``dh_m`` 1 - |dh|/dh_max, ``dv_mps`` 1 - |dv|/dv_max, ``dgamma_deg``
    1 - |dgamma|/dgamma_max, ``q_max_kpa`` 1 - q_max/q_limit, and for each commanded violation
    kind ``commanded.<kind>``: 1 if its count is 0, else -count. The robustness is the least
    term (the first in that order on a tie), floored at :data:`ROBUSTNESS_FLOOR`.

    Parameters
    ----------
    row : mapping
        A run row, nested or flat.
    bounds : mapping
        The summary's ``bounds`` (file units).

    Returns
    -------
    robustness : float
        Positive inside the bounds, negative outside; :data:`FAILED_ROBUSTNESS` for a failed
        run (status not "ok", or a judged number not finite).
    binding : str
        The name of the least term, or ``"failed"``.
    """
    if row.get("status") != "ok":
        return FAILED_ROBUSTNESS, "failed"
    terms: list[tuple[float, str]] = []
    for key, field in JUDGED:
        x, limit = number(value(row, field)), _bound(bounds, key)
        if not (math.isfinite(x) and math.isfinite(limit)):
            return FAILED_ROBUSTNESS, "failed"
        x = x if key == "q_max_kpa" else abs(x)
        if limit > 0:
            term = 1.0 - x / limit
        else:
            term = 1.0 if x <= limit else -math.inf
        terms.append((term, key))
    for kind, field in zip(VIOLATION_KINDS, COMMANDED, strict=True):
        n = number(value(row, field))
        if not math.isfinite(n):
            return FAILED_ROBUSTNESS, "failed"
        terms.append((1.0 if n == 0 else -n, f"commanded.{kind}"))
    term, name = min(terms, key=lambda t: t[0])  # min keeps the first of equal terms
    return max(float(term), ROBUSTNESS_FLOOR), name


# --------------------------------------------------------------------------------------------
# Expectations (a scenario's [expect])
# --------------------------------------------------------------------------------------------


def meets_expectation(within_bounds: bool, expect: str) -> bool:
    """Whether a run's verdict meets the method's expectation.

    Parameters
    ----------
    within_bounds : bool
        The run's verdict (``judge``): finished, every judged number finite and inside the
        bounds.
    expect : str
        One of :data:`EXPECTATIONS`.

    Returns
    -------
    bool
        ``within``: `within_bounds`; ``outside``: not `within_bounds`; ``any``: True.

    Raises
    ------
    ValueError
        For an `expect` that is not one of :data:`EXPECTATIONS`.
    """
    if expect == "within":
        return bool(within_bounds)
    if expect == "outside":
        return not within_bounds
    if expect == "any":
        return True
    raise ValueError(f"expect: expected one of {', '.join(EXPECTATIONS)}, got {expect!r}")


def record_expectation(entry: dict, expect: str) -> dict:
    """Add ``expect`` and ``meets_expectation`` to a run entry (in place); return it.

    Parameters
    ----------
    entry : dict
        A run entry with its ``within_bounds`` verdict.
    expect : str
        The method's expectation, one of :data:`EXPECTATIONS`.

    Returns
    -------
    dict
        `entry`.
    """
    entry["expect"] = expect
    if "verdict" in entry:
        entry["meets_expectation"] = meets(entry["verdict"], expect)
    else:
        entry["meets_expectation"] = meets_expectation(bool(entry.get("within_bounds")), expect)
    return entry


# --------------------------------------------------------------------------------------------
# Building a row
# --------------------------------------------------------------------------------------------


def judged_row(row: Mapping[str, Any], bounds: Mapping[str, Any] | None) -> dict[str, Any]:
    """A copy of `row` with ``within_bounds``, ``robustness`` and ``binding`` (re)set.

    They follow ``q_max_kpa`` in field order. Without `bounds` the row is judged failed.
    """
    if bounds is None:
        r, b, ok = FAILED_ROBUSTNESS, "failed", False
    else:
        (r, b), ok = robustness(row, bounds), judge(row, bounds)
    out: dict[str, Any] = {}
    for k, v in row.items():
        if k in ("within_bounds", "robustness", "binding"):
            continue
        out[k] = v
        if k == "q_max_kpa":
            out.update(within_bounds=ok, robustness=r, binding=b)
    return out


def judged_by_requirements(row: Mapping[str, Any], judgement: Any) -> dict[str, Any]:
    """A copy of `row` judged by its requirement set (a :class:`harness.results.verdict.Judgement`).

    ``robustness`` and ``binding`` become the requirement set's (on the default set they equal
    :func:`robustness`'s), ``within_bounds`` is "no fail-severity requirement violated" (on the
    default set: :func:`judge`), and ``verdict`` and ``requirements`` follow ``binding``. With
    `judgement` None (no history to judge) the row keeps its Table 1 judgement and its verdict
    is PASS or FAIL from it.
    """
    if judgement is None:
        ok = bool(row.get("within_bounds"))
        judgement = SimpleNamespace(
            verdict="PASS" if ok else "FAIL",
            robustness=row.get("robustness"),
            binding=row.get("binding"),
            requirements={},
        )
    out: dict[str, Any] = {}
    for k, v in row.items():
        if k in ("within_bounds", "robustness", "binding", "verdict", "requirements"):
            continue
        out[k] = v
        if k == "q_max_kpa":
            out.update(
                within_bounds=judgement.verdict != "FAIL",
                robustness=judgement.robustness,
                binding=judgement.binding,
                verdict=judgement.verdict,
                requirements=judgement.requirements,
            )
    return out


def run_row(
    method: str,
    status: str,
    reason: str,
    terminal: Mapping[str, float],
    q_max_kpa: float,
    violations: Mapping[str, Mapping[str, int | None]],
    wall_s: float,
    step_ms: Sequence[float],
    bounds: Mapping[str, Any],
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The run row of one method, from plain values.

    Parameters
    ----------
    method, status, reason : str
        The method, ``"ok"`` or ``"failed"``, and why it failed (``""`` when ok).
    terminal : mapping
        ``dh_m``, ``dv_mps``, ``dgamma_deg`` (signed; NaN when the run did not finish).
    q_max_kpa : float
        Peak dynamic pressure.
    violations : mapping
        ``{"commanded": {kind: count}, "applied": {kind: count}}``.
    wall_s : float
        Wall time of the run.
    step_ms : sequence of float
        Wall time of each guidance step, ms (empty: the median and p95 are NaN).
    bounds : mapping
        The bounds the row is judged against (file units).
    extra : mapping, optional
        Further fields (the plant's, the EKF's), appended after the contract's.

    Returns
    -------
    dict
        The fields :data:`RUN_FIELDS`, then `extra`.
    """
    steps = np.asarray(step_ms, dtype=float) if len(step_ms) else np.array([np.nan])
    row = {
        "method": method,
        "status": status,
        "reason": reason,
        "terminal": dict(terminal),
        "q_max_kpa": q_max_kpa,
        "violations": {k: dict(v) for k, v in violations.items()},
        "wall_s": wall_s,
        "guidance_step_ms": {
            "median": float(np.median(steps)),
            "p95": float(np.percentile(steps, 95)),
        },
    }
    row = judged_row(row, bounds)
    row.update(extra or {})
    return row


def failed_row(
    method: str, reason: str, bounds: Mapping[str, Any] | None = None, wall_s: float = 0.0
) -> dict[str, Any]:
    """The row of a method that produced no run result (it raised, timed out, never started)."""
    nan = math.nan
    none = dict.fromkeys(VIOLATION_KINDS)
    row = {
        "method": method,
        "status": "failed",
        "reason": reason,
        "terminal": dict.fromkeys(TERMINAL, nan),
        "q_max_kpa": nan,
        "violations": {"commanded": dict(none), "applied": dict(none)},
        "wall_s": wall_s,
        "guidance_step_ms": {"median": nan, "p95": nan},
    }
    return judged_row(row, bounds)


# --------------------------------------------------------------------------------------------
# Confidence: Clopper-Pearson and order statistics (Hanson & Beard 2012)
# --------------------------------------------------------------------------------------------


def _binom_cdf(k: int, n: int, p: float) -> float:
    """P(X <= k), X ~ Binomial(n, p), summed in logs (exact enough for n up to ~1e6)."""
    if k < 0:
        return 0.0
    if k >= n or p <= 0.0:
        return 1.0
    if p >= 1.0:
        return 0.0
    lp, lq = math.log(p), math.log1p(-p)
    ln = math.lgamma(n + 1)
    terms = [
        ln - math.lgamma(i + 1) - math.lgamma(n - i + 1) + i * lp + (n - i) * lq
        for i in range(k + 1)
    ]
    top = max(terms)
    return min(1.0, math.exp(top) * math.fsum(math.exp(t - top) for t in terms))


def _binom_sf(m: int, n: int, p: float) -> float:
    """P(X >= m), X ~ Binomial(n, p)."""
    return 1.0 - _binom_cdf(m - 1, n, p)


def clopper_pearson_upper(failures: int, n: int, confidence: float) -> float:
    """One-sided Clopper-Pearson upper bound on a failure probability.

    The p at which observing at most `failures` of `n` has probability ``1 - confidence``,
    i.e. the `confidence` quantile of Beta(failures + 1, n - failures), found by bisection on
    the binomial CDF (monotone in p). 0 of 300 at 0.95 gives 1 - 0.05^(1/300) = 0.99 %.

    Parameters
    ----------
    failures : int
        Observed failures, 0 <= failures <= n.
    n : int
        Trials (cases).
    confidence : float
        In (0, 1).

    Returns
    -------
    float
        The bound; 1.0 when ``failures >= n`` (or n = 0).
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    if n <= 0 or failures >= n:
        return 1.0
    if failures == 0:  # closed form
        return 1.0 - (1.0 - confidence) ** (1.0 / n)
    target = 1.0 - confidence
    lo, hi = failures / n, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _binom_cdf(failures, n, mid) > target:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15:
            break
    return 0.5 * (lo + hi)


def samples_needed(probability: float, confidence: float) -> int:
    """Cases needed for the largest value to bound the `probability` quantile at `confidence`.

    The least n with ``1 - probability**n >= confidence``: ln(1 - C) / ln(P), rounded up
    (299 for P = 0.99, C = 0.95).
    """
    n = math.ceil(math.log(1.0 - confidence) / math.log(probability) - 1e-12)
    while 1.0 - probability**n < confidence:  # guard the rounding of the logs
        n += 1
    return n


def order_statistic_bound(
    values: Iterable[float], probability: float, confidence: float
) -> dict[str, Any]:
    """Hanson & Beard's order-statistics bound on the `probability` quantile of `values`.

    With n values, the m-th largest bounds the `probability` quantile with confidence
    P(Binomial(n, 1 - probability) >= m); the bound is the m-th largest for the largest m with
    that probability >= `confidence` (the tightest statement the sample supports). A failed
    case is +inf: it can only make the bound unbounded.

    Parameters
    ----------
    values : iterable of float
        One value per case (NaN counts as +inf).
    probability, confidence : float
        In (0, 1).

    Returns
    -------
    dict
        ``bound`` (the value, None when the sample is too small or the bound is infinite),
        ``m`` (its rank from the top, 0 when too small), ``achieved_confidence``, ``n``, and
        ``n_needed`` (cases needed for m = 1).
    """
    a = np.asarray(list(values), dtype=float)
    a = np.where(np.isfinite(a), a, np.inf)
    n = int(a.size)
    needed = samples_needed(probability, confidence)
    out: dict[str, Any] = {
        "bound": None,
        "m": 0,
        "achieved_confidence": None,
        "n": n,
        "n_needed": needed,
        "too_small": n < needed,
    }
    if n < needed:
        return out
    m = 1
    while m < n and _binom_sf(m + 1, n, 1.0 - probability) >= confidence:
        m += 1
    x = float(np.sort(a)[n - m])
    out.update(
        m=m,
        bound=x if math.isfinite(x) else None,
        achieved_confidence=_binom_sf(m, n, 1.0 - probability),
    )
    return out


# --------------------------------------------------------------------------------------------
# Campaign statistics
# --------------------------------------------------------------------------------------------


def percentile(a: np.ndarray, p: float) -> float:
    """Linear percentile like numpy's, with +inf values last (numpy's gives NaN near them).

    Equal to :func:`numpy.percentile` on finite data; inf when the percentile touches an
    infinite value; NaN for an empty array.
    """
    a = np.asarray(a, dtype=float)
    if not a.size:
        return math.nan
    if np.all(np.isfinite(a)):
        return float(np.percentile(a, p))
    s = np.sort(a)
    pos = p / 100.0 * (s.size - 1)
    lo = math.floor(pos)
    t = pos - lo
    if t == 0.0 or not math.isfinite(s[lo]):
        return float(s[lo])
    x, y = float(s[lo]), float(s[lo + 1])
    if not math.isfinite(y):
        return math.inf
    return x + (y - x) * t if t < 0.5 else y - (y - x) * (1.0 - t)


class MethodStats:
    """Running aggregates of one method over a campaign's cases (a few floats per case).

    Statistics cover every case: a failed case (or a non-finite value) counts as +inf in the
    maxima, percentiles and order-statistic bounds, so they can only get worse with failures;
    an infinite statistic is written as null, with ``n_finished`` beside ``n_cases``.

    Memory: the exact percentiles and order-statistic bounds need every value, so each case
    keeps 8 bytes per column and its id in packed machine arrays (48 bytes a case, 4.8 MB
    for 10^5 cases), never Python objects; nothing else grows with the cases but the ids of
    the failed ones.
    """

    def __init__(self) -> None:
        self.n = self.ok = self.within = 0
        self.failed: list[int] = []
        self.case_ids = array("q")
        self.cols: dict[str, array] = {k: array("d") for k in (*TERMINAL, "q_max_kpa")}

    def add(self, case_id: int, row: Mapping[str, Any], bounds: Mapping[str, Any]) -> None:
        """Count one case's row, judging it against `bounds`."""
        self.n += 1
        self.within += judge(row, bounds)
        self.case_ids.append(case_id)
        ok = row.get("status") == "ok"
        if ok:
            self.ok += 1
        else:
            self.failed.append(case_id)
        for k in TERMINAL:
            x = abs(number(value(row, f"terminal.{k}"))) if ok else math.inf
            self.cols[k].append(x if math.isfinite(x) else math.inf)
        q = number(value(row, "q_max_kpa")) if ok else math.inf
        self.cols["q_max_kpa"].append(q if math.isfinite(q) else math.inf)

    def summary(self, probability: float = 0.99, confidence: float = 0.95) -> dict[str, Any]:
        """The method's entry of the campaign ``summary.json``."""
        n_fail = self.n - self.within
        out: dict[str, Any] = {
            "n_cases": self.n,
            "n_finished": self.ok,
            "n_ok": self.ok,
            "n_failed": len(self.failed),
            "n_within_bounds": self.within,
            "n_outside_bounds": n_fail,
        }
        arrays = {k: np.array(v, dtype=float) for k, v in self.cols.items()}
        ids = np.array(self.case_ids, dtype=np.int64)

        def finite(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        def worst(a: np.ndarray) -> tuple[float | None, int | None]:
            if not a.size:
                return None, None
            i = int(np.argmax(a))
            return finite(a[i]), int(ids[i])

        out["max_abs"] = {k: worst(arrays[k])[0] for k in TERMINAL}
        out["q_max_kpa"] = worst(arrays["q_max_kpa"])[0]
        out["worst_case_id"] = {k: worst(a)[1] for k, a in arrays.items()}
        out["percentiles"] = {
            f"p{p}": {k: (finite(percentile(a, p)) if a.size else None) for k, a in arrays.items()}
            for p in PERCENTILES
        }
        out["percentiles_of"] = (
            "|dh_m|, |dv_mps|, |dgamma_deg| and q_max_kpa over all cases, a failed case "
            "counting as +inf (null: infinite)"
        )
        out["failed_case_ids"] = self.failed
        out["confidence"] = {
            "confidence": confidence,
            "probability": probability,
            "failures": n_fail,
            "p_fail_upper": clopper_pearson_upper(n_fail, self.n, confidence) if self.n else None,
            "order_statistics": {
                k: order_statistic_bound(a, probability, confidence) for k, a in arrays.items()
            },
        }
        return out


def confidence_text(method: str, stats: Mapping[str, Any]) -> str:
    """One line stating a method's confidence statistics (from its campaign summary entry)."""
    c = stats.get("confidence") or {}
    conf, prob = c.get("confidence"), c.get("probability")
    if conf is None or prob is None:
        return f"{method}: no confidence statistics in this summary"
    head = (
        f"{method}: {c.get('failures')} of {stats.get('n_cases')} cases outside the bounds; "
        f"p_fail <= {100 * number(c.get('p_fail_upper')):.3g} % at {100 * conf:g} % confidence"
    )
    parts = []
    for key, o in (c.get("order_statistics") or {}).items():
        if o.get("too_small"):
            return (
                f"{head}; {o['n']} cases are too few for a {100 * prob:g} % / {100 * conf:g} % "
                f"order-statistic bound (needs {o['n_needed']})"
            )
        parts.append(f"{key} <= {o['bound']:.4g}" if o.get("bound") is not None else f"{key}: inf")
    return f"{head}; with {100 * conf:g} % confidence {100 * prob:g} % of cases have " + ", ".join(
        parts
    )


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------


def write_summary(out_dir: str | Path, summary: Mapping[str, Any]) -> None:
    """Write ``out_dir/summary.json`` atomically (NaN and inf become null)."""
    write_json(Path(out_dir) / SUMMARY, dict(summary))


def read_summary(results_dir: str | Path) -> dict[str, Any]:
    """Read and check ``results_dir/summary.json``.

    Raises
    ------
    SummaryError
        Missing, not JSON, not an object, an unknown ``kind``, no ``bounds`` object, or (a run)
        ``runs`` not a list of objects with a ``method`` and ``status``. One line naming the
        file.
    """
    path = Path(results_dir) / SUMMARY
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise SummaryError(f"{path}: no summary.json (is this a results directory?)") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise SummaryError(f"{path}: not valid JSON: {exc}") from None
    except OSError as exc:
        raise SummaryError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not isinstance(data, dict):
        raise SummaryError(f"{path}: expected a JSON object, got {type(data).__name__}")
    kind = data.get("kind", "run")
    if kind not in ("run", "campaign"):
        raise SummaryError(f"{path}: unknown kind {kind!r} (expected 'run' or 'campaign')")
    if "bounds" in data and not isinstance(data["bounds"], dict):
        raise SummaryError(f"{path}: bounds: expected an object")
    if kind == "run" and "runs" in data:
        runs = data["runs"]
        if not isinstance(runs, list):
            raise SummaryError(f"{path}: runs: expected a list, got {type(runs).__name__}")
        for i, run in enumerate(runs):
            if not isinstance(run, dict):
                raise SummaryError(f"{path}: runs[{i}]: expected an object")
            for key in ("method", "status"):
                if key not in run:
                    raise SummaryError(f"{path}: runs[{i}]: no {key!r} field")
    if kind == "campaign" and not isinstance(data.get("methods", {}), dict):
        raise SummaryError(f"{path}: methods: expected an object")
    return data


def csv_cell(x: Any) -> Any:
    """A value as ``results.csv`` writes it: floats round-trip exactly, None is empty."""
    if x is None:
        return ""
    if isinstance(x, float):
        return repr(x)
    return x


def write_results_csv(path: str | Path, columns: Sequence[str], rows: Iterable[Sequence]) -> None:
    """Write ``results.csv`` atomically, streaming `rows` (cells in `columns` order)."""
    with atomic_writer(Path(path)) as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(list(columns))
        for row in rows:
            writer.writerow([csv_cell(x) for x in row])


def read_results_csv(path: str | Path) -> Iterator[dict[str, str]]:
    """The rows of a ``results.csv``, as dicts of strings (coerce with :func:`number`).

    Raises
    ------
    SummaryError
        The file is missing, unreadable (not text, not CSV) or has no ``method`` column.
    """
    path = Path(path)
    try:
        fh = open(path, newline="")
    except FileNotFoundError:
        raise SummaryError(f"{path}: missing (the campaign's per-case results)") from None
    except OSError as exc:
        raise SummaryError(f"{path}: cannot read: {exc.strerror or exc}") from None
    with fh:
        try:
            reader = csv.DictReader(fh)
            if reader.fieldnames and "method" not in reader.fieldnames:
                raise SummaryError(f"{path}: no 'method' column")
            yield from reader
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise SummaryError(f"{path}: cannot read: {exc}") from None
