"""harness.results.contract: judge, robustness, coercion, flattening, statistics, file checks."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from harness.errors import ResultsError
from harness.results.contract import (
    FAILED_ROBUSTNESS,
    ROBUSTNESS_FLOOR,
    MethodStats,
    SummaryError,
    clopper_pearson_upper,
    failed_row,
    flatten,
    judge,
    number,
    order_statistic_bound,
    read_summary,
    robustness,
    run_row,
    samples_needed,
)

BOUNDS = {"dh_m": 100.0, "dv_mps": 10.0, "dgamma_deg": 0.5, "q_max_kpa": 150.0}
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}


def _row(dh=-50.0, dv=2.0, dg=0.1, q=120.0, cmd=None, status="ok"):
    return run_row(
        "proposed",
        status,
        "" if status == "ok" else "plant: EnvelopeError: left the table",
        {"dh_m": dh, "dv_mps": dv, "dgamma_deg": dg},
        q,
        {"commanded": dict(ZERO, **(cmd or {})), "applied": dict(ZERO)},
        1.0,
        [1.0, 2.0, 3.0],
        BOUNDS,
    )


def test_robustness_is_the_least_normalised_margin():
    # margins by hand: dh 1 - 50/100 = 0.5, dv 0.8, dgamma 0.8, q 1 - 120/150 = 0.2
    r, binding = robustness(_row(), BOUNDS)
    assert binding == "q_max_kpa", f"expected q_max_kpa to bind, got {binding}"
    np.testing.assert_allclose(r, 0.2, rtol=1e-12, err_msg="1 - 120/150")
    r, binding = robustness(_row(dh=-95.0), BOUNDS)  # 1 - 95/100 = 0.05 < 0.2
    assert binding == "dh_m"
    np.testing.assert_allclose(r, 0.05, rtol=1e-12)
    r, binding = robustness(_row(dv=-12.5), BOUNDS)  # 1 - 12.5/10 = -0.25, outside
    assert (binding, judge(_row(dv=-12.5), BOUNDS)) == ("dv_mps", False)
    np.testing.assert_allclose(r, -0.25, rtol=1e-12)


def test_a_commanded_violation_is_minus_its_count():
    row = _row(cmd={"alpha_rate": 3})
    assert robustness(row, BOUNDS) == (-3.0, "commanded.alpha_rate")
    assert not judge(row, BOUNDS)
    assert not row["within_bounds"], "run_row must record judge's verdict"


def test_floor_and_failed_values():
    r, binding = robustness(_row(dh=1e7), BOUNDS)  # 1 - 1e5, floored
    assert (r, binding) == (ROBUSTNESS_FLOOR, "dh_m")
    failed = failed_row("mpsp", "CaseTimeout", BOUNDS)
    assert (failed["robustness"], failed["binding"]) == (FAILED_ROBUSTNESS, "failed")
    assert failed["within_bounds"] is False
    for bad in (math.nan, math.inf, -math.inf):
        row = _row(dg=bad)
        assert robustness(row, BOUNDS) == (FAILED_ROBUSTNESS, "failed"), f"dgamma = {bad}"
        assert not judge(row, BOUNDS), f"a non-finite dgamma ({bad}) must never pass"
    assert FAILED_ROBUSTNESS < ROBUSTNESS_FLOOR


def test_judge_is_exact_at_the_bound_and_one_ulp_over():
    assert judge(_row(dh=100.0), BOUNDS), "|dh| equal to the bound is within"
    assert not judge(_row(dh=math.nextafter(100.0, math.inf)), BOUNDS)
    assert not judge(_row(q=math.nextafter(150.0, math.inf)), BOUNDS)
    assert not judge(_row(status="failed"), BOUNDS)


@pytest.mark.parametrize(
    ("cells", "expected"),
    [
        ({"terminal.dh_m": "-50.0", "violations.commanded.alpha": "0"}, True),
        ({"terminal.dh_m": ""}, False),  # an empty CSV cell is not a pass
        ({"terminal.dh_m": "nan"}, False),
        ({"violations.commanded.alpha": ""}, False),
        ({"q_max_kpa": "inf"}, False),
        ({"status": "failed"}, False),
    ],
)
def test_flat_csv_rows_are_judged_like_nested_rows(cells, expected):
    flat = {k: str(v) for k, v in flatten(_row()).items()}
    flat.update(cells)
    assert judge(flat, BOUNDS) is expected, f"{cells}: expected {expected}"


def test_number_and_flatten():
    assert number("1.5") == 1.5 and number(2) == 2.0 and number(np.float32(0.5)) == 0.5
    for x in (None, "", "abc", True, {}, []):
        assert math.isnan(number(x)), f"{x!r} should coerce to NaN"
    assert flatten({"a": {"b": 1, "c": {"d": 2}}, "e": 3}) == {"a.b": 1, "a.c.d": 2, "e": 3}
    assert flatten(4, "x.") == {"x": 4}


def test_clopper_pearson_closed_form_and_scipy():
    # 0 failures of 300 at 95 %: 1 - 0.05**(1/300) = 0.99 %
    np.testing.assert_allclose(clopper_pearson_upper(0, 300, 0.95), 0.0099, atol=5e-5)
    np.testing.assert_allclose(
        clopper_pearson_upper(0, 300, 0.95), 1 - 0.05 ** (1 / 300), rtol=1e-12
    )
    for k, n, c in [(1, 300, 0.95), (3, 20, 0.9), (10, 1000, 0.99), (19, 20, 0.95), (0, 5, 0.5)]:
        expected = stats.beta.ppf(c, k + 1, n - k)
        np.testing.assert_allclose(
            clopper_pearson_upper(k, n, c), expected, rtol=1e-9, err_msg=f"{k}/{n} at {c}"
        )
    assert clopper_pearson_upper(20, 20, 0.95) == 1.0
    with pytest.raises(ValueError, match="confidence"):
        clopper_pearson_upper(0, 10, 1.0)


def test_order_statistics_hand_examples():
    # m = 1 needs 1 - P**n >= C: n >= ln(0.05)/ln(0.99) = 298.07 -> 299 (0.99/0.95);
    # 59 for 0.95/0.95 (Wilks). The second largest needs 473 (0.99/0.95), 93 (0.95/0.95).
    assert samples_needed(0.99, 0.95) == 299
    assert samples_needed(0.95, 0.95) == 59
    values = np.arange(1.0, 1001.0)  # the m-th largest of 1..n is n + 1 - m
    small = order_statistic_bound(values[:298], 0.99, 0.95)
    assert small["too_small"] and small["bound"] is None and small["n_needed"] == 299
    for n, p, m in [(299, 0.99, 1), (472, 0.99, 1), (473, 0.99, 2), (59, 0.95, 1),
                    (92, 0.95, 1), (93, 0.95, 2)]:  # fmt: skip
        out = order_statistic_bound(values[:n], p, 0.95)
        assert (out["m"], out["bound"]) == (m, float(n + 1 - m)), f"n={n}, P={p}: {out}"
        assert out["achieved_confidence"] >= 0.95
    failed = order_statistic_bound([*values[:298], math.nan], 0.99, 0.95)
    assert failed["m"] == 1 and failed["bound"] is None, "a failed case is +inf"


def test_campaign_statistics_count_failed_cases():
    s = MethodStats()
    s.add(0, _row(dh=10.0), BOUNDS)
    s.add(1, _row(dh=-30.0), BOUNDS)
    s.add(2, failed_row("proposed", "boom", BOUNDS), BOUNDS)
    out = s.summary()
    assert (out["n_cases"], out["n_finished"], out["n_within_bounds"]) == (3, 2, 2)
    assert out["max_abs"]["dh_m"] is None, "a failed case makes the maximum unbounded"
    assert out["worst_case_id"]["dh_m"] == 2
    assert out["percentiles"]["p50"]["dh_m"] == 30.0, "median of 10, 30, +inf"
    assert out["confidence"]["failures"] == 1
    np.testing.assert_allclose(
        out["confidence"]["p_fail_upper"], stats.beta.ppf(0.95, 2, 2), rtol=1e-9
    )
    assert out["confidence"]["order_statistics"]["dh_m"]["n_needed"] == 299


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("[1, 2]", "expected a JSON object, got list"),
        ('{"runs": "x", "bounds": {}}', "runs: expected a list"),
        ('{"runs": [{"status": "ok"}], "bounds": {}}', r"runs\[0\]: no 'method'"),
        ('{"kind": "nope"}', "unknown kind"),
        ("{", "not valid JSON"),
    ],
)
def test_malformed_summaries_are_one_line_errors(tmp_path, content, match):
    (tmp_path / "summary.json").write_text(content)
    with pytest.raises(SummaryError, match=match) as info:
        read_summary(tmp_path)
    assert isinstance(info.value, ResultsError)
    assert str(tmp_path / "summary.json") in str(info.value) and "\n" not in str(info.value)


def test_summary_round_trip(tmp_path):
    data = {"kind": "run", "bounds": BOUNDS, "runs": [_row()]}
    (tmp_path / "summary.json").write_text(json.dumps(data))
    assert read_summary(tmp_path)["runs"][0]["binding"] == "q_max_kpa"


def test_percentile_matches_numpy_on_finite_data_and_orders_inf_last():
    from harness.results.contract import percentile

    rng = np.random.default_rng(3)
    a = rng.normal(size=37)
    for p in (0, 50, 95, 99, 100):
        assert percentile(a, p) == np.percentile(a, p), f"p{p} must equal numpy's exactly"
    b = np.array([3.0, 1.0, math.inf, 2.0])  # sorted 1, 2, 3, inf: positions 0..3
    assert percentile(b, 50) == 2.5 and percentile(b, 100) == math.inf
    assert percentile(b, 90) == math.inf, "between 3 and inf"
