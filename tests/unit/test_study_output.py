"""A study's text says what its numbers can tell: bounds, margins, and the last digit.

Issue 17 item 5 (numbers at a bound; falsify's exit code) and item 20 (chaos made visible),
on synthetic documents and a synthetic evaluator with an analytic answer.
"""

from __future__ import annotations

import math
import struct

import pytest

from harness.studies.engine import Evaluation, Outcome, study_exit_code
from harness.studies.falsify import format_falsify
from harness.studies.last_digit import FLOOR, last_digit_search, note, nudge, nudges, verdict
from harness.studies.margin import format_margin
from harness.studies.numbers import near_bound, pair

BOUNDS = {"dh_m": 500.0, "dv_mps": 50.0, "dgamma_deg": 0.5, "q_max_kpa": 150.0}


# ----------------------------------------------------------------- item 5: at the bound


@pytest.mark.parametrize(
    ("value", "bound", "text"),
    [
        (150.05, 150.0, "150.05"),
        (149.99, 150.0, "149.99"),
        (150.0, 150.0, "150"),
        (132.456, 150.0, "132.5"),
        (500.0000001, 500.0, "500.0000001"),
    ],
)
def test_near_bound_prints_the_side(value, bound, text):
    assert near_bound(value, bound) == text, f"{value} next to {bound}"


def test_near_bound_one_ulp_over_reads_over():
    x = math.nextafter(150.0, math.inf)
    shown = near_bound(x, 150.0, "kPa")
    assert shown.endswith(" kPa") and float(shown.split()[0]) > 150.0, shown


def test_pair_prints_two_close_values_apart_in_order():
    a, b = pair(0.2000001, 0.2000002)
    assert float(a) < float(b) and a != b, (a, b)
    assert pair(None, 0.5) == ("-", "0.5")


def _falsify_doc(q_max: float, within: bool, met: bool) -> dict:
    worst = {
        "robustness": 1 - q_max / 150.0,
        "binding": "q_max_kpa",
        "within_bounds": within,
        "values": {"deviations.drho": 0.2},
        "seed": 1,
        "evaluation": 3,
        "reason": "",
        "q_max_kpa": q_max,
        "terminal": {"dh_m": -12.0, "dv_mps": 1.0, "dgamma_deg": 0.01},
    }
    return {
        "scenario": {"name": "s"},
        "optimizer": "cma",
        "evaluations": 6,
        "budget": 6,
        "method": "proposed",
        "worst": worst,
        "n_outside": 0 if within else 1,
        "bounds": BOUNDS,
        "expectation": "within",
        "expectation_met": met,
    }


def test_falsify_text_shows_a_violation_by_0_05_kpa_and_exit_1():
    doc = _falsify_doc(150.05, within=False, met=False)
    text = format_falsify(doc)
    assert "q_max 150.05 kPa" in text, text
    assert "FALSIFIED" in text and study_exit_code(doc) == 1
    ok = _falsify_doc(149.5, within=True, met=True)
    assert "FALSIFIED" not in format_falsify(ok) and study_exit_code(ok) == 0


def test_the_reason_of_a_failing_outcome_reads_its_side():
    ev = Evaluation.of({"x": 1.0}, 7, "m")
    row = {"status": "ok", "q_max_kpa": 150.0001, "terminal": {}, "violations": {}}
    o = Outcome(ev, row, -6.7e-7, "q_max_kpa", BOUNDS)
    assert o.reason == "q_max_kpa = 150.0001 > 150 (seed 7)", o.reason


# --------------------------------------------------------------- item 20: the last digit


def _bits(x: float) -> int:
    return struct.unpack("<q", struct.pack("<d", x))[0]


def _smooth(ev: Evaluation) -> float:
    x = dict(ev.values)["x"]
    return 1.0 - x / 0.37 + 0.05 * (ev.seed % 3)  # the seeds spread it by 0.1


