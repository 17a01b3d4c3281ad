"""Studies search against the requirement asked for (``--requirement``), and name their set."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from harness.config.scenario import load_scenario
from harness.results.verdict import requirement_robustness
from harness.run.options import ExecutionOptions
from harness.studies.engine import Evaluation, Evaluator, StudyError

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
SERIAL = ExecutionOptions(executor="serial")


def _scenario(tmp_path: Path, body: str = ""):
    path = tmp_path / "s.toml"
    head = 'name = "s"\nseed = 2023\nmethods = ["open_loop"]\n'
    path.write_text(head + f'[reference]\nfile = "{REFERENCE}"\n' + textwrap.dedent(body))
    return load_scenario(path)


USER = """
[requirements.late_alpha]
formula = "always[30:240] (alpha_deg <= 30)"
scale = 30
"""


def test_the_least_robustness_over_the_ids_asked_for():
    row = {
        "status": "ok",
        "requirements": {"a": {"robustness": 0.4}, "b": {"robustness": -0.2}, "c": {}},
    }
    assert requirement_robustness(row, ["a"]) == (0.4, "a")
    assert requirement_robustness(row, ["a", "b"]) == (-0.2, "b")
    assert requirement_robustness(row, ["c"]) == (-1000.0, "failed"), "missing is never a pass"
    assert requirement_robustness({"status": "failed"}, ["a"])[1] == "failed"


def test_an_unknown_requirement_id_is_refused_naming_the_set(tmp_path):
    sc = _scenario(tmp_path, USER)
    with pytest.raises(StudyError, match=r"--requirement: no requirement nope .*late_alpha"):
        Evaluator(sc, tmp_path / "o", {"kind": "t", "requirements": ["nope"]}, options=SERIAL)


def test_a_study_judges_by_the_requirement_asked_for_and_names_its_set(tmp_path):
    """open_loop misses Table 1 on (52) but holds alpha <= 30 deg: judged on late_alpha alone
    it passes, on the default set it fails; study.json names the set used."""
    sc = _scenario(tmp_path, USER)
    only = Evaluator(
        sc, tmp_path / "a", {"kind": "t", "requirements": ["late_alpha"]}, options=SERIAL
    )
    every = Evaluator(sc, tmp_path / "b", {"kind": "t"}, options=SERIAL)
    ev = Evaluation.of({"deviations.drho": 0.1}, 2023, "open_loop")
    (o1,), (o2,) = only.evaluate([ev]), every.evaluate([ev])
    assert o1.binding == "late_alpha" and o1.passed, o1
    assert not o2.passed and o2.binding != "late_alpha", o2
    assert 0.0 < o1.robustness < 1.0, "alpha stays positive and under 30 deg"
    saved = json.loads((tmp_path / "a" / "study.json").read_text())
    assert saved["requirement_set"] == ["late_alpha"]
    saved = json.loads((tmp_path / "b" / "study.json").read_text())
    assert "dh_m" in saved["requirement_set"] and "late_alpha" in saved["requirement_set"]
    assert "ekf_dcl_clip" not in saved["requirement_set"], "warn-severity ones are not searched"
