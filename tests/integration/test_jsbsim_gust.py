"""The discrete gust of the JSBSim plant (issue 18, section 4): ``[mismatch] gust_*``.

The wind JSBSim reports (``atmosphere/total-wind-*-fps``) is checked frame by frame against the
analytic one-minus-cosine profile written out here from its definition (rise as
``(1 - cos(pi s / rise)) / 2``, hold, fall as ``(1 + cos(pi s / fall)) / 2``), with the peak
vector and the start time of the scenario. The scenario checks (JSBSim only, a start inside the
flight) need no JSBSim. The default keys leave every number of ``jsbsim_nominal`` as it was
before the gust existed: the flattened ``summary.json`` entries of ``harness run
scenarios/jsbsim_nominal.toml`` at commit 9be4f46 are in ``tests/fixtures/jsbsim_nominal_runs.json``
(``python -m tests.integration.test_jsbsim_gust --write`` rewrites them, only where
jsbsim_nominal's numbers are meant to change).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from guidance.units import FTPS_TO_MPS
from harness.config.scenario import scenario_from_dict
from harness.errors import ScenarioError
from harness.results.contract import record_expectation
from harness.run.preflight import preflight
from harness.run.single import prepare
from harness.sim.closed_loop import run_method
from harness.sim.plants import make_plant
from tests.fixtures import golden

ROOT = Path(__file__).resolve().parents[2]
NOMINAL = ROOT / "scenarios" / "jsbsim_nominal.toml"
BASELINE = ROOT / "tests" / "fixtures" / "jsbsim_nominal_runs.json"
WIND = tuple(f"atmosphere/total-wind-{axis}-fps" for axis in ("north", "east", "down"))


def one_minus_cosine(s: np.ndarray, rise: float, hold: float, fall: float) -> np.ndarray:
    """Gust factor at ``s`` seconds after the start (0 before it and after the fall)."""
    s = np.asarray(s, dtype=float)
    up = 0.5 * (1.0 - np.cos(np.pi * np.clip(s / rise, 0.0, 1.0)))
    down = 0.5 * (1.0 + np.cos(np.pi * np.clip((s - rise - hold) / fall, 0.0, 1.0)))
    return np.where((s < 0.0) | (s > rise + hold + fall), 0.0, np.minimum(up, down))


def _gust_plant(**gust):
    base, model, ref = prepare(NOMINAL)
    data = base.to_dict()
    data["mismatch"].update(gust)
    scenario = scenario_from_dict(data, NOMINAL)
    x0, u0 = ref.state_at(0.0), ref.control_at(0.0)
    plant = make_plant(scenario, model, ref, x0, u0, scenario.bounds, np.random.default_rng(0))
    return plant, u0


def _fly_and_read(plant, u0, step_s: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Fly the first reference control in ``step_s`` steps; JSBSim time and wind after each."""
    t, wind = [], []
    for _ in range(steps):
        plant.command(u0, step_s)
        plant.advance(step_s)
        t.append(plant.fdm["simulation/sim-time-sec"])
        wind.append([plant.fdm[p] * FTPS_TO_MPS for p in WIND])
    return np.array(t), np.array(wind)


@pytest.mark.jsbsim
def test_every_frame_flies_the_one_minus_cosine_gust():
    """Frame by frame: the total wind is f(t - 0.5 s) (3, -4, 12) m/s, peak 13 m/s at 0.8 s."""
    peak = np.array([3.0, -4.0, 12.0])
    plant, u0 = _gust_plant(
        gust_north_mps=3.0,
        gust_east_mps=-4.0,
        gust_down_mps=12.0,
        gust_start_s=0.5,
        gust_rise_s=0.3,
        gust_hold_s=0.2,
        gust_fall_s=0.4,
    )
    t, wind = _fly_and_read(plant, u0, plant.dt_s, 150)
    np.testing.assert_allclose(t, 0.01 * np.arange(1, 151), atol=1e-9, err_msg="JSBSim time [s]")
    want = one_minus_cosine(t - 0.5, 0.3, 0.2, 0.4)[:, None] * peak
    # FGWinds::CosineGust ends the gust, zeroing the frame's wind, once its summed elapsed time
    # plus dt exceeds rise + hold + fall: in floating point the frame one step before the end
    # (f = (1 - cos(pi dt / fall)) / 2 = 0.15 % of the peak here) may read 0.
    last = int(np.argmin(np.abs(t - 1.39)))
    np.testing.assert_allclose(
        np.delete(wind, last, axis=0),
        np.delete(want, last, axis=0),
        rtol=0.0,
        atol=1e-9,
        err_msg="total wind NED [m/s]: expected the 1-cos gust",
    )
    assert np.allclose(wind[last], want[last], atol=1e-9) or not wind[last].any(), wind[last]
    # the shape itself, not only the agreement: still before 0.5 s, 13 m/s held 0.8-1.0 s, gone
    # after 1.4 s, half the peak half-way up and half-way down
    speed = np.linalg.norm(wind, axis=1)
    at = {round(x, 2): v for x, v in zip(t, speed, strict=True)}
    assert max(at[x] for x in at if x <= 0.5) == 0.0, "expected no wind before the gust"
    assert all(abs(at[x] - 13.0) < 1e-9 for x in (0.8, 0.9, 1.0)), f"peak: {at[0.9]} m/s"
    assert max(at[x] for x in at if x >= 1.4) < 1e-9, "expected the gust gone after 1.4 s"
    np.testing.assert_allclose([at[0.65], at[1.2]], [6.5, 6.5], atol=1e-9, err_msg="mid-ramps")


