"""Acceptance on the JSBSim plant: `proposed` meets Table 1 on jsbsim_nominal.toml and
jsbsim_mismatch.toml; on the mismatch stack the open loop does not. On jsbsim_gust_recovery.toml
every law meets its ``[expect]``, the recovery requirement's robustness is the one computed by
hand from the history, and the gust shows in the dynamic pressure flown.

The thresholds are the paper's requirements (Table 1), not today's numbers.
"""

from pathlib import Path

import numpy as np
import pytest

from guidance.atmosphere import us76_density_sound
from harness.results.contract import record_expectation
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


# --------------------------------------------------------------------------------------------
# jsbsim_gust_recovery: a 30 m/s headwind 1 - cos gust at t = 100 s (2 s up, 12 s held, 2 s down)
# --------------------------------------------------------------------------------------------

GUST_HEADWIND_MPS, GUST_TIMES_S = 30.0, (100.0, 2.0, 12.0, 2.0)


@pytest.fixture(scope="module")
def gust_runs():
    scenario, model, ref = prepare(SCENARIOS / "jsbsim_gust_recovery.toml")
    runs = {}
    for method in scenario.methods:
        result = run_method(method, scenario, model, ref, np.random.default_rng(scenario.seed))
        entry = record_expectation(result.summary(scenario.bounds), scenario.expect.of(method))
        runs[method] = (entry, result)
    return scenario, runs


def test_gust_recovery_every_law_meets_its_expectation(gust_runs):
    """The verdicts the scenario's [expect] records; recovery robustness by hand from the
    history: min over the samples 120 <= t <= 250 s of (50 - |h - h_ref|) / 50."""
    scenario, runs = gust_runs
    missed = {m: (e["verdict"], e["expect"]) for m, (e, _) in runs.items()}
    missed = {m: v for m, v in missed.items() if not runs[m][0]["meets_expectation"]}
    assert not missed, (
        f"expected every law to meet its [expect], missed (verdict, expect): {missed}"
    )
    for method, (entry, result) in runs.items():
        sig = result.signal_history()
        t = sig["t_s"]
        assert t[-1] == 250.0, f"{method}: expected the final instant at 250 s, got {t[-1]}"
        window = (t >= 120.0) & (t <= 250.0)
        want = np.min(50.0 - np.abs(sig["h_m"] - sig["h_ref_m"])[window]) / 50.0
        got = entry["requirements"]["recovery_after_gust"]["robustness"]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=f"{method} recovery")
    recovered = {
        m: e["requirements"]["recovery_after_gust"]["satisfied"] for m, (e, _) in runs.items()
    }
    want = {m: m not in ("open_loop", "mpsp") for m in runs}
    assert recovered == want, f"recovery satisfied: expected {want}, got {recovered}"


def test_the_gust_flies_in_the_closed_loop(gust_runs):
    """The dynamic pressure flown over q_US76 = rho_US76(h) (1 + drho) v^2 / 2 at the truth
    state is 1 + f(t - 100 s) ((1 + V_w cos(gamma) / v)^2 - 1): the air speed is the ground
    speed plus the headwind, scaled by the 1 - cos factor f (JSBSim's USSA1976 is the harness's
    to 4e-6; 5e-4 allows the frame's lag at the ramps, against a 2.9 % effect)."""
    scenario, runs = gust_runs
    hist = runs["proposed"][1].to_pandas()
    t, h, v = hist["t_s"].to_numpy(), hist["h_m"].to_numpy(), hist["v_mps"].to_numpy()
    rho = np.array([us76_density_sound(x)[0] for x in h]) * (1.0 + scenario.deviations.drho)
    ratio = hist["q_kpa"].to_numpy() * 1e3 / (0.5 * rho * v**2) - 1.0
    t0, rise, hold, fall = GUST_TIMES_S
    s = t - t0
    f = np.select(
        [
            (s >= 0) & (s <= rise),
            (s > rise) & (s <= rise + hold),
            (s > rise + hold) & (s <= rise + hold + fall),
        ],
        [
            0.5 * (1 - np.cos(np.pi * s / rise)),
            1.0,
            0.5 * (1 + np.cos(np.pi * (s - rise - hold) / fall)),
        ],
        0.0,
    )
    cos_gamma = np.cos(np.radians(hist["gamma_deg"].to_numpy()))
    want = f * ((1.0 + GUST_HEADWIND_MPS * cos_gamma / v) ** 2 - 1.0)
    np.testing.assert_allclose(ratio, want, rtol=0, atol=5e-4, err_msg="q flown / q_US76 - 1")
    assert want.max() > 0.028, f"expected a ~2.9 % rise in q during the gust, got {want.max()}"
