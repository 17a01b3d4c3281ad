"""Scenario files: strict TOML loading, validation and conversion to SI.

A scenario file is TOML with the tables ``[reference]`` (and ``[reference.generator]``),
``[initial]``, ``[deviations]``, ``[sensors]``, ``[ekf]``, ``[guidance]``, ``[plant]``,
``[bounds]`` and ``[campaign]`` (with ``[campaign.dispersions]``), plus a few top-level keys.
Every key has a default, so an empty file is a valid scenario. Keys carry their file unit as a
suffix (``alpha_max_deg``, ``q_max_kpa``); the loader converts to SI with radians, once, and the
dataclasses below hold SI values whose field names carry the SI unit (``alpha_max_rad``,
``q_max_pa``).

The schema is declarative: each dataclass field is declared with :func:`_key`, which records
the file default, the accepted type and range, and the unit. The file key is the field name
with its SI suffix replaced by the file suffix (``gamma0_rad`` <-> ``gamma0_deg``). Adding a
key is one line in the dataclass; adding a table is one dataclass plus one :func:`_table` line
in :class:`Scenario`. Checks that involve several keys are listed in a ``_checks`` class
variable of the table that holds them.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields
from datetime import date, datetime, time
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from guidance.laws import METHODS as LAW_NAMES
from guidance.reference import ReferenceSettings
from guidance.tmpsp import TREATMENTS as TMPSP_TREATMENTS
from guidance.tmpsp import TmpspSettings
from harness.dispersions import DISTRIBUTIONS, SAMPLERS, Dispersion, parse_dispersion
from harness.errors import ScenarioError

_REF = ReferenceSettings()
_TMPSP = TmpspSettings()

__all__ = [
    "METHODS",
    "PLANT_TYPES",
    "TREATMENTS",
    "Bounds",
    "CampaignConfig",
    "Deviations",
    "EkfConfig",
    "GuidanceConfig",
    "InitialOffsets",
    "MismatchConfig",
    "PlantConfig",
    "ReferenceConfig",
    "ReferenceGeneratorConfig",
    "Scenario",
    "SensorConfig",
    "load_scenario",
    "scenario_from_dict",
]

#: Guidance methods a scenario can run, in the default order (the laws' own names).
METHODS: tuple[str, ...] = LAW_NAMES
#: Constraint treatments of the improved T-MPSP that ``proposed`` can use ("none" is the
#: classic law's, not a choice for ``proposed``).
TREATMENTS: tuple[str, ...] = tuple(t for t in TMPSP_TREATMENTS if t != "none")
#: Truth-plant types.
PLANT_TYPES: tuple[str, ...] = ("point_mass", "jsbsim")
#: Aerodynamic decks of the JSBSim plant and its Earth models.
AERO_DECKS: tuple[str, ...] = ("ghame6", "ghame3")
EARTH_MODELS: tuple[str, ...] = ("wgs84_rotating", "spherical_fixed")

_META = "harness.scenario"


# --------------------------------------------------------------------------------------------
# Value display and validation primitives
# --------------------------------------------------------------------------------------------


class _Invalid(Exception):
    """A value failed validation; `key` (dotted, relative to the table) locates it if set."""

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.key = key


@dataclass(frozen=True)
class _Context:
    """What a conversion needs to know besides the value."""

    path: str  # the scenario file as the user gave it, for messages
    directory: Path  # absolute directory of the scenario file
    require_reference: bool


def _show(value: Any) -> str:
    """Render a TOML value the way the user wrote it (strings quoted, booleans lower case)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        text = "[" + ", ".join(_show(v) for v in value) + "]"
        return text if len(text) <= 80 else text[:76] + " ...]"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, datetime | date | time):
        return value.isoformat()
    return repr(value)


