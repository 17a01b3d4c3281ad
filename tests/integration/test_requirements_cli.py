"""Requirements end to end: ``harness validate`` refuses bad ones, runs carry the verdict."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.fixtures.scenarios import REPO_ROOT

REFERENCE = REPO_ROOT / "scenarios" / "paper_reference.csv"


def _harness(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, cwd=cwd
    )


def _scenario(tmp_path, body: str, plant: str = "point_mass"):
    path = tmp_path / "s.toml"
    path.write_text(
        f'[reference]\nfile = "{REFERENCE}"\n[plant]\ntype = "{plant}"\n[requirements]\n{body}'
    )
    return path


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[requirements.r]\nformula = "always (alpha_deg <= 12"\n', r"\[requirements\.r\] formula: not STL at column \d+"),
        ('[requirements.r]\nformula = "always (alpha_dg <= 12)"\n', r"unknown signal 'alpha_dg'.*did you mean 'alpha_deg'"),
        ('[requirements.r]\nformula = "always (elevator_deg <= 12)"\n', r"produced by the jsbsim plant only"),
        ('[requirements.r]\nformula = "always (h_m >= 0)"\nscale = 0\n', r"\[requirements\.r\] scale: expected a number > 0"),
        ('[requirements.r]\nformula = "always (h_m >= 0)"\nscale = "big"\n', r"scale: expected a number > 0"),
        ('[requirements.r]\nformula = "always (h_m >= 0)"\nseverity = "minor"\n', r"severity: expected one of fail, warn"),
        ('[requirements.r]\nformla = "always (h_m >= 0)"\n', r"unknown key.*did you mean 'formula'"),
        ('disable = ["ekf_dcl_clp"]\n', r"\[requirements\] disable: no default requirement 'ekf_dcl_clp'"),
    ],
)  # fmt: skip
def test_validate_refuses_each_kind_of_bad_requirement(tmp_path, body, message):
    import re

    proc = _harness("validate", str(_scenario(tmp_path, body)))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert str(tmp_path / "s.toml") in lines[0], f"expected the file named: {lines[0]}"
    assert re.search(message, lines[0]), f"expected /{message}/ in: {lines[0]}"


def test_a_user_requirement_is_judged_and_can_fail_the_run(tmp_path):
    """A path requirement the law cannot meet makes the run FAIL, and `run` exit 1."""
    body = (
        '[requirements.alpha_low]\nformula = "always[30:240] (alpha_deg <= 1)"\nscale = 1\n'
        'doc = "alpha at most 1 deg after t = 30 s"\n'
    )
    path = _scenario(tmp_path, body)
    out = tmp_path / "out"
    proc = _harness("run", str(path), "--methods", "proposed", "--out", str(out), "--quiet")
    assert proc.returncode == 1, proc.stderr
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    req = run["requirements"]["alpha_low"]
    assert run["verdict"] == "FAIL" and run["binding"] == "alpha_low", run["binding"]
    assert req["satisfied"] is False and req["severity"] == "fail"
    assert 30.0 <= req["worst_t_s"] <= 240.0, f"worst time inside the window, got {req}"
    # the robustness is 1 - max alpha over the window, in degrees (scale 1)
    import pandas as pd

    h = pd.read_csv(out / "proposed.csv")
    window = h[(h.t_s >= 30.0) & (h.t_s <= 240.0)]
    assert req["robustness"] == pytest.approx(1.0 - window.alpha_deg.max(), abs=1e-6)


@pytest.mark.jsbsim
def test_jsbsim_mismatch_reads_warn_for_proposed_naming_the_clip(tmp_path):
    out = tmp_path / "out"
    scenario = REPO_ROOT / "scenarios" / "jsbsim_mismatch.toml"
    proc = _harness("run", str(scenario), "--methods", "proposed", "--out", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    assert run["verdict"] == "WARN", run["verdict"]
    clip = run["requirements"]["ekf_dcl_clip"]
    assert clip["satisfied"] is False and clip["severity"] == "warn", clip
    assert all(v["satisfied"] for v in run["requirements"].values() if v["severity"] == "fail")
    # the clip steps split into "the truth beyond the clip too" and "the estimate only"
    import pandas as pd

    h = pd.read_csv(out / "proposed.csv")
    at_clip = h.dcl_est.abs() >= run["beta_limit"] - 1e-12
    beyond = h.dcl_eff.abs() >= run["beta_limit"]
    assert clip["clip_truth_beyond_steps"] == int((at_clip & beyond).sum()), clip
    assert clip["clip_estimate_only_steps"] == int((at_clip & ~beyond).sum()), clip
    assert clip["clip_estimate_only_steps"] > 0, "on this scenario the filter lags the truth"


def test_campaign_exits_1_when_a_within_law_has_finished_cases_outside(tmp_path):
    """Every case finished, but Table 1 (here a 0.5 m dh bound) is missed: campaign, like run
    and check, exits 1 with the same gate line."""
    path = tmp_path / "tight.toml"
    path.write_text(
        f'name = "tight"\nmethods = ["proposed"]\n[reference]\nfile = "{REFERENCE}"\n'
        "[bounds]\ndh_m = 0.5\n[campaign]\nsamples = 2\n[campaign.dispersions]\n"
        'deviations.drho = { dist = "uniform", low = -0.1, high = 0.1 }\n'
    )
    out = tmp_path / "c"
    camp = _harness("campaign", str(path), "--out", str(out), "--quiet", "--workers", "1")
    assert camp.returncode == 1, camp.stderr
    line = camp.stderr.strip().splitlines()[-1]
    assert line.startswith("error: gate: proposed: expected within, got 2 cases: "), line
    check = _harness("check", str(out))
    assert check.returncode == 1 and check.stderr.strip().splitlines()[-1] == line, check.stderr


def test_strict_makes_warn_miss_within(tmp_path):
    body = (
        '[requirements.low_alpha]\nformula = "always (alpha_deg <= 1)"\nscale = 1\n'
        'severity = "warn"\n'
    )
    path = _scenario(tmp_path, body)
    out = tmp_path / "o"
    lax = _harness("run", str(path), "--methods", "proposed", "--out", str(out), "--quiet")
    assert lax.returncode == 0, lax.stderr
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    assert run["verdict"] == "WARN" and run["requirements"]["low_alpha"]["satisfied"] is False
    strict = _harness(
        "run", str(path), "--methods", "proposed", "--out", str(out), "--quiet", "--strict",
        "--overwrite",
    )  # fmt: skip
    assert strict.returncode == 1, strict.stderr
    assert "expected within, got 1 WARN: run WARN: low_alpha" in strict.stderr, strict.stderr
    assert _harness("check", str(out)).returncode == 0
    assert _harness("check", str(out), "--strict").returncode == 1


def test_margin_searches_against_the_requirement_asked_for(tmp_path):
    """On drho toward 0.4, proposed breaks q_max (Table 1) but never alpha <= 30 deg: the
    margin to `late_alpha` alone holds to the end; an unknown id is exit 2, one line."""
    body = (
        '[requirements.late_alpha]\nformula = "always[30:240] (alpha_deg <= 30)"\nscale = 30\n'
        "[margin]\ndeviations.drho = { toward = 0.4, tolerance = 0.1 }\n"
    )
    path = _scenario(tmp_path, body)
    args = ("margin", str(path), "--methods", "proposed", "--seeds", "1", "--quiet")
    bad = _harness(*args, "--requirement", "late_alpha,nope", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert "no requirement nope" in bad.stderr and "late_alpha" in bad.stderr
    ok = _harness(*args, "--requirement", "late_alpha", "--out", str(tmp_path / "a"))
    assert ok.returncode == 0, ok.stderr
    doc = json.loads((tmp_path / "a" / "margin.json").read_text())
    assert doc["requirement_set"] == ["late_alpha"]
    axis = doc["axes"][0]
    assert axis["first_fail"] is None and axis["last_pass"] == 0.4, axis
    full = _harness(*args, "--out", str(tmp_path / "b"))
    assert full.returncode == 0, full.stderr
    doc = json.loads((tmp_path / "b" / "margin.json").read_text())
    assert "q_max_kpa" in doc["requirement_set"] and "late_alpha" in doc["requirement_set"]
    axis = doc["axes"][0]
    assert axis["binding"] == "q_max_kpa" and axis["first_fail"] <= 0.4, axis


def test_a_study_report_names_the_requirement_it_searched_against():
    from reports.verification import requirement_name

    table1 = ["dh_m", "dv_mps", "dgamma_deg", "q_max_kpa"] + [
        f"commanded.{k}" for k in ("alpha", "throttle", "alpha_rate")
    ]
    assert requirement_name({}) == "Table 1", "older documents: Table 1"
    assert requirement_name({"requirement_set": table1}) == "Table 1"
    assert requirement_name({"requirement_set": [*table1, "late_alpha"]}) == (
        "Table 1 and late_alpha"
    )
    assert requirement_name({"requirement_set": ["late_alpha"]}) == "requirement late_alpha"
