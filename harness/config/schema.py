"""A small declarative schema engine for TOML tables held by frozen dataclasses.

A table is a dataclass whose fields are declared with :func:`key` (one file key: its default,
accepted :class:`Kind`, :class:`Unit` and doc) or :func:`table` (a nested table). The file key is
the field name with its SI suffix replaced by the file suffix (``gamma0_rad`` <-> ``gamma0_deg``);
values are checked in file units and stored in SI. A table may also inherit the fields of an
algorithm's own settings dataclass (``class Bounds(ControlBounds)``): :func:`inherited_keys`
gives those fields their kinds and units, and their defaults come from that dataclass, so each
setting has one definition. :func:`schema_table` checks a table and writes its docstring;
:func:`parse_table` validates a parsed TOML table and builds the dataclass; :func:`to_file`
goes back to file units.

Error messages: a failed check raises :class:`Invalid` (the message without the location);
:func:`parse_table` turns it into a :class:`~harness.errors.ScenarioError` naming the file,
table and key. Checks that involve several keys are listed in a ``_checks`` class variable of
the table that holds them (functions of the table's validated values in file units).
"""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields, replace
from datetime import date, datetime, time
from pathlib import Path
from typing import Any

from harness.errors import ScenarioError

__all__ = [
    "DEG",
    "DPS",
    "KPA",
    "Bool",
    "Choice",
    "ChoiceList",
    "Context",
    "FilePath",
    "Integer",
    "Invalid",
    "Key",
    "Kind",
    "Number",
    "NumberList",
    "String",
    "Sub",
    "Unit",
    "did_you_mean",
    "fmt_num",
    "inherited_keys",
    "key",
    "parse_table",
    "schema_of",
    "schema_table",
    "show",
    "table",
    "to_file",
]

_META = "harness.config.schema"
# Default of a Key whose default comes from an inherited dataclass (see inherited_keys).
_FROM_BASE: Any = object()


# --------------------------------------------------------------------------------------------
# Value display and validation primitives
# --------------------------------------------------------------------------------------------


class Invalid(Exception):
    """A value failed validation; `key` (dotted, relative to the table) locates it if set."""

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.key = key


@dataclass(frozen=True)
class Context:
    """What a conversion needs to know besides the value."""

    path: str  # the file as the user gave it, for messages
    directory: Path  # absolute directory of the file
    require_reference: bool


def show(value: Any) -> str:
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
        text = "[" + ", ".join(show(v) for v in value) + "]"
        return text if len(text) <= 80 else text[:76] + " ...]"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, datetime | date | time):
        return value.isoformat()
    return repr(value)


def fmt_num(x: float) -> str:
    """Format a range limit compactly (``80000`` rather than ``80000.0``)."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _range_text(ge: float | None, gt: float | None, le: float | None) -> str:
    low = ge if ge is not None else gt
    if low is not None and le is not None:
        left = "[" if ge is not None else "("
        return f" in {left}{fmt_num(low)}, {fmt_num(le)}]"
    if gt is not None:
        return f" > {fmt_num(gt)}"
    if ge is not None:
        return f" >= {fmt_num(ge)}"
    if le is not None:
        return f" <= {fmt_num(le)}"
    return ""


def _in_range(x: float, ge: float | None, gt: float | None, le: float | None) -> bool:
    return (ge is None or x >= ge) and (gt is None or x > gt) and (le is None or x <= le)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def did_you_mean(word: str, candidates: Sequence[str], show: Callable[[str], str] = str) -> str:
    """Return ``"; did you mean 'X'?"`` for a close match, else ``""``."""
    match = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{show(match[0])}'?" if match else ""


# --------------------------------------------------------------------------------------------
# Kinds: what a key accepts in the file
# --------------------------------------------------------------------------------------------


class Kind:
    """Accepted type and range of a key. `check` returns the value in file units."""

    def describe(self) -> str:
        """Return what the key accepts, as it reads after "expected" (``a number > 0``)."""
        raise NotImplementedError

    def check(self, value: Any) -> Any:
        """Return `value` validated, in file units; raise :class:`Invalid` otherwise."""
        raise NotImplementedError

    def fail(self, value: Any) -> Invalid:
        """Return the standard "expected ..., got ..." error for `value`."""
        return Invalid(f"expected {self.describe()}, got {show(value)}")

    def to_si(self, value: Any, ctx: Context) -> Any:
        """Convert a checked file value to its in-memory form (before any unit factor)."""
        return value

    def to_file(self, value: Any, ctx: Context) -> Any:
        """Convert an in-memory value (after any unit factor) back to its file form."""
        return value


@dataclass(frozen=True)
class Number(Kind):
    """A finite number, optionally bounded (``ge``: >=, ``gt``: >, ``le``: <=)."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None

    def describe(self) -> str:  # noqa: D102
        return "a number" + _range_text(self.ge, self.gt, self.le)

    def check(self, value: Any) -> float:  # noqa: D102
        if not _is_number(value):
            raise self.fail(value)
        x = float(value)
        if not math.isfinite(x):
            raise Invalid(f"expected a finite {self.describe()[2:]}, got {show(value)}")
        if not _in_range(x, self.ge, self.gt, self.le):
            raise self.fail(value)
        return x


