"""JSBSim campaigns (jsbsim_montecarlo.toml): the plant builds and flies in campaign workers,
every case finishes, and every dispersed mismatch key reaches the plant with its drawn value."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from guidance.units import FT_TO_M, IN_TO_M
from harness.config.scenario import load_scenario
from harness.run.campaign import run_campaign
from harness.run.options import ExecutionOptions
from harness.sim import closed_loop

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "jsbsim_montecarlo.toml"

pytestmark = pytest.mark.jsbsim

#: Per dispersed mismatch key, its value as the built aircraft holds it (file units): read
#: back from the JSBSim property tree where the plant writes one, else from the plant's config.
FROM_PLANT = {
    "mismatch.wind_north_mps": lambda p: p.fdm["atmosphere/wind-north-fps"] * FT_TO_M,
    "mismatch.wind_east_mps": lambda p: p.fdm["atmosphere/wind-east-fps"] * FT_TO_M,
    "mismatch.density_gradient_per_km": lambda p: p.fdm["ghame/atmosphere/density-gradient-per-km"],
    "mismatch.density_wave_amplitude": lambda p: p.fdm["ghame/atmosphere/density-wave-amplitude"],
    "mismatch.dcl_drift_per_100s": lambda p: 100.0 * p.fdm["ghame/deviation/dcl-drift-per-s"],
    "mismatch.dcd_drift_per_100s": lambda p: 100.0 * p.fdm["ghame/deviation/dcd-drift-per-s"],
    "mismatch.cg_offset_x_m": lambda p: p.fdm["metrics/aero-rp-x-in"] * IN_TO_M,
    "mismatch.cg_offset_z_m": lambda p: p.fdm["metrics/aero-rp-z-in"] * IN_TO_M,
    "mismatch.inertia_scale": lambda p: p.cfg.inertia_scale,
    "mismatch.elevator_effectiveness": lambda p: p.fdm["ghame/mismatch/elevator-effectiveness"],
    "mismatch.thrust_misalignment_deg": lambda p: math.degrees(
        math.atan2(-p.fdm["external_reactions/thrust/z"], p.fdm["external_reactions/thrust/x"])
    ),
    "mismatch.isp_scale": lambda p: p.fdm["ghame/mismatch/isp-scale"],
}
#: The sensor biases reach the sensor model: index into its bias vector, scale to file units.
FROM_SENSORS = {
    "mismatch.sensor_bias_h_m": (0, 1.0),
    "mismatch.sensor_bias_v_mps": (1, 1.0),
    "mismatch.sensor_bias_q_kpa": (6, 1e-3),
}


def test_small_jsbsim_campaign_completes_on_two_workers(tmp_path):
    scenario = load_scenario(SCENARIO)
    summary = run_campaign(
        scenario, tmp_path, options=ExecutionOptions(workers=2), samples=10,
        methods=["proposed"],
    )  # fmt: skip
    assert summary["complete"], f"expected all 10 cases done, got {summary['n_cases_done']}"
    s = summary["methods"]["proposed"]
    assert s["n_cases"] == 10 and s["n_ok"] == 10, (
        f"expected 10 ok cases, got {s['n_ok']} ok, failed {s['failed_case_ids']}"
    )
    rows = [json.loads(line) for line in (tmp_path / "manifest.jsonl").open()]
    assert len(rows) == 10 and len({r["pid"] for r in rows} - {None}) >= 1
    assert all(r["rows"][0]["alpha_tracking_rms_deg"] > 0 for r in rows), (
        "expected the JSBSim plant's alpha tracking in every case"
    )


def test_every_dispersed_mismatch_key_reaches_the_plant(tmp_path, monkeypatch):
    """Three cases, serial: each built aircraft (and its sensors) holds the case's drawn value
    of every dispersed mismatch key, read back from the plant, not from the scenario."""
    scenario = load_scenario(SCENARIO)
    dispersed = {d.key for d in scenario.campaign.dispersions if d.key.startswith("mismatch.")}
    assert dispersed == set(FROM_PLANT) | set(FROM_SENSORS), (
        f"expected this test to read back every dispersed mismatch key, "
        f"missing {sorted(dispersed - set(FROM_PLANT) - set(FROM_SENSORS))}"
    )
    seen: dict[int, dict[str, float]] = {}  # by case seed
    real_plant, real_sensors = closed_loop.make_plant, closed_loop.Sensors

    def make_plant(case, *args, **kwargs):  # the run builds its plant, then its sensors
        plant = real_plant(case, *args, **kwargs)
        seen[case.seed] = {k: read(plant) for k, read in FROM_PLANT.items()}
        seen[-1] = seen[case.seed]  # the case whose sensors come next
        return plant

    class Sensors(real_sensors):
        def __init__(self, config, rng, mismatch, *args, **kwargs):
            super().__init__(config, rng, mismatch, *args, **kwargs)
            for key, (i, scale) in FROM_SENSORS.items():
                seen[-1][key] = float(np.asarray(mismatch.bias)[i]) * scale

    monkeypatch.setattr(closed_loop, "make_plant", make_plant)
    monkeypatch.setattr(closed_loop, "Sensors", Sensors)
    run_campaign(
        scenario, tmp_path, options=ExecutionOptions(executor="serial"), samples=3,
        methods=["proposed"],
    )  # fmt: skip
    cases = pd.read_csv(tmp_path / "cases.csv")
    seen.pop(-1, None)
    assert sorted(seen) == sorted(cases.seed.tolist()), "expected one plant per case"
    for _, case in cases.iterrows():
        got = seen[int(case.seed)]
        for key in sorted(dispersed):
            np.testing.assert_allclose(
                got[key], case[key], rtol=1e-9, atol=1e-12,
                err_msg=f"case {case.case_id}: {key}: plant {got[key]}, drawn {case[key]}",
            )  # fmt: skip
