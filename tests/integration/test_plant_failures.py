"""Physical failure detection in both plants (issue 9, section 6): ground impact, departure, the
order of reasons, a scenario that cannot be trimmed, and the elevator-saturation fraction.

Each flight is short (a few seconds) except where the failure itself is what is flown.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from guidance.atmosphere import G0_MPS2, us76_density_sound
from guidance.errors import EnvelopeError
from harness.config.scenario import load_scenario, scenario_from_dict
from harness.errors import PlantFailure
from harness.run.single import prepare
from harness.sim.closed_loop import failure_reason, run_method
from harness.sim.plants import jsbsim_config, make_plant
from harness.sim.plants.point_mass import PointMassPlant, PointMassPlantConfig

ROOT = Path(__file__).resolve().parents[2]
SCENARIO_DIR = ROOT / "scenarios"
REFERENCE = SCENARIO_DIR / "paper_reference.csv"
IMPACT = re.compile(r"^ground impact at t = (\d+\.\d+) s$")
DEPARTURE = re.compile(r"^departure at t = (\d+\.\d+) s: ")
BALLISTIC = (0.0, -1.0, -1.0, -1.0)  # no thrust, lift or drag: only gravity acts
# A steep dive near the ground: 500 m, 400 m/s, 30 deg down.
H0_M, V0_MPS, GAMMA0_RAD = 500.0, 400.0, math.radians(-30.0)


@pytest.fixture(scope="module")
def loaded():
    _, model, ref = prepare(SCENARIO_DIR / "paper_comparison.toml")
    return model, ref


def _scenario(data: dict):
    base = {"reference": {"file": "paper_reference.csv"}, "sensors": {"enabled": False}}
    return scenario_from_dict({**base, **data}, SCENARIO_DIR / "test_failures.toml")


def _ballistic_h(t_s: float) -> float:
    """Altitude of a body under gravity alone (flat Earth: the dive covers < 1 km, so the
    curvature drop x^2 / 2R is < 0.1 m)."""
    return H0_M + V0_MPS * math.sin(GAMMA0_RAD) * t_s - 0.5 * G0_MPS2 * t_s**2


def _dive_start(ref) -> tuple[np.ndarray, np.ndarray]:
    x0 = np.array([H0_M, V0_MPS, GAMMA0_RAD, ref.state_at(0.0)[3]])
    return x0, np.array([ref.control_at(0.5)[0], 0.0])


def _fly(plant, u: np.ndarray, seconds: int) -> None:
    for _ in range(seconds):
        plant.command(u, 1.0)
        plant.advance(1.0)


# --------------------------------------------------------------------------------------------
# ground impact
# --------------------------------------------------------------------------------------------


def test_point_mass_ground_impact_at_the_ballistic_time(loaded):
    """h0 + v0 sin(gamma0) t - g t^2 / 2 = 0 at t = 2.363 s; the reason gives it to 0.01 s
    (rounding 0.005 s, the linear interpolation over the 0.1 s step g dt^2 / 8 / 210 m/s)."""
    model, ref = loaded
    x0, u0 = _dive_start(ref)
    cfg = PointMassPlantConfig(beta=BALLISTIC, rk4_step_s=0.1)
    plant = PointMassPlant(cfg, model, x0, u0, _scenario({}).bounds)
    with pytest.raises(PlantFailure, match=IMPACT.pattern) as info:
        _fly(plant, u0, 5)
    vz = V0_MPS * math.sin(GAMMA0_RAD)
    want = (vz + math.sqrt(vz**2 + 2.0 * G0_MPS2 * H0_M)) / G0_MPS2
    got = float(IMPACT.match(str(info.value)).group(1))
    np.testing.assert_allclose(got, want, atol=0.01, err_msg="ground impact time [s]")


@pytest.mark.jsbsim
def test_jsbsim_ground_impact_when_the_belly_touches(loaded):
    """The same dive on the JSBSim aircraft (sphere, no rotation): the impact is the first
    step with a force on a belly contact (ghame.xml, 3 m below the CG), at the time the lowest
    contact of the ballistic CG path, pitched at gamma + alpha, reaches the ground; within
    the 0.01 s step plus rounding."""
    model, ref = loaded
    x0, u0 = _dive_start(ref)
    s = _scenario({"plant": {"type": "jsbsim", "earth": "spherical_fixed"}})
    cfg = dataclasses.replace(jsbsim_config(s), beta=BALLISTIC)
    from harness.sim.plants.jsbsim_plant import JsbsimPlant

    plant = JsbsimPlant(cfg, model, x0, u0, s.bounds, np.random.default_rng(0))
    # contacts, body axes (x forward, z down) from the structural frame (x aft, z up; CG at 0)
    tree = ET.parse(ROOT / "aircraft" / "ghame" / "ghame.xml")
    body = [
        (-float(c.find("location/x").text), -float(c.find("location/z").text))
        for c in tree.iter("contact")
    ]
    alpha = u0[0]

    def clearance(t: float) -> float:
        gamma = math.atan2(
            V0_MPS * math.sin(GAMMA0_RAD) - G0_MPS2 * t, V0_MPS * math.cos(GAMMA0_RAD)
        )
        theta = gamma + alpha
        depth = max(-xb * math.sin(theta) + zb * math.cos(theta) for xb, zb in body)
        return _ballistic_h(t) - depth

    lo, hi = 0.0, 3.0
    for _ in range(60):
        lo, hi = (lo, (lo + hi) / 2) if clearance((lo + hi) / 2) <= 0 else ((lo + hi) / 2, hi)
    with pytest.raises(PlantFailure, match=IMPACT.pattern) as info:
        _fly(plant, u0, 5)
    got = float(IMPACT.match(str(info.value)).group(1))
    np.testing.assert_allclose(got, lo, atol=0.015, err_msg="belly-contact time [s]")


def test_a_run_into_the_ground_ends_with_the_plants_reason(loaded):
    """Point mass, 90 % of the lift and density gone, open loop: the vehicle falls from 20 km
    and the run ends at the ground, at the time the last recorded state extrapolates to
    (h / descent rate, within 0.05 s: gravity over the < 1 s left)."""
    model, ref = loaded
    s = _scenario({"deviations": {"drho": -0.9, "dcl": -0.9}})
    r = run_method("open_loop", s, model, ref, np.random.default_rng(0))
    assert r.status == "failed", f"expected a failed run, got {r.status}"
    assert r.reason.startswith("plant: ground impact at t = "), f"got {r.reason!r}"
    got = float(IMPACT.match(r.reason.removeprefix("plant: ")).group(1))
    h, _, gamma, _ = r.x[-1]
    v = r.x[-1][1]
    want = r.t_s[-1] + h / (-v * math.sin(gamma))
    assert r.t_s[-1] < got <= r.t_s[-1] + 1.0, f"impact {got} s outside the last step"
    np.testing.assert_allclose(got, want, atol=0.05, err_msg="impact time [s]")


# --------------------------------------------------------------------------------------------
# departure
# --------------------------------------------------------------------------------------------


@pytest.mark.jsbsim
def test_departure_is_latched_at_the_first_step_past_a_limit(loaded):
    """CG 2 m aft, alpha commanded to Table 1's 21 deg: the aircraft pitches past 40 deg in
    about 3 s. The plant's time (latched inside the aircraft, read per guidance step) is the
    first JSBSim step at which |alpha| > 40 deg or a body rate > 180 deg/s, found here by
    stepping JSBSim and checking every step in Python: within one step (the latch sees the
    previous frame's state)."""
    from harness.sim.plants.jsbsim_plant import DEPARTURE_ALPHA_DEG, DEPARTURE_RATE_DPS

    model, ref = loaded
    s = _scenario({"plant": {"type": "jsbsim"}, "mismatch": {"cg_offset_x_m": -2.0}})
    x0, u0 = ref.state_at(0.0), ref.control_at(0.5)
    u = np.array([math.radians(21.0), u0[1]])
    a = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    with pytest.raises(PlantFailure, match=DEPARTURE.pattern) as info:
        _fly(a, u, 10)
    t_plant = float(DEPARTURE.match(str(info.value)).group(1))

    b = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    t_check = None
    for k in range(1000):
        if k % 100 == 0:
            b.command(u, 1.0)
        assert b.fdm.run()
        alpha = abs(math.degrees(b._alpha.get_double_value()))
        rate = max(abs(math.degrees(n.get_double_value())) for n in (b._p, b._q, b._r))
        if alpha > DEPARTURE_ALPHA_DEG or rate > DEPARTURE_RATE_DPS:
            t_check = (k + 1) * b.dt_s
            break
    assert t_check is not None, "expected the CG-aft aircraft to depart within 10 s"
    assert 1.0 < t_check < 10.0
    np.testing.assert_allclose(t_plant, t_check, atol=b.dt_s + 1e-9, err_msg="departure [s]")


@pytest.mark.jsbsim
def test_the_cg_aft_tumble_is_the_plants_failure_not_the_guidance(loaded):
    """Issue 9's case: jsbsim_mismatch with the CG 2 m aft tumbles (alpha to 166 deg); the
    reason used to blame the guidance's GHAME3 Mach table. Now the plant ends the run within
    the guidance step of the departure, while the recorded alpha was still below the limit."""
    model, ref = loaded
    base = load_scenario(SCENARIO_DIR / "jsbsim_mismatch.toml")
    s = dataclasses.replace(base, mismatch=dataclasses.replace(base.mismatch, cg_offset_x_m=-2.0))
    r = run_method("proposed", s, model, ref, np.random.default_rng(s.seed))
    assert r.status == "failed", f"expected the tumble to fail the run, got {r.status}"
    assert r.reason.startswith("plant: departure at t = "), f"got {r.reason!r}"
    assert "guidance" not in r.reason, f"the plant's reason alone, got {r.reason!r}"
    t_dep = float(DEPARTURE.match(r.reason.removeprefix("plant: ")).group(1))
    hist = r.to_pandas()
    assert hist["t_s"].iloc[-1] < t_dep <= hist["t_s"].iloc[-1] + 1.0
    assert hist["alpha_true_deg"].abs().max() < 40.0
    frac = r.plant_summary["elevator_saturation_fraction"]
    assert 0.0 < frac < 1.0, f"expected the elevator at its stop for part of the flight: {frac}"


# --------------------------------------------------------------------------------------------
# order of reasons
# --------------------------------------------------------------------------------------------


def test_the_plants_reason_comes_before_the_guidances(loaded):
    """A guidance failure on a vehicle already below the ground: the plant's reason first."""
    model, ref = loaded
    bounds = _scenario({}).bounds
    cfg = PointMassPlantConfig(beta=(0.0,) * 4, rk4_step_s=0.1)
    x = ref.state_at(0.0)
    under = PointMassPlant(cfg, model, np.array([-10.0, *x[1:]]), ref.control_at(0.5), bounds)
    healthy = PointMassPlant(cfg, model, x, ref.control_at(0.5), bounds)
    try:
        us76_density_sound(-600.0)  # the guidance's model below its atmosphere
    except EnvelopeError as exc:
        error = exc
    reason = failure_reason("guidance", error, under)
    assert reason.startswith("plant: ground impact at t = 0.00 s; guidance: "), reason
    assert reason.endswith(f"{type(error).__name__}: {error}"), reason
    alone = failure_reason("guidance", error, healthy)
    assert alone == f"guidance: {type(error).__name__}: {error}", alone
    impact = PlantFailure("ground impact at t = 1.00 s")
    assert failure_reason("plant", impact, under) == "plant: ground impact at t = 1.00 s"


# --------------------------------------------------------------------------------------------
# trim, in a run and in a campaign
# --------------------------------------------------------------------------------------------


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, env=env, cwd=cwd
    )


