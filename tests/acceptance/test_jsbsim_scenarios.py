"""Acceptance on the JSBSim plant: `proposed` meets Table 1 on jsbsim_nominal.toml and
jsbsim_mismatch.toml; on the mismatch stack the open loop does not.

The thresholds are the paper's requirements (Table 1), not today's numbers.
"""

from pathlib import Path

import numpy as np
import pytest

from harness.run.single import prepare
from harness.sim.closed_loop import run_method

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

pytestmark = pytest.mark.jsbsim


def fly(name: str, method: str) -> tuple[dict, object]:
    return _fly(name, method)[:2]


def _fly(name: str, method: str):
    scenario, model, ref = prepare(SCENARIOS / f"{name}.toml")
    result = run_method(method, scenario, model, ref, np.random.default_rng(scenario.seed))
    return result.summary(scenario.bounds), scenario.bounds, result


@pytest.mark.parametrize("name", ["jsbsim_nominal", "jsbsim_mismatch"])
def test_proposed_meets_table1(name, meets_table1):
    r, b, result = _fly(name, "proposed")
    meets_table1(r, b, f"{name} proposed")
    for key in ("alpha_tracking_rms_deg", "elevator_max_deg"):
        assert key in r, f"{name}: expected {key} in the summary, got {sorted(r)}"
    assert r["elevator_max_deg"] <= 20.0 + 1e-9, "elevator beyond its stop"
    hist = result.to_pandas()
    for col in ("alpha_true_deg", "alpha_error_deg", "elevator_deg"):
        assert col in hist and hist[col].notna().all(), f"{name}: expected history column {col}"
    assert hist["elevator_deg"].abs().max() <= 20.0 + 1e-9, "elevator history beyond its stop"
    np.testing.assert_allclose(
        (hist["alpha_true_deg"] + hist["alpha_error_deg"]).to_numpy()[1:],
        hist["alpha_deg"].to_numpy()[:-1],
        atol=1e-9,
        err_msg="alpha error must be the command of the last interval minus the alpha flown",
    )


def test_open_loop_misses_table1_on_the_mismatch_stack():
    r, _ = fly("jsbsim_mismatch", "open_loop")
    assert r["status"] == "ok", f"expected the open loop to finish, got {r['reason']}"
    assert not r["within_bounds"], f"expected open loop outside Table 1, got {r['terminal']}"
