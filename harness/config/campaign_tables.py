"""The campaign's scenario tables: ``[campaign]``, ``[campaign.dispersions]`` and ``[margin]``.

These are the tables that name other scenario keys (a dispersion or a margin axis is a dotted
path such as ``deviations.drho``), so their kinds check each path against the whole
:class:`~harness.config.scenario.Scenario` schema. :mod:`harness.config.scenario` imports and
re-exports
everything here; import from there.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from guidance.names import METHODS
from harness.config.dispersions import (
    DISTRIBUTIONS,
    MAX_CASES,
    SAMPLERS,
    Dispersion,
    parse_dispersion,
)
from harness.config.schema import Choice as _Choice
from harness.config.schema import ChoiceList as _ChoiceList
from harness.config.schema import Context as _Context
from harness.config.schema import Integer as _Integer
from harness.config.schema import Invalid as _Invalid
from harness.config.schema import Key as _Key
from harness.config.schema import Kind as _Kind
from harness.config.schema import Number as _Number
from harness.config.schema import OpenUnit as _OpenUnit
from harness.config.schema import Sub as _Sub
from harness.config.schema import did_you_mean as _did_you_mean
from harness.config.schema import fmt_num as num
from harness.config.schema import key as _key
from harness.config.schema import schema_of as _schema
from harness.config.schema import schema_table as _schema_table
from harness.config.schema import show as _show

__all__ = ["BOX_SCALE", "CampaignConfig", "bind_scenario", "key_range"]

#: The scenario's root schema class, bound by :mod:`harness.config.scenario` when it defines it
#: (that module imports this one, so this one cannot import it back).
_ROOT: dict[str, type] = {}


def bind_scenario(cls: type) -> None:
    """Bind the scenario's root table class, whose keys dispersions and margins target."""
    _ROOT["scenario"] = cls


def _scalar_target(dotted: str) -> _Key:
    """The schema of the numeric scenario key at a dotted file path (``deviations.drho``)."""
    schema = _schema(_ROOT["scenario"])
    parts = dotted.split(".")
    for i, part in enumerate(parts):
        spec = schema[part][1] if part in schema else None
        last = i == len(parts) - 1
        if (
            spec is None
            or (isinstance(spec, _Sub) and last)
            or (isinstance(spec, _Key) and not last)
        ):
            known = _numeric_paths()
            hint = _did_you_mean(dotted, known) or " (e.g. deviations.drho, initial.dh_m)"
            raise _Invalid(f"{dotted}: not a numeric scenario key{hint}")
        if isinstance(spec, _Sub):
            schema = _schema(spec.cls)
    if parts[0] in ("campaign", "reference") or not isinstance(spec.kind, _Number):
        raise _Invalid(
            f"{dotted}: cannot be dispersed (only numbers outside [reference] and [campaign])"
        )
    return spec


def key_range(dotted: str) -> tuple[float, float]:
    """The closed range a numeric scenario key accepts on its own, in file units.

    ``(low, high)`` from the key's schema (``gt`` as the next float above it; an open end is
    -/+ inf). Cross-key checks can narrow it further; a study validates the whole scenario.

    Raises
    ------
    harness.config.schema.Invalid
        `dotted` is not a numeric scenario key.
    """
    import math

    kind = _scalar_target(dotted).kind
    low = -math.inf
    if kind.ge is not None:
        low = float(kind.ge)
    elif kind.gt is not None:
        low = math.nextafter(float(kind.gt), math.inf)
    high = float(kind.le) if kind.le is not None else math.inf
    return low, high


def _numeric_paths() -> list[str]:
    out: list[str] = []

    def walk(cls: type, prefix: str) -> None:
        for file_key, (_, spec) in _schema(cls).items():
            if isinstance(spec, _Sub):
                if file_key not in ("campaign", "reference"):
                    walk(spec.cls, f"{prefix}{file_key}.")
            elif isinstance(spec.kind, _Number):
                out.append(prefix + file_key)

    walk(_ROOT["scenario"], "")
    return out