@dataclass(frozen=True)
class OpenUnit(Kind):
    """A level in the open interval (0, 1) (a probability or a confidence)."""

    def describe(self) -> str:  # noqa: D102
        return "a number in (0, 1)"

    def check(self, value: Any) -> float:  # noqa: D102
        if not _is_number(value) or not 0.0 < float(value) < 1.0:
            raise self.fail(value)
        return float(value)


@dataclass(frozen=True)
class Integer(Kind):
    """An integer (a TOML integer, not a float), optionally ``>= ge`` and ``<= le``."""

    ge: int | None = None
    le: int | None = None

    def describe(self) -> str:  # noqa: D102
        return "an integer" + _range_text(self.ge, None, self.le)

    def check(self, value: Any) -> int:  # noqa: D102
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.fail(value)
        if not _in_range(value, self.ge, None, self.le):
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class Bool(Kind):
    """``true`` or ``false``."""

    def describe(self) -> str:  # noqa: D102
        return "true or false"

    def check(self, value: Any) -> bool:  # noqa: D102
        if not isinstance(value, bool):
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class String(Kind):
    """A string, non-blank if `nonempty`."""

    nonempty: bool = False

    def describe(self) -> str:  # noqa: D102
        return "a non-empty string" if self.nonempty else "a string"

    def check(self, value: Any) -> str:  # noqa: D102
        if not isinstance(value, str) or (self.nonempty and not value.strip()):
            raise self.fail(value)
        return value


@dataclass(frozen=True)
class Choice(Kind):
    """One of the strings `options`; a near miss gets "did you mean"."""

    options: tuple[str, ...]

    def describe(self) -> str:  # noqa: D102
        return "one of " + ", ".join(show(o) for o in self.options)

    def check(self, value: Any) -> str:  # noqa: D102
        if not isinstance(value, str):
            raise self.fail(value)
        if value not in self.options:
            raise Invalid(
                f"expected {self.describe()}, got {show(value)}" + did_you_mean(value, self.options)
            )
        return value


@dataclass(frozen=True)
class NumberList(Kind):
    """A list of exactly `length` finite numbers, each optionally bounded below."""

    length: int
    ge: float | None = None
    gt: float | None = None

    def describe(self) -> str:  # noqa: D102
        return f"a list of {self.length} numbers" + _range_text(self.ge, self.gt, None)

    def check(self, value: Any) -> tuple[float, ...]:  # noqa: D102
        if not isinstance(value, list) or len(value) != self.length:
            raise self.fail(value)
        for v in value:
            if not _is_number(v) or not math.isfinite(v):
                raise self.fail(value)
            if not _in_range(float(v), self.ge, self.gt, None):
                raise self.fail(value)
        return tuple(float(v) for v in value)

    def to_file(self, value: Any, ctx: Context) -> list[float]:  # noqa: D102
        return list(value)


@dataclass(frozen=True)
class ChoiceList(Kind):
    """A list of distinct names from `options`, non-empty unless `empty_ok`."""

    options: tuple[str, ...]
    what: str = "name"
    empty_ok: bool = False

    def describe(self) -> str:  # noqa: D102
        return f"a {'' if self.empty_ok else 'non-empty '}list of {self.what}s"

    def check(self, value: Any) -> tuple[str, ...]:  # noqa: D102
        if not isinstance(value, list) or not (value or self.empty_ok):
            raise self.fail(value)
        seen: set[str] = set()
        for v in value:
            if not isinstance(v, str):
                raise Invalid(f"expected a list of {self.what}s (strings), got {show(value)}")
            if v not in self.options:
                hint = did_you_mean(v, self.options) or (
                    " (known: " + ", ".join(self.options) + ")"
                )
                raise Invalid(f"unknown {self.what} {show(v)}{hint}")
            if v in seen:
                raise Invalid(f"duplicate {self.what} {show(v)}")
            seen.add(v)
        return tuple(value)

    def to_file(self, value: Any, ctx: Context) -> list[str]:  # noqa: D102
        return list(value)


