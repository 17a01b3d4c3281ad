"""``harness ladder`` end to end on a 30 s flight: the last step is ``harness run`` bit for bit,
"no change" steps are the step before's runs, the statistics are the runs' own, ``--resume``
flies nothing and rewrites the same document, and the report opens with the error budget."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from harness.cli.app import main
from harness.config.dispersions import case_seed
from reports.html import render_html
from reports.ladder_content import ladder_report

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
T_FINAL_S = 30.0

#: Fields of a run that must equal ``harness run``'s bit for bit (timings excluded).
SAME = ("terminal", "q_max_kpa", "robustness", "binding", "beta_estimate", "beta_error")


def _short_flight(folder: Path, body: str) -> Path:
    """A scenario flying the first 30 s of the shipped reference (the CSV cut at 45 s, pad)."""
    folder.mkdir(parents=True, exist_ok=True)
    lines = (SCENARIOS / "paper_reference.csv").read_text().splitlines()
    kept = [lines[0]] + [row for row in lines[1:] if float(row.split(",")[0]) <= 45.0 + 1e-9]
    (folder / "short.csv").write_text("\n".join(kept) + "\n")
    meta = json.loads((SCENARIOS / "paper_reference.json").read_text())
    meta["t_final_s"] = T_FINAL_S
    (folder / "short.json").write_text(json.dumps(meta))
    path = folder / "short.toml"
    path.write_text('name = "short"\nseed = 7\n' + body + '[reference]\nfile = "short.csv"\n')
    return path


POINT_MASS = """
methods = ["proposed"]
[deviations]
drho = 0.1
dcl = -0.1
[mismatch]
sensor_bias_h_m = 5.0
sensor_noise_scale = 1.5
"""

JSBSIM = """
methods = ["proposed"]
[deviations]
drho = 0.1
dcl = -0.1
[plant]
type = "jsbsim"
aero_deck = "ghame3"
earth = "spherical_fixed"
"""


def _ladder(path: Path, out: Path, *extra: str) -> int:
    return main(["ladder", str(path), "--out", str(out), "--quiet", *extra])


def _run(path: Path, out: Path) -> dict:
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    return json.loads((out / "summary.json").read_text())["runs"][0]


def _assert_same_run(got: dict, want: dict, what: str) -> None:
    for field in SAME:
        assert got[field] == want[field], (
            f"{what}: {field}: expected {want[field]}, got {got[field]}"
        )


def test_point_mass_ladder(tmp_path, capsys):
    path = _short_flight(tmp_path / "s", POINT_MASS)
    out = tmp_path / "lad"
    assert _ladder(path, out, "--seeds", "2", "--executor", "serial") == 0
    doc = json.loads((out / "ladder.json").read_text())
    assert doc["kind"] == "ladder" and doc["seeds"] == [7, case_seed(7, 1)]
    steps = doc["steps"]
    assert [s["no_change"] for s in steps] == [False, True, True, True, True, False, True]
    assert steps[5]["added"] == ["mismatch.sensor_bias_h_m", "mismatch.sensor_noise_scale"]

    # A step that changes nothing has the runs of the step before, and a zero increment.
    for k in (1, 2, 3, 4, 6):
        assert steps[k]["runs"] == steps[k - 1]["runs"], f"step {k}: no change but new runs"
        inc = doc["budget"][k - 1]["increments"]["proposed"]
        assert all(v == 0.0 for v in inc.values()), f"step {k}: expected zero increments, {inc}"
    # The sensor items change the flight (else the test below proves nothing).
    assert steps[5]["runs"][0]["terminal"] != steps[4]["runs"][0]["terminal"]

    # The last step is `harness run` of the scenario, bit for bit (its seed is the scenario's).
    last = steps[-1]["runs"][0]
    assert last["seed"] == 7
    _assert_same_run(last, _run(path, tmp_path / "run"), "last step vs harness run")

    # Mean and spread: numpy over the runs' own numbers.
    for s in steps:
        dh = np.array([r["terminal"]["dh_m"] for r in s["runs"]])
        st = s["stats"]["proposed"]["dh_m"]
        np.testing.assert_allclose(st["mean"], dh.mean(), rtol=1e-15, err_msg="dh mean")
        np.testing.assert_allclose(st["std"], dh.std(ddof=1), rtol=1e-12, err_msg="dh std")
        q = np.array([r["q_max_kpa"] for r in s["runs"]])
        np.testing.assert_allclose(
            s["stats"]["proposed"]["q_margin_kpa"]["mean"], 150.0 - q.mean(), rtol=1e-12
        )
    # Budget: the increments add up to last - first.
    total = sum(b["increments"]["proposed"]["dh_m"] for b in doc["budget"])
    first, final = (steps[i]["stats"]["proposed"]["dh_m"]["mean"] for i in (0, -1))
    np.testing.assert_allclose(total, final - first, rtol=1e-12, atol=1e-12)

    # Remove-one: without the sensor items the full scenario is step 0 (the same case).
    groups = {g["group"]: g for g in doc["remove_one"]}
    assert set(groups) == {"deviations", "sensors"}
    assert groups["sensors"]["runs"] == steps[0]["runs"]
    np.testing.assert_allclose(
        groups["sensors"]["cost"]["proposed"]["abs_dh_m"],
        steps[5]["stats"]["proposed"]["abs_dh_m"]["mean"]
        - steps[0]["stats"]["proposed"]["abs_dh_m"]["mean"],
        rtol=1e-12,
    )
    # Distinct cases flown: step 0, step 5, no deviations; two seeds each.
    manifest = (out / "manifest.jsonl").read_text().splitlines()
    assert len(manifest) == 6 == doc["evaluations"]

    # --resume flies nothing and writes the same document; without it the study is refused.
    before = (out / "ladder.json").read_bytes()
    capsys.readouterr()
    assert _ladder(path, out, "--seeds", "2", "--executor", "serial", "--resume") == 0
    assert "0 runs flown" in capsys.readouterr().out
    assert (out / "ladder.json").read_bytes() == before
    assert _ladder(path, out, "--seeds", "2", "--executor", "serial") == 2
    assert _ladder(path, out, "--seeds", "3", "--executor", "serial", "--resume") == 2

    # The report opens with the error budget, then the estimate against the truth.
    report = ladder_report([out])
    try:
        assert [s.key for s in report.sections] == ["header", "budget", "remove_one", "beta"]
        budget = report.sections[1]
        assert budget.figures[0].title == "Error budget of proposed"
        assert budget.tables[0].title == "Error budget of proposed"
        assert len(budget.tables[0].rows) == 7
        html = render_html(report, phone=False)
        assert "EKF estimate against the effective truth" in html
    finally:
        report.close()


def test_cli_refuses_bad_arguments(tmp_path, capsys):
    path = _short_flight(tmp_path / "s", POINT_MASS)
    assert _ladder(path, tmp_path / "a", "--seeds", "0") == 2
    assert "--seeds" in capsys.readouterr().err
    assert _ladder(path, tmp_path / "b", "--methods", "propsed") == 2
    assert "did you mean 'proposed'" in capsys.readouterr().err
    assert _ladder(path, tmp_path / "c", "--report", "docx") == 2


@pytest.mark.jsbsim
def test_jsbsim_ladder_last_step_is_harness_run(tmp_path):
    """A 2-step ladder (point mass, JSBSim GHAME3 on a sphere), on two worker processes."""
    path = _short_flight(tmp_path / "s", JSBSIM)
    out = tmp_path / "lad"
    assert _ladder(path, out, "--workers", "2") == 0
    doc = json.loads((out / "ladder.json").read_text())
    steps = doc["steps"]
    assert [s["no_change"] for s in steps] == [False, False, True, True, True, True, True]
    assert steps[0]["runs"][0]["terminal"] != steps[1]["runs"][0]["terminal"]
    _assert_same_run(steps[-1]["runs"][0], _run(path, tmp_path / "run"), "JSBSim last step")
    # The same study in this process (serial executor) writes the same document.
    assert _ladder(path, tmp_path / "serial", "--executor", "serial") == 0
    again = json.loads((tmp_path / "serial" / "ladder.json").read_text())
    assert again["steps"] == doc["steps"] and again["remove_one"] == doc["remove_one"]


@pytest.mark.jsbsim
def test_jsbsim_mismatch_last_step_is_harness_run(tmp_path):
    """The shipped stack, the whole 250 s flight: its last step is `harness run`, bit for bit."""
    path = SCENARIOS / "jsbsim_mismatch.toml"
    out = tmp_path / "lad"
    assert _ladder(path, out, "--methods", "proposed", "--no-remove-one", "--workers", "2") == 0
    doc = json.loads((out / "ladder.json").read_text())
    assert [s["no_change"] for s in doc["steps"]] == [False] * 7
    assert doc["remove_one"] == []
    run_dir = tmp_path / "run"
    main(["run", str(path), "--methods", "proposed", "--out", str(run_dir), "--quiet"])
    want = json.loads((run_dir / "summary.json").read_text())["runs"][0]
    _assert_same_run(doc["steps"][-1]["runs"][0], want, "jsbsim_mismatch last step")
    assert doc["steps"][-1]["runs"][0]["verdict"] == want["verdict"]
