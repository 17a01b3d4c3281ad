"""`harness reliability` end to end on the point-mass plant, with a tiny budget.

The scenario disperses drho (normal, std 0.15) and dct (std 0.05) for `proposed`, whose one
failure mode there is q_max > 150 kPa, reached near drho = +0.2 (q_max grows with the density):
P(fail) is about 0.1, so subset simulation with p0 = 0.5 and 20 points a level ends in a few
levels (about 80 runs of 20-80 ms).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
STD_DRHO = 0.15
BODY = f"""
methods = ["proposed"]
[reference]
file = "{REFERENCE}"
[campaign.dispersions]
deviations.drho = {{ dist = "normal", mean = 0.0, std = {STD_DRHO} }}
deviations.dct = {{ dist = "normal", mean = 0.0, std = 0.05 }}
"""
SMALL = ["--budget", "300", "--samples-per-level", "20", "--conditional-probability", "0.5"]


def _scenario(tmp: Path, body: str = BODY, name: str = "rel.toml") -> Path:
    path = tmp / name
    path.write_text(f'name = "{path.stem}"\nseed = 2023\n' + textwrap.dedent(body))
    return path


def _env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT))


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """One clean serial study: (scenario, directory, exit code, document)."""
    tmp = tmp_path_factory.mktemp("reliability")
    scen = _scenario(tmp)
    out = tmp / "clean"
    argv = ["reliability", str(scen), *SMALL, "--executor", "serial", "--out", str(out)]
    code = main([*argv, "--quiet"])
    doc = json.loads((out / "reliability.json").read_text())
    return scen, out, code, doc


def test_subset_estimate_brackets_the_failure_boundary(study):
    scen, out, code, doc = study
    assert code == 0, f"expected exit 0 (an estimate), got {code}"
    assert doc["status"] == "ok" and doc["method"] == "subset"
    assert doc["requirements"]["ids"][:4] == ["dh_m", "dv_mps", "dgamma_deg", "q_max_kpa"]
    levels = doc["levels"]
    assert len(levels) >= 2 and levels[-1]["threshold"] == 0.0, levels
    assert all(a["threshold"] > b["threshold"] for a, b in zip(levels, levels[1:], strict=False))
    # every evaluation is one manifest line, counted once
    lines = (out / "manifest.jsonl").read_text().count("\n")
    assert doc["evaluations"] == lines == sum(doc["batch_sizes"]) == len(doc["samples"]["g"])
    # The failure set is drho beyond a boundary b (q_max, monotone in the density; dct and
    # the noise blur it a little): b lies between the largest passing and the least failing
    # drho seen, so P(drho > b) = sf(b / std) is bracketed independently of the estimator.
    x = np.array(doc["samples"]["x"])
    g = np.array(doc["samples"]["g"])
    fails = g < 0
    assert fails.any() and (~fails).any()
    b_lo, b_hi = x[fails, 0].min(), x[~fails, 0].max()
    p_hi, p_lo = stats.norm.sf(b_lo / STD_DRHO), stats.norm.sf(b_hi / STD_DRHO)
    lo, hi = doc["confidence_interval"]
    assert lo <= p_hi and hi >= p_lo, (
        f"interval [{lo:.3g}, {hi:.3g}] misses the bracket [{p_lo:.3g}, {p_hi:.3g}] of "
        f"P(drho > b), b in [{b_lo:.3f}, {b_hi:.3f}]"
    )
    assert {c["binding"] for c in doc["failing"]} == {"q_max_kpa"}, doc["failing"][:3]
    imp = {e["key"]: e["importance"] for e in doc["inputs"]}
    assert imp["deviations.drho"] > 0.9, imp


def test_failing_case_scenarios_fly_to_the_same_value(study, tmp_path):
    _, out, _, doc = study
    worst = doc["worst"]
    assert worst["file"] and (out / worst["file"]).is_file() and (out / "worst.toml").is_file()
    assert len(doc["failing"]) == doc["n_failing"] == int((np.array(doc["samples"]["g"]) < 0).sum())
    rc = main(["run", str(out / worst["file"]), "--out", str(tmp_path / "rerun"), "--quiet"])
    summary = json.loads((tmp_path / "rerun" / "summary.json").read_text())
    assert rc == 1, "a failing case misses its expectation: exit 1"
    got = summary["runs"][0]["robustness"]
    assert got == worst["robustness"], f"harness run: {got}, reliability: {worst['robustness']}"


def test_max_p_fail_gate_and_resume_without_new_runs(study, capsys):
    scen, out, _, doc = study
    lines = (out / "manifest.jsonl").read_text()
    base = ["reliability", str(scen), *SMALL, "--executor", "serial", "--out", str(out)]
    hi = doc["confidence_interval"][1]
    assert main([*base, "--resume", "--quiet", "--max-p-fail", f"{hi * 1.01}"]) == 0
    assert main([*base, "--resume", "--quiet", "--max-p-fail", f"{hi * 0.99}"]) == 1
    assert "NOT met" in capsys.readouterr().out
    assert (out / "manifest.jsonl").read_text() == lines, "a resumed study ran again"
    assert json.loads((out / "reliability.json").read_text()) == doc


def test_report_builds(study):
    _, out, _, _ = study
    assert main(["report", str(out), "--format", "html"]) == 0
    html = (out / "report.html").read_text()
    assert "Level-by-level convergence" in html and "Failure region" in html


def test_resume_after_kill_9_gives_identical_results(study, tmp_path):
    scen, clean, _, doc = study
    killed = tmp_path / "killed"
    args = [sys.executable, "-m", "harness", "reliability", str(scen), *SMALL, "--quiet"]
    args += ["--workers", "2", "--out", str(killed)]
    proc = subprocess.Popen(
        args,
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    manifest = killed / "manifest.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if manifest.is_file() and manifest.read_text().count("\n") >= 25:
            os.killpg(proc.pid, signal.SIGKILL)
            break
        time.sleep(0.02)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, f"expected a kill -9, got {proc.returncode}"
    assert not (killed / "reliability.json").exists(), "the study finished before the kill"
    res = subprocess.run([*args, "--resume"], env=_env(), capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    got = json.loads((killed / "reliability.json").read_text())
    assert got == doc, "resumed (process pool, killed) and clean (serial) results differ"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--requirement", "q_max"], "did you mean 'q_max_kpa'"),
        (["--budget", "0"], "--budget: expected an integer >= 1"),
        (["--budget", "50"], "subset needs 100 to the budget per level"),
        (["--from-falsify", "x"], "only with --method is"),
        (["--max-p-fail", "2"], "--max-p-fail: expected a probability in (0, 1)"),
        (["--methods", "proposed,open_loop"], "reliability tests one method"),
        (["--conditional-probability", "0.3"], "1/p0 an integer"),
        (["--method", "is", "--from-falsify", "{tmp}"], "not a readable falsify study"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, message):
    scen = _scenario(tmp_path)
    extra = [a.format(tmp=tmp_path) for a in extra]
    code = main(["reliability", str(scen), *extra, "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    # the harness's own lines (a first import may log third-party DeprecationWarnings)
    lines = [x for x in err.strip().splitlines() if x.startswith("error:")]
    assert code == 2, f"expected exit 2, got {code}: {lines}"
    assert len(lines) == 1 and message in lines[0], f"expected one line with {message!r}: {lines}"
    assert not (tmp_path / "o" / "manifest.jsonl").exists(), "nothing flies on bad input"


def test_no_dispersions_is_exit_2(tmp_path, capsys):
    body = BODY.split("[campaign.dispersions]")[0]
    code = main(["reliability", str(_scenario(tmp_path, body)), "--quiet"])
    err = [x for x in capsys.readouterr().err.strip().splitlines() if x.startswith("error:")]
    assert code == 2 and len(err) == 1 and "no dispersed keys" in err[0], err


def test_importance_sampling_starts_from_a_falsify_studys_failing_points(tmp_path):
    scen = _scenario(tmp_path)
    fals = tmp_path / "falsify"
    serial = ["--executor", "serial", "--quiet"]
    argv = ["falsify", str(scen), "--methods", "proposed", "--budget", "8", *serial]
    # falsify exits 1 when it finds a case outside Table 1: the points IS starts from
    assert main([*argv, "--out", str(fals)]) == 1
    # every failing run of the study's manifest (the search and its last-digit re-runs)
    records = [json.loads(x) for x in (fals / "manifest.jsonl").read_text().splitlines()]
    n_fail = sum(r["rows"][0]["robustness"] < 0 for r in records)
    n_outside = json.loads((fals / "falsify.json").read_text())["n_outside"]
    assert n_fail >= n_outside >= 1, "the falsifier found no failing point to start from"
    out = tmp_path / "is"
    argv = ["reliability", str(scen), "--method", "is", "--from-falsify", str(fals)]
    argv += ["--budget", "60", "--samples-per-level", "10", *serial, "--out", str(out)]
    assert main(argv) == 0
    doc = json.loads((out / "reliability.json").read_text())
    assert doc["from_falsify"]["points"] == n_fail, (doc["from_falsify"], n_fail)
    assert doc["settings"]["from_points"] == n_fail
    assert "CrossEntropy" in doc["algorithm"] and doc["proposal"]["kind"] == "normal"
    assert 0.0 < doc["probability"] < 1.0 and doc["evaluations"] <= 60


def test_budget_run_out_is_no_estimate_and_exit_1(tmp_path, capsys):
    # P(fail) ~ 0.1 takes about four levels of p0 = 0.5; 40 runs stop it after two
    scen = _scenario(tmp_path)
    out = tmp_path / "short"
    argv = ["reliability", str(scen), "--budget", "40", "--samples-per-level", "20"]
    argv += ["--conditional-probability", "0.5", "--executor", "serial", "--quiet"]
    assert main([*argv, "--out", str(out)]) == 1
    assert "no estimate: budget" in capsys.readouterr().out
    doc = json.loads((out / "reliability.json").read_text())
    assert doc["status"] == "budget" and doc["probability"] is None, doc["status"]
    assert doc["evaluations"] == 40 and len(doc["samples"]["g"]) == 40


def test_a_failed_run_is_a_failure_with_its_reason(tmp_path):
    # every case overruns a 1 ms timeout: each run fails, so P(fail) = 1 at the first level
    scen = _scenario(tmp_path, BODY + "[campaign]\ntimeout_s = 0.001\n")
    out = tmp_path / "failed"
    argv = ["reliability", str(scen), *SMALL, "--executor", "serial", "--quiet"]
    assert main([*argv, "--out", str(out)]) == 0
    doc = json.loads((out / "reliability.json").read_text())
    np.testing.assert_allclose(doc["probability"], 1.0, rtol=1e-12, err_msg="P(fail)")
    assert doc["n_failed_runs"] == doc["evaluations"] == doc["n_failing"] == 20
    case = doc["worst"]
    assert case["robustness"] == -1000.0 and case["binding"] == "failed", case
    assert "CaseTimeout" in case["reason"], case["reason"]
