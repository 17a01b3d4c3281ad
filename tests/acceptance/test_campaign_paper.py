"""Acceptance on the shipped campaign scenarios, run through the CLI.

The thresholds are requirements, not today's numbers: Table 1 (|dh| <= 500 m, |dv| <= 50 m/s,
|dgamma| <= 0.5 deg, q <= 150 kPa, no commanded control violation) in every case, and the
campaign issue's accuracy target for the proposed law, a fifth of the paper's Table 3 maxima
(148.73 m, 47.26 m/s, 0.313 deg): 30 m, 10 m/s, 0.06 deg.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
TARGET = {"dh_m": 30.0, "dv_mps": 10.0, "dgamma_deg": 0.06}


def _campaign(scenario: str, out: Path, *args: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "campaign", str(SCENARIOS / scenario),
         "--out", str(out), "--workers", "2", "--quiet", *args],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, f"expected every case to finish, got:\n{proc.stdout}{proc.stderr}"
    return json.loads((out / "summary.json").read_text())


def _assert_table1_and_target(out: Path, summary: dict) -> None:
    b = summary["bounds"]
    table = pd.read_csv(out / "results.csv")
    rows = table[table.method == "proposed"]
    assert (rows.status == "ok").all(), rows.reason.tolist()
    for key in TARGET:
        worst = rows[f"terminal.{key}"].abs()
        i = worst.idxmax()
        assert worst.max() <= b[key], (
            f"expected |{key}| <= {b[key]} (Table 1) in every case, got {worst.max():.4g} in "
            f"case {rows.case_id[i]}"
        )
        assert worst.max() <= TARGET[key], (
            f"expected |{key}| <= {TARGET[key]} (a fifth of Table 3), got {worst.max():.4g} "
            f"in case {rows.case_id[i]}"
        )
    assert rows.q_max_kpa.max() <= b["q_max_kpa"], (
        f"expected q <= {b['q_max_kpa']} kPa in every case, got {rows.q_max_kpa.max():.2f}"
    )
    commanded = rows.filter(like="violations.commanded.").to_numpy().sum()
    assert commanded == 0, f"expected no commanded control violation, got {commanded}"
    assert rows.within_bounds.all()


def test_proposed_holds_table1_on_20_lhs_cases_of_52(tmp_path):
    summary = _campaign("paper_montecarlo.toml", tmp_path, "--samples", "20", "--methods",
                        "proposed")  # fmt: skip
    assert summary["n_cases"] == 20 and summary["campaign"]["sampler"] == "lhs"
    assert summary["methods"]["proposed"]["n_within_bounds"] == 20
    _assert_table1_and_target(tmp_path, summary)


def test_proposed_holds_table1_at_every_corner_of_52(tmp_path):
    summary = _campaign("paper_extremes.toml", tmp_path, "--methods", "proposed")
    cases = pd.read_csv(tmp_path / "cases.csv")
    assert len(cases) == 17, "expected the 16 corners of (52) and the centre"
    assert set(cases["deviations.dct"].round(12)) == {-0.05, 0.0, 0.05}
    assert summary["methods"]["proposed"]["n_within_bounds"] == 17
    _assert_table1_and_target(tmp_path, summary)


@pytest.mark.slow
def test_full_paper_montecarlo_campaign(tmp_path):
    """The 300-case Table 3 analogue with all three laws (minutes on two cores)."""
    summary = _campaign("paper_montecarlo.toml", tmp_path)
    assert summary["n_cases"] == 300
    _assert_table1_and_target(tmp_path, summary)
