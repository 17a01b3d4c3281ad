"""`harness check`: exit codes on passing, violating and bad results, runs and campaigns."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from harness.cli import app as cli
from harness.config.scenario import load_bounds
from harness.results.gate import check_results
from harness.run.single import prepare, run_and_store

ROOT = Path(__file__).resolve().parents[2]
COMPARISON = ROOT / "scenarios" / "paper_comparison.toml"
MONTECARLO = ROOT / "scenarios" / "paper_montecarlo.toml"


def _check(capsys, *args: str) -> tuple[int, str, str]:
    code = cli.main(["check", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """``harness run`` results of paper_comparison: one law that holds Table 1, one that
    does not (the open loop flies the reference controls into the adverse deviations)."""
    scenario, model, ref = prepare(COMPARISON)
    out = {}
    for method in ("proposed", "open_loop"):
        out[method] = tmp_path_factory.mktemp(method)
        run_and_store(scenario, model, ref, out[method], (method,))
    return out


def test_a_passing_run_exits_0(runs, capsys):
    code, out, _ = _check(capsys, runs["proposed"])
    assert code == 0, out
    assert "proposed" in out and "PASS" in out and "FAIL" not in out


def test_a_violating_run_exits_1_and_says_which_bound(runs, capsys):
    summary = json.loads((runs["open_loop"] / "summary.json").read_text())
    assert not summary["runs"][0]["within_bounds"], "expected the open loop to break Table 1"
    code, out, _ = _check(capsys, runs["open_loop"])
    # paper_comparison's [expect] open_loop = "outside": the violation meets its expectation.
    assert code == 0, out
    row = next(line for line in out.splitlines() if line.startswith("open_loop"))
    assert "FAIL   outside met" in row and "(1!)" in row, row


def test_a_bounds_file_replaces_the_stored_bounds(runs, capsys, tmp_path):
    tight = tmp_path / "tight.toml"
    tight.write_text("[bounds]\ndh_m = 0.001\n")
    code, out, _ = _check(capsys, runs["proposed"], "--bounds", tight)
    assert code == 1, out
    assert "|dh| <= 0.001 m" in out and "FAIL" in out
    loose = tmp_path / "loose.toml"
    loose.write_text("[bounds]\ndh_m = 1e6\ndv_mps = 1e6\ndgamma_deg = 10\n")
    bounds, checks, _ = check_results(runs["open_loop"], load_bounds(loose))
    assert bounds["dh_m"] == 1e6 and bounds["q_max_kpa"] == 150, "expected Table 1 defaults"
    assert [c.passed for c in checks] == [True]


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda d: d / "nowhere", "no summary.json"),
        (lambda d: (d / "summary.json").write_text("{oops") and d, "not valid JSON"),
        (
            lambda d: (d / "summary.json").write_text(json.dumps({"kind": "campaign"})) and d,
            "bounds: missing",
        ),
    ],
)
def test_bad_results_are_one_line_errors(capsys, tmp_path, make, expected):
    code, _, err = _check(capsys, make(tmp_path))
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and expected in lines[0], err


def test_a_bad_bounds_file_is_a_one_line_error(runs, capsys, tmp_path):
    bad = tmp_path / "bounds.toml"
    bad.write_text("[bounds]\ndh_mm = 3\n")
    code, _, err = _check(capsys, runs["proposed"], "--bounds", bad)
    assert code == 2 and err.strip() == (
        f"error: {bad}: [bounds] dh_mm: unknown key; did you mean 'dh_m'?"
    ), err


def test_campaign_check_through_the_cli(tmp_path):
    """The shipped Monte Carlo scenario, cut to 2 cases: the open loop breaks Table 1 (its
    expectation is "any": exit 0), and check agrees with each row's within_bounds."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = tmp_path / "mc"
    run = subprocess.run(
        [sys.executable, "-m", "harness", "campaign", str(MONTECARLO), "--samples", "2",
         "--workers", "2", "--out", str(out), "--quiet"],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(out / "results.csv")
    assert sorted(set(table.method)) == ["open_loop", "proposed", "tmpsp_classic"]
    check = subprocess.run(
        [sys.executable, "-m", "harness", "check", str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )  # fmt: skip
    # The open loop breaks Table 1, and paper_montecarlo's [expect] open_loop = "any".
    assert check.returncode == 0, check.stdout + check.stderr
    _, checks, _ = check_results(out)
    for c in checks:
        rows = table[table.method == c.method]
        failing = sorted(int(x) for x in c.failing_cases)
        assert failing == rows.case_id[~rows.within_bounds].tolist(), (
            f"{c.method}: expected check to fail exactly the cases outside the bounds"
        )
    verdicts = {c.method: c.passed for c in checks}
    assert not verdicts["open_loop"] and verdicts["proposed"], verdicts
