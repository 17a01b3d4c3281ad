"""The last-digit test: whether a study's answer depends on the last digit of its inputs.

A closed loop can be sensitive to the last bit of an input: on the JSBSim plant with the
elevator pinned, ``elevator_effectiveness = 0.3`` and ``0.30000000000000004`` (one unit in the
last place apart) give terminal altitude errors of 52.6 m and 29.4 m. A margin bisected to a
tolerance of 1e-3 then reports digits the flight does not have.

The test (:func:`last_digit_search`): at each *anchor* of the study (a margin's last passing
and first failing values, a falsifier's worst case, the centre of a sensitivity box), fly the
anchor with its values moved (:func:`nudges`), on the same noise seed:

- by one unit in the last place (:func:`nudge`; the unit of the larger of the value and the
  study's scale for that key, so a value of 0 moves by the last digit of the search, not by
  5e-324);
- by :data:`DIGIT` of that scale (the tenth digit, the last a study prints), because a key
  that enters the plant as ``1 + x`` (``deviations.drho``) loses its last unit in the sum, and
  the first nudge then flies the very same flight.

Compare:

- ``ulp_change``: the largest change of robustness that either nudge makes;
- ``seed_spread``: the range (max - min) of robustness over the study's noise seeds at the
  first anchor (what the noise alone does to the same values).

The study is *sensitive to the last digit* when ``ulp_change > max(FLOOR, SEED_FRACTION x
seed_spread)``: a smooth closed loop moves its robustness by about its slope times 1e-16 for
one unit in the last place, far below both; a change of a tenth of what a different noise
sequence does means the value flown is as good as a fresh draw of the noise, and the study's
digits past that are not the flight's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from harness.studies.engine import Evaluation, Search
from harness.studies.numbers import significant

__all__ = [
    "DIGIT",
    "FLOOR",
    "SEED_FRACTION",
    "last_digit_search",
    "note",
    "nudge",
    "nudges",
    "verdict",
]

#: A change of robustness below this is round-off, whatever the seeds do (robustness is a
#: fraction of a bound: 1e-6 of a 500 m bound is 0.5 mm).
FLOOR = 1e-6
#: The fraction of the seeds' spread of robustness that one unit in the last place may move it.
SEED_FRACTION = 0.1
#: The second nudge, as a fraction of the key's scale: the tenth significant digit.
DIGIT = 1e-10


def nudge(x: float, scale: float, toward: float) -> float:
    """`x` moved by one unit in the last place of ``max(|x|, |scale|)``, toward `toward`."""
    step = math.ulp(max(abs(float(x)), abs(float(scale)), math.ulp(0.0)))
    if toward == x:
        return float(x)
    y = float(x) + math.copysign(step, float(toward) - float(x))
    return y if y != x else math.nextafter(float(x), float(toward))


def nudges(x: float, scale: float, toward: float) -> list[float]:
    """`x` moved toward `toward` by one unit in the last place and by ``DIGIT * scale``.

    The second is left out where it would pass `toward` or equals the first.
    """
    out = [nudge(x, scale, toward)]
    step = DIGIT * max(abs(float(scale)), abs(float(x)))
    if toward != x and step < abs(float(toward) - float(x)):
        y = float(x) + math.copysign(step, float(toward) - float(x))
        if y not in (x, out[0]):
            out.append(y)
    return [y for y in out if y != x]


def verdict(ulp_change: float, seed_spread: float) -> bool:
    """Whether a one-ulp change of robustness is more than the noise seeds explain."""
    if not math.isfinite(ulp_change):
        return True
    return ulp_change > max(FLOOR, SEED_FRACTION * seed_spread)


def last_digit_search(
    anchors: Sequence[tuple[Mapping[str, float], Mapping[str, float]]],
    seed: int,
    method: str,
    spread_seeds: Sequence[int] = (),
) -> Search:
    """The last-digit test of a study (a :data:`~harness.studies.engine.Search`).

    Parameters
    ----------
    anchors : sequence of (dict, dict)
        Pairs (values flown by the study, the same values nudged by one unit in the last
        place).
    seed : int
        The noise seed both are flown on.
    method : str
        The guidance method.
    spread_seeds : sequence of int
        Other noise seeds flown at the first anchor for the seeds' spread (may be empty).

    Returns
    -------
    dict
        ``sensitive``, ``ulp_change``, ``seed_spread``, ``threshold``, ``flips`` (a pass that
        became a fail, or back, within one unit), ``probes`` [{``values``, ``nudged``,
        ``robustness``, ``nudged_robustness``}] and ``evaluations``.
    """
    batch: list[Evaluation] = []
    for values, nudged in anchors:
        batch.append(Evaluation.of(values, seed, method))
        batch.append(Evaluation.of(nudged, seed, method))
    first = anchors[0][0] if anchors else None
    spread_batch = [Evaluation.of(first, s, method) for s in spread_seeds] if anchors else []
    outcomes = yield batch + spread_batch
    probes, changes, flips = [], [], False
    for j, (values, nudged) in enumerate(anchors):
        a, b = outcomes[2 * j], outcomes[2 * j + 1]
        changes.append(abs(a.robustness - b.robustness))
        flips = flips or a.passed != b.passed
        probes.append(
            {
                "values": dict(values),
                "nudged": dict(nudged),
                "robustness": a.robustness,
                "nudged_robustness": b.robustness,
            }
        )
    at_seeds = [outcomes[0].robustness] + [o.robustness for o in outcomes[len(batch) :]]
    spread = (max(at_seeds) - min(at_seeds)) if anchors else 0.0
    ulp_change = max(changes, default=0.0)
    return {
        "sensitive": verdict(ulp_change, spread),
        "ulp_change": ulp_change,
        "seed_spread": spread,
        "n_seeds": len(at_seeds) if anchors else 0,
        "threshold": max(FLOOR, SEED_FRACTION * spread),
        "flips": flips,
        "probes": probes,
        "evaluations": len({ev.key for ev in batch + spread_batch}),
    }


def note(what: str, result: Mapping[str, Any] | None) -> str | None:
    """The one-line "sensitive to the last digit" note of a study, or None."""
    if not result or not result.get("sensitive"):
        return None
    seeds = result.get("n_seeds", 0)
    spread = (
        f"the {seeds} noise seeds spread it by {significant(result['seed_spread'], 3)}"
        if seeds > 1
        else "one noise seed, no spread to compare"
    )
    flip = "; the verdict flips" if result.get("flips") else ""
    return (
        f"{what}: sensitive to the last digit: one unit in the last place changes robustness "
        f"by {significant(result['ulp_change'], 3)} ({spread}){flip}; do not read it to more "
        "digits than that"
    )
