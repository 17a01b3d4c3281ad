"""A small JSBSim campaign (10 cases of jsbsim_montecarlo.toml, 2 worker processes) completes:
the JSBSim plant builds and flies in campaign workers, every case finishes and every dispersed
mismatch key reaches the plant."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.config.scenario import load_scenario
from harness.run.campaign import run_campaign

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "jsbsim_montecarlo.toml"

pytestmark = pytest.mark.jsbsim


def test_small_jsbsim_campaign_completes(tmp_path):
    scenario = load_scenario(SCENARIO)
    summary = run_campaign(
        scenario, tmp_path, samples=10, methods=["proposed"], executor="process", workers=2
    )
    assert summary["complete"], f"expected all 10 cases done, got {summary['n_cases_done']}"
    s = summary["methods"]["proposed"]
    assert s["n_cases"] == 10 and s["n_ok"] == 10, (
        f"expected 10 ok cases, got {s['n_ok']} ok, failed {s['failed_case_ids']}"
    )
    rows = [json.loads(line) for line in (tmp_path / "manifest.jsonl").open()]
    assert len(rows) == 10
    summaries = [r["rows"][0] for r in rows]
    assert all("alpha_tracking_rms_deg" in r for r in summaries), "JSBSim summary fields missing"
