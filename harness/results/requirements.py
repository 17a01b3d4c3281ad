"""Requirements as Signal Temporal Logic: parsing, signals, robustness (issue 18, section 1).

A requirement is an STL formula over a run's signals in RTAMT's discrete-time syntax
(``always``, ``eventually``, ``until``, time intervals in seconds, ``abs``, arithmetic,
comparisons, ``and``, ``or``, ``not``, ``implies``), with a ``scale`` (its robustness is the
formula's robustness divided by it) and a ``severity`` (``"fail"`` or ``"warn"``). A scenario
writes them in its ``[requirements]`` table::

    [requirements.recovery_after_gust]
    formula = "always[100:230] (abs(h_m - h_ref_m) <= 50)"
    scale = 50
    severity = "fail"
    doc = "Altitude tracking back within 50 m after the t = 100 s gust"

A formula is evaluated at t = 0 on the histories sampled at the guidance steps, plus one
sample at the final instant (``RunResult.signal_history`` in the runner). A *terminal*
requirement sets ``final = true``: its formula is evaluated at the last sample (the final
state) instead of t = 0, so ``formula = "abs(dh_m) <= 500"``, ``final = true`` is Table 1's
terminal altitude row.

Signals are the history columns and the derived signals of :func:`derived_signals`; every
one is listed, with its unit, meaning and the plants that produce it, in :data:`SIGNALS`.

The default requirement set (:func:`default_requirements`) is Table 1 and the default health
checks, shipped as ``harness/data/requirements/table1.toml`` in the same format and templated
on ``[bounds]``. Its fail-severity entries reproduce ``harness.results.contract.robustness`` term by
term (:func:`aggregate` gives the run's robustness and binding requirement).
:func:`evaluate_default` evaluates the default set with numpy alone (the same numbers as
RTAMT, a fraction of the cost); :func:`evaluate` evaluates any set with RTAMT.

This module imports only numpy, rtamt (and its ANTLR runtime, whose lexer lists a formula's
signals), the standard library and :mod:`harness.errors`; rtamt is imported on first use.
"""

from __future__ import annotations

import contextlib
import difflib
import functools
import io
import logging
import math
import re
import string
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from harness.errors import ResultsError, ScenarioError

__all__ = [
    "AT_CLIP_TOL",
    "BETA_NAMES",
    "DEFAULT_FILE",
    "FAILED_ROBUSTNESS",
    "PLANTS",
    "ROBUSTNESS_FLOOR",
    "SEVERITIES",
    "SIGNALS",
    "STOP_TOL_DEG",
    "SURFACE_LIMIT_DEG",
    "VIOLATION_TOL_RAD",
    "Requirement",
    "RequirementResult",
    "SignalInfo",
    "aggregate",
    "default_requirements",
    "derived_signals",
    "evaluate",
    "evaluate_default",
    "nees_band",
    "parse_requirements",
    "plant_signals",
    "requirement_signals",
]

log = logging.getLogger(__name__)

#: Severities of a requirement, the default first.
SEVERITIES = ("fail", "warn")
#: The plants a signal can come from.
PLANTS = ("point_mass", "jsbsim")
#: The deviations (7) the EKF estimates, in the order of its state.
BETA_NAMES = ("drho", "dct", "dcl", "dcd")
#: Lowest robustness of a finished run (``harness.results.contract.ROBUSTNESS_FLOOR``).
ROBUSTNESS_FLOOR = -100.0
#: Robustness of a failed run (``harness.results.contract.FAILED_ROBUSTNESS``).
FAILED_ROBUSTNESS = -1000.0
#: Tolerance on counting a control violation, rad (the runner's ``VIOLATION_TOL``).
VIOLATION_TOL_RAD = 1e-6
#: An estimate counts as at its clip where ``|estimate| >= beta_limit - AT_CLIP_TOL``. The EKF
#: hands the controller its estimate clipped to exactly ``+-beta_limit`` and counts a step as
#: clipped where ``|beta| >= beta_limit``, so this only absorbs the round trip through a file.
AT_CLIP_TOL = 1e-12
#: The elevator's stop, deg (``guidance.ghame_constants.SURFACE_LIMIT_DEG``).
SURFACE_LIMIT_DEG = 20.0
#: Within this of the stop the elevator is at its stop, deg (the JSBSim plant's ``_STOP_TOL_DEG``).
STOP_TOL_DEG = 1e-6
#: The default requirement set, a template on ``[bounds]`` (package data).
DEFAULT_FILE = "harness/data/requirements/table1.toml"

_KEYS = ("formula", "scale", "severity", "doc", "final", "enabled", "plant")
_BOUND_KEYS = (
    "dh_m",
    "dv_mps",
    "dgamma_deg",
    "q_max_kpa",
    "alpha_min_deg",
    "alpha_max_deg",
    "throttle_min",
    "throttle_max",
    "alpha_rate_max_dps",
)


# --------------------------------------------------------------------------------------------
# Signals
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SignalInfo:
    """One signal a formula may name.

    Attributes
    ----------
    name : str
        The name in a formula.
    unit : str
        Its unit (``"1"`` for a dimensionless number or a 0/1 flag).
    meaning : str
        What it is.
    plants : tuple of str
        The plants that produce it (:data:`PLANTS`).
    source : str
        ``"history"`` (a column of the run's history), ``"ekf"`` (a history column of the
        EKF laws only: proposed, proposed_q, nmpc, ...) or ``"derived"`` (:func:`derived_signals`).
    """

    name: str
    unit: str
    meaning: str
    plants: tuple[str, ...] = PLANTS
    source: str = "history"


