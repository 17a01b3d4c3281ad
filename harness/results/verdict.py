"""One verdict: a run's PASS, WARN or FAIL against its requirements, and its ``[expect]``.

Every command and report decides through this module: ``run``, ``campaign`` and ``check`` (the
exit codes), the studies (``margin``, ``falsify``, ``sensitivity``: a value passes when the run's
verdict is not FAIL on the requirements asked for), ``report`` and ``compare`` (the counts).

- A run's **requirement set** is the default set (Table 1 on the scenario's bounds and the
  health requirements, :func:`harness.results.requirements.default_requirements`) with the
  scenario's ``[requirements]`` applied: an entry with a default's id replaces that default,
  other entries are added, and ``disable = [ids]`` switches defaults off.
- The **verdict**: FAIL when the run failed (status not "ok") or a fail-severity requirement is
  violated; WARN when only warn-severity ones are; PASS otherwise.
- An **expectation** is met: ``within`` by PASS and WARN (``strict``: PASS only); ``outside`` by
  FAIL; ``any`` always.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.results import requirements as R

__all__ = [
    "EXPECTATIONS",
    "VERDICTS",
    "Judgement",
    "RequirementSpec",
    "check_requirement_ids",
    "requirement_robustness",
    "judge_results",
    "meets",
    "miss_message",
    "requirement_set",
    "row_verdict",
]

#: A run's verdict, best first.
VERDICTS = ("PASS", "WARN", "FAIL")
#: Values of an ``[expect]`` key, the default first.
EXPECTATIONS: tuple[str, ...] = ("within", "outside", "any")


@dataclass(frozen=True)
class RequirementSpec:
    """A scenario's ``[requirements]``: the user's entries and the default ids switched off."""

    entries: tuple[R.Requirement, ...] = ()
    disabled: tuple[str, ...] = ()


@dataclass(frozen=True)
class Judgement:
    """A run judged against its requirement set.

    Attributes
    ----------
    verdict : str
        One of :data:`VERDICTS`.
    robustness : float
        The least fail-severity robustness (normalised; :data:`R.FAILED_ROBUSTNESS` for a failed
        run).
    binding : str
        The id of the requirement that sets it (``"failed"`` for a failed run).
    requirements : dict
        Per requirement id: ``robustness``, ``satisfied``, ``severity``, ``worst_t_s``.
    violated : tuple of str
        The ids of the violated requirements, fail-severity first.
    """

    verdict: str
    robustness: float
    binding: str
    requirements: dict[str, dict[str, Any]]
    violated: tuple[str, ...]


def requirement_set(
    bounds: Mapping[str, Any], plant: str, spec: RequirementSpec | None = None
) -> tuple[R.Requirement, ...]:
    """The requirements a run on `plant` is judged against (defaults, then the user's).

    Parameters
    ----------
    bounds : mapping
        The scenario's bounds in file units (``bounds_dict``).
    plant : str
        ``"point_mass"`` or ``"jsbsim"``.
    spec : RequirementSpec, optional
        The scenario's ``[requirements]``.

    Returns
    -------
    tuple of Requirement
        In order: the defaults (a replaced one in its place), then the user's new entries.
    """
    spec = spec or RequirementSpec()
    defaults = R.default_requirements(bounds, plant=plant, disabled=spec.disabled)
    user = {r.id: r for r in spec.entries}
    out = [user.pop(r.id, r) for r in defaults]
    out.extend(r for r in user.values() if r.plant is None or r.plant == plant)
    return tuple(out)


def judge_results(results: Sequence[R.RequirementResult], *, status: str = "ok") -> Judgement:
    """The verdict of a run from its requirement results.

    Parameters
    ----------
    results : sequence of RequirementResult
        From :func:`harness.results.requirements.evaluate_default`.
    status : str, optional
        The run's status; anything but ``"ok"`` is FAIL.

    Returns
    -------
    Judgement
    """
    robustness, binding = R.aggregate(results, status=status)
    table = {
        r.id: {
            "robustness": float(r.robustness),
            "satisfied": bool(r.satisfied),
            "severity": r.severity,
            "worst_t_s": float(r.worst_t_s),
        }
        for r in results
    }
    fails = tuple(r.id for r in results if r.severity == "fail" and not r.satisfied)
    warns = tuple(r.id for r in results if r.severity == "warn" and not r.satisfied)
    if status != "ok" or fails or not math.isfinite(robustness):
        verdict = "FAIL"
    elif warns:
        verdict = "WARN"
    else:
        verdict = "PASS"
    return Judgement(verdict, robustness, binding, table, fails + warns)


def requirement_robustness(row: Mapping[str, Any], ids: Sequence[str]) -> tuple[float, str]:
    """The least robustness over the requirements `ids` of a stored (nested) run row.

    A failed run, or a requirement the row does not hold, gives
    (:data:`R.FAILED_ROBUSTNESS`, ``"failed"``): a missing answer is never a pass.
    """
    if row.get("status") != "ok":
        return R.FAILED_ROBUSTNESS, "failed"
    table = row.get("requirements") or {}
    worst, binding = math.inf, ""
    for rid in ids:
        entry = table.get(rid)
        r = entry.get("robustness") if isinstance(entry, Mapping) else None
        if not isinstance(r, int | float) or not math.isfinite(r):
            return R.FAILED_ROBUSTNESS, "failed"
        if r < worst:
            worst, binding = float(r), rid
    return max(worst, R.ROBUSTNESS_FLOOR), binding


def check_requirement_ids(ids: Iterable[str], reqs: Sequence[R.Requirement]) -> tuple[str, ...]:
    """`ids` checked against a requirement set (``--requirement``); ValueError names the rest."""
    known = [r.id for r in reqs if r.enabled]
    out = tuple(ids)
    unknown = [i for i in out if i not in known]
    if unknown:
        raise ValueError(
            f"no requirement {', '.join(unknown)} in the scenario's set (it has {', '.join(known)})"
        )
    return out


def row_verdict(row: Mapping[str, Any]) -> str:
    """The verdict of a stored run row (nested or flat); rows from before verdicts qualify.

    A row with a ``verdict`` field gives it (anything not a known verdict is FAIL); an older row
    is PASS when ``within_bounds`` is true and FAIL otherwise. Never PASS for a failed run.
    """
    if row.get("status") != "ok":
        return "FAIL"
    v = row.get("verdict")
    if v is not None:
        return v if v in VERDICTS else "FAIL"
    within = row.get("within_bounds")
    return "PASS" if within is True or within in ("True", "true") else "FAIL"


def meets(verdict: str, expect: str, *, strict: bool = False) -> bool:
    """Whether a run's verdict meets the method's expectation.

    Parameters
    ----------
    verdict : str
        One of :data:`VERDICTS`.
    expect : str
        One of :data:`EXPECTATIONS`.
    strict : bool, optional
        WARN misses ``within`` too (``--strict``).

    Raises
    ------
    ValueError
        For an `expect` that is not one of :data:`EXPECTATIONS`.
    """
    if expect == "within":
        return verdict == "PASS" or (verdict == "WARN" and not strict)
    if expect == "outside":
        return verdict == "FAIL"
    if expect == "any":
        return True
    raise ValueError(f"expect: expected one of {', '.join(EXPECTATIONS)}, got {expect!r}")


def miss_message(
    method: str, expect: str, verdicts: Iterable[str], *, cases: int | None = None, why: str = ""
) -> str:
    """The one stderr line of a method that misses its expectation (the same everywhere).

    Parameters
    ----------
    method, expect : str
        The method and its expectation.
    verdicts : iterable of str
        The verdicts of its runs (one for a run, one per case for a campaign).
    cases : int, optional
        The number of cases (a campaign); None for a single run.
    why : str, optional
        What decided it (the binding requirement, a failure reason), appended after a colon.
    """
    counts = {v: 0 for v in VERDICTS}
    for v in verdicts:
        counts[v if v in counts else "FAIL"] += 1
    tally = ", ".join(f"{counts[v]} {v}" for v in VERDICTS if counts[v])
    where = f"{cases} cases: " if cases is not None else ""
    tail = f": {why}" if why else ""
    return f"{method}: expected {expect}, got {where}{tally}{tail}"
