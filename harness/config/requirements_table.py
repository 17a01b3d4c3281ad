"""``[requirements]``: the user's STL requirements and the default ones switched off.

Each entry ``[requirements.<id>]`` is parsed by :func:`harness.results.requirements.
parse_requirements` (RTAMT checks the formula; signals, scale and severity are checked too); an
entry whose id is a default's replaces that default. ``disable = ["ekf_dcl_clip", ...]`` at the
top of the table switches defaults off. The signals a formula may use depend on the plant: that
cross-key check is :func:`check_requirement_signals`, run with the scenario's other checks.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from harness.config.schema import Context, Invalid, Kind, show
from harness.errors import ScenarioError
from harness.results import requirements as R
from harness.results.verdict import RequirementSpec

__all__ = [
    "DISABLE",
    "RequirementsTable",
    "check_requirement_signals",
    "default_ids",
    "no_requirements",
]

#: The key of ``[requirements]`` that lists the default ids switched off.
DISABLE = "disable"
_TABLE1_DEFAULTS = {
    "dh_m": 500.0,
    "dv_mps": 50.0,
    "dgamma_deg": 0.5,
    "q_max_kpa": 150.0,
    "alpha_min_deg": -3.0,
    "alpha_max_deg": 21.0,
    "throttle_min": 0.0,
    "throttle_max": 2.0,
    "alpha_rate_max_dps": 5.0,
}


def default_ids() -> tuple[str, ...]:
    """The ids of the default requirement set, on either plant."""
    ids: dict[str, None] = {}
    for plant in R.PLANTS:
        ids.update(
            dict.fromkeys(r.id for r in R.default_requirements(_TABLE1_DEFAULTS, plant=plant))
        )
    return tuple(ids)


def _invalid(exc: ScenarioError, prefix: str = "") -> Invalid:
    table = (exc.table or "requirements").removeprefix("requirements").lstrip(".")
    key = ".".join(p for p in (prefix, table, exc.key) if p)
    return Invalid(exc.message, key=key or None)


def _parse(value: Mapping[str, Any], signals: frozenset[str], prefix: str = "") -> RequirementSpec:
    entries = {k: v for k, v in value.items() if k != DISABLE}
    try:
        reqs = R.parse_requirements(entries, source="", signals=signals)
    except ScenarioError as exc:
        raise _invalid(exc, prefix) from None
    disabled = value.get(DISABLE, [])
    if not isinstance(disabled, list) or not all(isinstance(d, str) for d in disabled):
        raise Invalid(f"expected a list of requirement ids, got {show(disabled)}", key=DISABLE)
    known = default_ids()
    for rid in disabled:
        if rid not in known:
            raise Invalid(
                f"no default requirement {rid!r}; the defaults are {', '.join(known)}", key=DISABLE
            )
    return RequirementSpec(entries=reqs, disabled=tuple(disabled))


class RequirementsTable(Kind):
    """``[requirements]``: a table of ``[requirements.<id>]`` entries and ``disable``."""

    def describe(self) -> str:
        """What the table accepts."""
        return "a table of requirements ([requirements.<id>] formula = ..., scale = ...)"

    def check(self, value: Any) -> dict[str, Any]:
        """Validate the table against the signals of either plant (the plant is checked later)."""
        if not isinstance(value, dict):
            raise self.fail(value)
        every = frozenset().union(*(R.plant_signals(p) for p in R.PLANTS))
        _parse(value, every)
        return value

    def to_si(self, value: Any, ctx: Context) -> RequirementSpec:
        """The parsed requirements."""
        return _parse(value or {}, frozenset().union(*(R.plant_signals(p) for p in R.PLANTS)))

    def to_file(self, value: Any, ctx: Context) -> dict[str, Any]:
        """The table as a user writes it."""
        out: dict[str, Any] = {}
        if value.disabled:
            out[DISABLE] = list(value.disabled)
        for r in value.entries:
            entry: dict[str, Any] = {"formula": r.formula, "scale": r.scale, "severity": r.severity}
            if r.doc:
                entry["doc"] = r.doc
            if r.final:
                entry["final"] = True
            if not r.enabled:
                entry["enabled"] = False
            if r.plant:
                entry["plant"] = r.plant
            out[r.id] = entry
        return out


def no_requirements(ctx: Context) -> dict:
    """The default ``[requirements]``: none of the user's, every default on."""
    return {}


def check_requirement_signals(values: Mapping[str, Any]) -> None:
    """Cross-key check: every signal of a requirement is one the scenario's plant produces."""
    table = values.get("requirements") or {}
    if table:
        _parse(table, R.plant_signals(values["plant"]["type"]), prefix="requirements")
