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
