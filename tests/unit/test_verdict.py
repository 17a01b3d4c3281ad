"""harness.results.verdict: the one verdict and the one expectation rule."""

from __future__ import annotations

import pytest

from harness.results import requirements as R
from harness.results.verdict import (
    RequirementSpec,
    judge_results,
    meets,
    miss_message,
    requirement_set,
    row_verdict,
)

BOUNDS = {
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


def _result(rid: str, robustness: float, severity: str = "fail") -> R.RequirementResult:
    return R.RequirementResult(rid, robustness, robustness >= 0, severity, 1.0, "x")


@pytest.mark.parametrize(
    ("verdict", "expect", "strict", "met"),
    [
        ("PASS", "within", False, True),
        ("WARN", "within", False, True),
        ("WARN", "within", True, False),
        ("FAIL", "within", False, False),
        ("FAIL", "outside", False, True),
        ("WARN", "outside", False, False),
        ("PASS", "outside", False, False),
        ("FAIL", "any", True, True),
    ],
)
def test_expectation_rule(verdict, expect, strict, met):
    assert meets(verdict, expect, strict=strict) is met, f"{verdict} vs {expect} strict={strict}"


def test_unknown_expectation_is_refused():
    with pytest.raises(ValueError, match="expected one of within, outside, any"):
        meets("PASS", "inside")


def test_verdict_is_fail_then_warn_then_pass():
    assert judge_results([_result("a", 0.2), _result("h", -1.0, "warn")]).verdict == "WARN"
    j = judge_results([_result("a", -0.1), _result("h", -1.0, "warn")])
    assert j.verdict == "FAIL" and j.binding == "a" and j.violated == ("a", "h")
    assert judge_results([_result("a", 0.2), _result("h", 0.5, "warn")]).verdict == "PASS"
    # a warn-severity requirement never sets the robustness
    assert judge_results([_result("a", 0.2), _result("h", -5.0, "warn")]).robustness == 0.2


def test_a_failed_run_is_fail_whatever_its_requirements():
    j = judge_results([_result("a", 0.9)], status="failed")
    assert j.verdict == "FAIL" and j.robustness == R.FAILED_ROBUSTNESS and j.binding == "failed"


def test_user_entries_replace_defaults_and_disable_switches_them_off():
    user = R.Requirement(id="dh_m", formula="abs(dh_m) <= 40", scale=40.0, final=True)
    extra = R.Requirement(id="late_alpha", formula="always[30:240] (alpha_deg <= 12)", scale=12)
    spec = RequirementSpec(entries=(user, extra), disabled=("ekf_dcl_clip",))
    reqs = requirement_set(BOUNDS, "point_mass", spec)
    ids = [r.id for r in reqs]
    assert ids[0] == "dh_m" and reqs[0].formula == "abs(dh_m) <= 40", "replaced in place"
    assert ids[-1] == "late_alpha", "added after the defaults"
    clip = {r.id: r for r in reqs}["ekf_dcl_clip"]
    assert clip.enabled is False, "disabled, not dropped"
    assert "elevator_stop" not in ids, "a JSBSim-only default is left out on the point mass"
    assert "elevator_stop" in [r.id for r in requirement_set(BOUNDS, "jsbsim")]


def test_stored_rows_give_their_verdict_and_old_rows_qualify():
    assert row_verdict({"status": "ok", "verdict": "WARN"}) == "WARN"
    assert row_verdict({"status": "failed", "verdict": "PASS"}) == "FAIL"
    assert row_verdict({"status": "ok", "verdict": "maybe"}) == "FAIL"
    assert row_verdict({"status": "ok", "within_bounds": True}) == "PASS"
    assert row_verdict({"status": "ok", "within_bounds": "True"}) == "PASS"
    assert row_verdict({"status": "ok", "within_bounds": False}) == "FAIL"


def test_miss_message_counts_verdicts_the_same_way_everywhere():
    line = miss_message("proposed", "within", ["PASS", "FAIL", "WARN", "FAIL"], cases=4)
    assert line == "proposed: expected within, got 4 cases: 1 PASS, 1 WARN, 2 FAIL"
    assert miss_message("open_loop", "outside", ["PASS"], why="dh_m") == (
        "open_loop: expected outside, got 1 PASS: dh_m"
    )
