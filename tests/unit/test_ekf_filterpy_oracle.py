"""filterpy is the oracle of the compiled EKF (guidance/core/ekf.py), step by step.

filterpy's own ``ExtendedKalmanFilter.update`` (numpy products, LAPACK inverse) is given the
same prior ``x, P``, measurement ``z``, covariance ``R``, Jacobian ``H`` and prediction ``h(x)``
as the compiled :func:`guidance.core.ekf.update` (index-order sums, Gauss-Jordan inverse), and
must return the same estimate and covariance; filterpy's ``predict`` with ``F = Phi = I + F_a dt``
and ``Q`` must return the compiled (16) ``P- = Phi P Phi' + Q``. ``H``, ``h(x)`` and ``F_a``
come from the compiled model in both: this checks the filter's algebra, not the model (the
model's Jacobians are checked against central differences in test_dynamics.py).

The norms (1e-12 on each; measured worst below):

- covariance: ``max_ij |P_c - P_f|_ij / sqrt(P_f,ii P_f,jj)``, the difference in units of the
  oracle's own standard deviations, so the beta block (variances 1e-6) counts as much as the
  altitude (variances 1e2). Measured worst: 1.0e-15 (400 random updates), 2.0e-13 (the 249
  updates of the recorded run, whose late covariances are strongly correlated, so the Joseph
  form cancels more), 5.5e-16 and 1.1e-14 for the predicts (random, recorded 250).
- estimate: ``max_i |x_c - x_f|_i / max(|x_f,i|, sqrt(P-_ii))``, relative to the component, or
  to its prior standard deviation where the component is near zero (gamma, beta). Relative to
  the prior standard deviation alone it would fail on round-off that is not the filter's: the
  last bit of ``x + K y`` at h = 3e4 m is 4e-12 m, a 1e-11 fraction of a 0.2 m prior sigma.
  Measured worst 3.3e-13 (random), 1.2e-13 (recorded): the gain's round-off on the small
  components (beta, gamma) in their prior sigmas.

The tolerance has teeth: a relative change of 1e-9 in R or in P moves the result by 2.6e-10
at the least over 100 of the random steps (measured), 260 times the tolerance.

Where the compiled filter differs from filterpy by design (docs/method/estimator.md):

- the state prediction (15) is the second-order Taylor step ``x + f dt + F f dt^2/2`` of the
  nonlinear model; filterpy's ``predict_x`` is linear (``F x + B u``). Only the covariance part of
  the predict is compared here; (15) has its own test, third-order accuracy against RK4
  (test_ekf.py ``test_second_order_prediction_is_third_order_accurate``).
- the clip of beta at ``beta_limit`` acts on the estimate handed to the controller, after the
  update: :func:`update_clipped`'s ``x+, P+`` are compared to filterpy's, unclipped, and its
  clipped beta to ``np.clip`` of them.
- the iterated first update (IEKF, ``first_update_iterations > 1``) has no filterpy counterpart;
  with one iteration it is :func:`update` to the bit (checked here), and its Gauss-Newton
  iterations are tested in test_ekf_iterated.py.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from filterpy.kalman import ExtendedKalmanFilter

from guidance.core import ekf as core
from guidance.dynamics import measurement_jacobian
from guidance.ekf import ParameterEKF

ROOT = Path(__file__).resolve().parents[2]
TOL = 1e-12
MEAS_STD = np.array([5.0, 0.1, math.radians(0.01), 100.0, 0.01, 0.01, 500.0])
P0_STD = np.array([10.0, 1.0, math.radians(0.05), 200.0, 0.15, 0.15, 0.15, 0.15])
N_RANDOM = 400


def _filterpy_update(model, x, p, r, z, u) -> ExtendedKalmanFilter:
    """filterpy's update from the prior ``x, P`` with the model's ``h`` and ``H`` at ``u``."""
    f = ExtendedKalmanFilter(dim_x=8, dim_z=7)
    f.x, f.P, f.R = x.copy(), p.copy(), r.copy()
    with warnings.catch_warnings():
        # S spans 1e-8 (gamma) to 1e5 (q) in SI: LAPACK's unscaled rcond warns, the scaled
        # condition number is below 2e3 (measured).
        warnings.simplefilter("ignore")
        f.update(
            z,
            lambda xa: measurement_jacobian(model, xa[:4], u, xa[4:])[1],
            lambda xa: measurement_jacobian(model, xa[:4], u, xa[4:])[0],
        )
    return f


def _filterpy_predict_cov(model, x, p, q, u, dt_s) -> np.ndarray:
    """filterpy's predict covariance ``F P F' + Q`` with ``F = Phi = I + F_a dt`` (16)."""
    st, _, _, big_f = core.augmented_jacobian(model.arrays, x, u)
    assert st == 0, f"F_a at {x}, {u}: status {st}"
    f = ExtendedKalmanFilter(dim_x=8, dim_z=7)
    f.x, f.P, f.Q = x.copy(), p.copy(), q.copy()
    f.F = np.eye(8) + big_f * dt_s
    f.predict()
    return f.P


def _cov_error(p_got: np.ndarray, p_want: np.ndarray) -> float:
    sd = np.sqrt(np.diag(p_want))
    return float(np.max(np.abs(p_got - p_want) / np.outer(sd, sd)))


def _state_error(x_got: np.ndarray, x_want: np.ndarray, p_prior: np.ndarray) -> float:
    scale = np.maximum(np.abs(x_want), np.sqrt(np.diag(p_prior)))
    return float(np.max(np.abs(x_got - x_want) / scale))


def _assert_update_matches(model, x, p, r, z, u, where: str) -> None:
    st, bad, x_c, p_c = core.update(model.arrays, x, p, r, z, u)
    assert st == 0, f"{where}: compiled update status {st} ({bad})"
    f = _filterpy_update(model, x, p, r, z, u)
    ex, ep = _state_error(x_c, f.x, p), _cov_error(p_c, f.P)
    assert ep <= TOL, f"{where}: P+ differs from filterpy's by {ep:.2e} (sigma units), > {TOL}"
    assert ex <= TOL, f"{where}: x+ differs from filterpy's by {ex:.2e} (relative), > {TOL}"
    # the update moved the estimate by much more than the tolerance: the test can fail
    moved = _state_error(x_c, x, p)
    assert moved > 1e3 * TOL, f"{where}: the update moved x by only {moved:.1e}"


def _random_step(model, rng):
    """A prior over and beyond the ascent, with a correlated covariance and a measurement."""
    while True:
        x = np.array(
            [
                rng.uniform(15e3, 40e3),
                rng.uniform(1200.0, 2600.0),
                math.radians(rng.uniform(-5.0, 5.0)),
                rng.uniform(90e3, 140e3),
                *rng.uniform(-0.2, 0.2, 4),
            ]
        )
        u = np.array([math.radians(rng.uniform(0.0, 10.0)), rng.uniform(0.3, 1.0)])
        sd = P0_STD * np.exp(rng.uniform(-4.0, 0.0, 8))  # confident to the initial sigmas
        a = rng.normal(size=(8, 8))
        c = a @ a.T / 8 + np.eye(8) * rng.uniform(0.01, 1.0)
        c /= np.sqrt(np.outer(np.diag(c), np.diag(c)))
        p = c * np.outer(sd, sd)
        r = np.diag((MEAS_STD * np.exp(rng.uniform(-1.0, 1.0, 7))) ** 2)
        y = np.empty(7)
        big_h = np.empty((7, 8))
        st, _ = core.measurement_jacobian(model.arrays, x[:4], u, x[4:], True, y, big_h)
        if st != 0:  # outside the tables: not a filter step
            continue
        # a measurement of a truth drawn from the prior, linearised: an innovation of ~1 sigma
        z = y + big_h @ (np.linalg.cholesky(p) @ rng.normal(size=8))
        z += rng.normal(size=7) * np.sqrt(np.diag(r))
        return x, p, r, z, u


def test_random_updates_are_filterpys_update(ghame):
    rng = np.random.default_rng(20231)
    for k in range(N_RANDOM):
        _assert_update_matches(ghame, *_random_step(ghame, rng), f"#{k}")


def test_random_predict_covariance_is_filterpys_predict(ghame):
    rng = np.random.default_rng(20232)
    q = np.diag((0.01 * P0_STD) ** 2)
    for k in range(N_RANDOM // 4):
        x, p, _, _, u = _random_step(ghame, rng)
        dt_s = rng.uniform(0.1, 2.0)
        st, _, _, p_c = core.predict(ghame.arrays, x, p, q, u, dt_s)
        assert st == 0, f"#{k}: predict status {st}"
        ep = _cov_error(p_c, _filterpy_predict_cov(ghame, x, p, q, u, dt_s))
        assert ep <= TOL, f"#{k}: P- differs from filterpy's F P F' + Q by {ep:.2e}, > {TOL}"


def test_clipped_and_single_iterated_updates_are_the_update(ghame):
    """update_clipped's x+, P+ are the update's (filterpy's); its beta is np.clip of x+."""
    rng = np.random.default_rng(20233)
    limit = 0.1
    reached = 0
    for k in range(50):
        x, p, r, z, u = _random_step(ghame, rng)
        want = core.update(ghame.arrays, x, p, r, z, u)
        steps = np.zeros(4, dtype=np.int64)
        got = core.update_clipped(ghame.arrays, x, p, r, z, u, limit, steps)
        once = core.update_iterated(ghame.arrays, x, p, r, z, u, 1)
        for name, a, b in (("x+", got[2], want[2]), ("P+", got[3], want[3])):
            np.testing.assert_array_equal(a, b, err_msg=f"#{k}: update_clipped {name}")
        for name, a, b in (("x+", once[2], want[2]), ("P+", once[3], want[3])):
            np.testing.assert_array_equal(a, b, err_msg=f"#{k}: update_iterated(1) {name}")
        np.testing.assert_array_equal(got[5], np.clip(want[2][4:], -limit, limit))
        np.testing.assert_array_equal(steps, np.abs(want[2][4:]) >= limit)
        reached += int(steps.sum())
        _assert_update_matches(ghame, x, p, r, z, u, f"#{k}")
    assert reached > 10, f"the clip should act on some draws: {reached}"


@pytest.fixture(scope="module")
def recorded_steps():
    """Every predict and update the EKF of a point-mass ``proposed`` run makes (paper_comparison).

    Recorded by wrapping :class:`ParameterEKF`'s methods for the run: the prior, the covariances,
    the measurement and the control each step was given.
    """
    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method

    scenario, model, ref = prepare(ROOT / "scenarios" / "paper_comparison.toml")
    steps: dict[str, list] = {"predict": [], "update": []}
    orig = {n: getattr(ParameterEKF, n) for n in ("predict", "update_measurement_clipped")}

    def predict(self, u, dt_s):
        steps["predict"].append((self.x.copy(), self.P.copy(), self.Q.copy(), np.array(u), dt_s))
        return orig["predict"](self, u, dt_s)

    def update_clipped(self, y, u, beta_limit, clipped_steps):
        steps["update"].append((self.x.copy(), self.P.copy(), self.R.copy(), np.array(y), u))
        out = orig["update_measurement_clipped"](self, y, u, beta_limit, clipped_steps)
        steps["update"][-1] += (self.x.copy(), self.P.copy())
        return out

    mp = pytest.MonkeyPatch()
    mp.setattr(ParameterEKF, "predict", predict)
    mp.setattr(ParameterEKF, "update_measurement_clipped", update_clipped)
    try:
        result = run_method("proposed", scenario, model, ref, np.random.default_rng(scenario.seed))
    finally:
        mp.undo()
    assert result.summary(scenario.bounds)["status"] == "ok", "the recorded run should finish"
    return model, steps


def test_recorded_updates_of_a_proposed_run_are_filterpys_update(recorded_steps):
    model, steps = recorded_steps
    assert len(steps["update"]) > 100, f"a flight's updates expected, got {len(steps['update'])}"
    for k, (x, p, r, z, u, x_run, p_run) in enumerate(steps["update"]):
        f = _filterpy_update(model, x, p, r, z, np.asarray(u, dtype=float))
        where = f"update {k} of the run"
        ep, ex = _cov_error(p_run, f.P), _state_error(x_run, f.x, p)
        assert ep <= TOL, f"{where}: P+ differs from filterpy's by {ep:.2e}, > {TOL}"
        assert ex <= TOL, f"{where}: x+ differs from filterpy's by {ex:.2e}, > {TOL}"


def test_recorded_predicts_of_a_proposed_run_are_filterpys_predict_covariance(recorded_steps):
    model, steps = recorded_steps
    assert len(steps["predict"]) > 100, f"a flight's predicts expected, {len(steps['predict'])}"
    for k, (x, p, q, u, dt_s) in enumerate(steps["predict"]):
        st, _, _, p_c = core.predict(model.arrays, x, p, q, u, float(dt_s))
        assert st == 0, f"predict {k}: status {st}"
        ep = _cov_error(p_c, _filterpy_predict_cov(model, x, p, q, u, float(dt_s)))
        assert ep <= TOL, f"predict {k} of the run: P- differs from filterpy's by {ep:.2e}"


def test_parameter_ekf_is_no_filterpy_filter_and_keeps_its_attributes(ghame):
    """Composition, not inheritance: filterpy's linear predict_x and update are not inherited."""
    rng = np.random.default_rng(5)
    x, p, r, z, u = _random_step(ghame, rng)
    ekf = ParameterEKF(ghame, x, p, np.zeros((8, 8)), r)
    assert not isinstance(ekf, ExtendedKalmanFilter)
    assert not hasattr(ekf, "predict_x") and not hasattr(ekf, "update")
    assert (ekf.dim_x, ekf.dim_z) == (8, 7)
    ekf.update_measurement(z, u)
    f = _filterpy_update(ghame, x, p, r, z, u)
    assert _cov_error(ekf.P_post, f.P) <= TOL and _state_error(ekf.x_post, f.x, p) <= TOL
    np.testing.assert_array_equal(ekf.z, z)
