"""The sensor mismatch (harness/sim/sensors.py) flies on both plants: the lag fed at each plant's
integration rate, and a biased altimeter moving the point-mass closed loop by the bias."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from harness.config.scenario import scenario_from_dict
from harness.run.single import prepare
from harness.sim.closed_loop import run_method
from harness.sim.plants import make_plant
from harness.sim.sensors import SensorMismatch, Sensors

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
TABLE2 = {"drho": 0.1, "dct": -0.05, "dcl": -0.1, "dcd": 0.1}


@pytest.fixture(scope="module")
def loaded():
    _, model, ref = prepare(SCENARIO_DIR / "paper_comparison.toml")
    return model, ref


def _scenario(plant: dict, mismatch: dict, sensors: dict | None = None):
    data = {
        "reference": {"file": "paper_reference.csv"},
        "plant": plant,
        "mismatch": mismatch,
        "deviations": TABLE2,
        "sensors": sensors or {"enabled": False},
    }
    return scenario_from_dict(data, SCENARIO_DIR / "test_sensor_mismatch.toml")


@pytest.mark.parametrize(
    "plant",
    [
        pytest.param({"type": "point_mass"}, id="point_mass"),
        pytest.param({"type": "jsbsim"}, id="jsbsim", marks=pytest.mark.jsbsim),
    ],
)
def test_the_lag_trails_the_fuel_burn_as_a_sampled_first_order_lag(loaded, plant):
    """Mass falls at a nearly constant rate r; a first-order lag fed with the end-of-step
    sample trails a ramp by e_k = r dt (1 - K) / K (1 - (1 - K)^k), K = 1 - exp(-dt / tau)
    (-> r tau as dt -> 0): 2 s of flight, the plant's own integration step dt."""
    model, ref = loaded
    tau = 0.5
    s = _scenario(plant, {"sensor_lag_s": tau})
    p = make_plant(s, model, ref, ref.state_at(0.0), ref.control_at(0.5), s.bounds)
    sensors = Sensors(s.sensors, np.random.default_rng(0), SensorMismatch.from_mismatch(s.mismatch))
    sensors.attach(p)
    fed = p.step_hook is not None if plant["type"] == "point_mass" else p.fdm["ghame/sensor/lag-on"]
    assert fed, "the sensors must be fed by the plant (a step hook, or the aircraft's own lag)"
    m0 = p.state[3]
    p.command(p.u, 2.0)
    p.advance(2.0)
    rate = (m0 - p.state[3]) / 2.0
    dt = s.plant.rk4_step_s if plant["type"] == "point_mass" else s.plant.dt_s
    k_lag, n = 1.0 - math.exp(-dt / tau), round(2.0 / dt)
    want = rate * dt * (1.0 - k_lag) / k_lag * (1.0 - (1.0 - k_lag) ** n)
    got = sensors.measure(p.true_measurement())[3] - p.state[3]
    np.testing.assert_allclose(got, want, rtol=0.02, err_msg="lagged minus true mass [kg]")


def test_an_altimeter_bias_moves_the_point_mass_closed_loop_by_the_bias(loaded):
    """tmpsp_classic flies the measured state: a +50 m altimeter flies the vehicle 50 m low
    (a -50 m one 50 m high). 2 m: what the loop's tracking of a shifted target leaves."""
    model, ref = loaded
    dh = {}
    for bias in (0.0, 50.0, -50.0):
        s = _scenario({"type": "point_mass"}, {"sensor_bias_h_m": bias})
        r = run_method("tmpsp_classic", s, model, ref, np.random.default_rng(0))
        assert r.status == "ok", r.reason
        dh[bias] = r.terminal["dh_m"]
    for bias in (50.0, -50.0):
        np.testing.assert_allclose(
            dh[bias] - dh[0.0], -bias, atol=2.0, err_msg=f"terminal dh shift, bias {bias} m"
        )


@pytest.mark.jsbsim
def test_the_aircrafts_lag_is_the_sampled_lag_fed_after_every_jsbsim_step(loaded):
    """The JSBSim aircraft lags its measurement itself (systems/sensors.xml). Fed instead from
    Python with the end-of-step measurement after every JSBSim step (harness.sim.sensors.SensorLag,
    the point-mass plant's lag), a twin aircraft flying the same commands gives the same lagged
    measurement to round-off, on every channel, through a 1 deg alpha step (1.5 s)."""
    from harness.sim.sensors import SensorLag

    model, ref = loaded
    s = _scenario({"type": "jsbsim"}, {"sensor_lag_s": 0.2})
    x0, u0 = ref.state_at(0.0), ref.control_at(0.5)
    a = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    sensors = Sensors(s.sensors, np.random.default_rng(0), SensorMismatch.from_mismatch(s.mismatch))
    sensors.attach(a)
    b = make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(0))
    lag = SensorLag(0.2, b.true_measurement())
    u = np.array([u0[0] + math.radians(1.0), u0[1]])
    for plant in (a, b):
        plant.command(u, 1.5)
    a.advance(1.5)
    for _ in range(150):
        b.advance(b.dt_s)
        lag.update(b.true_measurement(), b.dt_s)
    got = sensors.measure(a.true_measurement())
    np.testing.assert_allclose(a.true_measurement(), b.true_measurement(), rtol=1e-12)
    assert np.all(np.abs(got - a.true_measurement()) > 0), "expected every channel to lag"
    np.testing.assert_allclose(got, lag.y, rtol=1e-11, err_msg="aircraft lag vs SensorLag")
