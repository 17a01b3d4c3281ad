"""Issue 17 item 18 end to end: ``proposed_q`` on jsbsim_nominal with a 0.3 elevator.

Before the projection of the QP's controls onto the box, DAQP's round-off (a throttle of
-6.35e-7) reached the guidance model's tables and the run failed at t = 152 s with
``TableRangeError``. With it the law flies the whole 250 s; whether it meets Table 1 is the
flight's answer (with the elevator saturated most of the time it does not), not a crash.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "jsbsim_nominal.toml"

pytestmark = [pytest.mark.jsbsim, pytest.mark.slow]  # one 250 s JSBSim flight, ~40-90 s


def test_proposed_q_with_a_weak_elevator_flies_to_the_end(tmp_path):
    text = SCENARIO.read_text().replace(
        'file = "paper_reference.csv"', f'file = "{(SCENARIO.parent / "paper_reference.csv")}"'
    )
    assert "[mismatch]" not in text, "jsbsim_nominal gained a [mismatch] table: edit this test"
    scenario = tmp_path / "weak_elevator.toml"
    scenario.write_text(text + "\n[mismatch]\nelevator_effectiveness = 0.3\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "harness", "run", str(scenario), "--methods", "proposed_q"]
    proc = subprocess.run(
        [*cmd, "--out", str(out), "--quiet"], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert "Traceback" not in proc.stderr, proc.stderr
    (row,) = json.loads((out / "summary.json").read_text())["runs"]
    assert row["status"] == "ok", f"expected the flight to finish, got {row['status']}: {row}"
    assert "TableRangeError" not in row["reason"], row["reason"]
    assert proc.returncode in (0, 1), f"expected a gate verdict (0 or 1), got {proc.returncode}"