@dataclass(frozen=True)
class FilePath(Kind):
    """A file named relative to the file's directory; resolved to an absolute path.

    `reference=True` checks existence only when the loader is asked to require the reference
    (``load_scenario(..., require_reference=True)``); otherwise the file must always exist.
    """

    reference: bool = False

    def describe(self) -> str:  # noqa: D102
        return "a file path (string)"

    def check(self, value: Any) -> str:  # noqa: D102
        if not isinstance(value, str) or not value.strip():
            raise self.fail(value)
        return value

    def to_si(self, value: Any, ctx: Context) -> Path:  # noqa: D102
        p = Path(value).expanduser()
        relative = not p.is_absolute()
        if relative:
            p = ctx.directory / p
        try:
            p = p.resolve()
        except (OSError, RuntimeError) as exc:  # a symlink loop
            raise Invalid(f"cannot resolve {value!r}: {exc}") from None
        if self.reference and relative and not p.is_relative_to(ctx.directory):
            # `harness reference` writes this file: a relative path must stay in the folder.
            raise Invalid(
                f"{value!r} resolves to {p}, outside the scenario's folder {ctx.directory}; "
                "keep the reference beside its scenario (an absolute path is read-only)"
            )
        if (ctx.require_reference or not self.reference) and not p.is_file():
            raise Invalid(f"file not found: {p}")
        return p

    def to_file(self, value: Any, ctx: Context) -> str:  # noqa: D102
        try:
            return Path(value).relative_to(ctx.directory).as_posix()
        except ValueError:
            return str(value)


# --------------------------------------------------------------------------------------------
# Units and the declarative field helpers
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Unit:
    """A linear file -> SI conversion: ``si = file * factor``; field names swap the suffix."""

    file_suffix: str
    si_suffix: str
    factor: float
    label: str

    def to_si(self, x: float) -> float:
        """Convert a file value to SI."""
        return x * self.factor

    def to_file(self, x: float) -> float:
        """Convert an SI value to file units, rounded to 15 significant digits."""
        # Round away the last-ulp noise of the round trip (0.5 deg -> rad -> 0.49999999999999994).
        return float(f"{x / self.factor:.15g}")


DEG = Unit("_deg", "_rad", math.pi / 180.0, "deg")
DPS = Unit("_dps", "_radps", math.pi / 180.0, "deg/s")
KPA = Unit("_kpa", "_pa", 1.0e3, "kPa")


@dataclass(frozen=True)
class Key:
    """Schema of one file key (stored in the dataclass field's metadata).

    Attributes
    ----------
    kind : Kind
        Accepted type and range, in file units.
    default : object or callable
        Default in file units, or ``f(ctx)`` for a context-dependent default. Left out in
        :func:`inherited_keys`, which takes it from the inherited dataclass.
    unit : Unit or None
        File -> SI conversion.
    doc : str
        One-line description.
    """

    kind: Kind
    default: Any = _FROM_BASE
    unit: Unit | None = None
    doc: str = ""

    def file_default(self, ctx: Context) -> Any:
        """Return the default in file units."""
        return self.default(ctx) if callable(self.default) else self.default

    def to_si(self, value: Any, ctx: Context) -> Any:
        """Convert a checked file value to SI."""
        value = self.kind.to_si(value, ctx)
        return self.unit.to_si(value) if self.unit is not None else value

    def to_file(self, value: Any, ctx: Context) -> Any:
        """Convert an SI value to file units."""
        if self.unit is not None:
            value = self.unit.to_file(value)
        return self.kind.to_file(value, ctx)


@dataclass(frozen=True)
class Sub:
    """Schema of a nested table (stored in the dataclass field's metadata)."""

    cls: type
    doc: str