def _signals() -> dict[str, SignalInfo]:
    both, pm, js = PLANTS, ("point_mass",), ("jsbsim",)
    rows: list[tuple[str, str, str, tuple[str, ...], str]] = [
        ("t_s", "s", "time of the sample (guidance step k: k period; then the final instant)",
         both, "history"),
        ("h_m", "m", "altitude of the truth vehicle", both, "history"),
        ("v_mps", "m/s", "speed of the truth vehicle", both, "history"),
        ("gamma_deg", "deg", "flight-path angle of the truth vehicle", both, "history"),
        ("m_kg", "kg", "mass of the truth vehicle", both, "history"),
        ("h_ref_m", "m", "reference altitude", both, "history"),
        ("v_ref_mps", "m/s", "reference speed", both, "history"),
        ("gamma_ref_deg", "deg", "reference flight-path angle", both, "history"),
        ("alpha_cmd_deg", "deg", "angle of attack commanded by the guidance law", both, "history"),
        ("throttle_cmd", "1", "throttle commanded by the guidance law", both, "history"),
        ("alpha_deg", "deg", "angle of attack applied (after the plant's box and rate limits)",
         both, "history"),
        ("throttle", "1", "throttle applied", both, "history"),
        ("alpha_prev_deg", "deg", "applied alpha in effect before the step", both, "history"),
        ("q_kpa", "kPa", "dynamic pressure at the sample", both, "history"),
        ("q_step_max_kpa", "kPa",
         "largest dynamic pressure over the step's integration (RK4 or JSBSim steps)",
         both, "history"),
        ("guidance_step_ms", "ms", "wall time of the guidance step (not reproducible)", both,
         "history"),
        ("step_flown", "1", "1 at a guidance step, 0 at the final instant", both, "history"),
        ("h_est_m", "m", "EKF altitude estimate", both, "ekf"),
        ("v_est_mps", "m/s", "EKF speed estimate", both, "ekf"),
        ("gamma_est_deg", "deg", "EKF flight-path-angle estimate", both, "ekf"),
        ("m_est_kg", "kg", "EKF mass estimate", both, "ekf"),
        *[(f"{d}_est", "1", f"EKF estimate of {d} (clipped to +-beta_limit)", both, "ekf")
          for d in BETA_NAMES],
        *[(f"{d}_std", "1", f"EKF standard deviation of {d}", both, "ekf") for d in BETA_NAMES],
        ("beta_nees", "1",
         "NEES of the EKF's beta against the flown (point mass) or effective (JSBSim) truth, "
         "4 dof", both, "ekf"),
        *[(f"{d}_eff", "1",
           f"effective {d} of the step: the constant deviation with which the guidance model "
           "reproduces the density and forces flown (docs/method/effective_truth.md)", both,
           "history") for d in BETA_NAMES],
        ("alpha_flown_deg", "deg", "q-weighted mean alpha flown over the step", js, "history"),
        ("alpha_flown_std_deg", "deg", "spread of the alpha flown over the step", js,
         "history"),
        ("mach_flown", "1", "q-weighted mean Mach over the step", js, "history"),
        ("elevator_flown_deg", "deg", "q-weighted mean elevator over the step", js, "history"),
        ("throttle_flown", "1", "q-weighted mean throttle over the step", js, "history"),
        ("alpha_true_deg", "deg", "angle of attack the JSBSim aircraft flies", js, "history"),
        ("alpha_error_deg", "deg", "alpha command in effect minus the alpha flown", js,
         "history"),
        ("elevator_deg", "deg", "elevator deflection (stop at +-20 deg)", js, "history"),
        ("elevator_stop_fraction", "1",
         "fraction of the JSBSim steps so far that ended with the elevator at its stop (at "
         "the end: the summary's elevator_saturation_fraction)", js, "history"),
        ("dh_m", "m", "altitude tracking error h_m - h_ref_m (terminal error at the last sample)",
         both, "derived"),
        ("dv_mps", "m/s", "speed tracking error v_mps - v_ref_mps", both, "derived"),
        ("dgamma_deg", "deg", "flight-path-angle tracking error gamma_deg - gamma_ref_deg", both,
         "derived"),
        ("alpha_rate_degps", "deg/s",
         "applied alpha rate over the step: (alpha_deg - alpha_prev_deg) / period", both,
         "derived"),
        ("alpha_cmd_rate_degps", "deg/s",
         "commanded alpha rate over the step: (alpha_cmd_deg - alpha_prev_deg) / period "
         "(0 at the final instant)", both, "derived"),
        ("alpha_cmd_out", "1",
         "1 at a step whose commanded alpha is outside [alpha_min, alpha_max] by more than "
         "1e-6 rad, else 0", both, "derived"),
        ("throttle_cmd_out", "1",
         "1 at a step whose commanded throttle is outside [throttle_min, throttle_max] by more "
         "than 1e-6, else 0", both, "derived"),
        ("alpha_cmd_rate_out", "1",
         "1 at a step whose commanded alpha moves more than alpha_rate_max * period + 1e-6 rad "
         "from alpha_prev, else 0", both, "derived"),
        ("alpha_cmd_violations", "1", "running count of alpha_cmd_out (the total at the end)",
         both, "derived"),
        ("throttle_cmd_violations", "1", "running count of throttle_cmd_out", both, "derived"),
        ("alpha_cmd_rate_violations", "1", "running count of alpha_cmd_rate_out", both,
         "derived"),
        *[(f"{d}_at_clip", "1",
           f"1 where |{d}_est| >= beta_limit - 1e-12 (the estimate at its clip), else 0", both,
           "derived") for d in BETA_NAMES],
        *[(f"{d}_clip_fraction", "1",
           f"fraction of the guidance steps so far with {d} at its clip (at the end: of all)",
           both, "derived") for d in BETA_NAMES],
        ("beta_nees_mean", "1", "running time average of beta_nees", pm, "derived"),
        ("beta_nees_lo", "1",
         "lower end of the 95 % band of the time-averaged NEES over the steps so far "
         "(chi-square with 4 K dof, divided by K)", pm, "derived"),
        ("beta_nees_hi", "1", "upper end of that band", pm, "derived"),
        ("elevator_at_stop", "1", "1 where |elevator_deg| >= 20 - 1e-6 deg, else 0", js,
         "derived"),

    ]  # fmt: skip
    return {r[0]: SignalInfo(*r) for r in rows}


