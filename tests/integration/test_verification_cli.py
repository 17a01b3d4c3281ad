"""`harness margin`, `falsify` and `sensitivity` end to end on the point-mass plant.

Kept small: a few runs of `proposed` (about 0.5 s each) or `open_loop` (0.2 s), serial
executor in process where the executor does not matter, subprocesses for kill -9 and exit
codes.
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

from harness.cli.app import main
from harness.results.contract import robustness
from harness.studies.engine import study_exit_code

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
BOX = """
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.1, high = 0.1 }
deviations.dct = { dist = "uniform", low = -0.05, high = 0.05 }
deviations.dcl = { dist = "uniform", low = -0.1, high = 0.1 }
deviations.dcd = { dist = "uniform", low = -0.1, high = 0.1 }
"""


def _scenario(tmp_path: Path, body: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    text = f'name = "{path.stem}"\nseed = 2023\n[reference]\nfile = "{REFERENCE}"\n'
    path.write_text(text + textwrap.dedent(body))
    return path


def _cli(*args: str, **kw) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, env=env, **kw
    )


def _run_robustness(scenario: Path, out: Path, method: str) -> float:
    # Exit 1 is the gate saying the method missed its expectation (within): a valid result.
    rc = main(["run", str(scenario), "--out", str(out), "--methods", method, "--quiet"])
    summary = json.loads((out / "summary.json").read_text())
    r = robustness(summary["runs"][0], summary["bounds"])[0]
    assert rc == (0 if r >= 0 else 1), f"expected exit {0 if r >= 0 else 1} for robustness {r}"
    assert summary["runs"][0]["robustness"] == r, "the run row's robustness is the judge's"
    return r


def test_margin_agrees_with_a_sweep_of_harness_run(tmp_path):
    # q_max grows with drho (about 125 kPa x (1 + drho) on this reference): proposed keeps
    # every terminal error small, so the 150 kPa limit sets the margin near drho = 0.2.
    scen = _scenario(tmp_path, "[margin]\ndeviations.drho = { toward = 0.4, tolerance = 0.03 }\n")
    out = tmp_path / "margin"
    argv = [
        "margin",
        str(scen),
        "--methods",
        "proposed",
        "--seeds",
        "1",
        "--executor",
        "serial",
        "--out",
        str(out),
        "--quiet",
    ]
    assert main(argv) == 0
    axis = json.loads((out / "margin.json").read_text())["axes"][0]
    lp, ff = axis["last_pass"], axis["first_fail"]
    assert ff is not None and ff - lp <= 0.03, f"expected a bracket <= 0.03, got {lp}..{ff}"
    assert axis["binding"] == "q_max_kpa", f"expected q_max to bind, got {axis['binding']}"
    # The sweep: `harness run` with drho set, the scenario's own seed (margin's first seed).
    for x in (0.1, lp, ff, 0.3):
        s = _scenario(tmp_path, f"[deviations]\ndrho = {x!r}\n", f"sweep_{x}.toml")
        r = _run_robustness(s, tmp_path / f"run_{x}", "proposed")
        expect_pass = x <= lp
        assert (r >= 0) == expect_pass, (
            f"drho = {x}: harness run robustness {r}; margin says last pass {lp}, first fail {ff}"
        )


def _kill_after(args: list[str], manifest: Path, lines: int) -> None:
    """Start the CLI, kill -9 its process group once `manifest` has `lines` lines."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", *args],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if manifest.is_file() and manifest.read_text().count("\n") >= lines:
            os.killpg(proc.pid, signal.SIGKILL)
            break
        time.sleep(0.02)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, f"expected a kill -9, got exit {proc.returncode}"


@pytest.mark.parametrize(
    ("command", "document", "extra"),
    [
        ("margin", "margin.json", ["--methods", "open_loop", "--seeds", "2"]),
        ("falsify", "falsify.json", ["--methods", "open_loop", "--budget", "6"]),
        ("sensitivity", "sensitivity.json", ["--methods", "open_loop", "--samples", "2"]),
    ],
)
def test_resume_after_kill_9_gives_identical_results(tmp_path, command, document, extra):
    margin = "[margin]\ndeviations.dcd = { toward = 0.6, tolerance = 0.1 }\n"
    scen = _scenario(tmp_path, (margin if command == "margin" else "") + BOX)
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    args = [command, str(scen), *extra, "--quiet", "--workers", "2"]
    _kill_after([*args, "--out", str(killed)], killed / "manifest.jsonl", 3)
    assert not (killed / document).exists(), "the study finished before the kill"
    proc = _cli(*args, "--out", str(killed), "--resume")
    code = main(
        [command, str(scen), *extra, "--quiet", "--executor", "serial", "--out", str(clean)]
    )
    a, b = (json.loads((d / document).read_text()) for d in (killed, clean))
    assert a == b, f"{command}: resumed (process pool) and clean (serial) results differ"
    # falsify exits 1 when it finds the law outside Table 1 (open_loop on the (52) box).
    expected = study_exit_code(b)
    assert proc.returncode == code == expected, (proc.returncode, code, expected, proc.stderr)