_DIST_PARAMS = {p for params in DISTRIBUTIONS.values() for p in params}


@dataclass(frozen=True)
class _Dispersions(_Kind):
    """``[campaign.dispersions]``: dotted scenario keys -> distribution tables (file units).

    TOML reads an unquoted ``deviations.drho = {...}`` as nested tables; both that and a quoted
    ``"deviations.drho"`` are accepted. In SI the value is a tuple of
    :class:`~harness.config.dispersions.Dispersion`, in file order.
    """

    def describe(self) -> str:
        return "a table of dotted scenario keys -> distribution tables"

    def check(self, value: Any) -> dict[str, dict[str, Any]]:
        if not isinstance(value, dict):
            raise self.fail(value)
        flat: dict[str, Any] = {}

        def walk(table: Mapping[str, Any], prefix: str) -> None:
            for name, v in table.items():
                path = prefix + name
                if isinstance(v, dict) and v and not {"dist", *_DIST_PARAMS} & set(v):
                    walk(v, path + ".")
                else:
                    flat[path] = v

        walk(value, "")
        out: dict[str, dict[str, Any]] = {}
        for path, table in flat.items():
            spec = _scalar_target(path)
            try:
                disp = parse_dispersion(path, table)
            except ValueError as exc:
                raise _Invalid(f"{path}: {exc}") from None
            for end in ("low", "high"):
                x = getattr(disp, end)
                if x is not None:
                    try:
                        spec.kind.check(x)
                    except _Invalid as exc:
                        raise _Invalid(
                            f"{path}: {end} = {num(x)} is outside the key's range ({exc.message})"
                        ) from None
            out[path] = disp.to_file()
        return out

    def to_si(self, value: Any, ctx: _Context) -> tuple[Dispersion, ...]:
        if not value:
            return ()
        return tuple(parse_dispersion(k, v) for k, v in value.items())

    def to_file(self, value: Any, ctx: _Context) -> dict[str, dict[str, Any]]:
        return {d.key: d.to_file() for d in value}


#: Parameters of one ``[margin]`` axis (``harness margin``).
_MARGIN_PARAMS = ("toward", "tolerance", "from", "clip")
#: The ``[margin]`` axis that scales the whole ``[campaign.dispersions]`` box about its centre.
BOX_SCALE = "box_scale"


