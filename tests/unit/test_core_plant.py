"""The truth plant's period kernel (guidance/core/plant.py ``advance_measure``) and the
point-mass plant that keeps what it returns.

``advance_measure`` stands for three calls the plant made before: the RK4 ``advance``, the truth
dynamic pressure and the noise-free measurement (13) at the state reached. It must give their
numbers to the bit (the closed loop carries any last-bit change to the end of the flight), on
random flight conditions, and the plant must answer ``true_measurement`` and
``dynamic_pressure_pa`` with the numbers of the uncached functions, whatever came in between.
"""

import math

import numpy as np
import pytest

from guidance.core import plant as core_plant
from guidance.core.errors import OK
from guidance.dynamics import measurement
from guidance.settings import ControlBounds
from harness.sim.plants.point_mass import PointMassPlant, PointMassPlantConfig


def _random_conditions(rng, n):
    """Flight conditions around the GHAME ascent: state, control, deviations."""
    for _ in range(n):
        x = np.array(
            [
                rng.uniform(18_000.0, 32_000.0),
                rng.uniform(1400.0, 2300.0),
                math.radians(rng.uniform(-3.0, 3.0)),
                rng.uniform(100_000.0, 140_000.0),
            ]
        )
        u = np.array([math.radians(rng.uniform(-2.0, 14.0)), rng.uniform(0.0, 2.0)])
        yield x, u, rng.uniform(-0.3, 0.3, 4)


def test_advance_measure_is_advance_then_q_then_the_measurement_to_the_bit(ghame):
    rng = np.random.default_rng(10)
    for x, u, beta in _random_conditions(rng, 200):
        n, dt, q0 = int(rng.integers(1, 12)), float(rng.choice([0.05, 0.1, 0.25])), 1e4
        st, bad, x_want, q_max_want, steps_want = core_plant.advance(
            ghame.arrays, x, u, beta, n, dt, q0
        )
        assert st == OK, f"the random condition {x}, {u} should fly; status {st}"
        _, q_want = core_plant.dynamic_pressure(x_want[0], x_want[1], beta[0])
        y_want = measurement(ghame, x_want, u, beta)
        x_got, y_got = np.empty(4), np.empty(7)
        got = core_plant.advance_measure(ghame.arrays, x, u, beta, n, dt, q0, x_got, y_got)
        status, _bad, q_max, steps, q, y_status, _y_bad = got
        assert (status, steps, y_status) == (OK, steps_want, OK), f"got {got}"
        np.testing.assert_array_equal(x_got, x_want, err_msg="state reached")
        np.testing.assert_array_equal(y_got, y_want, err_msg="measurement (13) at the end")
        assert (q_max, q) == (q_max_want, q_want), f"q_max, q: got {q_max, q}"


def test_advance_measure_reports_the_integrations_failure_as_advance_does(ghame):
    """Below ground after a step: GROUND with the altitude one step before, as advance."""
    x = np.array([30.0, 1500.0, math.radians(-30.0), 120_000.0])
    u, beta = np.array([0.0, 0.0]), np.zeros(4)
    want = core_plant.advance(ghame.arrays, x, u, beta, 10, 0.1, 0.0)
    x_got, y_got = np.empty(4), np.empty(7)
    got = core_plant.advance_measure(ghame.arrays, x, u, beta, 10, 0.1, 0.0, x_got, y_got)
    assert got[0] == want[0] != OK, f"status: want {want[0]}, got {got[0]}"
    assert (got[1], got[3]) == (want[1], want[4]), f"bad value, steps: want {want}, got {got}"
    np.testing.assert_array_equal(x_got, want[2], err_msg="state reached")
    assert np.all(np.isnan(y_got)) and math.isnan(got[4]), "no measurement, no q after a failure"


@pytest.mark.parametrize("lag", [False, True], ids=["one_call", "per_step_hook"])
def test_the_plant_answers_with_the_numbers_of_the_uncached_functions(ghame, lag):
    """After every advance and every command: true_measurement is measurement(x, u, beta) with
    the control in effect, dynamic_pressure_pa the truth q at x (with a step hook the plant
    integrates one step per call, and the hook sees each step's measurement)."""
    rng = np.random.default_rng(3)
    beta = (0.1, -0.05, -0.1, 0.1)
    x0 = np.array([22_000.0, 1550.0, math.radians(0.3), 130_000.0])
    plant = PointMassPlant(
        PointMassPlantConfig(beta=beta, rk4_step_s=0.1),
        ghame,
        x0,
        np.array([math.radians(4.0), 0.8]),
        ControlBounds(),
    )
    seen = []
    if lag:
        plant.step_hook = lambda dt_s: seen.append((plant.true_measurement(), plant.state))

    def uncached():
        x, u = plant.state, plant.u
        _, q = core_plant.dynamic_pressure(x[0], x[1], beta[0])
        return measurement(ghame, x, u, np.array(beta)), q

    for _ in range(4):
        y_want, q_want = uncached()
        np.testing.assert_array_equal(plant.true_measurement(), y_want, err_msg="measurement")
        assert plant.dynamic_pressure_pa() == q_want, f"q: want {q_want}"
        u_cmd = plant.u + np.array([math.radians(rng.uniform(-3.0, 3.0)), rng.uniform(-0.2, 0.2)])
        plant.command(u_cmd, 1.0)  # the control changes: the measurement must follow it
        np.testing.assert_array_equal(
            plant.true_measurement(), uncached()[0], err_msg="measurement after a command"
        )
        plant.advance(1.0)
    if lag:
        assert len(seen) == 40, f"expected the hook after each of 40 RK4 steps, got {len(seen)}"
        y_hook, x_hook = seen[-1]
        np.testing.assert_array_equal(x_hook, plant.state, err_msg="last hook state")
        np.testing.assert_array_equal(
            y_hook, measurement(ghame, x_hook, plant.u, np.array(beta)), err_msg="hook's y"
        )
