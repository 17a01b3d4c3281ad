"""One "within bounds": the runner, ``harness check`` and the reports judge rows alike.

A table of rows, each with the verdict worked out by hand against Table 1, goes through each
tool: the runner's ``RunResult.summary``, ``harness check`` on a run directory and on a
campaign's ``results.csv`` (flat string cells, empty cells for missing values), and the run
report's verdict column. NaN, infinite and empty values must never pass.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from harness.cli import app as cli
from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.results.contract import RESULTS, flatten, judge, write_results_csv, write_summary
from harness.results.gate import check_results
from harness.sim.closed_loop import RunResult
from reports import run_content
from reports.load import load_results

SCENARIO = scenario_from_dict({}, "defaults.toml", require_reference=False)
B = bounds_dict(SCENARIO.bounds)  # Table 1: 500 m, 50 m/s, 0.5 deg, 150 kPa
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}

# name: (status, dh_m, dv_mps, dgamma_deg, q_max_kpa, commanded alpha_rate count, within?)
CASES = {
    "inside": ("ok", 10.0, -1.0, 0.01, 100.0, 0, True),
    "at_the_bounds": ("ok", -B["dh_m"], B["dv_mps"], -B["dgamma_deg"] / 2, B["q_max_kpa"], 0, True),
    "dh_over": ("ok", 1.2 * B["dh_m"], 0.0, 0.0, 100.0, 0, False),
    "q_over": ("ok", 0.0, 0.0, 0.0, 1.01 * B["q_max_kpa"], 0, False),
    "commanded_violation": ("ok", 0.0, 0.0, 0.0, 100.0, 2, False),
    "nan_dh": ("ok", math.nan, 0.0, 0.0, 100.0, 0, False),
    "inf_dv": ("ok", 0.0, -math.inf, 0.0, 100.0, 0, False),
    "failed": ("failed", 0.0, 0.0, 0.0, 100.0, 0, False),
}


def _result(name: str) -> RunResult:
    status, dh, dv, dg, q, n_rate, _ = CASES[name]
    return RunResult(
        method=name,
        status=status,
        reason="" if status == "ok" else "plant: EnvelopeError: test",
        terminal={"dh_m": dh, "dv_mps": dv, "dgamma_deg": dg},
        q_max_pa=q * 1000.0,
        violations={"commanded": dict(ZERO, alpha_rate=n_rate), "applied": dict(ZERO)},
        step_ms=[1.0, 2.0],
    )


EXPECTED = {name: case[-1] for name, case in CASES.items()}


@pytest.fixture(scope="module")
def rows() -> list[dict]:
    return [_result(name).summary(SCENARIO.bounds) for name in CASES]


def test_the_runner_records_judge(rows):
    got = {r["method"]: r["within_bounds"] for r in rows}
    assert got == EXPECTED, f"runner: expected {EXPECTED}, got {got}"
    assert {r["method"]: judge(r, B) for r in rows} == EXPECTED


def test_check_on_a_run_directory(tmp_path, rows):
    write_summary(tmp_path, {"kind": "run", "bounds": B, "runs": rows})
    _, checks, _ = check_results(tmp_path)
    got = {c.method: c.passed for c in checks}
    assert got == EXPECTED, f"check (run): expected {EXPECTED}, got {got}"


def test_check_on_campaign_rows_with_empty_cells(tmp_path, rows):
    flat = [flatten(r) for r in rows]
    columns = ["case_id", *flat[0]]
    cells = [[i, *(None if _nan(v) and k == "terminal.dh_m" else v for k, v in f.items())]
             for i, f in enumerate(flat)]  # fmt: skip
    write_results_csv(tmp_path / RESULTS, columns, cells)
    assert ",," in (tmp_path / RESULTS).read_text(), "expected an empty cell for the NaN dh"
    write_summary(tmp_path, {"kind": "campaign", "bounds": B, "methods": {}})
    _, checks, _ = check_results(tmp_path)
    got = {c.method: c.passed for c in checks}
    assert got == EXPECTED, f"check (campaign): expected {EXPECTED}, got {got}"


def test_the_run_report_verdicts(tmp_path, rows):
    write_summary(tmp_path, {"kind": "run", "scenario": {}, "bounds": B, "runs": rows})
    loaded = [load_results(tmp_path)]
    table = run_content._table2(loaded)
    got = {row[0].text: row[1].text for row in table.rows}  # the verdict comes first
    want = {k: "PASS" if v else "FAIL" for k, v in EXPECTED.items()}
    assert got == want, f"report verdicts: expected {want}, got {got}"
    block = run_content.verdict_run(loaded).tables[0]
    got = {row[0].text: row[1].text for row in block.rows}
    assert got == want, f"report verdict block: expected {want}, got {got}"


def test_the_campaign_report_counts_with_the_gates_judge(tmp_path, rows):
    """Issue 17 item 4: a results.csv whose numbers are NaN but whose stored verdict says PASS
    (a tampered or half-written table). The report's counts come from the gate's judge, so it
    cannot say "within bounds 12 of 12" where `harness check` fails every case."""
    from reports import campaign_content

    ok = flatten(dict(rows[0], method="proposed"))  # "inside": a PASS
    tampered = dict(ok, **{"terminal.dh_m": math.nan, "verdict": "PASS"})
    cells = [[i, *(tampered if i < 4 else ok).values()] for i in range(12)]
    write_results_csv(tmp_path / RESULTS, ["case_id", *ok], cells)
    write_summary(
        tmp_path,
        {
            "kind": "campaign",
            "scenario": {},
            "bounds": B,
            "methods": {"proposed": {"n_cases": 12}},
        },
    )
    _, checks, _ = check_results(tmp_path)
    gate = checks[0].verdicts
    assert gate == {"PASS": 8, "WARN": 0, "FAIL": 4}, gate
    loaded = load_results(tmp_path)
    got = loaded.verdicts("proposed")
    assert {v: got.count(v) for v in gate} == gate, f"report counts {got}, gate {gate}"
    text = " ".join(
        c.text
        for t in campaign_content.verdict_campaign([loaded]).tables
        for r in t.rows
        for c in r
    )
    assert "8" in text and "12 of 12" not in text, text


def _nan(v: object) -> bool:
    return isinstance(v, float) and math.isnan(v)


def _campaign(tmp_path: Path, n: int, n_fail: int) -> Path:
    ok = _result("inside").summary(SCENARIO.bounds)
    bad = _result("dh_over").summary(SCENARIO.bounds)
    flat_ok, flat_bad = flatten(dict(ok, method="proposed")), flatten(dict(bad, method="proposed"))
    cells = [[i, *(flat_bad if i < n_fail else flat_ok).values()] for i in range(n)]
    write_results_csv(tmp_path / RESULTS, ["case_id", *flat_ok], cells)
    write_summary(tmp_path, {"kind": "campaign", "bounds": B, "methods": {}})
    return tmp_path


@pytest.mark.parametrize(
    ("n", "n_fail", "every_case", "probabilistic"),
    [
        (300, 0, 0, 0),  # p_fail <= 1 - 0.05**(1/300) = 0.99 % <= 1 %
        (298, 0, 0, 1),  # 1 - 0.05**(1/298) = 1.0003 % > 1 %: too few cases
        (1000, 1, 1, 0),  # Clopper-Pearson 1/1000 at 95 %: 0.47 %
    ],
)
def test_check_gates_on_the_probabilistic_requirement(
    tmp_path, capsys, n, n_fail, every_case, probabilistic
):
    d = _campaign(tmp_path, n, n_fail)
    assert cli.main(["check", str(d)]) == every_case
    code = cli.main(["check", str(d), "--probability", "0.99", "--confidence", "0.95"])
    out = capsys.readouterr().out
    assert code == probabilistic, f"{n_fail} of {n}: expected exit {probabilistic}\n{out}"
    assert f"{n_fail} of {n} cases outside the bounds" in out


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--probability", "1.5"], "--probability: expected a number in (0, 1), got 1.5"),
        (["--probability", "0.99", "--confidence", "0"], "--confidence: expected a number"),
        (["--confidence", "0.9"], "--confidence: needs --max-p-fail"),
    ],
)
def test_bad_levels_are_one_line_exit_2(tmp_path, capsys, args, match):
    d = _campaign(tmp_path, 3, 0)
    assert cli.main(["check", str(d), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and "\n" not in err, f"expected one line with {match!r}, got {err!r}"


def test_the_judge_needs_only_its_judged_columns(rows):
    """A report judges 10^5 rows on :func:`judged_columns` alone: the same verdicts."""
    from harness.results.gate import judged_columns, row_judgement

    recorded = {  # as a campaign row records them: the numbers and the verdict of each
        f"requirements.{rid}.{k}": v
        for rid in ("dh_m", "q_alpha_product")
        for k, v in (("robustness", 0.5), ("satisfied", "True"), ("severity", "fail"))
    }
    flat = [dict(flatten(dict(r, method="proposed")), **recorded) for r in rows]
    for sev in ("warn", "fail"):
        one = dict(flat[0])
        rid = "requirements.q_alpha_product"
        one.update({f"{rid}.severity": sev, f"{rid}.satisfied": "False"})
        flat.append(one)
    # a row that kept no requirements: its own verdict speaks for the others
    bare = {k: v for k, v in flat[0].items() if not k.startswith("requirements.")}
    flat += [dict(bare, verdict=v) for v in ("PASS", "WARN", "FAIL")]
    verdicts = set()
    for row in flat:
        kept = {k: row[k] for k in judged_columns(row)}
        assert len(kept) < len(row)
        for replaced in (frozenset(), frozenset({"dh_m"})):
            full = row_judgement(row, B, replaced)
            assert row_judgement(kept, B, replaced) == full, row
            verdicts.add(full)
    assert verdicts == {"PASS", "WARN", "FAIL"}
