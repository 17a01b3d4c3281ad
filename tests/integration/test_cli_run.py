"""`harness run` end to end in a subprocess, and failure isolation inside a run."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from guidance.errors import EnvelopeError
from harness.run.single import prepare, run_and_store
from harness.sim import closed_loop as runner

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper_comparison.toml"


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, env=env, cwd=ROOT
    )


def test_run_writes_summary_and_histories(tmp_path):
    out = tmp_path / "res"
    proc = _cli(
        "run", str(SCENARIO), "--out", str(out), "--methods", "open_loop,proposed", "--quiet"
    )
    assert proc.returncode == 0, f"expected exit 0, got {proc.returncode}: {proc.stderr}"
    assert "proposed" in proc.stdout and "PASS" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["name"] == "paper_comparison"
    assert summary["plant"] == "point_mass"
    assert set(summary["bounds"]) >= {"dh_m", "dv_mps", "dgamma_deg", "q_max_kpa"}
    assert [r["method"] for r in summary["runs"]] == ["open_loop", "proposed"]
    for r in summary["runs"]:
        assert r["status"] == "ok"
        assert set(r["terminal"]) == {"dh_m", "dv_mps", "dgamma_deg"}
        assert set(r["violations"]) == {"commanded", "applied"}
        assert set(r["violations"]["commanded"]) == {"alpha", "throttle", "alpha_rate"}
        assert set(r["guidance_step_ms"]) == {"median", "p95"}
        assert r["wall_s"] > 0
        hist = pd.read_csv(out / f"{r['method']}.csv")
        assert len(hist) == 250, f"expected one row per 1 s guidance step, got {len(hist)}"
        assert {"t_s", "h_m", "v_mps", "gamma_deg", "alpha_deg", "q_kpa"} <= set(hist.columns)


def test_unknown_method_is_a_one_line_error(tmp_path):
    proc = _cli("run", str(SCENARIO), "--out", str(tmp_path), "--methods", "propsed", "--quiet")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "did you mean 'proposed'" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_crashing_method_is_recorded_and_the_others_run(tmp_path, monkeypatch):
    scenario, model, ref = prepare(SCENARIO)
    real_build = runner.build_law

    def build(method, *args):
        law = real_build(method, *args)
        if method == "tmpsp_classic":

            def boom(*_a):
                raise EnvelopeError("table ca_vs_alpha_mach: alpha_deg = 30 outside [-3, 21]")

            law.step = boom
        return law

    monkeypatch.setattr(runner, "build_law", build)
    summary = run_and_store(scenario, model, ref, tmp_path, ("tmpsp_classic", "open_loop"))
    failed, ok = summary["runs"]
    assert failed["status"] == "failed" and "alpha_deg = 30" in failed["reason"]
    assert np.isnan(failed["terminal"]["dh_m"]) or failed["terminal"]["dh_m"] is None
    assert ok["status"] == "ok"
    assert json.loads((tmp_path / "summary.json").read_text())["runs"][0]["status"] == "failed"


def test_reference_command_regenerates_a_reference_that_runs(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(
        'methods = ["open_loop", "proposed"]\n'
        '[reference]\nfile = "short_ref.csv"\n'
        "[reference.generator]\nduration_s = 40.0\nn_knots = 4\ntarget_dh_m = 200.0\n"
        "target_dmach = 0.3\nq_peak_kpa = 120.0\noptimiser_dt_s = 2.0\ndt_s = 0.5\npad_s = 8.0\n"
    )
    proc = _cli("reference", str(scenario))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "short_ref.csv").exists() and (tmp_path / "short_ref.json").exists()
    assert "Mach 5.00 -> 5.30" in proc.stdout, proc.stdout
    proc = _cli("run", str(scenario), "--out", str(tmp_path / "res"), "--quiet")
    assert proc.returncode == 0, proc.stderr
    runs = json.loads((tmp_path / "res" / "summary.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["ok", "ok"]


def test_every_shipped_scenario_validates():
    scenarios = sorted(str(p) for p in (ROOT / "scenarios").glob("*.toml"))
    proc = _cli("validate", *scenarios)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count("ok: ") == len(scenarios)
