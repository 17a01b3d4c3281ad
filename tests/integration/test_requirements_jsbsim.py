"""The default requirement set on the JSBSim plant: jsbsim_mismatch, proposed and tmpsp_classic.

The fail-severity set reproduces ``harness.results.contract.robustness``; the health rows read the
EKF's own clip count and the plant's own elevator statistic from the run summary.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.results import requirements as R
from tests.fixtures.scenarios import REPO_ROOT

pytest.importorskip("jsbsim")
pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def mismatch_runs():
    from harness.config.scenario import bounds_dict
    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method

    scenario, model, ref = prepare(REPO_ROOT / "scenarios" / "jsbsim_mismatch.toml")
    runs = {
        m: run_method(m, scenario, model, ref, np.random.default_rng(0), warn_clip=False)
        for m in ("proposed", "tmpsp_classic")
    }
    return scenario, bounds_dict(scenario.bounds), runs


def test_default_set_on_jsbsim_mismatch(mismatch_runs):
    from harness.results.contract import robustness

    scenario, bounds, runs = mismatch_runs
    reqs = R.default_requirements(bounds, plant="jsbsim")
    for method, res in runs.items():
        assert res.status == "ok", res.reason
        row = res.summary(scenario.bounds)
        sig = R.requirement_signals(
            res.signal_history(), beta_limit=scenario.ekf.beta_limit, bounds=bounds
        )
        fast = R.evaluate_default(reqs, sig, t_s=sig["t_s"], bounds=bounds)
        slow = R.evaluate(reqs, sig, t_s=sig["t_s"])
        for f, s in zip(fast, slow, strict=True):
            np.testing.assert_allclose(f.robustness, s.robustness, rtol=0, atol=1e-12)
        assert R.aggregate(fast, status=res.status) == robustness(row, bounds), method
        by_id = {r.id: r for r in fast}
        frac = row["elevator_saturation_fraction"]
        np.testing.assert_allclose(
            by_id["elevator_stop"].robustness, (0.05 - frac) / 0.05, rtol=0, atol=1e-12
        )
        if method == "proposed":  # the dcl estimate sits at the clip: the health check warns
            n_clip = row["beta_clipped_steps"]["dcl"]
            assert n_clip / len(res.t_s) > 0.05, f"dcl clipped {n_clip} steps"
            want = (0.05 - n_clip / len(res.t_s)) / 0.05
            clip = by_id["ekf_dcl_clip"]
            np.testing.assert_allclose(clip.robustness, want, rtol=0, atol=1e-12)
            assert (clip.satisfied, clip.severity) == (False, "warn")
        else:
            assert "ekf_dcl_clip" not in by_id, "tmpsp_classic has no EKF"
