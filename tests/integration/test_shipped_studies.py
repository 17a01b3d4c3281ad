"""The shipped margin scenarios run: each one's study, cut to one axis and a coarse tolerance.

The full studies are CLI runs (docs/guide/studies.md); here every shipped `[margin]`
file is loaded as users load it and one of its axes is searched end to end through the campaign
engine, so a broken axis, key or plant setting in a shipped file fails a test.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from harness.config.scenario import load_scenario
from harness.run.options import ExecutionOptions
from harness.studies.margin import run_margin

ROOT = Path(__file__).resolve().parents[2]
SERIAL = ExecutionOptions(executor="serial")


def _one_axis(name: str, axis: str, tolerance: float):
    scenario = load_scenario(ROOT / "scenarios" / name)
    params = dict(scenario.margin)[axis]
    cut = dict(params, tolerance=tolerance)
    return dataclasses.replace(scenario, margin=((axis, tuple(cut.items())),)), dict(params)


def _check(doc: dict, axis: str, params: dict, tolerance: float) -> dict:
    assert doc["kind"] == "margin"
    (row,) = doc["axes"]
    assert row["key"] == axis and row["method"] == "proposed"
    assert row["toward"] == params["toward"]
    if row["first_fail"] is not None:
        gap = abs(row["first_fail"] - row["last_pass"])
        assert gap <= tolerance + 1e-12, f"expected a bracket <= {tolerance}, got {gap}"
        assert row["reason"], "a failing value records its reason"
    return row


def test_paper_margins_drho_axis_brackets_the_q_limit(tmp_path):
    # drho: q grows as (1 + drho) * ~125 kPa, so proposed must fail on q before +0.5.
    tol = 0.05
    scenario, params = _one_axis("paper_margins.toml", "deviations.drho", tol)
    run_margin(scenario, tmp_path, methods=["proposed"], seeds=1, options=SERIAL)
    row = _check(json.loads((tmp_path / "margin.json").read_text()), "deviations.drho", params, tol)
    assert row["first_fail"] is not None and row["binding"] == "q_max_kpa", row
    assert 0.1 <= row["last_pass"] <= 0.25, f"expected the q margin near drho 0.2, got {row}"


@pytest.mark.jsbsim
def test_jsbsim_margins_scenario_flies_an_axis(tmp_path):
    tol = 40.0  # coarse: wind_north over its whole 80 m/s range in two or three values
    scenario, params = _one_axis("jsbsim_margins.toml", "mismatch.wind_north_mps", tol)
    run_margin(scenario, tmp_path, methods=["proposed"], seeds=1, options=SERIAL)
    _check(
        json.loads((tmp_path / "margin.json").read_text()), "mismatch.wind_north_mps", params, tol
    )