def _num(x: float) -> str:
    """Format a range limit compactly (``80000`` rather than ``80000.0``)."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _range_text(ge: float | None, gt: float | None, le: float | None) -> str:
    low = ge if ge is not None else gt
    if low is not None and le is not None:
        left = "[" if ge is not None else "("
        return f" in {left}{_num(low)}, {_num(le)}]"
    if gt is not None:
        return f" > {_num(gt)}"
    if ge is not None:
        return f" >= {_num(ge)}"
    if le is not None:
        return f" <= {_num(le)}"
    return ""


def _in_range(x: float, ge: float | None, gt: float | None, le: float | None) -> bool:
    return (ge is None or x >= ge) and (gt is None or x > gt) and (le is None or x <= le)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _did_you_mean(word: str, candidates: Sequence[str], show: Callable[[str], str] = str) -> str:
    """Return ``"; did you mean 'X'?"`` for a close match, else ``""``."""
    match = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{show(match[0])}'?" if match else ""


# --------------------------------------------------------------------------------------------
# Kinds: what a key accepts in the file
# --------------------------------------------------------------------------------------------


class _Kind:
    """Accepted type and range of a key. `check` returns the value in file units."""

    def describe(self) -> str:
        raise NotImplementedError

    def check(self, value: Any) -> Any:
        raise NotImplementedError

    def fail(self, value: Any) -> _Invalid:
        return _Invalid(f"expected {self.describe()}, got {_show(value)}")

    def to_si(self, value: Any, ctx: _Context) -> Any:
        return value

    def to_file(self, value: Any, ctx: _Context) -> Any:
        return value


@dataclass(frozen=True)
class _Number(_Kind):
    ge: float | None = None
    gt: float | None = None
    le: float | None = None

    def describe(self) -> str:
        return "a number" + _range_text(self.ge, self.gt, self.le)

    def check(self, value: Any) -> float:
        if not _is_number(value):
            raise self.fail(value)
        x = float(value)
        if not math.isfinite(x):
            raise _Invalid(f"expected a finite {self.describe()[2:]}, got {_show(value)}")
        if not _in_range(x, self.ge, self.gt, self.le):
            raise self.fail(value)
        return x


@dataclass(frozen=True)
class _Integer(_Kind):
    ge: int | None = None

    def describe(self) -> str:
        return "an integer" + _range_text(self.ge, None, None)

    def check(self, value: Any) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.fail(value)
        if self.ge is not None and value < self.ge:
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class _Bool(_Kind):
    def describe(self) -> str:
        return "true or false"

    def check(self, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class _String(_Kind):
    nonempty: bool = False

    def describe(self) -> str:
        return "a non-empty string" if self.nonempty else "a string"

    def check(self, value: Any) -> str:
        if not isinstance(value, str) or (self.nonempty and not value.strip()):
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class _Choice(_Kind):
    options: tuple[str, ...]

    def describe(self) -> str:
        return "one of " + ", ".join(_show(o) for o in self.options)

    def check(self, value: Any) -> str:
        if not isinstance(value, str):
            raise self.fail(value)
        if value not in self.options:
            raise _Invalid(
                f"expected {self.describe()}, got {_show(value)}"
                + _did_you_mean(value, self.options)
            )
        return value


@dataclass(frozen=True)
class _NumberList(_Kind):
    length: int
    ge: float | None = None
    gt: float | None = None

    def describe(self) -> str:
        return f"a list of {self.length} numbers" + _range_text(self.ge, self.gt, None)

    def check(self, value: Any) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != self.length:
            raise self.fail(value)
        for v in value:
            if not _is_number(v) or not math.isfinite(v):
                raise self.fail(value)
            if not _in_range(float(v), self.ge, self.gt, None):
                raise self.fail(value)
        return tuple(float(v) for v in value)

    def to_file(self, value: Any, ctx: _Context) -> list[float]:
        return list(value)


@dataclass(frozen=True)
class _ChoiceList(_Kind):
    """A list of distinct names from `options`, non-empty unless `empty_ok`."""

    options: tuple[str, ...]
    what: str = "name"
    empty_ok: bool = False

    def describe(self) -> str:
        return f"a {'' if self.empty_ok else 'non-empty '}list of {self.what}s"

    def check(self, value: Any) -> tuple[str, ...]:
        if not isinstance(value, list) or not (value or self.empty_ok):
            raise self.fail(value)
        seen: set[str] = set()
        for v in value:
            if not isinstance(v, str):
                raise _Invalid(f"expected a list of {self.what}s (strings), got {_show(value)}")
            if v not in self.options:
                hint = _did_you_mean(v, self.options) or (
                    " (known: " + ", ".join(self.options) + ")"
                )
                raise _Invalid(f"unknown {self.what} {_show(v)}{hint}")
            if v in seen:
                raise _Invalid(f"duplicate {self.what} {_show(v)}")
            seen.add(v)
        return tuple(value)

    def to_file(self, value: Any, ctx: _Context) -> list[str]:
        return list(value)


@dataclass(frozen=True)
class _FilePath(_Kind):
    """A file named relative to the scenario's directory; resolved to an absolute path.

    `reference=True` checks existence only when the loader is asked to require the reference
    (``load_scenario(..., require_reference=True)``); otherwise the file must always exist.
    """

    reference: bool = False

    def describe(self) -> str:
        return "a file path (string)"

    def check(self, value: Any) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(value)
        return value

    def to_si(self, value: Any, ctx: _Context) -> Path:
        p = Path(value).expanduser()
        if not p.is_absolute():
            p = ctx.directory / p
        p = p.resolve()
        if (ctx.require_reference or not self.reference) and not p.is_file():
            raise _Invalid(f"file not found: {p}")
        return p

    def to_file(self, value: Any, ctx: _Context) -> str:
        try:
            return Path(value).relative_to(ctx.directory).as_posix()
        except ValueError:
            return str(value)


def _scalar_target(dotted: str) -> _Key:
    """The schema of the numeric scenario key at a dotted file path (``deviations.drho``)."""
    schema = _schema(Scenario)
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


def _numeric_paths() -> list[str]:
    out: list[str] = []

    def walk(cls: type, prefix: str) -> None:
        for file_key, (_, spec) in _schema(cls).items():
            if isinstance(spec, _Sub):
                if file_key not in ("campaign", "reference"):
                    walk(spec.cls, f"{prefix}{file_key}.")
            elif isinstance(spec.kind, _Number):
                out.append(prefix + file_key)

    walk(Scenario, "")
    return out


_DIST_PARAMS = {p for params in DISTRIBUTIONS.values() for p in params}


@dataclass(frozen=True)
class _Dispersions(_Kind):
    """``[campaign.dispersions]``: dotted scenario keys -> distribution tables (file units).

    TOML reads an unquoted ``deviations.drho = {...}`` as nested tables; both that and a quoted
    ``"deviations.drho"`` are accepted. In SI the value is a tuple of
    :class:`~harness.dispersions.Dispersion`, in file order.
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
                            f"{path}: {end} = {_num(x)} is outside the key's range ({exc.message})"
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
_MARGIN_PARAMS = ("toward", "tolerance", "from")
#: The ``[margin]`` axis that scales the whole ``[campaign.dispersions]`` box about its centre.
BOX_SCALE = "box_scale"