UNTRIMMABLE = f"""\
name = "untrimmable"
methods = ["proposed"]
[reference]
file = "{REFERENCE.as_posix()}"
[plant]
type = "jsbsim"
[mismatch]
elevator_effectiveness = 0.2
"""


@pytest.mark.jsbsim
def test_an_untrimmable_scenario_is_a_failed_run_naming_the_key(tmp_path):
    path = tmp_path / "untrimmable.toml"
    path.write_text(UNTRIMMABLE)
    proc = _cli("run", str(path), "--out", str(tmp_path / "out"), "--quiet", cwd=tmp_path)
    assert proc.returncode == 1, f"expected exit 1 (a failed run), got {proc.returncode}"
    assert "Traceback" not in proc.stderr, proc.stderr
    (row,) = json.loads((tmp_path / "out" / "summary.json").read_text())["runs"]
    assert row["status"] == "failed"
    assert row["reason"].startswith("plant: cannot trim: elevator "), row["reason"]
    assert "[mismatch] elevator_effectiveness = 0.2" in row["reason"], row["reason"]
    assert "\n" not in row["reason"]


@pytest.mark.jsbsim
def test_an_untrimmable_campaign_case_is_a_failed_case_without_traceback(tmp_path):
    path = tmp_path / "untrimmable.toml"
    path.write_text(
        UNTRIMMABLE
        + "[campaign]\nsamples = 2\n[campaign.dispersions]\n"
        + 'deviations.drho = { dist = "uniform", low = 0.0, high = 0.1 }\n'
    )
    out = tmp_path / "campaign"
    proc = _cli(
        "campaign", str(path), "--out", str(out), "--executor", "serial", "--quiet", cwd=tmp_path
    )
    assert proc.returncode == 1, f"expected exit 1 (failed cases), got {proc.returncode}"
    assert "Traceback" not in proc.stderr, proc.stderr
    rows = pd.read_csv(out / "results.csv")
    assert len(rows) == 2 and (rows["status"] == "failed").all(), rows[["status", "reason"]]
    for reason in rows["reason"]:
        assert reason.startswith("plant: cannot trim: elevator "), reason
        assert "[mismatch] elevator_effectiveness = 0.2" in reason, reason


