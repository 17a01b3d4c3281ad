"""``harness check``: the probabilistic requirement named by what it bounds, and tampered inputs.

Issue 17 item 6: ``--probability P`` took the fraction that must pass, so ``--probability
0.001`` passed vacuously, and a failing check printed "FAIL: 20 of 20 cases within the
bounds". Now ``--max-p-fail P --confidence C`` passes when the Clopper-Pearson bound is at
most P; the bound with no failure in n cases is ``1 - (1 - C)**(1/n)`` (the analytic oracle
here). Item 12: a summary whose bounds were tampered to "|dh| <= -1 m", and a results table
with a case -1, are bad input (exit 2), not a failure of the law (exit 1).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from harness.cli.app import main
from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.results.contract import RESULTS, flatten, write_results_csv, write_summary
from harness.sim.closed_loop import RunResult

SCENARIO = scenario_from_dict({}, "defaults.toml", require_reference=False)
B = bounds_dict(SCENARIO.bounds)
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}


def _row(dh_m: float) -> dict:
    return RunResult(
        method="proposed",
        terminal={"dh_m": dh_m, "dv_mps": -1.0, "dgamma_deg": 0.01},
        q_max_pa=100e3,
        violations={"commanded": dict(ZERO), "applied": dict(ZERO)},
        step_ms=[1.0, 2.0],
    ).summary(SCENARIO.bounds)


def _campaign(d: Path, n: int, n_fail: int = 0, case_ids=None) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    ok, bad = flatten(_row(10.0)), flatten(_row(2 * B["dh_m"]))
    ids = list(range(n)) if case_ids is None else case_ids
    cells = [[i, *(bad if k < n_fail else ok).values()] for k, i in enumerate(ids)]
    write_results_csv(d / RESULTS, ["case_id", *ok], cells)
    write_summary(d, {"kind": "campaign", "bounds": B, "methods": {}, "n_cases": n})
    return d


def _check(capsys, *args) -> tuple[int, str, str]:
    code = main(["check", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_twenty_clean_cases_do_not_show_p_fail_below_one_percent(tmp_path, capsys):
    d = _campaign(tmp_path / "c", 20)
    code, out, err = _check(capsys, d, "--max-p-fail", "0.01", "--confidence", "0.95")
    bound = 1 - 0.05 ** (1 / 20)  # 13.9 %: no failure in 20 cases at 95 %
    assert code == 1, out + err
    assert f"p_fail <= {100 * bound:.3g} % at 95 % confidence" in out, out
    assert "requirement p_fail <= 1 % not met" in out and "not met" in err, out + err
    assert "20 of 20 cases within the bounds" not in err, err
    assert "(0 of 20 cases outside the bounds)" in err, err


def test_enough_clean_cases_meet_the_requirement_and_say_so(tmp_path, capsys):
    d = _campaign(tmp_path / "c", 300)
    code, out, err = _check(capsys, d, "--max-p-fail", "0.01")  # confidence 0.95 by default
    bound = 1 - 0.05 ** (1 / 300)
    assert code == 0, out + err
    assert f"p_fail <= {100 * bound:.3g} % at 95 % confidence" in out, out
    assert "requirement p_fail <= 1 % met" in out, out
    code, out, _ = _check(capsys, d, "--json", "--max-p-fail", "0.01")
    m = json.loads(out)["methods"][0]
    assert math.isclose(m["p_fail_upper"], bound, rel_tol=1e-9) and m["max_p_fail"] == 0.01


def test_probability_below_one_half_is_refused_with_a_hint(tmp_path, capsys):
    d = _campaign(tmp_path / "c", 20)
    code, out, err = _check(capsys, d, "--probability", "0.001")
    assert code == 2 and err.count("\n") == 1, err
    assert "--max-p-fail 0.001" in err, err


def test_the_deprecated_probability_still_means_the_pass_fraction(tmp_path, capsys):
    d = _campaign(tmp_path / "c", 300)
    code, out, err = _check(capsys, d, "--probability", "0.99")
    assert code == 0 and "requirement p_fail <= 1 % met" in out, out + err
    assert "deprecated" in err and "--max-p-fail 0.01" in err, err


def test_tampered_bounds_are_bad_input_not_a_failure(tmp_path, capsys):
    d = tmp_path / "r"
    d.mkdir()
    write_summary(
        d,
        {"kind": "run", "harness_version": "t", "bounds": dict(B, dh_m=-1.0), "runs": [_row(1)]},
    )
    code, out, err = _check(capsys, d)
    assert code == 2 and err.count("\n") == 1, (code, err)
    assert "bounds: dh_m: expected a number >= 0, got -1.0" in err, err


@pytest.mark.parametrize("bad", [-1, 12, "x", 2.5])
def test_a_case_outside_the_table_is_refused(tmp_path, capsys, bad):
    d = _campaign(tmp_path / "c", 12, case_ids=[*range(11), bad])
    code, out, err = _check(capsys, d)
    assert code == 2 and err.count("\n") == 1, (code, out, err)
    assert f"case_id {str(bad)!r}: not a case of this campaign" in err, err