@dataclass(frozen=True)
class MarginAxes(_Kind):
    """``[margin]``: dotted numeric scenario keys (or ``box_scale``) -> search axes.

    Each axis is ``{ toward, tolerance, from, clip }`` in file units (all but ``toward``
    optional). ``clip = true`` lets ``toward`` pass the values the scenario accepts: the study
    then searches to the end of those (``harness margin`` says so), where without it the axis is
    refused; ``toward`` is then only checked to be a finite number.
    In SI: ``((key, ((param, value), ...)), ...)`` (hashable, like the rest of the
    scenario).
    """

    def describe(self) -> str:
        return "a table of dotted scenario keys -> { toward = ..., tolerance = ... }"

    def check(self, value: Any) -> dict[str, dict[str, float]]:
        if not isinstance(value, dict):
            raise self.fail(value)
        flat: dict[str, Any] = {}

        def walk(table: Mapping[str, Any], prefix: str) -> None:
            for name, v in table.items():
                nested = not (prefix == "" and name == BOX_SCALE)
                if nested and isinstance(v, dict) and v and not set(_MARGIN_PARAMS) & set(v):
                    walk(v, prefix + name + ".")
                else:
                    flat[prefix + name] = v

        walk(value, "")
        out: dict[str, dict[str, float]] = {}
        for path, axis in flat.items():
            if not isinstance(axis, dict):
                raise _Invalid(
                    f"{path}: expected {{ toward = <value>, tolerance = <value> }}, "
                    f"got {_show(axis)}"
                )
            for name in axis:
                if name not in _MARGIN_PARAMS:
                    hint = _did_you_mean(name, _MARGIN_PARAMS)
                    raise _Invalid(f"{path}: unknown parameter '{name}'{hint}")
            if "toward" not in axis:
                raise _Invalid(f"{path}: missing 'toward' (the value the search goes to)")
            if path == BOX_SCALE:
                spec_kind: _Kind = _Number(ge=0.0)
            else:
                spec_kind = _scalar_target(path).kind
            checked: dict[str, Any] = {}
            clip = axis.get("clip", False)
            if not isinstance(clip, bool):
                raise _Invalid(f"{path}: clip: expected true or false, got {_show(clip)}")
            for name in ("toward", "from"):
                if name in axis:
                    free = name == "toward" and clip and path != BOX_SCALE
                    kind = _Number() if free else spec_kind
                    try:
                        checked[name] = kind.check(axis[name])
                    except _Invalid as exc:
                        raise _Invalid(f"{path}: {name}: {exc.message}") from None
            if clip:
                checked["clip"] = True
            if "tolerance" in axis:
                try:
                    checked["tolerance"] = _Number(gt=0.0).check(axis["tolerance"])
                except _Invalid as exc:
                    raise _Invalid(f"{path}: tolerance: {exc.message}") from None
            out[path] = checked
        return out

    def to_si(
        self, value: Any, ctx: _Context
    ) -> tuple[tuple[str, tuple[tuple[str, float], ...]], ...]:
        return tuple((k, tuple(v.items())) for k, v in (value or {}).items())

    def to_file(self, value: Any, ctx: _Context) -> dict[str, dict[str, float]]:
        return {k: dict(v) for k, v in value}


def no_margin(ctx: _Context) -> dict:
    return {}


def _check_corners_size(values: Mapping[str, Any]) -> None:
    n = len(values["dispersions"])
    if values["sampler"] == "corners" and 2**n + 1 > MAX_CASES:
        raise _Invalid(
            f"the corners sampler over {n} dispersions gives 2^{n} + 1 cases, more than the "
            f"{MAX_CASES} a campaign accepts; disperse fewer keys or use lhs",
            key="sampler",
        )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class CampaignConfig:
    """Monte Carlo campaign: how cases are drawn and what runs on each.

    File table ``[campaign]``; see ``harness.config.dispersions``. Each case is the scenario with
    the
    drawn values substituted and the top-level ``seed`` replaced by the case's seed, derived
    from ``seed`` below and the case id.
    """

    samples: int = _key(
        100,
        _Integer(ge=1, le=MAX_CASES),
        doc="Number of cases (``corners`` ignores it: 2^n + 1 cases).",
    )
    seed: int = _key(0, _Integer(ge=0), doc="Root seed of the sampler and of every case seed.")
    sampler: str = _key("lhs", _Choice(SAMPLERS), doc="Case sampler.")
    methods: tuple[str, ...] = _key(
        (),
        _ChoiceList(METHODS, what="method", empty_ok=True),
        doc="Methods run on each case (empty: the scenario's ``methods``).",
    )
    timeout_s: float = _key(600.0, _Number(gt=0.0), doc="Wall-time limit of one case.")
    confidence: float = _key(
        0.95,
        _OpenUnit(),
        doc="Confidence level of the campaign's failure-probability and order-statistic bounds.",
    )
    probability: float = _key(
        0.99,
        _OpenUnit(),
        doc="Fraction of cases the order-statistic bounds cover (the requirement's P).",
    )
    dispersions: tuple[Dispersion, ...] = _key(
        (),
        _Dispersions(),
        doc='Dispersed keys: ``deviations.drho = { dist = "uniform", low = -0.05, '
        "high = 0.05 }``; dists uniform (low, high), normal (mean, std), truncnorm (mean, "
        "std, low, high), lognormal (mean, std of the variable).",
    )

    _checks: ClassVar[tuple[Callable[[Mapping[str, Any]], None], ...]] = (_check_corners_size,)