#: Every signal a formula may name: name -> :class:`SignalInfo` (for the docs generator).
SIGNALS: dict[str, SignalInfo] = _signals()


def plant_signals(plant: str, *, ekf: bool = True) -> frozenset[str]:
    """The signals a run on `plant` produces (the `signals` of :func:`parse_requirements`).

    Parameters
    ----------
    plant : str
        ``"point_mass"`` or ``"jsbsim"``.
    ekf : bool, optional
        Include the EKF laws' signals (default True: a scenario's laws may include them).

    Returns
    -------
    frozenset of str
    """
    return frozenset(
        name
        for name, s in SIGNALS.items()
        if plant in s.plants and (ekf or (s.source != "ekf" and not _needs_ekf(name)))
    )


def _needs_ekf(name: str) -> bool:
    return name.startswith(BETA_NAMES) or name.startswith("beta_nees")


def _running_fraction(flag: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Steps flagged so far over steps so far (the final instant adds no step)."""
    steps = np.maximum(np.cumsum(step), 1.0)
    return np.cumsum(flag * step) / steps


#: Up to this many averaged steps the band is exact (chi-square quantiles by bisection, cached);
#: beyond, Wilson-Hilferty's approximation, within 0.3 % there.
_NEES_EXACT_STEPS = 25


def nees_band(k: np.ndarray | float, dof: int = 4, p: float = 0.95) -> tuple[Any, Any]:
    """Two-sided `p` band of a time-averaged NEES over `k` steps (Bar-Shalom et al. 2001, 5.4).

    ``k`` times the time average is chi-square with ``dof k`` degrees of freedom when the
    filter is consistent and its errors are independent in time; the band is its
    ``(1 -+ p) / 2`` quantiles divided by ``k``. They are exact (bisection on the chi-square
    CDF, closed form for an even number of degrees of freedom) up to
    :data:`_NEES_EXACT_STEPS` steps and Wilson-Hilferty's approximation beyond.

    Parameters
    ----------
    k : float or numpy.ndarray
        Steps averaged (whole numbers >= 1).
    dof : int, optional
        Degrees of freedom of one NEES (4: the deviations; must be even).
    p : float, optional
        Probability of the band.

    Returns
    -------
    lo, hi : float or numpy.ndarray
        The band, like `k`.
    """
    kk = np.asarray(k, dtype=float)
    n = dof * kk
    z = _normal_quantile(0.5 + 0.5 * p)
    c = 2.0 / (9.0 * n)
    lo = n * (1.0 - c - z * np.sqrt(c)) ** 3 / kk
    hi = n * (1.0 - c + z * np.sqrt(c)) ** 3 / kk
    small = np.array(kk <= _NEES_EXACT_STEPS, ndmin=1)
    if np.any(small):
        lo, hi = np.array(lo, dtype=float, ndmin=1), np.array(hi, dtype=float, ndmin=1)
        exact_lo, exact_hi = _exact_band(dof, p)
        ks = np.rint(np.array(kk, ndmin=1)[small]).astype(int) - 1
        lo[small], hi[small] = exact_lo[ks], exact_hi[ks]
        if kk.ndim == 0:
            return float(lo[0]), float(hi[0])
    return lo, hi


@functools.lru_cache(maxsize=8)
def _exact_band(dof: int, p: float) -> tuple[np.ndarray, np.ndarray]:
    """The exact band of :func:`nees_band` for 1 .. :data:`_NEES_EXACT_STEPS` steps."""
    ks = range(1, _NEES_EXACT_STEPS + 1)
    lo = np.array([_chi2_quantile_even(0.5 - 0.5 * p, dof * k) / k for k in ks])
    hi = np.array([_chi2_quantile_even(0.5 + 0.5 * p, dof * k) / k for k in ks])
    return lo, hi


@functools.lru_cache(maxsize=512)
def _chi2_quantile_even(p: float, dof: int) -> float:
    """The `p` quantile of chi-square with an even `dof`, by bisection on its closed-form CDF."""
    m = dof // 2

    def cdf(x: float) -> float:  # 1 - P(Poisson(x / 2) < m)
        y = 0.5 * x
        if y <= 0:
            return 0.0
        terms = [math.exp(-y + j * math.log(y) - math.lgamma(j + 1)) for j in range(m)]
        return 1.0 - math.fsum(terms)

    lo, hi = 0.0, max(10.0, 10.0 * dof)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if cdf(mid) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


@functools.lru_cache(maxsize=8)
def _normal_quantile(p: float) -> float:
    """Standard normal quantile, by bisection on :func:`math.erf` (p in (0, 1))."""
    lo, hi = -10.0, 10.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if 0.5 * (1.0 + math.erf(mid / math.sqrt(2.0))) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def derived_signals(
    history: Mapping[str, np.ndarray], *, beta_limit: float, bounds: Mapping[str, Any]
) -> dict[str, np.ndarray]:
    """The derived signals of :data:`SIGNALS` from a run's history columns.

    Parameters
    ----------
    history : mapping of str to numpy.ndarray
        The columns of ``RunResult.signal_history()``, each of shape (n,): ``t_s``, the state,
        reference, command and control columns, ``alpha_prev_deg`` and ``step_flown``, the EKF
        columns where the law has an EKF, the plant's. A column it lacks leaves out the
        signals derived from it.
    beta_limit : float
        The EKF's clip, ``[ekf] beta_limit``.
    bounds : mapping
        The summary's bounds in file units (``alpha_min_deg``, ``alpha_max_deg``,
        ``throttle_min``, ``throttle_max``, ``alpha_rate_max_dps``, ...).

    Returns
    -------
    dict of str to numpy.ndarray
        Each derived signal of shape (n,).
    """
    h = {k: np.asarray(v, dtype=float) for k, v in history.items()}
    out: dict[str, np.ndarray] = {}
    for err, x, r in (
        ("dh_m", "h_m", "h_ref_m"),
        ("dv_mps", "v_mps", "v_ref_mps"),
        ("dgamma_deg", "gamma_deg", "gamma_ref_deg"),
    ):
        if x in h and r in h:
            out[err] = h[x] - h[r]
    t = h.get("t_s")
    n = 0 if t is None else t.size
    step = h.get("step_flown", np.ones(n))
    flown = step > 0.5
    period = float(t[1] - t[0]) if n > 1 else 1.0
    tol_deg = math.degrees(VIOLATION_TOL_RAD)
    if "alpha_prev_deg" in h:
        prev = h["alpha_prev_deg"]
        if "alpha_deg" in h:
            out["alpha_rate_degps"] = (h["alpha_deg"] - prev) / period
        if "alpha_cmd_deg" in h:
            d_cmd = np.where(flown, h["alpha_cmd_deg"] - prev, 0.0)
            out["alpha_cmd_rate_degps"] = d_cmd / period
            rate = _bound(bounds, "alpha_rate_max_dps")
            bad = np.abs(d_cmd) > math.degrees(math.radians(rate) * period) + tol_deg
            out["alpha_cmd_rate_out"] = (bad & flown).astype(float)
    if "alpha_cmd_deg" in h:
        a = h["alpha_cmd_deg"]
        lo, hi = _bound(bounds, "alpha_min_deg"), _bound(bounds, "alpha_max_deg")
        out["alpha_cmd_out"] = (((a < lo - tol_deg) | (a > hi + tol_deg)) & flown).astype(float)
    if "throttle_cmd" in h:
        u = h["throttle_cmd"]
        lo, hi = _bound(bounds, "throttle_min"), _bound(bounds, "throttle_max")
        bad = (u < lo - VIOLATION_TOL_RAD) | (u > hi + VIOLATION_TOL_RAD)
        out["throttle_cmd_out"] = (bad & flown).astype(float)
    for flag, count in (
        ("alpha_cmd_out", "alpha_cmd_violations"),
        ("throttle_cmd_out", "throttle_cmd_violations"),
        ("alpha_cmd_rate_out", "alpha_cmd_rate_violations"),
    ):
        if flag in out:
            out[count] = np.cumsum(out[flag])
    for d in BETA_NAMES:
        if f"{d}_est" in h:
            at = (np.abs(h[f"{d}_est"]) >= beta_limit - AT_CLIP_TOL).astype(float)
            out[f"{d}_at_clip"] = at
            out[f"{d}_clip_fraction"] = _running_fraction(at, step)
    if "beta_nees" in h:
        k = np.maximum(np.cumsum(step), 1.0)
        out["beta_nees_mean"] = np.cumsum(h["beta_nees"] * step) / k
        out["beta_nees_lo"], out["beta_nees_hi"] = nees_band(k)
    if "elevator_deg" in h:
        at = (np.abs(h["elevator_deg"]) >= SURFACE_LIMIT_DEG - STOP_TOL_DEG).astype(float)
        out["elevator_at_stop"] = at
    return out


def requirement_signals(
    history: Mapping[str, np.ndarray], *, beta_limit: float, bounds: Mapping[str, Any]
) -> dict[str, np.ndarray]:
    """The history columns and the derived signals in one mapping (what :func:`evaluate` takes).

    Parameters
    ----------
    history, beta_limit, bounds
        As :func:`derived_signals`.

    Returns
    -------
    dict of str to numpy.ndarray
    """
    out = {k: np.asarray(v, dtype=float) for k, v in history.items()}
    out.update(derived_signals(history, beta_limit=beta_limit, bounds=bounds))
    return out


def _bound(bounds: Mapping[str, Any], key: str) -> float:
    try:
        return float(bounds[key])
    except (KeyError, TypeError, ValueError):
        raise ResultsError(
            f"bounds: no number {key!r} (expected {', '.join(_BOUND_KEYS)})"
        ) from None


# --------------------------------------------------------------------------------------------
# Requirements and their parsing
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Requirement:
    """One requirement: an STL formula, its scale and severity.

    Attributes
    ----------
    id : str
        Its name, the key of ``[requirements.<id>]``.
    formula : str
        RTAMT discrete-time STL over :data:`SIGNALS`, intervals in seconds.
    scale : float
        > 0; the reported robustness is the formula's divided by it.
    severity : str
        ``"fail"`` (a violation fails the run) or ``"warn"`` (it makes the verdict WARN).
    doc : str
        What it asks, in words.
    final : bool
        Evaluate at the last sample (the final state) instead of t = 0: the spelling of a
        terminal requirement.
    enabled : bool
        False: listed but not evaluated (a default switched off).
    plant : str or None
        The plant it applies to (None: every plant); on another plant it is not evaluated.
    """

    id: str
    formula: str
    scale: float = 1.0
    severity: str = "fail"
    doc: str = ""
    final: bool = False
    enabled: bool = True
    plant: str | None = None


@dataclass(frozen=True)
class RequirementResult:
    """The robustness of one requirement on one run.

    Attributes
    ----------
    id : str
    robustness : float
        The formula's robustness divided by the requirement's scale (NaN: a signal was not
        finite).
    satisfied : bool
        The formula's robustness >= 0, decided before the division by the scale (so a value
        one ulp over a bound is a violation even where the quotient rounds to 0); False for
        NaN. For the default set, the bound's direct comparison (``|dh| <= dh_max``, ...), as
        ``harness.results.contract.judge`` decides it.
    severity : str
    worst_t_s : float
        The time at which the robustness is attained (see :func:`evaluate`).
    formula : str
    """

    id: str
    robustness: float
    satisfied: bool
    severity: str
    worst_t_s: float
    formula: str


def _error(source: str, rid: str, key: str | None, message: str) -> ScenarioError:
    return ScenarioError(source, key, message, table=f"requirements.{rid}")


@functools.lru_cache(maxsize=1024)
def _identifiers(formula: str) -> tuple[tuple[str, int], ...]:
    """The identifiers of `formula` with their columns (RTAMT's own lexer)."""
    from antlr4 import InputStream
    from rtamt.antlr.parser.stl.StlLexer import StlLexer

    with contextlib.redirect_stdout(io.StringIO()):  # ANTLR prints a version note
        lexer = StlLexer(InputStream(formula))
    lexer.removeErrorListeners()
    return tuple(
        (tok.text, tok.column) for tok in lexer.getAllTokens() if tok.type == StlLexer.Identifier
    )


def parse_requirements(
    table: Mapping[str, Any], *, source: str, signals: Iterable[str]
) -> tuple[Requirement, ...]:
    """The requirements of a scenario's ``[requirements]`` table, checked without a history.

    Parameters
    ----------
    table : mapping
        ``{id: {"formula": ..., "scale": ..., ...}}``, the TOML table as read.
    source : str
        The file, for the messages.
    signals : iterable of str
        The signals the scenario's plant produces (:func:`plant_signals`).

    Returns
    -------
    tuple of Requirement
        In the table's order.

    Raises
    ------
    ScenarioError
        One line naming `source`, ``[requirements.<id>]`` and the key: an unknown key, a
        formula that is not a string or not STL (with the parser's column), an unknown signal
        (with a did-you-mean), a signal the plant does not produce, a scale that is not a
        number > 0, an unknown severity, a ``final``/``enabled`` that is not a boolean.
    """
    produced = frozenset(signals)
    out = []
    if not isinstance(table, Mapping):
        raise ScenarioError(source, None, "expected a table of requirements", table="requirements")
    for rid, entry in table.items():
        if not isinstance(entry, Mapping):
            raise _error(source, rid, None, f"expected a table, got {entry!r}")
        for key in entry:
            if key not in _KEYS:
                near = difflib.get_close_matches(key, _KEYS, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                raise _error(source, rid, key, f"unknown key{hint}; expected {', '.join(_KEYS)}")
        if "formula" not in entry:
            raise _error(source, rid, "formula", "missing (an STL formula over the signals)")
        formula = entry["formula"]
        if not isinstance(formula, str) or not formula.strip():
            raise _error(source, rid, "formula", f"expected an STL formula string, got {formula!r}")
        scale = entry.get("scale", 1.0)
        if isinstance(scale, bool) or not isinstance(scale, int | float):
            raise _error(source, rid, "scale", f"expected a number > 0, got {scale!r}")
        if not (math.isfinite(scale) and scale > 0):
            raise _error(source, rid, "scale", f"expected a number > 0, got {scale!r}")
        severity = entry.get("severity", "fail")
        if severity not in SEVERITIES:
            raise _error(
                source,
                rid,
                "severity",
                f"expected one of {', '.join(SEVERITIES)}, got {severity!r}",
            )
        for key in ("final", "enabled"):
            if not isinstance(entry.get(key, True), bool):
                raise _error(source, rid, key, f"expected true or false, got {entry[key]!r}")
        plant = entry.get("plant")
        if plant is not None and plant not in PLANTS:
            raise _error(
                source, rid, "plant", f"expected one of {', '.join(PLANTS)}, got {plant!r}"
            )
        doc = entry.get("doc", "")
        if not isinstance(doc, str):
            raise _error(source, rid, "doc", f"expected a string, got {doc!r}")
        applies = plant is None or plant in _plants_of(produced)
        for name, col in _identifiers(formula):
            if name not in SIGNALS:
                near = difflib.get_close_matches(name, SIGNALS, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise _error(
                    source, rid, "formula", f"unknown signal {name!r} at column {col + 1}{hint}"
                )
            if applies and name not in produced:
                only = " and ".join(SIGNALS[name].plants)
                raise _error(
                    source,
                    rid,
                    "formula",
                    f"signal {name!r} is produced by the {only} plant only, not this scenario's",
                )
        try:
            _compile(formula)
        except _SyntaxError as exc:
            raise _error(source, rid, "formula", f"not STL at {exc}") from None
        out.append(
            Requirement(
                id=str(rid),
                formula=formula,
                scale=float(scale),
                severity=severity,
                doc=doc,
                final=entry.get("final", False),
                enabled=entry.get("enabled", True),
                plant=plant,
            )
        )
    return tuple(out)


def _plants_of(produced: frozenset[str]) -> set[str]:
    """The plants whose plant-only signals all appear in `produced`."""
    out = set()
    for plant in PLANTS:
        own = {n for n, s in SIGNALS.items() if s.plants == (plant,) and s.source != "ekf"}
        if own <= produced:
            out.add(plant)
    return out


def default_requirements(
    bounds: Mapping[str, Any], *, plant: str, disabled: Iterable[str] = ()
) -> tuple[Requirement, ...]:
    """The default requirement set: Table 1 on `bounds` and the default health checks.

    Read from :data:`DEFAULT_FILE` with ``${key}`` replaced by ``repr(bounds[key])``.

    Parameters
    ----------
    bounds : mapping
        The summary's bounds in file units (``dh_m``, ``dv_mps``, ``dgamma_deg``,
        ``q_max_kpa``, the control bounds).
    plant : str
        ``"point_mass"`` or ``"jsbsim"``: entries for the other plant are left out.
    disabled : iterable of str, optional
        Ids to switch off (kept, with ``enabled`` False).

    Returns
    -------
    tuple of Requirement
        ``dh_m``, ``dv_mps``, ``dgamma_deg``, ``q_max_kpa``, ``commanded.alpha``,
        ``commanded.throttle``, ``commanded.alpha_rate`` (severity fail), then
        ``ekf_<d>_clip`` for each deviation, ``elevator_stop`` (JSBSim) and ``ekf_nees`` (point
        mass, disabled) with severity warn.
    """
    if plant not in PLANTS:
        raise ValueError(f"plant: expected one of {', '.join(PLANTS)}, got {plant!r}")
    reqs = _defaults_on(_key(bounds))
    off = set(disabled)
    unknown = off - {r.id for r in reqs}
    if unknown:
        raise ValueError(f"disabled: no default requirement {sorted(unknown)}")
    return tuple(
        _replace(r, enabled=r.enabled and r.id not in off)
        for r in reqs
        if r.plant is None or r.plant == plant
    )


def _replace(r: Requirement, **changes: Any) -> Requirement:
    from dataclasses import replace

    return replace(r, **changes)


_DEFAULT_TEXT: list[str] = []


def _default_text() -> str:
    if not _DEFAULT_TEXT:
        path = resources.files("harness") / "data" / "requirements" / "table1.toml"
        _DEFAULT_TEXT.append(path.read_text(encoding="utf-8"))
    return _DEFAULT_TEXT[0]


# --------------------------------------------------------------------------------------------
# RTAMT
# --------------------------------------------------------------------------------------------


class _SyntaxError(Exception):
    """RTAMT could not parse a formula (message: RTAMT's, with line:column)."""


_COMPILED: dict[tuple[str, float], Any] = {}


def _compile(formula: str, period_s: float = 1.0) -> Any:
    """The parsed RTAMT specification of `formula` at `period_s`, parsed once and cached."""
    key = (formula, period_s)
    spec = _COMPILED.get(key)
    if spec is not None:
        return spec
    import rtamt

    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    names = {n for n, _ in _identifiers(formula)}
    for name in sorted(names):
        spec.declare_var(name, "float")
    spec.set_sampling_period(period_s, "s", 0.01)
    spec.spec = formula
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # ANTLR prints a version note
            spec.parse()
    except rtamt.RTAMTException as exc:
        text = str(exc).strip()
        m = re.search(r"(\d+):(\d+):\s*(?:Syntax ERROR,\s*)?(.*)", text)
        if m is None:
            raise _SyntaxError(text) from None
        line, col, what = int(m.group(1)), int(m.group(2)) + 1, m.group(3).strip()
        where = f"column {col}" if line == 1 else f"line {line}, column {col}"
        raise _SyntaxError(f"{where}: {what}") from None
    except Exception as exc:  # the ANTLR tree walk on malformed input  # noqa: BLE001
        raise _SyntaxError(f"{type(exc).__name__}: {exc}") from None
    _COMPILED[key] = spec
    return spec


def _period(t_s: np.ndarray) -> float:
    t = np.asarray(t_s, dtype=float)
    if t.size < 2:
        return 1.0
    dt = np.diff(t)
    period = float(np.median(dt))
    if not (period > 0 and np.allclose(dt, period, rtol=1e-6, atol=1e-9)):
        raise ResultsError(
            f"t_s: expected uniform samples, got steps from {dt.min():g} to {dt.max():g} s"
        )
    return period


def _signal_series(
    formula: str, signals: Mapping[str, np.ndarray], n: int
) -> dict[str, list[float]] | None:
    data: dict[str, list[float]] = {}
    for name, _ in _identifiers(formula):
        if name not in signals:
            return None
        a = np.asarray(signals[name], dtype=float)
        if a.shape != (n,):
            raise ResultsError(f"signal {name!r}: expected shape ({n},), got {a.shape}")
        data[name] = a.tolist()
    return data


def _rtamt_series(formula: str, data: dict, t: list[float], period: float) -> np.ndarray:
    spec = _compile(formula, period)
    out = spec.evaluate({"time": t, **data})
    return np.array([v for _, v in out], dtype=float)


def _worst_index(node: Any, i: int, data: dict, t: list[float], period: float, depth: int) -> int:
    """The sample where the robustness of `node` evaluated at sample `i` is attained."""
    from rtamt.syntax.node.ltl.always import Always
    from rtamt.syntax.node.ltl.conjunction import Conjunction
    from rtamt.syntax.node.ltl.disjunction import Disjunction
    from rtamt.syntax.node.ltl.eventually import Eventually
    from rtamt.syntax.node.ltl.implies import Implies
    from rtamt.syntax.node.ltl.neg import Neg
    from rtamt.syntax.node.stl.timed_always import TimedAlways
    from rtamt.syntax.node.stl.timed_eventually import TimedEventually

    if depth > 20:
        return i
    n = len(t)
    if isinstance(node, Always | Eventually | TimedAlways | TimedEventually):
        child = node.children[0]
        if isinstance(node, TimedAlways | TimedEventually):
            a = i + round(float(node.begin) / period)
            b = min(n - 1, i + round(float(node.end) / period))
        else:
            a, b = i, n - 1
        if a > b or a >= n:
            return i
        rho = _rtamt_series(child.name, _sub(data, child.name), t, period)[a : b + 1]
        pick = np.argmin if isinstance(node, Always | TimedAlways) else np.argmax
        j = a + int(pick(np.where(np.isnan(rho), -np.inf if pick is np.argmax else np.inf, rho)))
        return _worst_index(child, j, data, t, period, depth + 1)
    if isinstance(node, Conjunction | Disjunction | Implies):
        left, right = node.children
        rl = _rtamt_series(left.name, _sub(data, left.name), t, period)[i]
        rr = _rtamt_series(right.name, _sub(data, right.name), t, period)[i]
        if isinstance(node, Implies):
            rl = -rl
            take_left = rl >= rr
        elif isinstance(node, Conjunction):
            take_left = rl <= rr
        else:
            take_left = rl >= rr
        child = left if take_left else right
        return _worst_index(child, i, data, t, period, depth + 1)
    if isinstance(node, Neg):
        return _worst_index(node.children[0], i, data, t, period, depth + 1)
    return i


def _sub(data: dict, formula: str) -> dict:
    names = {n for n, _ in _identifiers(formula)}
    return {k: v for k, v in data.items() if k in names}


def evaluate(
    requirements: Sequence[Requirement],
    signals: Mapping[str, np.ndarray],
    *,
    t_s: np.ndarray,
    plant: str | None = None,
) -> list[RequirementResult]:
    """The robustness of each enabled requirement on one run, with RTAMT.

    Offline discrete-time evaluation over the samples `t_s` (uniform; the sampling period is
    taken from them, so intervals are in seconds), at the first sample, or at the last for a
    ``final`` requirement. A requirement naming a signal that `signals` lacks (an EKF signal
    on a law without an EKF, a plant signal of another plant) is not judged for this run and
    is left out of the list, as are disabled ones and, given `plant`, those for another plant.

    ``worst_t_s``, the time at which the robustness is attained, is defined by descending the
    formula from its evaluation sample: ``always[a:b] phi`` at sample i goes to the sample of
    [i + a, i + b] where phi's robustness is least (``eventually``: greatest) and continues in
    phi there; ``and`` (``or``) goes into the operand of least (greatest) robustness, ``not``
    into its operand, ``p implies q`` into the greater of ``not p`` and ``q``; any other
    formula (a predicate, ``until``, ...) stops at the sample it is evaluated at. So for
    ``always (x <= c)`` it is the sample of the largest x, and for a ``final`` requirement
    the last sample.

    Parameters
    ----------
    requirements : sequence of Requirement
    signals : mapping of str to numpy.ndarray
        History columns and derived signals (:func:`requirement_signals`), each of shape (n,).
    t_s : numpy.ndarray, shape (n,)
        Sample times, s.
    plant : str, optional
        The run's plant; a requirement with another ``plant`` is left out (None: none is).

    Returns
    -------
    list of RequirementResult
        In the order of `requirements`.

    Raises
    ------
    ResultsError
        Samples not uniform in time, or a signal of the wrong length.
    """
    t_arr = np.asarray(t_s, dtype=float)
    period = _period(t_arr)
    t = t_arr.tolist()
    n = len(t)
    out = []
    for req in requirements:
        if not req.enabled or n == 0 or (plant and req.plant and req.plant != plant):
            continue
        data = _signal_series(req.formula, signals, n)
        if data is None:
            continue
        rho = _rtamt_series(req.formula, data, t, period)
        i = n - 1 if req.final else 0
        raw = float(rho[i])
        r = raw / req.scale
        if math.isnan(r):
            j = i
        else:
            node = _compile(req.formula, period).ast.specs[0]
            j = _worst_index(node, i, data, t, period, 0)
        # satisfied by direct comparison: the formula's own robustness, not its quotient
        out.append(RequirementResult(req.id, r, raw >= 0, req.severity, t[j], req.formula))
    return out


# --------------------------------------------------------------------------------------------
# The default set with numpy
# --------------------------------------------------------------------------------------------


_FAST: dict[tuple[float, ...], dict[str, tuple[tuple[str, float, bool], tuple[str, ...], Any]]] = {}


def _fast_table(
    bounds: Mapping[str, Any],
) -> dict[str, tuple[tuple[str, float, bool], tuple[str, ...], Any]]:
    """The numpy evaluators by id: (formula, scale, final) of the default, signals, function."""
    key = _key(bounds)
    table = _FAST.get(key)
    if table is None:
        table = _FAST[key] = _make_fast_table(dict(zip(_BOUND_KEYS, key, strict=True)))
    return table


def _make_fast_table(
    bounds: Mapping[str, float],
) -> dict[str, tuple[tuple[str, float, bool], tuple[str, ...], Any]]:
    defaults = {r.id: r for r in _defaults_on(_key(bounds))}

    def terminal(name: str, key: str):
        limit = float(bounds[key])

        def f(s, t):
            e = abs(float(s[name][-1]))
            return 1.0 - e / limit, len(t) - 1, e <= limit

        return f

    def q_term(s, t):
        q = s["q_step_max_kpa"]
        k = int(np.argmax(q))
        limit = float(bounds["q_max_kpa"])
        return 1.0 - float(q[k]) / limit, k, float(q[k]) <= limit

    def count(name: str):
        def f(s, t):
            c = float(s[name][-1])
            return (1.0 if c == 0 else -c), len(t) - 1, c == 0

        return f

    def fraction(name: str, limit: float = 0.05):
        def f(s, t):
            x = float(s[name][-1])
            return (limit - x) / limit, len(t) - 1, x <= limit

        return f

    def nees(s, t):
        m, lo, hi = (float(s[k][-1]) for k in ("beta_nees_mean", "beta_nees_lo", "beta_nees_hi"))
        return min(m - lo, hi - m), len(t) - 1, lo <= m <= hi

    evaluators: dict[str, tuple[tuple[str, ...], Any]] = {
        "dh_m": (("dh_m",), terminal("dh_m", "dh_m")),
        "dv_mps": (("dv_mps",), terminal("dv_mps", "dv_mps")),
        "dgamma_deg": (("dgamma_deg",), terminal("dgamma_deg", "dgamma_deg")),
        "q_max_kpa": (("q_step_max_kpa",), q_term),
        "commanded.alpha": (("alpha_cmd_violations",), count("alpha_cmd_violations")),
        "commanded.throttle": (("throttle_cmd_violations",), count("throttle_cmd_violations")),
        "commanded.alpha_rate": (
            ("alpha_cmd_rate_violations",),
            count("alpha_cmd_rate_violations"),
        ),
        **{
            f"ekf_{d}_clip": ((f"{d}_clip_fraction",), fraction(f"{d}_clip_fraction"))
            for d in BETA_NAMES
        },
        "elevator_stop": (("elevator_stop_fraction",), fraction("elevator_stop_fraction")),
        "ekf_nees": (("beta_nees_mean", "beta_nees_lo", "beta_nees_hi"), nees),
    }
    return {
        rid: ((defaults[rid].formula, defaults[rid].scale, defaults[rid].final), names, ev)
        for rid, (names, ev) in evaluators.items()
    }


_DEFAULTS_ON: dict[tuple[float, ...], tuple[Requirement, ...]] = {}


def _defaults_on(values: tuple[float, ...]) -> tuple[Requirement, ...]:
    reqs = _DEFAULTS_ON.get(values)
    if reqs is None:
        text = _default_text()
        subs = {k: repr(v) for k, v in zip(_BOUND_KEYS, values, strict=True)}
        table = tomllib.loads(string.Template(text).substitute(subs))["requirements"]
        reqs = parse_requirements(table, source=DEFAULT_FILE, signals=SIGNALS)
        _DEFAULTS_ON[values] = reqs
    return reqs


def evaluate_default(
    requirements: Sequence[Requirement],
    signals: Mapping[str, np.ndarray],
    *,
    t_s: np.ndarray,
    bounds: Mapping[str, Any],
    plant: str | None = None,
) -> list[RequirementResult]:
    """:func:`evaluate` with numpy for the entries of the default set, RTAMT for the rest.

    An entry is evaluated with numpy when its id and formula are those of
    :func:`default_requirements` on `bounds` (and its scale and ``final`` too): the terminal
    terms as ``1 - |e|/limit`` on the last sample, ``q_max_kpa`` as ``1 - max q/limit``, the
    count terms as ``1`` if the count is 0 else ``-count``, exactly as
    ``harness.results.contract.robustness`` writes them; RTAMT's numbers agree to rounding (1e-12).
    Any other requirement (a user's, or a default whose formula was changed) goes to
    :func:`evaluate`.

    Parameters
    ----------
    requirements : sequence of Requirement
    signals : mapping of str to numpy.ndarray
        As :func:`evaluate`.
    t_s : numpy.ndarray, shape (n,)
    bounds : mapping
        The bounds the default set was made from (file units).
    plant : str, optional
        As :func:`evaluate`.

    Returns
    -------
    list of RequirementResult
        As :func:`evaluate`.
    """
    table = _fast_table(bounds)
    t = np.asarray(t_s, dtype=float)
    out: list[RequirementResult] = []
    for req in requirements:
        if not req.enabled or t.size == 0 or (plant and req.plant and req.plant != plant):
            continue
        fast = table.get(req.id)
        if fast is None or (req.formula, req.scale, req.final) != fast[0]:
            out.extend(evaluate([req], signals, t_s=t))
            continue
        names, ev = fast[1], fast[2]
        if any(n not in signals for n in names):
            continue
        r, j, ok = ev(signals, t)
        out.append(
            RequirementResult(req.id, float(r), bool(ok), req.severity, float(t[j]), req.formula)
        )
    return out


def _key(bounds: Mapping[str, Any]) -> tuple[float, ...]:
    return tuple(float(_bound(bounds, k)) for k in _BOUND_KEYS)


def aggregate(results: Sequence[RequirementResult], *, status: str = "ok") -> tuple[float, str]:
    """The run's robustness and binding requirement: the least fail-severity robustness.

    The same rule as ``harness.results.contract.robustness``: the least robustness over the
    fail-severity results (the first in order on a tie), floored at :data:`ROBUSTNESS_FLOOR`;
    :data:`FAILED_ROBUSTNESS` and ``"failed"`` for a run whose status is not ``"ok"`` or whose
    fail-severity robustness is not finite.

    Parameters
    ----------
    results : sequence of RequirementResult
    status : str, optional
        The run's status.

    Returns
    -------
    robustness : float
    binding : str
        The id of the requirement that sets it, ``"failed"``, or ``""`` with robustness
        +inf when no fail-severity requirement was judged.
    """
    if status != "ok":
        return FAILED_ROBUSTNESS, "failed"
    fail = [r for r in results if r.severity == "fail"]
    if not fail:
        return math.inf, ""
    if any(not math.isfinite(r.robustness) for r in fail):
        return FAILED_ROBUSTNESS, "failed"
    worst = min(fail, key=lambda r: r.robustness)  # min keeps the first of equal terms
    return max(worst.robustness, ROBUSTNESS_FLOOR), worst.id
