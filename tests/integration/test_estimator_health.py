"""Estimator health in closed loop: steps at the beta clip, NEES on the point-mass plant, and
beta_error against the effective truth (or none) on the JSBSim plant."""

from __future__ import annotations

import copy
import logging
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from harness.config.scenario import scenario_from_dict
from harness.run.single import prepare
from harness.sim.closed_loop import NEES_BAND_95, run_method
from harness.sim.plants import make_plant

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_comparison.toml"


@pytest.fixture(scope="module")
def loaded():
    return prepare(SCENARIO)


def _variant(scenario, **tables):
    data = copy.deepcopy(scenario.to_dict())
    for table, values in tables.items():
        data[table].update(values)
    return scenario_from_dict(data, SCENARIO)


def test_nees_band_is_the_chi_square_95_percent_band_of_4_dof():
    np.testing.assert_allclose(
        NEES_BAND_95, stats.chi2.ppf([0.025, 0.975], df=4), rtol=0, atol=1e-4
    )


def test_a_deviation_beyond_the_clip_is_counted_and_warned(loaded, caplog):
    scenario, model, ref = loaded
    # drag 70 % above the model: the filter's dcd runs into the 0.5 clip and sits there
    s = _variant(scenario, deviations={"dcd": 0.7})
    with caplog.at_level(logging.WARNING, logger="harness.sim.closed_loop"):
        r = run_method("proposed", s, model, ref, np.random.default_rng(s.seed))
    assert r.status == "ok", r.reason
    entry = r.summary(s.bounds)
    clipped = entry["beta_clipped_steps"]
    beta = np.array(r.beta_hat)
    # independent count from the history: steps whose estimate equals the clip
    at_clip = int(np.sum(np.isclose(np.abs(beta[:, 3]), 0.5, rtol=0, atol=1e-12)))
    assert clipped["dcd"] == at_clip, f"expected {at_clip} dcd steps at the clip, got {clipped}"
    assert clipped["dcd"] > 100, f"expected dcd at the clip for most of the flight: {clipped}"
    assert clipped["drho"] == 0, f"drho should not reach the clip: {clipped}"
    assert any(f"dcd {at_clip}" in m and "clip" in m for m in caplog.messages), caplog.messages
    # the limit is a scenario key: at 0.9 the filter is free to find 0.7 (its first updates
    # overshoot to about 0.87, linearised around beta = 0, then it settles)
    s9 = _variant(scenario, deviations={"dcd": 0.7}, ekf={"beta_limit": 0.9})
    r9 = run_method("proposed", s9, model, ref, np.random.default_rng(s9.seed)).summary(s9.bounds)
    assert r9["beta_clipped_steps"]["dcd"] < 10, r9["beta_clipped_steps"]
    assert abs(r9["beta_error"]["dcd"]) < 0.05, f"expected dcd found: {r9['beta_error']}"


def test_nees_history_is_the_filters_error_against_its_covariance(loaded):
    scenario, model, ref = loaded
    r = run_method("proposed", scenario, model, ref, np.random.default_rng(scenario.seed))
    entry = r.summary(scenario.bounds)
    hist = r.to_pandas()
    assert "beta_nees" in hist and len(hist) == 250
    # last step, recomputed from the recorded estimate and 1-sigma: the covariance's diagonal
    # part bounds the NEES from neither side, but with the estimate inside the clip the
    # per-axis terms must be of the recorded sizes
    err = np.array(r.beta_hat[-1]) - np.array([0.1, -0.05, -0.1, 0.1])
    diag_nees = float(np.sum((err / np.array(r.beta_std[-1])) ** 2))
    assert 0.0 < hist.beta_nees.iloc[-1] < 50.0 * max(diag_nees, 1.0)
    np.testing.assert_allclose(entry["beta_nees_mean"], hist.beta_nees.mean(), rtol=1e-12)
    assert entry["beta_nees_band_95"] == list(NEES_BAND_95)


