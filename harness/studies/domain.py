"""The values a study may fly: the whole substituted scenario validated before anything flies.

A study flies the base scenario with some keys set (a margin step, a falsifier's point, a
sensitivity sample). Each of those scenarios passes the same schema as a user's scenario,
cross-key checks included (a guidance period that no longer divides the RK4 step, a JSBSim-only
mismatch on the point-mass plant), and the preflight checks of a run (a period shorter than the
reference flight). :class:`Domain` does that check for any set of values.

At preflight a study checks the whole region it will search:

- :func:`study_box`, the ``[campaign.dispersions]`` box of ``falsify``, ``sensitivity`` and a
  margin's ``box_scale``: each key over a grid of its range (the others at the scenario's
  values), then the box's corners together;
- :func:`axis_end`, one margin axis: a grid from ``from`` to ``toward``.

A region that reaches a value the scenario refuses is refused (:class:`ScenarioError`, exit 2,
naming the key, the values accepted and the offending value), or, where the user asked for it
(``--clip``, or ``clip = true`` on a ``[margin]`` axis), cut to the values accepted, with a
one-line notice. Cutting finds the end of the accepted values by bisection on the check itself
(to a few units of the last place), or exactly at a key's own schema limit. A region whose
accepted values are not one interval (a period that divides the step only at some values)
cannot be cut and is always refused.

The engine checks each evaluation again before it flies (:meth:`Domain.require`), and a run
that still fails for an input reason (:data:`INPUT_ERRORS`) stops the study as a harness error:
it is never counted as a failure of the law.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from harness.config.scenario import Scenario, scenario_from_dict
from harness.config.schema import Invalid
from harness.errors import ScenarioError
from harness.run.campaign import case_scenario_dict

__all__ = [
    "GRID_POINTS",
    "INPUT_ERRORS",
    "MAX_CORNER_CHECKS",
    "Box",
    "Domain",
    "axis_end",
    "input_error",
    "study_box",
]

#: Points of the grid a key's range or a margin axis is checked on (ends included).
GRID_POINTS = 33
#: Most box corners checked together (beyond: the two extreme corners only).
MAX_CORNER_CHECKS = 256
#: Exception names in a failed run's reason that mean its inputs were refused, not the law.
INPUT_ERRORS = ("ScenarioError", "MissingExtraError")

Check = Callable[[float], "str | None"]


def input_error(reason: str | None) -> bool:
    """Whether a failed run's `reason` (``"ScenarioError: ..."``) is an input error."""
    return bool(reason) and str(reason).split(":", 1)[0].strip() in INPUT_ERRORS


def _located(exc: ScenarioError) -> str:
    """The error without its file: ``[plant] rk4_step_s: must divide ...``."""
    text = str(exc)
    prefix = f"{exc.path}: "
    return text[len(prefix) :] if text.startswith(prefix) else text


class Domain:
    """Validate the scenarios a study flies: the base scenario with some keys set.

    Parameters
    ----------
    scenario : Scenario
        The base scenario. Its reference is read once (the preflight of a run), for the
        checks that need it.

    Raises
    ------
    ScenarioError
        The base scenario fails the preflight of a run (a bad reference or aircraft file).
    """

    def __init__(self, scenario: Scenario) -> None:
        from harness.run.preflight import preflight

        self.scenario = scenario
        self.base = scenario.to_dict()
        ref = preflight(scenario, reference=scenario.reference.file is not None)
        self.t_final_s = None if ref is None else float(ref.t_final_s)
        self._memo: dict[tuple[tuple[str, float], ...], str | None] = {}

    def check(self, values: Mapping[str, float]) -> str | None:
        """Why the scenario with `values` set is refused (``[table] key: ...``), or None."""
        memo_key = tuple(sorted((k, float(v)) for k, v in values.items()))
        if memo_key in self._memo:
            return self._memo[memo_key]
        data = case_scenario_dict(self.base, dict(values), self.scenario.seed)
        why = None
        try:
            sc = scenario_from_dict(data, self.scenario.path)
        except ScenarioError as exc:
            why = _located(exc)
        else:
            if self.t_final_s is not None and sc.guidance.period_s >= self.t_final_s:
                why = (
                    f"[guidance] period_s: must be shorter than the reference flight "
                    f"({self.t_final_s:g} s), got {sc.guidance.period_s:g}"
                )
        self._memo[memo_key] = why
        return why

    def require(self, values: Mapping[str, float]) -> None:
        """Raise :class:`ScenarioError` when the scenario with `values` set is refused."""
        why = self.check(values)
        if why is not None:
            shown = ", ".join(f"{k} = {float(v)!r}" for k, v in sorted(values.items()))
            raise ScenarioError(
                self.scenario.path,
                None,
                f"a value the study would fly is refused: {shown}: {why}; an input error, "
                "not a failure of the law",
            )


