"""The results contract: per-method expectations (the rest is the `structure` helper's).

A scenario's ``[expect]`` table says, per method, what the gate expects of it:

- ``within`` (default): the method finishes inside the bounds (every case of a campaign);
- ``outside``: the method misses the bounds (e.g. ``open_loop``, which replays the reference
  controls on a perturbed plant and misses Table 1 by design);
- ``any``: the method is flown for comparison only; its verdict, and a failed run, never fail
  the gate.
"""

from __future__ import annotations

__all__ = ["EXPECTATIONS", "meets_expectation", "record_expectation"]

#: Values of an ``[expect]`` key, the default first.
EXPECTATIONS: tuple[str, ...] = ("within", "outside", "any")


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
    entry["meets_expectation"] = meets_expectation(bool(entry.get("within_bounds")), expect)
    return entry