@pytest.mark.jsbsim
def test_effective_truth_on_jsbsim_follows_density_and_drifts(loaded):
    scenario, model, ref = loaded
    data = copy.deepcopy(scenario.to_dict())
    data["plant"].update({"type": "jsbsim", "aero_deck": "ghame3"})
    data["mismatch"].update({"density_gradient_per_km": 0.02, "dcl_drift_per_100s": 0.05})
    data["sensors"]["enabled"] = False
    s = scenario_from_dict(data, SCENARIO)
    x0, u0 = ref.state_at(0.0), ref.control_at(0.5)
    p = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    p.command(u0, 1.0)
    for _ in range(20):
        p.advance(1.0)
    eff = p.effective_beta()  # over the 20th second, the command held since the start
    row = p.step_row()
    dh_km = (p.state[0] - x0[0]) / 1000.0
    assert abs(dh_km) > 0.05, "the test needs an altitude change"
    # JSBSim's USSA1976 density times the aircraft's factor, against the guidance model's: the
    # two implementations differ by <= 3.9e-6 relative at 11-25 km
    # (docs/method/jsbsim-plant.md, *Atmosphere*); the step's mean altitude is within its
    # climb of the end's
    climb_km = abs(p.state[1] * math.sin(p.state[2])) / 1000.0
    np.testing.assert_allclose(
        eff[0], 0.1 + 0.02 * dh_km, rtol=0, atol=1.1 * 4e-6 + 0.02 * climb_km, err_msg="drho"
    )
    # dcl(t) at the step's middle (t = 19.5 s), moved by the alpha flown off the command
    c = model.coefficients(row["mach_flown"], math.degrees(u0[0]), 1.0)
    rel_alpha = c[6] * (row["alpha_flown_deg"] - math.degrees(u0[0]))
    rel_alpha /= c[8] + c[6] * math.degrees(u0[0])
    want = (1 - 0.1 + 0.05 * 19.5 / 100.0) * (1 + rel_alpha) - 1
    np.testing.assert_allclose(eff[2], want, rtol=0, atol=1e-4, err_msg="dcl(t)")
    # GHAME6 deck: the effective truth too, now (tests/integration/test_effective_truth.py)
    data["plant"]["aero_deck"] = "ghame6"
    s6 = scenario_from_dict(data, SCENARIO)
    r = run_method("proposed", s6, model, ref, np.random.default_rng(0))
    entry = r.summary(s6.bounds)
    assert entry["beta_truth"] == "effective" and entry["beta_error"] is not None, entry
    assert np.isfinite(entry["beta_nees_mean"]) and not math.isnan(entry["beta_estimate"]["drho"])


@pytest.mark.jsbsim
def test_report_says_none_for_no_truth_and_warns_about_the_clip(loaded, tmp_path):
    """A failed JSBSim run (no effective truth over its unfinished last step): the report's
    truth column says none; drag 70 % above the model on the point-mass plant: the report warns
    that the estimate sat at the clip."""
    from harness.run.single import run_and_store
    from reports.build import write_report

    scenario, model, ref = loaded
    data = copy.deepcopy(scenario.to_dict())
    data["plant"]["type"] = "jsbsim"
    data["mismatch"]["cg_offset_x_m"] = -2.0  # the CG 2 m aft: departs at about 21 s
    run_and_store(scenario_from_dict(data, SCENARIO), model, ref, tmp_path / "j", ("proposed",))
    html = write_report([tmp_path / "j"], tmp_path / "j" / "r", formats=("html",), phone=False)[
        "html"
    ]
    text = html.read_text()
    assert ">none<" in text, "expected the truth column to say none"
    s = _variant(scenario, deviations={"dcd": 0.7})
    run_and_store(s, model, ref, tmp_path / "c", ("proposed",))
    html = write_report([tmp_path / "c"], tmp_path / "c" / "r", formats=("html",))["html"]
    text = html.read_text()
    assert "sat at its clip" in text and "dcd" in text, "expected the clip warning"
    assert "mean NEES" in text, "expected the NEES line on the point-mass plant"