def _grid(a: float, b: float, n: int = GRID_POINTS) -> list[float]:
    """`n` points from `a` to `b`, both ends exact."""
    return [a] + [a + (b - a) * i / (n - 1) for i in range(1, n - 1)] + [b]


def _extend(check: Check, good: float, bad: float, limit: float | None = None) -> float:
    """The farthest accepted value from `good` toward `bad` (`good` accepted, `bad` not).

    `limit` is the key's own schema limit on that side: the answer when it is accepted and
    `bad` is past it. Otherwise bisection on `check`, to 4 units of the last place of the
    larger end.
    """
    if limit is not None and math.isfinite(limit):
        beyond = (bad - limit) * (bad - good) > 0 and (limit - good) * (bad - good) >= 0
        if beyond and check(limit) is None:
            return limit
    resolution = 4.0 * math.ulp(max(abs(good), abs(bad)))
    for _ in range(200):  # each step halves the gap: 200 covers every double
        if abs(bad - good) <= resolution:
            break
        mid = 0.5 * (good + bad)
        if mid in (good, bad):
            break
        if check(mid) is None:
            good = mid
        else:
            bad = mid
    return good


def _end_name(scenario: Scenario, key: str, side: int) -> str:
    for d in scenario.campaign.dispersions:
        if d.key == key and d.dist == "normal":
            return ("mean - 3 std", "mean + 3 std")[side]
    return ("low", "high")[side]


def _limits(key: str) -> tuple[float | None, float | None]:
    from harness.config.campaign_tables import key_range

    try:
        return key_range(key)
    except Invalid:
        return None, None


@dataclass
class Box:
    """The box a study searches, after the preflight.

    Attributes
    ----------
    ends : dict
        Per key ``(low, high)``, file units: the box searched.
    clipped : dict
        Per key cut to the values accepted: ``{"from": [low, high], "to": [low, high],
        "reason": why}``.
    notices : list of str
        One line per key cut.
    """

    ends: dict[str, tuple[float, float]]
    clipped: dict[str, dict[str, Any]] = field(default_factory=dict)
    notices: list[str] = field(default_factory=list)


def study_box(
    scenario: Scenario, domain: Domain, ends: Mapping[str, tuple[float, float]], *, clip: bool
) -> Box:
    """Check the box `ends` (per key its range ends) before a study searches it.

    Each key is checked on a grid of :data:`GRID_POINTS` values over its range, the other keys
    at the scenario's values; then the box's corners together (all of them up to
    :data:`MAX_CORNER_CHECKS`, else the all-low and all-high corners).

    Parameters
    ----------
    scenario : Scenario
        The base scenario (for the file name in errors and the distributions' names).
    domain : Domain
        The check.
    ends : mapping
        ``{key: (low, high)}``, file units.
    clip : bool
        Cut a key whose range reaches refused values to the values accepted (with a notice)
        instead of refusing the box.

    Returns
    -------
    Box

    Raises
    ------
    ScenarioError
        A key's range reaches a refused value (without `clip`), its accepted values are not one
        interval, none of them is accepted, or corners of the box are refused together.
    """
    out = Box(ends={})
    for key, (lo, hi) in ends.items():

        def check(x: float, key: str = key) -> str | None:
            return domain.check({key: x})

        grid = _grid(float(lo), float(hi), GRID_POINTS)
        why = [check(x) for x in grid]
        if all(w is None for w in why):
            out.ends[key] = (float(lo), float(hi))
            continue
        ok = [i for i, w in enumerate(why) if w is None]
        first_bad = next(i for i, w in enumerate(why) if w is not None)
        if not ok:
            raise ScenarioError(
                scenario.path,
                key,
                f"no value of the box from {lo:g} to {hi:g} is accepted ({why[first_bad]})",
                table="campaign.dispersions",
            )
        a, b = ok[0], ok[-1]
        if b - a + 1 != len(ok):
            gap = next(i for i in range(a, b) if why[i] is not None)
            raise ScenarioError(
                scenario.path,
                key,
                f"the box from {lo:g} to {hi:g} passes {grid[gap]!r}, which the scenario "
                f"refuses ({why[gap]}); the accepted values are not one interval, so the box "
                "cannot be cut to them: narrow it",
                table="campaign.dispersions",
            )
        low_lim, high_lim = _limits(key)
        new_lo = grid[a] if a == 0 else _extend(check, grid[a], grid[a - 1], low_lim)
        last = len(grid) - 1
        new_hi = grid[b] if b == last else _extend(check, grid[b], grid[b + 1], high_lim)
        side = 0 if a > 0 else 1
        bad_value = float(lo) if side == 0 else float(hi)
        bad_why = why[0] if side == 0 else why[-1]
        if not clip:
            raise ScenarioError(
                scenario.path,
                key,
                f"the box reaches {bad_value:g} ({_end_name(scenario, key, side)}), which the "
                f"scenario refuses ({bad_why}); the values accepted run from {new_lo:.10g} "
                f"to {new_hi:.10g}; narrow the dispersion, or pass --clip to search only those",
                table="campaign.dispersions",
            )
        if not new_lo < new_hi:
            raise ScenarioError(
                scenario.path,
                key,
                f"only {new_lo:g} of the box is accepted ({bad_why}); nothing to search",
                table="campaign.dispersions",
            )
        out.ends[key] = (new_lo, new_hi)
        out.clipped[key] = {
            "from": [float(lo), float(hi)],
            "to": [new_lo, new_hi],
            "reason": bad_why,
        }
        out.notices.append(
            f"{scenario.path}: [campaign.dispersions] {key}: box cut from [{lo:g}, {hi:g}] to "
            f"[{new_lo:.10g}, {new_hi:.10g}], the values the scenario accepts (--clip; {bad_why})"
        )
    _check_corners(scenario, domain, out.ends)
    return out