def _chaotic(amplitude: float):
    """Smooth, plus a term that a one-ulp change of x redraws (a hash of its bits)."""

    def robust(ev: Evaluation) -> float:
        x = dict(ev.values)["x"]
        return _smooth(ev) + amplitude * ((_bits(x) * 2654435761) % 1000) / 1000.0

    return robust


def _drive(search, robust):
    try:
        batch = search.send(None)
        while True:
            outs = [Outcome(ev, {"status": "ok"}, robust(ev), "dh_m") for ev in batch]
            batch = search.send(outs)
    except StopIteration as stop:
        return stop.value


def _probe(robust):
    x = 0.3
    anchors = [({"x": x}, {"x": nudge(x, 1.0, 1.0)})]
    return _drive(last_digit_search(anchors, 0, "m", [1, 2]), robust)


def test_a_smooth_evaluator_is_not_sensitive_to_the_last_digit():
    res = _probe(_smooth)
    assert not res["sensitive"], res
    assert res["ulp_change"] < 1e-12, f"one ulp of a slope 2.7 is ~3e-16, got {res['ulp_change']}"
    assert res["seed_spread"] == pytest.approx(0.1), "seeds 0, 1, 2 spread it by 0.1"
    assert note("x", res) is None


def test_a_chaotic_evaluator_is_flagged_with_a_note():
    res = _probe(_chaotic(0.5))
    assert res["sensitive"] and res["ulp_change"] > 0.01, res
    text = note("deviations.x / proposed", res)
    assert "sensitive to the last digit" in text and "noise seeds spread it by 0.1" in text


def test_chaos_well_below_the_seed_spread_is_not_flagged():
    # A last-digit term of at most 1e-4, against a seed spread of 0.1: 1e-4 < 0.1 x 0.1.
    res = _probe(_chaotic(1e-4))
    assert 0 < res["ulp_change"] <= 1e-4 and not res["sensitive"], res


def test_the_verdict_rule():
    assert not verdict(FLOOR / 2, 0.0) and verdict(2 * FLOOR, 0.0)
    assert not verdict(0.009, 0.1) and verdict(0.011, 0.1) and verdict(math.nan, 0.1)
    assert nudge(0.0, 1.0, 1.0) == math.ulp(1.0), "a 0 moves by the last digit of the scale"
    assert nudge(0.3, 0.1, 0.0) == math.nextafter(0.3, 0.0)


def test_margin_text_says_holds_to_the_valid_end_and_prints_notes():
    row = {
        "key": "mismatch.sensor_noise_scale",
        "method": "proposed",
        "from": 1.5,
        "toward": 0.5,
        "end": 1.0,
        "clipped": True,
        "last_pass": 1.0,
        "first_fail": None,
        "evaluations": 4,
        "binding": None,
        "reason": "",
    }
    doc = {"scenario": {"name": "s"}, "seeds": [1], "axes": [row], "notes": ["a note"]}
    text = format_margin(doc)
    assert "holds to the end of the valid range" in text and "note: a note" in text, text


def test_a_key_entering_as_one_plus_x_is_still_probed():
    # drho enters the plant as 1 + drho: one ulp of 0.1875 at the scale 0.5 is lost in the sum,
    # the DIGIT nudge is not; chaos in the bits of 1 + x is found through the second.
    x = 0.1875
    ys = nudges(x, 0.5, 1.0)
    assert len(ys) == 2 and 1.0 + ys[0] == 1.0 + x and 1.0 + ys[1] != 1.0 + x, ys

    def robust(ev: Evaluation) -> float:
        y = 1.0 + dict(ev.values)["x"]
        return 0.5 + 0.3 * ((_bits(y) * 2654435761) % 1000) / 1000.0

    anchors = [({"x": x}, {"x": y}) for y in ys]
    res = _drive(last_digit_search(anchors, 0, "m"), robust)
    changes = [abs(p["robustness"] - p["nudged_robustness"]) for p in res["probes"]]
    assert changes[0] == 0.0 and changes[1] > 0.0 and res["sensitive"], res