def key(default: Any, kind: Kind, unit: Unit | None = None, *, doc: str = "") -> Any:
    """Declare a file key as a dataclass field.

    Parameters
    ----------
    default : object or callable
        Default in file units (degrees, kPa, ...), or ``f(ctx)`` for a default that depends on
        the file (the scenario name). A callable default or a path makes the field required
        when the dataclass is built directly.
    kind : Kind
        Accepted type and range, checked in file units.
    unit : Unit, optional
        File -> SI conversion; the field name must end in the unit's SI suffix.
    doc : str
        One-line description, used in the generated class docstring.

    Returns
    -------
    dataclasses.Field
        The field, with its SI default and the :class:`Key` in its metadata.
    """
    spec = Key(kind=kind, default=default, unit=unit, doc=doc)
    meta = {_META: spec}
    if callable(default) or isinstance(kind, FilePath):
        return field(metadata=meta)
    si = unit.to_si(default) if unit is not None else default
    return field(default=si, metadata=meta)


def table(cls: type, *, doc: str = "") -> Any:
    """Declare a nested table as a dataclass field (default: all of its defaults).

    Parameters
    ----------
    cls : type
        The nested table's dataclass.
    doc : str
        One-line description.

    Returns
    -------
    dataclasses.Field
        The field, with the :class:`Sub` in its metadata.
    """
    meta = {_META: Sub(cls=cls, doc=doc)}
    complete = all(
        f.default is not MISSING or f.default_factory is not MISSING for f in fields(cls)
    )
    return field(default_factory=cls, metadata=meta) if complete else field(metadata=meta)


def inherited_keys(base: type, **keys: Key) -> dict[str, Key]:
    """File keys for the fields a table inherits from an algorithm's settings dataclass.

    The table subclasses `base` (``class Bounds(ControlBounds)``) and assigns the result to a
    ``_inherited_keys`` class variable; in the file, the inherited keys come where that variable
    is declared among the table's own fields. Each field of `base` needs a :class:`Key` without a
    default; the default is `base`'s own field default, converted to file units, so the
    algorithm's dataclass stays the one definition of the setting.

    Parameters
    ----------
    base : type
        A dataclass whose fields all have defaults.
    **keys : Key
        One per field of `base`, by field name: kind, unit and doc.

    Returns
    -------
    dict
        Field name -> :class:`Key` with the file default filled in.

    Raises
    ------
    TypeError
        If `keys` does not name exactly the fields of `base`, or gives a default.
    """
    names = [f.name for f in fields(base)]
    if set(keys) != set(names):
        missing, extra = sorted(set(names) - set(keys)), sorted(set(keys) - set(names))
        raise TypeError(f"keys of {base.__name__}: missing {missing}, unknown {extra}")
    defaults = base()
    out: dict[str, Key] = {}
    for name in names:
        spec = keys[name]
        if spec.default is not _FROM_BASE:
            raise TypeError(f"{base.__name__}.{name}: the default comes from {base.__name__}")
        si = getattr(defaults, name)
        default = spec.unit.to_file(si) if spec.unit is not None else si
        out[name] = replace(spec, default=default)
    return out


def _spec(cls: type, f: Any) -> Key | Sub | None:
    return f.metadata.get(_META) or getattr(cls, "_inherited_keys", {}).get(f.name)


def _file_key(field_name: str, spec: Key | Sub) -> str:
    if isinstance(spec, Key) and spec.unit is not None:
        return field_name.removesuffix(spec.unit.si_suffix) + spec.unit.file_suffix
    return field_name


def _ordered_fields(cls: type) -> list[Any]:
    """Return the table's fields in file order.

    Its own fields in declaration order, with the inherited ones where ``_inherited_keys`` is
    declared among them.
    """
    inherited = getattr(cls, "_inherited_keys", {})
    all_fields = list(fields(cls))
    own = [f for f in all_fields if f.name not in inherited]
    declared = list(vars(cls).get("__annotations__", {}))
    at = len(own)
    if "_inherited_keys" in declared:
        before = set(declared[: declared.index("_inherited_keys")])
        at = sum(f.name in before for f in own)
    return own[:at] + [f for f in all_fields if f.name in inherited] + own[at:]


def schema_of(cls: type) -> dict[str, tuple[str, Key | Sub]]:
    """Map file key -> (field name, spec) for a table dataclass, in file order.

    Parameters
    ----------
    cls : type
        A table dataclass.

    Returns
    -------
    dict
        File key -> (field name, :class:`Key` or :class:`Sub`); fields that are not keys
        (the scenario's ``path``) are left out.
    """
    out: dict[str, tuple[str, Key | Sub]] = {}
    for f in _ordered_fields(cls):
        spec = _spec(cls, f)
        if spec is not None:
            out[_file_key(f.name, spec)] = (f.name, spec)
    return out