def _corners(ends: Mapping[str, tuple[float, float]]) -> list[dict[str, float]]:
    keys = list(ends)
    if 2 ** len(keys) <= MAX_CORNER_CHECKS:
        combos = itertools.product(*(ends[k] for k in keys))
        return [dict(zip(keys, c, strict=True)) for c in combos]
    return [{k: ends[k][0] for k in keys}, {k: ends[k][1] for k in keys}]


def _check_corners(scenario: Scenario, domain: Domain, ends: Mapping[str, tuple[float, float]]):
    if len(ends) < 2:
        return
    for corner in _corners(ends):
        why = domain.check(corner)
        if why is not None:
            shown = ", ".join(f"{k} = {v:g}" for k, v in corner.items())
            raise ScenarioError(
                scenario.path,
                None,
                f"the box corner {shown} is refused ({why}): its keys cannot be at these ends "
                "together; narrow the dispersions",
                table="campaign.dispersions",
            )


def axis_end(
    scenario: Scenario,
    key: str,
    check: Check,
    start: float,
    toward: float,
    *,
    clip: bool,
    tolerance: float,
    limit: float | None = None,
    grid_points: int = GRID_POINTS,
) -> tuple[float, str | None]:
    """The end of a margin axis's search: `toward`, or the end of the values accepted.

    Parameters
    ----------
    scenario : Scenario
        For the file name in errors.
    key : str
        The axis (a dotted key or ``box_scale``).
    check : callable
        ``check(x)``: why the axis value `x` is refused, or None.
    start, toward : float
        The search's ``from`` and ``toward``.
    clip : bool
        Cut the axis to the values accepted (the answer then says so) instead of refusing.
    tolerance : float
        The axis's tolerance: a cut axis must still reach farther than it.
    limit : float, optional
        The key's own schema limit on the side of `toward`.
    grid_points : int
        Points of the grid checked from `start` to `toward`.

    Returns
    -------
    (float, str or None)
        The end of the search and, when cut, the one-line notice.

    Raises
    ------
    ScenarioError
        `start` refused; the axis reaches a refused value (without `clip`); or cut, it ends
        within `tolerance` of `start`.
    """
    why0 = check(start)
    if why0 is not None:
        raise ScenarioError(
            scenario.path, key, f"from = {start:g} is refused ({why0})", table="margin"
        )
    grid = _grid(float(start), float(toward), grid_points)
    whys = [check(x) for x in grid]
    bad = next((i for i, w in enumerate(whys) if w is not None), None)
    if bad is None:
        return float(toward), None
    end = _extend(check, grid[bad - 1], grid[bad], limit)
    why = whys[bad]
    later = [i for i in range(bad, len(grid)) if whys[i] is None]
    if later:
        raise ScenarioError(
            scenario.path,
            key,
            f"the axis passes {grid[bad]:.10g}, which the scenario refuses ({why}), and then "
            f"{grid[later[0]]:.10g}, which it accepts: the values accepted are not one interval, "
            "so the axis can be neither searched nor cut to them; move toward inside",
            table="margin",
        )
    if abs(end - start) <= tolerance:
        raise ScenarioError(
            scenario.path,
            key,
            f"toward = {toward:g} takes the search to {grid[bad]:.10g}, which the scenario "
            f"refuses ({why}); the axis is accepted only within its tolerance of from = "
            f"{start:g}: nothing to search",
            table="margin",
        )
    if not clip:
        raise ScenarioError(
            scenario.path,
            key,
            f"toward = {toward:g} takes the search to {grid[bad]:.10g}, which the scenario "
            f"refuses ({why}); the axis is accepted from {start:g} to {end:.10g}; move toward "
            "inside, or set clip = true on the axis (or pass --clip) to search to that end",
            table="margin",
        )
    notice = (
        f"{scenario.path}: [margin] {key}: toward = {toward:g} cut to {end:.10g}, the end of "
        f"the values the scenario accepts (clip; {why})"
    )
    return end, notice