# --------------------------------------------------------------------------------------------
# elevator saturation
# --------------------------------------------------------------------------------------------


@pytest.mark.jsbsim
def test_the_saturation_fraction_counts_the_steps_ending_at_the_stop(loaded):
    """Alpha stepped by 5 deg at each guidance step (Table 1's rate, no slew): the elevator
    runs into its 20 deg stop. The plant's fraction (counted inside the aircraft) equals the
    count of JSBSim steps that end with |elevator| at 20 deg, made here step by step."""
    model, ref = loaded
    s = _scenario({"plant": {"type": "jsbsim", "alpha_command_rate_dps": 0.0}})
    x0, u0 = ref.state_at(0.0), ref.control_at(0.5)
    u = np.array([math.radians(21.0), u0[1]])
    a = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    _fly(a, u, 3)
    b = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    at_stop = 0
    for k in range(300):
        if k % 100 == 0:
            b.command(u, 1.0)
        b.advance(b.dt_s)
        at_stop += abs(b._de_pos.get_double_value()) >= 20.0 - 1e-6
    assert 0 < at_stop < 300, f"expected the elevator at its stop part of the time: {at_stop}"
    got = a.extra_summary()["elevator_saturation_fraction"]
    np.testing.assert_allclose(got, at_stop / 300, rtol=0, atol=1e-12, err_msg="fraction")
    np.testing.assert_allclose(
        b.extra_summary()["elevator_saturation_fraction"], at_stop / 300, atol=1e-12
    )