@dataclass(frozen=True)
class _MarginAxes(_Kind):
    """``[margin]``: dotted numeric scenario keys (or ``box_scale``) -> ``{ toward, tolerance,
    from }`` (file units; ``tolerance`` and ``from`` optional).

    In SI: ``((key, ((param, value), ...)), ...)`` (hashable, like the rest of the scenario).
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
            checked: dict[str, float] = {}
            for name in ("toward", "from"):
                if name in axis:
                    try:
                        checked[name] = spec_kind.check(axis[name])
                    except _Invalid as exc:
                        raise _Invalid(f"{path}: {name}: {exc.message}") from None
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


def _no_margin(ctx: _Context) -> dict:
    return {}


# --------------------------------------------------------------------------------------------
# Units and the declarative field helpers
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Unit:
    """A linear file -> SI conversion: ``si = file * factor``; field names swap the suffix."""

    file_suffix: str
    si_suffix: str
    factor: float
    label: str

    def to_si(self, x: float) -> float:
        return x * self.factor

    def to_file(self, x: float) -> float:
        # Round away the last-ulp noise of the round trip (0.5 deg -> rad -> 0.49999999999999994).
        return float(f"{x / self.factor:.15g}")


_DEG = _Unit("_deg", "_rad", math.pi / 180.0, "deg")
_DPS = _Unit("_dps", "_radps", math.pi / 180.0, "deg/s")
_KPA = _Unit("_kpa", "_pa", 1.0e3, "kPa")


@dataclass(frozen=True)
class _Key:
    """Schema of one file key (stored in the dataclass field's metadata)."""

    kind: _Kind
    default: Any  # in file units; or a callable (ctx) -> value for context-dependent defaults
    unit: _Unit | None
    doc: str

    def file_default(self, ctx: _Context) -> Any:
        return self.default(ctx) if callable(self.default) else self.default

    def to_si(self, value: Any, ctx: _Context) -> Any:
        value = self.kind.to_si(value, ctx)
        return self.unit.to_si(value) if self.unit is not None else value

    def to_file(self, value: Any, ctx: _Context) -> Any:
        if self.unit is not None:
            value = self.unit.to_file(value)
        return self.kind.to_file(value, ctx)


@dataclass(frozen=True)
class _Sub:
    """Schema of a nested table (stored in the dataclass field's metadata)."""

    cls: type
    doc: str


def _key(default: Any, kind: _Kind, unit: _Unit | None = None, *, doc: str = "") -> Any:
    """Declare a scenario key as a dataclass field.

    Parameters
    ----------
    default : object or callable
        Default in file units (degrees, kPa, ...), or ``f(ctx)`` for a default that depends on
        the file (the scenario name). A callable default or a path makes the field required
        when the dataclass is built directly.
    kind : _Kind
        Accepted type and range, checked in file units.
    unit : _Unit, optional
        File -> SI conversion; the field name must end in the unit's SI suffix.
    doc : str
        One-line description, used in the generated class docstring.
    """
    spec = _Key(kind=kind, default=default, unit=unit, doc=doc)
    meta = {_META: spec}
    if callable(default) or isinstance(kind, _FilePath):
        return field(metadata=meta)
    si = unit.to_si(default) if unit is not None else default
    return field(default=si, metadata=meta)


def _table(cls: type, *, doc: str = "") -> Any:
    """Declare a nested table as a dataclass field (default: all of its defaults)."""
    meta = {_META: _Sub(cls=cls, doc=doc)}
    complete = all(
        f.default is not MISSING or f.default_factory is not MISSING for f in fields(cls)
    )
    return field(default_factory=cls, metadata=meta) if complete else field(metadata=meta)


def _file_key(field_name: str, spec: _Key | _Sub) -> str:
    if isinstance(spec, _Key) and spec.unit is not None:
        return field_name.removesuffix(spec.unit.si_suffix) + spec.unit.file_suffix
    return field_name


def _schema(cls: type) -> dict[str, tuple[str, _Key | _Sub]]:
    """Map file key -> (field name, spec) for a table dataclass, in declaration order."""
    out: dict[str, tuple[str, _Key | _Sub]] = {}
    for f in fields(cls):
        spec = f.metadata.get(_META)
        if spec is not None:
            out[_file_key(f.name, spec)] = (f.name, spec)
    return out


def _schema_table(cls: type) -> type:
    """Check a table dataclass's schema and append an Attributes section to its docstring."""
    lines = ["", "    Attributes", "    ----------"]
    for f in fields(cls):
        spec = f.metadata.get(_META)
        type_name = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
        if isinstance(spec, _Key):
            if spec.unit is not None and not f.name.endswith(spec.unit.si_suffix):
                raise TypeError(f"{cls.__name__}.{f.name} must end in {spec.unit.si_suffix}")
            file_key = _file_key(f.name, spec)
            default = "the file stem" if callable(spec.default) else _show_default(spec.default)
            unit = f" [{spec.unit.label} in the file]" if spec.unit is not None else ""
            lines.append(f"    {f.name} : {type_name}")
            lines.append(
                f"        {spec.doc} File key ``{file_key}``{unit}, default {default}, "
                f"{spec.kind.describe()}."
            )
        elif isinstance(spec, _Sub):
            lines.append(f"    {f.name} : {type_name}")
            lines.append(f"        {spec.doc} File table ``[{f.name}]``.")
        else:
            lines.append(f"    {f.name} : {type_name}")
            lines.append("        Not read from the file; see the class description.")
    cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n" + "\n".join(lines) + "\n"
    return cls


def _show_default(value: Any) -> str:
    if isinstance(value, tuple):
        value = list(value)
    return f"``{_show(value)}``"


# --------------------------------------------------------------------------------------------
# Cross-key checks (each gets the table's validated values in file units)
# --------------------------------------------------------------------------------------------


def _check_min_below_max(low: str, high: str) -> Callable[[Mapping[str, Any]], None]:
    def check(values: Mapping[str, Any]) -> None:
        if not values[low] < values[high]:
            raise _Invalid(
                f"must be < {high} = {_num(values[high])}, got {_num(values[low])}", key=low
            )

    return check


def _check_rk4_divides_period(values: Mapping[str, Any]) -> None:
    step = values["plant"]["rk4_step_s"]
    period = values["guidance"]["period_s"]
    ratio = period / step
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise _Invalid(
            f"must divide [guidance] period_s = {_num(period)} into an integer number of "
            f"steps, got {_num(step)} ({ratio:.6g} steps)",
            key="plant.rk4_step_s",
        )


def _check_jsbsim_step_divides_period(values: Mapping[str, Any]) -> None:
    if values["plant"]["type"] != "jsbsim":
        return
    step, period = values["plant"]["dt_s"], values["guidance"]["period_s"]
    ratio = period / step
    if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        raise _Invalid(
            f"must divide [guidance] period_s = {_num(period)} into an integer number of "
            f"steps, got {_num(step)} ({ratio:.6g} steps)",
            key="plant.dt_s",
        )


def _check_mismatch_needs_jsbsim(values: Mapping[str, Any]) -> None:
    if values["plant"]["type"] == "jsbsim":
        return
    for key, (_, spec) in _schema(MismatchConfig).items():
        if values["mismatch"][key] != spec.default:
            raise _Invalid(
                f"is only flown by the JSBSim plant; [plant] type is "
                f"{_show(values['plant']['type'])}",
                key=f"mismatch.{key}",
            )


def _default_aircraft(ctx: _Context) -> str:
    """The repository's GHAME aircraft (``aircraft/ghame/ghame.xml``), absolute."""
    return str(Path(__file__).resolve().parents[1] / "aircraft" / "ghame" / "ghame.xml")


# --------------------------------------------------------------------------------------------
# The scenario dataclasses (SI, radians)
# --------------------------------------------------------------------------------------------


@_schema_table
@dataclass(frozen=True, kw_only=True)
class ReferenceGeneratorConfig:
    """Settings of the reference-trajectory generator (file table ``[reference.generator]``)."""

    # Defaults come from the generator itself, so there is one place that sets them.
    h0_m: float = _key(_REF.h0_m, _Number(ge=0.0, le=80000.0), doc="Initial altitude.")
    mach0: float = _key(_REF.mach0, _Number(ge=0.5, le=20.0), doc="Initial Mach number.")
    gamma0_rad: float = _key(
        math.degrees(_REF.gamma0_rad),
        _Number(ge=-10.0, le=10.0),
        _DEG,
        doc="Initial flight-path angle.",
    )
    m0_kg: float = _key(_REF.m0_kg, _Number(gt=0.0), doc="Initial mass.")
    duration_s: float = _key(
        _REF.duration_s, _Number(ge=10.0, le=2000.0), doc="Duration of the ascent."
    )
    dt_s: float = _key(_REF.dt_s, _Number(gt=0.0), doc="Output step of the reference.")
    n_knots: int = _key(_REF.n_knots, _Integer(ge=3), doc="Number of control knots.")
    target_dh_m: float = _key(_REF.target_dh_m, _Number(), doc="Altitude gain to reach.")
    target_dmach: float = _key(_REF.target_dmach, _Number(), doc="Mach gain to reach.")
    target_gamma_f_rad: float = _key(
        math.degrees(_REF.target_gamma_f_rad), _Number(), _DEG, doc="Final flight-path angle."
    )
    q_peak_pa: float = _key(
        _REF.q_peak_pa / 1000.0, _Number(gt=0.0), _KPA, doc="Design (peak) dynamic pressure."
    )
    alpha_rate_limit_radps: float = _key(
        math.degrees(_REF.alpha_rate_limit_radps),
        _Number(gt=0.0),
        _DPS,
        doc="Angle-of-attack rate limit.",
    )
    gamma_max_rad: float = _key(
        math.degrees(_REF.gamma_max_rad), _Number(gt=0.0), _DEG, doc="Flight-path angle limit."
    )
    alpha_init_rad: float = _key(
        math.degrees(_REF.alpha_init_rad), _Number(), _DEG, doc="Initial guess of angle of attack."
    )
    throttle_init: float = _key(_REF.throttle_init, _Number(), doc="Initial guess of throttle.")
    pad_s: float = _key(
        _REF.pad_s, _Number(ge=0.0), doc="Hold-control extension past the final time."
    )
    optimiser_dt_s: float = _key(
        _REF.optimiser_dt_s, _Number(gt=0.0), doc="RK4 step inside the optimiser."
    )
    max_optimiser_iterations: int = _key(
        _REF.max_optimiser_iterations, _Integer(ge=1), doc="SLSQP iteration limit."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class ReferenceConfig:
    """The reference trajectory (file table ``[reference]``)."""

    file: Path = _key(
        "paper_reference.csv",
        _FilePath(reference=True),
        doc="Reference CSV, absolute (relative to the scenario file in the file).",
    )
    generator: ReferenceGeneratorConfig = _table(
        ReferenceGeneratorConfig, doc="Settings of the reference generator."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class InitialOffsets:
    """Offsets of the initial truth state from the reference start (file table ``[initial]``)."""

    dh_m: float = _key(0.0, _Number(), doc="Altitude offset.")
    dv_mps: float = _key(0.0, _Number(), doc="Speed offset.")
    dgamma_rad: float = _key(0.0, _Number(), _DEG, doc="Flight-path-angle offset.")
    dm_kg: float = _key(0.0, _Number(), doc="Mass offset.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Deviations:
    """Truth-plant parameter deviations beta of (7), as fractions (file table ``[deviations]``)."""

    drho: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Air-density deviation.")
    dct: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Thrust-coefficient deviation.")
    dcl: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Lift-coefficient deviation.")
    dcd: float = _key(0.0, _Number(ge=-0.9, le=1.0), doc="Drag-coefficient deviation.")

    def as_array(self) -> np.ndarray:
        """Return beta of (7) as an array.

        Returns
        -------
        numpy.ndarray
            Shape (4,): ``[drho, dct, dcl, dcd]``.
        """
        return np.array([self.drho, self.dct, self.dcl, self.dcd], dtype=float)


@_schema_table
@dataclass(frozen=True, kw_only=True)
class SensorConfig:
    """1-sigma white noise of each measurement (file table ``[sensors]``)."""

    enabled: bool = _key(True, _Bool(), doc="Add measurement noise at all.")
    h_std_m: float = _key(5.0, _Number(ge=0.0), doc="Altitude noise.")
    v_std_mps: float = _key(0.1, _Number(ge=0.0), doc="Speed noise.")
    gamma_std_rad: float = _key(0.01, _Number(ge=0.0), _DEG, doc="Flight-path-angle noise.")
    m_std_kg: float = _key(100.0, _Number(ge=0.0), doc="Mass noise.")
    ax_std_mps2: float = _key(0.01, _Number(ge=0.0), doc="Axial-acceleration noise.")
    az_std_mps2: float = _key(0.01, _Number(ge=0.0), doc="Normal-acceleration noise.")
    q_std_pa: float = _key(0.5, _Number(ge=0.0), _KPA, doc="Dynamic-pressure noise.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class EkfConfig:
    """Adaptive EKF tuning: initial and process-noise 1-sigma (file table ``[ekf]``)."""

    p0_h_m: float = _key(10.0, _Number(gt=0.0), doc="Initial altitude 1-sigma.")
    p0_v_mps: float = _key(1.0, _Number(gt=0.0), doc="Initial speed 1-sigma.")
    p0_gamma_rad: float = _key(0.05, _Number(gt=0.0), _DEG, doc="Initial gamma 1-sigma.")
    p0_m_kg: float = _key(200.0, _Number(gt=0.0), doc="Initial mass 1-sigma.")
    p0_beta: float = _key(0.15, _Number(gt=0.0), doc="Initial 1-sigma of each beta.")
    process_std_h_m: float = _key(0.5, _Number(ge=0.0), doc="Altitude process noise per step.")
    process_std_v_mps: float = _key(0.05, _Number(ge=0.0), doc="Speed process noise per step.")
    process_std_gamma_rad: float = _key(
        0.002, _Number(ge=0.0), _DEG, doc="Gamma process noise per step."
    )
    process_std_m_kg: float = _key(1.0, _Number(ge=0.0), doc="Mass process noise per step.")
    process_std_beta: float = _key(0.002, _Number(ge=0.0), doc="Beta process noise per step.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class GuidanceConfig:
    """Guidance settings of the T-MPSP family (file table ``[guidance]``)."""

    period_s: float = _key(1.0, _Number(gt=0.0), doc="Guidance update period.")
    horizon: int = _key(_TMPSP.horizon, _Integer(ge=2), doc="Prediction horizon N_y of (51).")
    window_step_s: float = _key(
        _TMPSP.step_s, _Number(gt=0.0), doc="Sampling step h inside the prediction window."
    )
    q_weights: tuple[float, ...] = _key(
        _TMPSP.q_weights,
        _NumberList(3, gt=0.0),
        doc="Q of (51) on h [m], v [m/s], gamma [rad] (no conversion).",
    )
    r_weights: tuple[float, ...] = _key(
        _TMPSP.r_weights, _NumberList(2, gt=0.0), doc="R of (51) on alpha [rad], throttle."
    )
    max_iterations: int = _key(
        _TMPSP.max_iterations, _Integer(ge=1), doc="Iterations per guidance update."
    )
    tolerance: float = _key(_TMPSP.tolerance, _Number(gt=0.0), doc="Convergence tolerance.")
    treatment: str = _key(
        _TMPSP.treatment, _Choice(TREATMENTS), doc="Constraint treatment used by ``proposed``."
    )
    sigma: tuple[float, ...] = _key(
        _TMPSP.sigma,
        _NumberList(4, ge=0.0),
        doc="Penalty factors sigma1..sigma4 of (44).",
    )
    active_set_sigma: float = _key(
        _TMPSP.active_set_sigma, _Number(gt=0.0), doc="Active-set penalty factor."
    )
    active_set_max_passes: int = _key(
        _TMPSP.active_set_max_passes, _Integer(ge=1), doc="Active-set passes at most."
    )
    mpsp_nodes: int = _key(
        25, _Integer(ge=2), doc="Nodes of Padhi's terminal MPSP over the remaining time."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class PlantConfig:
    """Truth plant (file table ``[plant]``)."""

    type: str = _key("point_mass", _Choice(PLANT_TYPES), doc="Plant model.")
    # 0.1 s: RK4 at 0.1 s and at 0.05 s agree to 0.1 mm in h after the 250 s ascent.
    rk4_step_s: float = _key(
        0.1, _Number(gt=0.0), doc="RK4 step; divides the guidance period into whole steps."
    )
    # JSBSim plant (type = "jsbsim"); ignored by the point-mass plant.
    aircraft: Path = _key(
        _default_aircraft, _FilePath(), doc="JSBSim aircraft file <dir>/<name>/<name>.xml."
    )
    dt_s: float = _key(
        0.01,
        _Number(ge=0.005, le=0.01),
        doc="JSBSim integration step (1/200 to 1/100 s); divides the guidance period.",
    )
    aero_deck: str = _key(
        "ghame6", _Choice(AERO_DECKS), doc="Lift/drag: GHAME6 6-DoF tables or GHAME3 polar."
    )
    earth: str = _key(
        "wgs84_rotating", _Choice(EARTH_MODELS), doc="JSBSim Earth: WGS84 rotating or sphere."
    )
    engine_tau_s: float = _key(0.1, _Number(ge=0.0), doc="Engine lag time constant (0: none).")
    autopilot_bandwidth_radps: float = _key(
        4.0, _Number(gt=0.0, le=20.0), doc="Alpha autopilot closed-loop natural frequency."
    )
    autopilot_damping: float = _key(
        0.8, _Number(gt=0.0, le=2.0), doc="Alpha autopilot closed-loop damping ratio."
    )
    alpha_command_rate_radps: float = _key(
        5.0,
        _Number(ge=0.0, le=100.0),
        _DPS,
        doc="Slew rate of the autopilot's alpha command towards each new guidance command "
        "(0: a step). The default is Table 1's alpha-rate bound.",
    )
    latitude_rad: float = _key(0.0, _Number(ge=-89.0, le=89.0), _DEG, doc="Start latitude.")
    longitude_rad: float = _key(0.0, _Number(ge=-180.0, le=180.0), _DEG, doc="Start longitude.")
    heading_rad: float = _key(90.0, _Number(ge=0.0, le=360.0), _DEG, doc="True heading.")


@_schema_table
@dataclass(frozen=True, kw_only=True)
class MismatchConfig:
    """Extra truth-plant mismatch of the JSBSim plant (file table ``[mismatch]``).

    Every item is off at its default (0, or 1 for a scale) and is a number, so campaigns can
    disperse it. Only the JSBSim plant flies them; ``harness/plants/jsbsim_plant.py`` says how.
    """

    wind_north_mps: float = _key(0.0, _Number(), doc="Constant wind towards north.")
    wind_east_mps: float = _key(0.0, _Number(), doc="Constant wind towards east.")
    wind_down_mps: float = _key(0.0, _Number(), doc="Constant wind downwards.")
    turbulence_severity: float = _key(
        0.0,
        _Number(ge=0.0, le=7.0),
        doc="JSBSim MIL-F-8785C turbulence exceedance index (rounded; 0 off, 3 moderate).",
    )
    density_gradient_per_km: float = _key(
        0.0, _Number(ge=-0.2, le=0.2), doc="Density deviation added per km above the start."
    )
    density_wave_amplitude: float = _key(
        0.0, _Number(ge=0.0, le=0.3), doc="Amplitude of a density deviation sine in altitude."
    )
    density_wavelength_km: float = _key(
        5.0, _Number(gt=0.0), doc="Altitude wavelength of the density sine."
    )
    drho_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of drho per 100 s.")
    dct_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dct per 100 s.")
    dcl_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dcl per 100 s.")
    dcd_drift_per_100s: float = _key(0.0, _Number(), doc="Time drift of dcd per 100 s.")
    sensor_bias_h_m: float = _key(0.0, _Number(), doc="Altitude sensor bias.")
    sensor_bias_v_mps: float = _key(0.0, _Number(), doc="Speed sensor bias.")
    sensor_bias_gamma_rad: float = _key(0.0, _Number(), _DEG, doc="Flight-path sensor bias.")
    sensor_bias_m_kg: float = _key(0.0, _Number(), doc="Mass estimate bias.")
    sensor_bias_ax_mps2: float = _key(0.0, _Number(), doc="Axial accelerometer bias.")
    sensor_bias_az_mps2: float = _key(0.0, _Number(), doc="Normal accelerometer bias.")
    sensor_bias_q_pa: float = _key(0.0, _Number(), _KPA, doc="Dynamic-pressure sensor bias.")
    sensor_noise_scale: float = _key(
        1.0, _Number(ge=1.0, le=10.0), doc="True noise / the [sensors] noise the EKF assumes."
    )
    sensor_lag_s: float = _key(0.0, _Number(ge=0.0, le=2.0), doc="First-order sensor lag.")
    cg_offset_x_m: float = _key(
        0.0, _Number(ge=-2.0, le=2.0), doc="CG ahead of the aero/thrust reference point."
    )
    cg_offset_z_m: float = _key(
        0.0, _Number(ge=-2.0, le=2.0), doc="CG below the aero/thrust reference point."
    )
    inertia_scale: float = _key(
        1.0, _Number(ge=0.5, le=2.0), doc="Factor on Ixx, Iyy, Izz (Ixz unchanged)."
    )
    elevator_effectiveness: float = _key(
        1.0, _Number(ge=0.2, le=2.0), doc="Factor on the elevator's moment and lift."
    )
    thrust_misalignment_rad: float = _key(
        0.0, _Number(ge=-5.0, le=5.0), _DEG, doc="Thrust line pitched nose-up from body x."
    )
    isp_scale: float = _key(
        1.0, _Number(ge=0.5, le=1.5), doc="Factor on Isp (thrust; not the fuel flow)."
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Bounds:
    """Terminal tolerances, path and control constraints of Table 1 (file table ``[bounds]``)."""

    dh_m: float = _key(500.0, _Number(gt=0.0), doc="Terminal altitude tolerance.")
    dv_mps: float = _key(50.0, _Number(gt=0.0), doc="Terminal speed tolerance.")
    dgamma_rad: float = _key(0.5, _Number(gt=0.0), _DEG, doc="Terminal gamma tolerance.")
    q_max_pa: float = _key(150.0, _Number(gt=0.0), _KPA, doc="Dynamic-pressure limit.")
    alpha_min_rad: float = _key(-3.0, _Number(), _DEG, doc="Lower angle-of-attack limit.")
    alpha_max_rad: float = _key(21.0, _Number(gt=0.0), _DEG, doc="Upper angle-of-attack limit.")
    throttle_min: float = _key(0.0, _Number(), doc="Lower throttle limit.")
    throttle_max: float = _key(2.0, _Number(gt=0.0), doc="Upper throttle limit.")
    alpha_rate_max_radps: float = _key(
        5.0, _Number(gt=0.0), _DPS, doc="Angle-of-attack rate limit."
    )

    _checks: ClassVar[tuple[Callable[[Mapping[str, Any]], None], ...]] = (
        _check_min_below_max("alpha_min_deg", "alpha_max_deg"),
        _check_min_below_max("throttle_min", "throttle_max"),
    )


@_schema_table
@dataclass(frozen=True, kw_only=True)
class CampaignConfig:
    """Monte Carlo campaign: how cases are drawn and what runs on each (file table
    ``[campaign]``; see ``harness.dispersions``).

    Each case is the scenario with the drawn values substituted and the top-level ``seed``
    replaced by the case's seed, derived from ``seed`` below and the case id.
    """

    samples: int = _key(
        100, _Integer(ge=1), doc="Number of cases (``corners`` ignores it: 2^n + 1 cases)."
    )
    seed: int = _key(0, _Integer(ge=0), doc="Root seed of the sampler and of every case seed.")
    sampler: str = _key("lhs", _Choice(SAMPLERS), doc="Case sampler.")
    methods: tuple[str, ...] = _key(
        (),
        _ChoiceList(METHODS, what="method", empty_ok=True),
        doc="Methods run on each case (empty: the scenario's ``methods``).",
    )
    timeout_s: float = _key(600.0, _Number(gt=0.0), doc="Wall-time limit of one case.")
    dispersions: tuple[Dispersion, ...] = _key(
        (),
        _Dispersions(),
        doc='Dispersed keys: ``deviations.drho = { dist = "uniform", low = -0.05, '
        "high = 0.05 }``; dists uniform (low, high), normal (mean, std), truncnorm (mean, "
        "std, low, high).",
    )


def _stem(ctx: _Context) -> str:
    return Path(ctx.path).stem


@_schema_table
@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A validated scenario, in SI with radians.

    Build one with :func:`load_scenario`. ``path`` is the file as the user gave it (for
    messages and reports); ``directory`` is its absolute directory, against which the file's
    relative paths were resolved.
    """

    name: str = _key(_stem, _String(nonempty=True), doc="Scenario name.")
    description: str = _key("", _String(), doc="Free text.")
    seed: int = _key(0, _Integer(ge=0), doc="Seed of the run's random generator.")
    methods: tuple[str, ...] = _key(
        METHODS, _ChoiceList(METHODS, what="method"), doc="Guidance methods to run, in order."
    )
    reference: ReferenceConfig = _table(ReferenceConfig, doc="Reference trajectory.")
    initial: InitialOffsets = _table(InitialOffsets, doc="Initial-state offsets.")
    deviations: Deviations = _table(Deviations, doc="Truth-plant deviations beta.")
    sensors: SensorConfig = _table(SensorConfig, doc="Measurement noise.")
    ekf: EkfConfig = _table(EkfConfig, doc="EKF tuning.")
    guidance: GuidanceConfig = _table(GuidanceConfig, doc="Guidance settings.")
    plant: PlantConfig = _table(PlantConfig, doc="Truth plant.")
    mismatch: MismatchConfig = _table(MismatchConfig, doc="JSBSim plant mismatch catalogue.")
    bounds: Bounds = _table(Bounds, doc="Table 1 bounds.")
    campaign: CampaignConfig = _table(CampaignConfig, doc="Monte Carlo campaign.")
    margin: tuple = _key(
        _no_margin,
        _MarginAxes(),
        doc="Axes of ``harness margin``: ``deviations.drho = { toward = 0.4, tolerance = "
        "0.005 }``, or ``box_scale = { toward = 3 }`` for the dispersion box.",
    )
    path: Path
    directory: Path

    _checks: ClassVar[tuple[Callable[[Mapping[str, Any]], None], ...]] = (
        _check_rk4_divides_period,
        _check_jsbsim_step_divides_period,
        _check_mismatch_needs_jsbsim,
    )

    def to_dict(self) -> dict[str, Any]:
        """Return the scenario in file units, as a user would write it.

        Every key is present (defaults included), angles in degrees, pressures in kPa, the
        reference file relative to the scenario's directory when it lies inside it. Feeding
        the result back to :func:`scenario_from_dict` with the same path gives an equal
        scenario.

        Returns
        -------
        dict
            Nested plain dict of str, int, float, bool and lists (TOML- and JSON-ready).
        """
        ctx = _Context(path=str(self.path), directory=self.directory, require_reference=False)
        return _to_file(self, ctx)


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------


def _join(table: str, key: str) -> str:
    return f"{table}.{key}" if table else key


def _unknown(
    name: str, value: Any, table: str, schema: Mapping[str, tuple[str, Any]], ctx: _Context
) -> ScenarioError:
    def show(candidate: str) -> str:
        spec = schema[candidate][1]
        return f"[{_join(table, candidate)}]" if isinstance(spec, _Sub) else candidate

    hint = _did_you_mean(name, list(schema), show)
    if isinstance(value, dict):
        if not hint:
            tables = [show(k) for k, (_, s) in schema.items() if isinstance(s, _Sub)]
            hint = f" (known tables: {', '.join(tables)})" if tables else ""
        return ScenarioError(ctx.path, None, "unknown table" + hint, table=_join(table, name))
    if not hint:
        keys = [k for k, (_, s) in schema.items() if isinstance(s, _Key)]
        hint = f" (known keys: {', '.join(keys)})"
    return ScenarioError(ctx.path, name, "unknown key" + hint, table=table)


def _parse_table(
    cls: type, data: Mapping[str, Any], table: str, ctx: _Context, **extra: Any
) -> tuple[Any, dict[str, Any]]:
    """Validate one table and build its dataclass.

    Returns the instance and the validated values in file units (defaults filled in).
    """
    schema = _schema(cls)
    for name, value in data.items():
        if name not in schema:
            raise _unknown(name, value, table, schema, ctx)

    kwargs: dict[str, Any] = dict(extra)
    values: dict[str, Any] = {}
    for file_key, (field_name, spec) in schema.items():
        if isinstance(spec, _Sub):
            raw = data.get(file_key, {})
            if not isinstance(raw, dict):
                raise ScenarioError(
                    ctx.path, file_key, f"expected a table, got {_show(raw)}", table=table
                )
            kwargs[field_name], values[file_key] = _parse_table(
                spec.cls, raw, _join(table, file_key), ctx
            )
            continue
        try:
            if file_key in data:
                value = spec.kind.check(data[file_key])
            else:
                value = spec.file_default(ctx)
            values[file_key] = value
            kwargs[field_name] = spec.to_si(value, ctx)
        except _Invalid as exc:
            raise ScenarioError(ctx.path, file_key, exc.message, table=table) from None

    for check in getattr(cls, "_checks", ()):
        try:
            check(values)
        except _Invalid as exc:
            if exc.key is None:
                raise ScenarioError(ctx.path, None, exc.message, table=table) from None
            raise ScenarioError(ctx.path, _join(table, exc.key), exc.message) from None
    return cls(**kwargs), values


def _to_file(obj: Any, ctx: _Context) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for file_key, (field_name, spec) in _schema(type(obj)).items():
        value = getattr(obj, field_name)
        out[file_key] = _to_file(value, ctx) if isinstance(spec, _Sub) else spec.to_file(value, ctx)
    return out


def scenario_from_dict(
    data: Mapping[str, Any], path: str | Path, *, require_reference: bool = True
) -> Scenario:
    """Validate a parsed scenario (file units) and convert it to SI.

    Parameters
    ----------
    data : Mapping
        The TOML document as a nested dict, in file units (as from ``tomllib`` or
        :meth:`Scenario.to_dict`).
    path : str or pathlib.Path
        The scenario file it came from (need not exist): names the scenario by default, anchors
        relative paths, and starts every error message.
    require_reference : bool, optional
        Require ``[reference] file`` to exist (default True). Pass False to validate a
        scenario whose reference has not been generated yet.

    Returns
    -------
    Scenario
        The validated scenario, SI with radians.

    Raises
    ------
    ScenarioError
        On an unknown table or key, a value of the wrong type or out of range, a failed
        cross-key check, or a missing referenced file.
    """
    given = Path(path)
    ctx = _Context(
        path=str(path),
        directory=given.expanduser().resolve().parent,
        require_reference=require_reference,
    )
    scenario, _ = _parse_table(Scenario, data, "", ctx, path=given, directory=ctx.directory)
    return scenario


def load_scenario(path: str | Path, *, require_reference: bool = True) -> Scenario:
    """Load, validate and convert a scenario TOML file to SI.

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file. Error messages start with it as given.
    require_reference : bool, optional
        Require the ``[reference] file`` CSV to exist (default True).

    Returns
    -------
    Scenario
        The validated scenario, SI with radians.

    Raises
    ------
    ScenarioError
        If the file is missing or unreadable, is not valid TOML, or fails validation (see
        :func:`scenario_from_dict`).
    """
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ScenarioError(path, None, "scenario file not found") from None
    except IsADirectoryError:
        raise ScenarioError(path, None, "is a directory, not a scenario file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(path, None, f"invalid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, None, f"not valid UTF-8 text: {exc.reason}") from None
    except OSError as exc:
        raise ScenarioError(path, None, f"cannot read: {exc.strerror or exc}") from None
    return scenario_from_dict(data, path, require_reference=require_reference)
