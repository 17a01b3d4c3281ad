"""The studies end to end on the point-mass plant: refused inputs, exit codes, limits, resume.

Issue 17 items 1, 2, 5, 8, 9 and 15 through ``harness margin|falsify|sensitivity``. Small
studies of ``open_loop`` (about 0.2 s a run) on the serial executor, in process where the
process does not matter; subprocesses where a hang must end in a timeout, not a stuck suite.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
SERIAL = ["--executor", "serial", "--quiet"]


def _scenario(tmp_path: Path, body: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    head = f'name = "{path.stem}"\nseed = 2023\nmethods = ["open_loop"]\n'
    path.write_text(head + f'[reference]\nfile = "{REFERENCE}"\n' + textwrap.dedent(body))
    return path


NORMAL_BOX = """
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }
mismatch.sensor_noise_scale = { dist = "normal", mean = 1.5, std = 0.2 }
"""
# Bounds no flight of open_loop misses, and bounds every flight misses.
LOOSE = "[bounds]\ndh_m = 1e6\ndv_mps = 1e5\ndgamma_deg = 90.0\nq_max_kpa = 1e4\n"
TIGHT = "[bounds]\ndh_m = 1e-3\n"


def _one_line(capsys) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, f"expected one error line, got {lines}"
    return lines[0]


def test_falsify_refuses_a_box_outside_the_schema_and_clips_on_request(tmp_path, capsys):
    scen = _scenario(tmp_path, NORMAL_BOX)
    out = tmp_path / "f"
    argv = ["falsify", str(scen), "--budget", "2", "--out", str(out), *SERIAL]
    assert main(argv) == 2, "a box past a key's range is an input error"
    line = _one_line(capsys)
    assert "sensor_noise_scale" in line and "0.9" in line and "from 1 to 2.1" in line, line
    assert not (out / "manifest.jsonl").exists(), "nothing flew"
    # --clip: the box is cut to [1, 2.1] and worst.toml is a scenario `harness run` flies.
    assert main([*argv, "--clip"]) in (0, 1)
    doc = json.loads((out / "falsify.json").read_text())
    assert doc["box"]["mismatch.sensor_noise_scale"] == [1.0, pytest.approx(2.1)], doc["box"]
    assert doc["clipped"]["mismatch.sensor_noise_scale"]["from"][0] == pytest.approx(0.9)
    assert main(["validate", str(out / "worst.toml")]) == 0, "worst.toml must validate"


def test_margin_refuses_an_axis_the_plant_does_not_fly(tmp_path, capsys):
    scen = _scenario(tmp_path, "[margin]\nmismatch.wind_north_mps = { toward = -5.0 }\n")
    out = tmp_path / "m"
    assert main(["margin", str(scen), "--seeds", "1", "--out", str(out), *SERIAL]) == 2
    line = _one_line(capsys)
    assert "wind_north_mps" in line and "only flown by the JSBSim plant" in line, line
    assert not (out / "margin.json").exists(), "no margin is reported for an input error"


def test_margin_clipped_axis_holds_to_the_end_of_the_valid_range(tmp_path, capsys):
    axis = (
        "mismatch.sensor_noise_scale = { from = 1.5, toward = 0.5, tolerance = 0.3, clip = true }"
    )
    scen = _scenario(tmp_path, f"{LOOSE}[margin]\n{axis}\n")
    out = tmp_path / "m"
    assert main(["margin", str(scen), "--seeds", "1", "--out", str(out), *SERIAL]) == 0
    (row,) = json.loads((out / "margin.json").read_text())["axes"]
    assert row["end"] == 1.0 and row["clipped"] and row["first_fail"] is None, row
    assert row["last_pass"] == 1.0, "the search stops at the end of the valid range"
    assert "holds to the end of the valid range" in capsys.readouterr().out


@pytest.mark.parametrize(("bounds", "code"), [(TIGHT, 1), (LOOSE, 0)])
def test_falsify_exits_1_when_it_finds_a_violation(tmp_path, capsys, bounds, code):
    box = (
        '[campaign.dispersions]\ndeviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }\n'
    )
    scen = _scenario(tmp_path, bounds + box)
    out = tmp_path / "f"
    assert main(["falsify", str(scen), "--budget", "2", "--out", str(out), *SERIAL]) == code
    doc = json.loads((out / "falsify.json").read_text())
    assert doc["expectation_met"] is (code == 0) and doc["expectation"] == "within"
    text = capsys.readouterr().out
    assert ("FALSIFIED" in text) is (code == 1), text
    assert doc["last_digit"] is not None and "sensitive" in doc["last_digit"]


def test_falsify_with_a_seed_of_2_to_the_70_and_one_key(tmp_path, capsys):
    box = (
        '[campaign.dispersions]\ndeviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }\n'
    )
    scen = _scenario(tmp_path, LOOSE + box)
    out = tmp_path / "f"
    seed = str(2**70)
    assert (
        main(["falsify", str(scen), "--budget", "3", "--seed", seed, "--out", str(out), *SERIAL])
        == 0
    )
    doc = json.loads((out / "falsify.json").read_text())
    assert (
        doc["seed"] == 2**70
        and doc["evaluations"] == 3
        and list(doc["worst"]["values"]) == ["deviations.drho"]
    )


@pytest.mark.parametrize(
    "args",
    [
        ["margin", "{m}", "--seeds", "1000000000"],
        ["sensitivity", "{b}", "--method", "sobol", "--samples", "100000000"],
        ["falsify", "{b}", "--budget", "1000000000000"],
    ],
)
def test_huge_studies_are_refused_at_once(tmp_path, args):
    paths = {
        "m": _scenario(tmp_path, "[margin]\ndeviations.drho = { toward = 0.3 }\n", "m.toml"),
        "b": _scenario(tmp_path, NORMAL_BOX.replace("1.5, std = 0.2", "3.0, std = 0.2"), "b.toml"),
    }
    argv = [a.format(**paths) for a in args] + ["--out", str(tmp_path / "o"), *SERIAL]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "harness", *argv],
        capture_output=True,
        text=True,
        env=env,
        timeout=90,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "more than the 100000 a study accepts" in lines[0], lines


def test_resume_accepts_the_scenario_by_an_absolute_path_from_another_folder(
    tmp_path, monkeypatch, capsys
):
    folder = tmp_path / "scenarios"
    folder.mkdir()
    _scenario(folder, "[margin]\ndeviations.drho = { toward = 0.3, tolerance = 0.2 }\n")
    out = tmp_path / "m"
    monkeypatch.chdir(folder)
    argv = ["--methods", "open_loop", "--seeds", "1", "--out", str(out), *SERIAL]
    assert main(["margin", "s.toml", *argv]) == 0
    first = json.loads((out / "margin.json").read_text())
    lines = (out / "manifest.jsonl").read_text().count("\n")
    monkeypatch.chdir(tmp_path)
    assert main(["margin", str(folder / "s.toml"), *argv, "--resume"]) == 0, capsys.readouterr()
    assert main(["margin", "scenarios/s.toml", *argv, "--resume"]) == 0
    assert (out / "manifest.jsonl").read_text().count("\n") == lines, "nothing flew again"
    again = json.loads((out / "margin.json").read_text())
    assert again["axes"] == first["axes"], "a resumed study gives the same margins"
