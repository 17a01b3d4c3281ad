"""TOML out: the one writer of scenario files the harness generates (``worst.toml``, case files).

The standard library reads TOML (``tomllib``) but does not write it; scenario dicts hold only
str, int, float, bool, lists and nested tables, so a small writer is enough. Floats are written
with ``repr``, the shortest text that reads back to the same float, so a written scenario flies
bit-identically.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from harness.results.io import atomic_write_text

__all__ = ["format_toml", "write_toml"]


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    bare = k.replace("_", "").replace("-", "").isalnum()
    return k if bare else json.dumps(k)


def format_toml(data: Mapping[str, Any], header: str = "") -> str:
    """Write a scenario dict as TOML: tables down to two levels, deeper dicts inline.

    Floats are written to round-trip exactly; ``[campaign.dispersions]`` becomes a table of
    inline distribution tables under quoted dotted keys. None values are left out.
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]

    def table(d: Mapping[str, Any], name: str, depth: int) -> None:
        if name:
            lines.extend(["", f"[{name}]"])
        subs = []
        for k, v in d.items():
            if v is None:
                continue
            if isinstance(v, dict) and depth < 2:
                subs.append((k, v))
            else:
                lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
        for k, v in subs:
            table(v, f"{name}.{_toml_key(k)}" if name else _toml_key(k), depth + 1)

    table(data, "", 0)
    return "\n".join(lines).strip("\n") + "\n"


def write_toml(path: Path, data: Mapping[str, Any], header: str = "") -> None:
    """Write :func:`format_toml` atomically."""
    atomic_write_text(path, format_toml(data, header))
