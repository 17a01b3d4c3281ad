"""Acceptance: the q path constraint of ``proposed_q`` (scenarios/paper_dense_air.toml).

In air 25 % denser than the model, tracking the 125 kPa-peak reference gives ~156 kPa: the
tracking law breaks Table 1's 150 kPa, the law with the q rows must hold it and still meet the
terminal tolerances. On paper_comparison, where q stays near 138 kPa, the rows never bind and
``proposed_q`` must fly exactly what ``proposed`` flies.
"""

from pathlib import Path

import numpy as np
import pytest

from harness.run.single import prepare
from harness.sim.closed_loop import run_method

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _runs(name, methods):
    scenario, model, ref = prepare(SCENARIOS / f"{name}.toml")
    out = {}
    for m in methods:
        out[m] = run_method(m, scenario, model, ref, np.random.default_rng(scenario.seed))
    return scenario, out


@pytest.fixture(scope="module")
def dense():
    return _runs("paper_dense_air", ("proposed", "proposed_q"))


def test_proposed_breaks_q_in_dense_air(dense):
    scenario, runs = dense
    r = runs["proposed"].summary(scenario.bounds)
    limit = scenario.bounds.q_max_pa / 1000.0
    assert r["status"] == "ok", r["reason"]
    assert r["q_max_kpa"] > limit, f"expected q_max > {limit} kPa, got {r['q_max_kpa']:.1f}"
    assert not r["within_bounds"]


def test_proposed_q_holds_q_and_the_terminal_tolerances(dense):
    scenario, runs = dense
    b = scenario.bounds
    r = runs["proposed_q"].summary(b)
    assert r["status"] == "ok", r["reason"]
    t = r["terminal"]
    assert r["q_max_kpa"] <= b.q_max_pa / 1000.0, f"expected q <= 150 kPa, got {r['q_max_kpa']}"
    assert abs(t["dh_m"]) <= b.dh_m, f"expected |dh| <= {b.dh_m} m, got {t['dh_m']:.2f}"
    assert abs(t["dv_mps"]) <= b.dv_mps, f"expected |dv| <= {b.dv_mps} m/s, got {t['dv_mps']:.2f}"
    assert abs(np.radians(t["dgamma_deg"])) <= b.dgamma_rad, f"dgamma {t['dgamma_deg']:.3f} deg"
    assert r["violations"]["commanded"] == {"alpha": 0, "throttle": 0, "alpha_rate": 0}, r
    assert r["within_bounds"]
    assert r["q_slack_steps"] == 0, f"expected the q rows never softened, got {r['q_slack_steps']}"


def test_proposed_q_is_proposed_where_q_does_not_bind():
    scenario, runs = _runs("paper_comparison", ("proposed", "proposed_q"))
    a, b = runs["proposed"].to_pandas(), runs["proposed_q"].to_pandas()
    assert a["q_kpa"].max() < 148.0, "the comparison needs q below the 148 kPa the rows hold"
    for col in ("h_m", "v_mps", "gamma_deg", "alpha_cmd_deg", "throttle_cmd", "q_kpa"):
        np.testing.assert_allclose(
            b[col], a[col], rtol=1e-9, atol=1e-9, err_msg=f"{col}: proposed_q vs proposed"
        )