@pytest.mark.jsbsim
def test_the_gust_starts_inside_a_guidance_step_at_its_time():
    """Flown in 0.5 s steps with the start at 1.0 s (the last frame of a step starts it):
    f = 0, 0.5, 1, 1, 0.5, 0 at 1.0 .. 3.5 s for rise 1 s, hold 0.5 s, fall 1 s."""
    plant, u0 = _gust_plant(
        gust_down_mps=-20.0, gust_start_s=1.0, gust_rise_s=1.0, gust_hold_s=0.5, gust_fall_s=1.0
    )
    t, wind = _fly_and_read(plant, u0, 0.5, 8)
    np.testing.assert_allclose(t, 0.5 * np.arange(1, 9), atol=1e-9, err_msg="step ends [s]")
    want = [0.0, 0.0, 0.5, 1.0, 1.0, 0.5, 0.0, 0.0]  # at 0.5, 1.0, .., 4.0 s
    np.testing.assert_allclose(wind[:, 2], -20.0 * np.array(want), rtol=0.0, atol=1e-9,
                               err_msg="wind down [m/s] at the step ends")  # fmt: skip
    np.testing.assert_allclose(wind[:, :2], 0.0, atol=0.0, err_msg="a vertical gust only")


# --------------------------------------------------------------------------------------------
# the scenario checks
# --------------------------------------------------------------------------------------------


def _scenario(extra: dict, plant: str = "jsbsim"):
    data = {"reference": {"file": "paper_reference.csv"}, "plant": {"type": plant}} | extra
    return scenario_from_dict(data, ROOT / "scenarios" / "gust.toml")


@pytest.mark.parametrize(
    "key, value",
    [("gust_down_mps", 10.0), ("gust_north_mps", -5.0), ("gust_start_s", 100.0),
     ("gust_hold_s", 3.0)],
)  # fmt: skip
def test_a_gust_key_is_only_flown_by_the_jsbsim_plant(key, value):
    """_check_mismatch_needs_jsbsim covers every non-sensor [mismatch] key, the gust's too."""
    with pytest.raises(ScenarioError) as info:
        _scenario({"mismatch": {key: value}}, plant="point_mass")
    want = f"[mismatch] {key}: is only flown by the JSBSim plant"
    assert want in str(info.value), f"expected {want!r}, got {info.value}"


def test_the_gust_must_start_inside_the_flight():
    """At or after the generator's 250 s end: refused; just before it, and without a gust
    (every velocity 0) at any start, accepted."""
    with pytest.raises(ScenarioError, match=r"\[mismatch\] gust_start_s: the gust must start "):
        _scenario({"mismatch": {"gust_down_mps": 10.0, "gust_start_s": 250.0}})
    assert _scenario({"mismatch": {"gust_down_mps": 10.0, "gust_start_s": 249.0}})
    assert _scenario({"mismatch": {"gust_start_s": 400.0}})


def test_preflight_refuses_a_gust_after_the_reference_file_ends():
    """A generator longer than the reference file (250 s) passes the schema; preflight, which
    reads the file, refuses a start at 260 s."""
    s = _scenario(
        {
            "reference": {"file": "paper_reference.csv", "generator": {"duration_s": 300.0}},
            "mismatch": {"gust_down_mps": 10.0, "gust_start_s": 260.0},
        }
    )
    with pytest.raises(ScenarioError, match=r"gust_start_s: the gust must start inside the ref"):
        preflight(s)


@pytest.mark.parametrize("key", ["gust_rise_s", "gust_fall_s"])
def test_a_ramp_of_zero_seconds_is_refused(key):
    """JSBSim's profile divides by the rise and fall times (0 would give NaN)."""
    with pytest.raises(ScenarioError, match=rf"\[mismatch\] {key}: expected a number in \(0, "):
        _scenario({"mismatch": {"gust_down_mps": 10.0, key: 0.0}})


# --------------------------------------------------------------------------------------------
# the default keys change nothing
# --------------------------------------------------------------------------------------------


def nominal_runs() -> dict[str, dict]:
    """Every method of jsbsim_nominal, its summary.json entry flattened (timing fields apart)."""
    scenario, model, ref = prepare(NOMINAL)
    out = {}
    for method in scenario.methods:
        result = run_method(method, scenario, model, ref, np.random.default_rng(scenario.seed))
        entry = record_expectation(result.summary(scenario.bounds), scenario.expect.of(method))
        out[method] = golden.flatten(json.loads(json.dumps(entry)))
    return out


@pytest.mark.jsbsim
def test_default_keys_leave_jsbsim_nominal_bit_identical():
    """Every field of every method's summary equals the one flown before the gust existed
    (fields the summary gained since are left out)."""
    want = json.loads(BASELINE.read_text())["runs"]
    got = nominal_runs()
    assert set(got) == set(want), f"methods {sorted(want)} expected, got {sorted(got)}"
    # a field added to the summary since (the contract adds fields freely) is not compared
    diff = [d for d in golden.differences(got, want) if not d.endswith(": new")]
    assert not diff, f"{len(diff)} fields differ from {BASELINE.name}:\n" + "\n".join(diff[:20])
    assert not math.isnan(want["proposed"]["terminal.dh_m"]), "a baseline worth comparing"


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    BASELINE.write_text(
        json.dumps({"about": __doc__.split("\n")[0], "runs": nominal_runs()}, indent=1) + "\n"
    )
