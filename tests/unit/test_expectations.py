"""Per-method expectations: ``meets_expectation``, the ``[expect]`` table, the check's verdict."""

from __future__ import annotations

import math

import pytest

from harness.config.scenario import METHODS, scenario_from_dict
from harness.errors import ScenarioError
from harness.results.contract import EXPECTATIONS, meets_expectation, record_expectation
from harness.results.gate import MethodCheck

BOUNDS = {"dh_m": 500.0, "dv_mps": 50.0, "dgamma_deg": 0.5, "q_max_kpa": 150.0}


@pytest.mark.parametrize(
    ("within", "expect", "meets"),
    [
        (True, "within", True),
        (False, "within", False),
        (True, "outside", False),
        (False, "outside", True),
        (True, "any", True),
        (False, "any", True),
    ],
)
def test_meets_expectation_truth_table(within, expect, meets):
    assert meets_expectation(within, expect) is meets, (
        f"within_bounds={within}, expect={expect}: expected {meets}"
    )


def test_an_unknown_expectation_is_an_error():
    with pytest.raises(ValueError, match="expect: expected one of within, outside, any"):
        meets_expectation(True, "inside")


def test_record_expectation_adds_both_fields():
    entry = record_expectation({"method": "mpsp", "within_bounds": False}, "any")
    assert entry["expect"] == "any" and entry["meets_expectation"] is True, entry


def test_expect_table_defaults_to_within_for_every_method(tmp_path):
    s = scenario_from_dict({}, tmp_path / "s.toml", require_reference=False)
    assert [s.expect.of(m) for m in METHODS] == ["within"] * len(METHODS)
    assert EXPECTATIONS[0] == "within"


def test_expect_table_reads_each_method(tmp_path):
    s = scenario_from_dict(
        {"expect": {"open_loop": "outside", "mpsp": "any"}},
        tmp_path / "s.toml",
        require_reference=False,
    )
    assert (s.expect.of("open_loop"), s.expect.of("mpsp"), s.expect.of("proposed")) == (
        "outside",
        "any",
        "within",
    )
    assert s.to_dict()["expect"]["open_loop"] == "outside", "expected [expect] in the summary"


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"proposed": "inside"}, r'\[expect\] proposed: expected one of "within", "outside"'),
        ({"propsed": "within"}, r"\[expect\] propsed: unknown key; did you mean 'proposed'\?"),
    ],
)
def test_bad_expect_tables_are_one_line_errors(tmp_path, table, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict({"expect": table}, tmp_path / "s.toml", require_reference=False)


def _row(status="ok", dh=1.0, dv=1.0, dg=0.01, q=100.0, cmd=0):
    return {
        "status": status,
        "reason": "" if status == "ok" else "plant: boom",
        "terminal.dh_m": dh,
        "terminal.dv_mps": dv,
        "terminal.dgamma_deg": dg,
        "q_max_kpa": q,
        "violations.commanded.alpha": cmd,
        "violations.commanded.throttle": 0,
        "violations.commanded.alpha_rate": 0,
    }


@pytest.mark.parametrize(
    ("expect", "rows", "meets"),
    [
        ("within", [_row(), _row()], True),
        ("within", [_row(), _row(dh=600.0)], False),
        ("outside", [_row(dh=600.0), _row(q=151.0)], True),
        ("outside", [_row(dh=600.0), _row()], False),
        ("outside", [_row(status="failed", dh=math.nan)], True),
        ("any", [_row(status="failed", dh=math.nan), _row(dh=600.0)], True),
        ("within", [_row(cmd=1)], False),
    ],
)
def test_method_check_meets_its_expectation(expect, rows, meets):
    c = MethodCheck("m", expect=expect)
    for i, row in enumerate(rows):
        c.add(i, row, BOUNDS)
    assert c.meets is meets, f"{expect} over {rows}: expected meets={meets}"


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("terminal.dh_m", math.nan),
        ("terminal.dv_mps", ""),
        ("terminal.dgamma_deg", "abc"),
        ("q_max_kpa", None),
        ("q_max_kpa", "inf"),
        ("violations.commanded.alpha", ""),
    ],
)
@pytest.mark.parametrize("expect", EXPECTATIONS)
def test_a_missing_number_in_a_finished_row_never_passes(field, value, expect):
    c = MethodCheck("m", expect=expect)
    row = _row()
    row[field] = value
    c.add(7, row, BOUNDS)
    assert not c.passed and not c.meets, f"{field} = {value!r} passed under expect={expect}"
    assert c.bad_numbers == [(7, field, value)], c.bad_numbers
