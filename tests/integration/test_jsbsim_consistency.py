"""The consistency configuration: the JSBSim plant agrees with the point-mass plant.

GHAME3 polar for lift and drag, the non-rotating spherical Earth with GM/r^2 gravity, the same
US76 density (the plant writes the harness's), no engine lag, a fast alpha loop (8 rad/s), the
Table 2 deviations on both plants; the reference open loop replayed on each, sensors off.

Residual sources, all small: the alpha loop lags each 1 s command step (RMS ~0.001 deg), JSBSim
integrates with Adams-Bashforth / Euler at 100 Hz against RK4 at 10 Hz, the tank lags the fuel
flow by one frame (~1.7 kg at the start), JSBSim's USSA1976 speed of sound (Mach) differs from
the harness's by ~2e-6, and the 6-DoF vehicle flies its pitch rotation. Measured (JSBSim 1.3.3,
code of 068b5a9; docs/results/cadac_ghame6.md): |dh| 1.87 m, |dV| 0.212 m/s, |dgamma| 0.0019 deg,
|dm| 0.0021 %. The tolerances (10 m, 1 m/s,
0.01 deg, 0.01 %) are the error budget of those residual sources, a tenth of the issue's example
(100 m, 5 m/s, 0.1 deg, 0.5 %): any wiring error (a unit, a frame, a sign) shows at the 100 m
level, so a later difference on the full plant comes from the mismatch, not the wiring.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from harness.config.scenario import scenario_from_dict
from harness.run.single import prepare
from harness.sim.closed_loop import run_method

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

pytestmark = pytest.mark.jsbsim
CONSISTENCY = {
    "type": "jsbsim",
    "aero_deck": "ghame3",
    "earth": "spherical_fixed",
    "engine_tau_s": 0.0,
    "autopilot_bandwidth_radps": 8.0,
}
TOL = {"h_m": 10.0, "v_mps": 1.0, "gamma_deg": 0.01, "m_pct": 0.01}


@pytest.fixture(scope="module")
def histories():
    _, model, ref = prepare(SCENARIOS / "paper_comparison.toml")
    out = {}
    for plant in (CONSISTENCY, {"type": "point_mass"}):
        data = tomllib.loads((SCENARIOS / "paper_comparison.toml").read_text())
        data["plant"] = plant
        data["sensors"] = {"enabled": False}
        s = scenario_from_dict(data, SCENARIOS / "consistency.toml")
        r = run_method("open_loop", s, model, ref, np.random.default_rng(s.seed))
        assert r.status == "ok", (
            f"{plant['type']}: expected the open loop to finish, got {r.reason}"
        )
        out[plant["type"]] = (np.array(r.x), r)
    return out


def test_open_loop_replay_agrees_along_the_whole_trajectory(histories):
    xj, _ = histories["jsbsim"]
    xp, _ = histories["point_mass"]
    assert xj.shape == xp.shape == (251, 4)
    dx = np.abs(xj - xp)
    got = {
        "h_m": dx[:, 0].max(),
        "v_mps": dx[:, 1].max(),
        "gamma_deg": np.degrees(dx[:, 2].max()),
        "m_pct": 100.0 * (dx[:, 3] / xp[:, 3]).max(),
    }
    for key, tol in TOL.items():
        assert got[key] < tol, f"max |d{key}| over the flight: expected < {tol}, got {got[key]:.4g}"


def test_dynamic_pressure_and_tracking_agree(histories):
    _, rj = histories["jsbsim"]
    _, rp = histories["point_mass"]
    np.testing.assert_allclose(
        rj.q_max_pa, rp.q_max_pa, rtol=2e-3, err_msg="q_max: JSBSim vs point mass"
    )
    rms = rj.plant_summary["alpha_tracking_rms_deg"]
    assert rms < 0.01, f"expected near-ideal alpha tracking (RMS < 0.01 deg), got {rms:.4f}"