def schema_table(cls: type) -> type:
    """Check a table dataclass's schema and append an Attributes section to its docstring.

    Parameters
    ----------
    cls : type
        A dataclass declared with :func:`key`, :func:`table` and, for a subclass of an
        algorithm's settings, ``_inherited_keys``.

    Returns
    -------
    type
        `cls`, with its docstring completed.

    Raises
    ------
    TypeError
        If a field with a unit does not end in the unit's SI suffix.
    """
    lines = ["", "    Attributes", "    ----------"]
    for f in _ordered_fields(cls):
        spec = _spec(cls, f)
        type_name = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
        if isinstance(spec, Key):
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
        elif isinstance(spec, Sub):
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
    return f"``{show(value)}``"


# --------------------------------------------------------------------------------------------
# Parsing and writing back
# --------------------------------------------------------------------------------------------


def _join(table: str, key: str) -> str:
    return f"{table}.{key}" if table else key


def _unknown(
    name: str, value: Any, table: str, schema: Mapping[str, tuple[str, Any]], ctx: Context
) -> ScenarioError:
    def show_candidate(candidate: str) -> str:
        spec = schema[candidate][1]
        return f"[{_join(table, candidate)}]" if isinstance(spec, Sub) else candidate

    hint = did_you_mean(name, list(schema), show_candidate)
    if isinstance(value, dict):
        if not hint:
            tables = [show_candidate(k) for k, (_, s) in schema.items() if isinstance(s, Sub)]
            hint = f" (known tables: {', '.join(tables)})" if tables else ""
        return ScenarioError(ctx.path, None, "unknown table" + hint, table=_join(table, name))
    if not hint:
        keys = [k for k, (_, s) in schema.items() if isinstance(s, Key)]
        hint = f" (known keys: {', '.join(keys)})"
    return ScenarioError(ctx.path, name, "unknown key" + hint, table=table)


def parse_table(
    cls: type, data: Mapping[str, Any], table: str, ctx: Context, **extra: Any
) -> tuple[Any, dict[str, Any]]:
    """Validate one table (and its nested tables) and build its dataclass.

    Parameters
    ----------
    cls : type
        The table's dataclass.
    data : Mapping
        The table as parsed from TOML, in file units.
    table : str
        Dotted name of the table (``""`` for the top level), for messages.
    ctx : Context
        The file being read.
    **extra
        Fields of `cls` that are not file keys.

    Returns
    -------
    tuple
        The instance, and the validated values in file units (defaults filled in).

    Raises
    ------
    ScenarioError
        On an unknown table or key, a value of the wrong type or out of range, or a failed
        cross-key check of ``cls._checks``.
    """
    schema = schema_of(cls)
    for name, value in data.items():
        if name not in schema:
            raise _unknown(name, value, table, schema, ctx)

    kwargs: dict[str, Any] = dict(extra)
    values: dict[str, Any] = {}
    for file_key, (field_name, spec) in schema.items():
        if isinstance(spec, Sub):
            raw = data.get(file_key, {})
            if not isinstance(raw, dict):
                raise ScenarioError(
                    ctx.path, file_key, f"expected a table, got {show(raw)}", table=table
                )
            kwargs[field_name], values[file_key] = parse_table(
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
        except Invalid as exc:
            if exc.key is not None:  # a kind that locates the error inside its own value
                where = _join(_join(table, file_key), exc.key)
                raise ScenarioError(ctx.path, where, exc.message) from None
            raise ScenarioError(ctx.path, file_key, exc.message, table=table) from None

    for check in getattr(cls, "_checks", ()):
        try:
            check(values)
        except Invalid as exc:
            if exc.key is None:
                raise ScenarioError(ctx.path, None, exc.message, table=table) from None
            raise ScenarioError(ctx.path, _join(table, exc.key), exc.message) from None
    return cls(**kwargs), values


def to_file(obj: Any, ctx: Context) -> dict[str, Any]:
    """Return a table dataclass instance in file units, every key present.

    Parameters
    ----------
    obj : object
        An instance of a table dataclass.
    ctx : Context
        The file it belongs to (paths are written relative to its directory).

    Returns
    -------
    dict
        Nested plain dict of str, int, float, bool and lists (TOML- and JSON-ready).
    """
    out: dict[str, Any] = {}
    for file_key, (field_name, spec) in schema_of(type(obj)).items():
        value = getattr(obj, field_name)
        out[file_key] = to_file(value, ctx) if isinstance(spec, Sub) else spec.to_file(value, ctx)
    return out