def test_worst_toml_reproduces_the_robustness(tmp_path):
    scen = _scenario(tmp_path, BOX)
    out = tmp_path / "falsify"
    argv = [
        "falsify",
        str(scen),
        "--methods",
        "open_loop",
        "--budget",
        "6",
        "--executor",
        "serial",
        "--out",
        str(out),
        "--quiet",
    ]
    code = main(argv)
    doc = json.loads((out / "falsify.json").read_text())
    assert code == study_exit_code(doc) == (0 if doc["n_outside"] == 0 else 1)
    worst = doc["worst"]
    r = _run_robustness(out / "worst.toml", tmp_path / "rerun", "open_loop")
    assert r == worst["robustness"], f"harness run worst.toml: {r}, falsify: {worst['robustness']}"


def test_q_max_depends_on_drho_far_more_than_on_any_other_key(tmp_path):
    scen = _scenario(tmp_path, BOX)
    out = tmp_path / "sens"
    argv = [
        "sensitivity",
        str(scen),
        "--methods",
        "proposed",
        "--samples",
        "2",
        "--executor",
        "serial",
        "--out",
        str(out),
        "--quiet",
    ]
    assert main(argv) == 0
    q = json.loads((out / "sensitivity.json").read_text())["outputs"]["q_max_kpa"]
    drho = q["deviations.drho"]["mu_star"]
    # Physics: q = rho v^2 / 2 scales with (1 + drho), ~125 kPa x 0.2 over the range: ~25 kPa.
    np.testing.assert_allclose(drho, 25.0, rtol=0.25, err_msg="mu* of q_max to drho (kPa)")
    for key, idx in q.items():
        if key != "deviations.drho":
            assert idx["mu_star"] < drho / 20, f"{key}: mu* {idx['mu_star']} vs drho's {drho}"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["margin", "{plain}"], "no [margin] table"),
        (["margin", "{margin}", "--seeds", "0"], "--seeds: expected an integer >= 1"),
        (["margin", "{bad_margin}"], "mismatch.inertia_scale: toward"),
        (["falsify", "{plain}"], "no dispersed keys"),
        (["falsify", "{box}", "--budget", "1"], "--budget: expected an integer >= 2"),
        (["falsify", "{box}", "--methods", "proposed,open_loop"], "falsify takes one method"),
        (["sensitivity", "{box}", "--samples", "1"], "--samples: expected an integer >= 2"),
        (["sensitivity", "{box}", "--methods", "propsed"], "did you mean 'proposed'"),
        (["sensitivity", "{plain}"], "at least 2 dispersed keys"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, message):
    paths = {
        "plain": _scenario(tmp_path, "", "plain.toml"),
        "box": _scenario(tmp_path, BOX, "box.toml"),
        "margin": _scenario(tmp_path, "[margin]\ndeviations.drho = { toward = 0.3 }\n", "m.toml"),
        "bad_margin": _scenario(
            tmp_path, "[margin]\nmismatch.inertia_scale = { toward = 9.0 }\n", "bm.toml"
        ),
    }
    argv = [a.format(**paths) for a in args] + ["--out", str(tmp_path / "out"), "--quiet"]
    code = main(argv)  # in process: the CLI's own error path, without a Python start-up
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2, f"expected exit 2, got {code}: {lines}"
    assert len(lines) == 1 and message in lines[0], f"expected one line with {message!r}: {lines}"


def test_existing_study_needs_resume_and_same_settings(tmp_path, capsys):
    scen = _scenario(tmp_path, BOX)
    out = tmp_path / "f"
    base = [
        "falsify",
        str(scen),
        "--methods",
        "open_loop",
        "--executor",
        "serial",
        "--quiet",
        "--out",
        str(out),
    ]
    assert main([*base, "--budget", "2"]) in (0, 1)  # 1: falsified (open_loop on the box)
    proc = _cli(*base, "--budget", "2")  # one subprocess: the installed entry point
    assert proc.returncode == 2 and "pass --resume" in proc.stderr, proc.stderr
    assert main([*base, "--budget", "3", "--resume"]) == 2
    assert "budget: the scenario or the study" in capsys.readouterr().err
