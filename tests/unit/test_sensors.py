"""The sensor models (harness/sim/sensors.py): lag, bias, the extra noise of the mismatch, and the
scenario accepting the sensor mismatch on the point-mass plant."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from harness.config.scenario import SensorConfig, scenario_from_dict
from harness.errors import ScenarioError
from harness.sim.sensors import SensorLag, SensorMismatch, Sensors, sensor_std

Y = np.array([20_000.0, 1500.0, 0.01, 130_000.0, 0.5, -9.0, 125_000.0])
BIAS = (5.0, 0.1, 1e-4, 20.0, 0.005, -0.005, 300.0)


@pytest.mark.parametrize("dt_s", [0.01, 0.1, 0.3])
def test_lag_step_response_is_one_minus_exp_whatever_the_step(dt_s):
    """A unit step through y' = (u - y) / tau: y(t) = 1 - exp(-t / tau), exactly at the
    samples, for any step (the update is the exact solution for a held input)."""
    tau, t_end = 0.2, 0.6
    lag = SensorLag(tau, np.zeros(7))
    for _ in range(round(t_end / dt_s)):
        lag.update(np.ones(7), dt_s)
    want = 1.0 - math.exp(-t_end / tau)
    np.testing.assert_allclose(lag.y, want, rtol=1e-12, err_msg=f"lag at t = {t_end} s")


def test_bias_is_added_on_top_of_the_modelled_noise_which_keeps_its_sequence():
    cfg = SensorConfig()
    plain = Sensors(cfg, np.random.default_rng(7))
    biased = Sensors(cfg, np.random.default_rng(7), SensorMismatch(BIAS, 1.0, 0.0))
    for _ in range(3):
        np.testing.assert_allclose(
            biased.measure(Y) - plain.measure(Y), BIAS, rtol=1e-9, atol=1e-9, err_msg="bias"
        )


def test_noise_scale_makes_the_total_noise_scale_times_the_modelled():
    """Total std = scale x the [sensors] std: modelled noise (run's generator) plus extra
    noise sqrt(scale^2 - 1) sigma (the mismatch's). 20000 samples estimate a std to ~0.5 %
    (1 sigma), so 3 %."""
    cfg, scale = SensorConfig(), 2.0
    s = Sensors(
        cfg,
        np.random.default_rng(1),
        SensorMismatch((0.0,) * 7, scale, 0.0),
        np.random.default_rng(2),
    )
    samples = np.array([s.measure(Y) for _ in range(20_000)])
    np.testing.assert_allclose(
        samples.std(axis=0), scale * sensor_std(cfg), rtol=0.03, err_msg="total noise std"
    )
    # zero-mean: the mean within 5.6 standard errors (scale sigma / sqrt(20000)) of the truth
    err = np.abs(samples.mean(axis=0) - Y) / (scale * sensor_std(cfg) / math.sqrt(20_000))
    assert np.all(err < 5.6), f"expected zero-mean noise, got mean errors {err} standard errors"


def test_noise_scale_adds_nothing_with_the_sensors_off_and_needs_its_generator():
    off = SensorConfig(enabled=False)
    s = Sensors(off, np.random.default_rng(1), SensorMismatch((0.0,) * 7, 3.0, 0.0))
    np.testing.assert_array_equal(s.measure(Y), Y, err_msg="sensors off: no noise at all")
    with pytest.raises(ValueError, match="needs a mismatch generator"):
        Sensors(SensorConfig(), np.random.default_rng(1), SensorMismatch((0.0,) * 7, 3.0, 0.0))


def test_the_point_mass_scenario_accepts_the_sensor_mismatch_only():
    path = Path("scenarios/x.toml")
    mis = {"sensor_bias_h_m": 5.0, "sensor_bias_q_kpa": 0.3, "sensor_noise_scale": 1.5}
    s = scenario_from_dict({"mismatch": {**mis, "sensor_lag_s": 0.05}}, path)
    got = SensorMismatch.from_mismatch(s.mismatch)
    np.testing.assert_allclose(got.bias, [5.0, 0, 0, 0, 0, 0, 300.0], err_msg="SI bias")
    assert (got.noise_scale, got.lag_s) == (1.5, 0.05), f"got {got}"
    message = "x.toml: [mismatch] cg_offset_x_m: is only flown by the JSBSim plant"
    with pytest.raises(ScenarioError, match=re.escape(message)):
        scenario_from_dict({"mismatch": {"cg_offset_x_m": 0.3}}, path)


@pytest.mark.parametrize(
    "mismatch",
    [None, SensorMismatch(BIAS, 1.5, 0.0)],
    ids=["modelled_noise", "bias_and_extra_noise"],
)
def test_noise_drawn_ahead_is_the_noise_drawn_per_measurement(mismatch):
    """draw_ahead(n) gives the numbers of n measurements drawing as they come, bit for bit,
    continues the streams past n, and leaves both generators where per-measurement drawing
    leaves them."""
    cfg = SensorConfig()

    def sensors():
        return Sensors(cfg, np.random.default_rng(11), mismatch, np.random.default_rng(12))

    plain, ahead = sensors(), sensors()
    ahead.draw_ahead(5)
    for k in range(8):  # 5 drawn ahead, then 3 as they come
        np.testing.assert_array_equal(
            ahead.measure(Y + k), plain.measure(Y + k), err_msg=f"measurement {k}"
        )
    ahead.release()
    for a, b in ((ahead.rng, plain.rng), (ahead.mismatch_rng, plain.mismatch_rng)):
        assert a.bit_generator.state == b.bit_generator.state, "generator state after the run"


def test_release_gives_back_the_draws_no_measurement_used():
    """A run that stops early (a failure at step 3 of 250) leaves the generators as if only 3
    measurements had drawn: the next draws are the 4th measurement's."""
    cfg = SensorConfig()
    mis = SensorMismatch((0.0,) * 7, 2.0, 0.0)
    plain = Sensors(cfg, np.random.default_rng(5), mis, np.random.default_rng(6))
    ahead = Sensors(cfg, np.random.default_rng(5), mis, np.random.default_rng(6))
    ahead.draw_ahead(250)
    for _ in range(3):
        ahead.measure(Y)
        plain.measure(Y)
    ahead.release()
    np.testing.assert_array_equal(ahead.measure(Y), plain.measure(Y), err_msg="4th measurement")
    np.testing.assert_array_equal(
        ahead.rng.standard_normal(3), plain.rng.standard_normal(3), err_msg="run's stream"
    )
    np.testing.assert_array_equal(
        ahead.mismatch_rng.standard_normal(3),
        plain.mismatch_rng.standard_normal(3),
        err_msg="mismatch stream",
    )
