"""Acceptance: the Table 2 analogue (scenarios/paper_comparison.toml) meets Table 1.

The thresholds are the paper's requirements (Table 1), not today's numbers: terminal
|dh| <= 500 m, |dv| <= 50 m/s, |dgamma| <= 0.5 deg, q <= 150 kPa, and the control bounds, which
the proposed law must honour in every command it issues.
"""

from pathlib import Path

import numpy as np
import pytest

from harness.run.single import prepare
from harness.sim.closed_loop import run_method

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_comparison.toml"


@pytest.fixture(scope="module")
def loaded():
    return prepare(SCENARIO)


@pytest.fixture(scope="module")
def runs(loaded):
    scenario, model, ref = loaded
    return {
        m: run_method(m, scenario, model, ref, np.random.default_rng(scenario.seed)).summary(
            scenario.bounds
        )
        for m in ("proposed", "open_loop")
    }


def test_proposed_meets_table1(runs, loaded, meets_table1):
    meets_table1(runs["proposed"], loaded[0].bounds, "paper_comparison proposed")


def test_proposed_identifies_the_deviations(runs, loaded):
    """The EKF must have learned beta (1-sigma far below the 0.15 prior, and below the smallest
    deviation of (52), 0.05) and be consistent: every final error within 3 of its own sigma."""
    truth = loaded[0].deviations.as_array()
    r = runs["proposed"]
    est = np.array(list(r["beta_estimate"].values()))
    std = np.array(list(r["beta_std"].values()))
    assert np.all(std < 0.02), f"expected every beta 1-sigma < 0.02, got {std}"
    assert np.all(np.abs(est - truth) <= 3.0 * std), (
        f"expected |beta error| <= 3 sigma = {3 * std}, got {est - truth}"
    )


def test_open_loop_misses_a_tolerance(runs, loaded):
    b = loaded[0].bounds
    r = runs["open_loop"]
    t = r["terminal"]
    misses = {
        "dh": abs(t["dh_m"]) > b.dh_m,
        "dv": abs(t["dv_mps"]) > b.dv_mps,
        "dgamma": abs(np.radians(t["dgamma_deg"])) > b.dgamma_rad,
        "q": r["q_max_kpa"] > b.q_max_pa / 1000.0,
    }
    assert any(misses.values()), f"expected open loop to miss a Table 1 bound, got {t}"
    assert not r["within_bounds"]
