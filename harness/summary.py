"""The results contract: robustness of a run against its Table 1 bounds.

This file holds only the part of the contract the verification studies need
(:func:`robustness`); the ``structure`` branch owns the full module.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

__all__ = ["FAILED_ROBUSTNESS", "ROBUSTNESS_FLOOR", "robustness"]

#: Finite robustness values are floored here, so one wild run cannot swamp a study's scale.
ROBUSTNESS_FLOOR = -100.0
#: The robustness of a failed run (status "failed" or a judged number not finite): below every
#: finite value.
FAILED_ROBUSTNESS = -1000.0

_TERMINAL = ("dh_m", "dv_mps", "dgamma_deg")
_COMMANDED = ("alpha", "throttle", "alpha_rate")


def _finite(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def robustness(row: Mapping[str, Any], bounds: Mapping[str, Any]) -> tuple[float, str]:
    """Signed, normalised distance of one run to Table 1, and the term that sets it.

    Terms: ``1 - |dh|/dh_max``, ``1 - |dv|/dv_max``, ``1 - |dgamma|/dgamma_max``,
    ``1 - q_max/q_limit`` and, per commanded violation kind, 1.0 for no violation else minus
    the count. Positive inside the bounds, negative outside.

    Parameters
    ----------
    row : Mapping
        A run entry (``status``, ``terminal``, ``q_max_kpa``, ``violations``).
    bounds : Mapping
        The summary's ``bounds`` (file units: ``dh_m``, ``dv_mps``, ``dgamma_deg``,
        ``q_max_kpa``).

    Returns
    -------
    tuple of (float, str)
        The minimum over the terms, floored at :data:`ROBUSTNESS_FLOOR`, and the name of the
        minimising term (``"dh_m"``, ``"q_max_kpa"``, ``"commanded.alpha_rate"``, ...);
        ``(FAILED_ROBUSTNESS, "failed")`` for a failed run.
    """
    if row.get("status") != "ok":
        return FAILED_ROBUSTNESS, "failed"
    terminal = row.get("terminal") or {}
    terms: dict[str, float] = {}
    for key in _TERMINAL:
        x = terminal.get(key)
        if not _finite(x):
            return FAILED_ROBUSTNESS, "failed"
        terms[key] = 1.0 - abs(x) / float(bounds[key])
    q = row.get("q_max_kpa")
    if not _finite(q):
        return FAILED_ROBUSTNESS, "failed"
    terms["q_max_kpa"] = 1.0 - q / float(bounds["q_max_kpa"])
    commanded = (row.get("violations") or {}).get("commanded") or {}
    for kind in _COMMANDED:
        n = commanded.get(kind)
        if not _finite(n):
            return FAILED_ROBUSTNESS, "failed"
        terms[f"commanded.{kind}"] = 1.0 if n == 0 else -float(n)
    binding = min(terms, key=terms.__getitem__)
    return max(terms[binding], ROBUSTNESS_FLOOR), binding
