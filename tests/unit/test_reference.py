"""The reference generator and the shipped reference trajectory.

The shipped reference must be what the core issue asks for: a GHAME ascent from about Mach 5 at
20-25 km, lasting 200-300 s, gaining at least 1.5 Mach and 3 km, inside every Table 1 bound with
margin, and with a nominal q_max in 110-140 kPa so that the 150 kPa limit is live under the
deviations of (52).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from guidance.reference import ReferenceSettings, generate_reference, simulate
from harness.config.reference_io import read_reference, settings_from_config
from harness.config.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def shipped():
    return read_reference(SCENARIOS / "paper_reference.csv")


def test_shipped_reference_is_the_required_ascent(shipped, ghame):
    ref = shipped
    mach, q = ref.mach_q()
    final = ref.t_s <= ref.t_final_s + 1e-9
    i_f = int(np.flatnonzero(final)[-1])
    assert 200.0 <= ref.t_final_s <= 300.0, f"expected 200-300 s, got {ref.t_final_s}"
    assert 20_000.0 <= ref.x[0, 0] <= 25_000.0, f"expected start at 20-25 km, got {ref.x[0, 0]}"
    assert abs(mach[0] - 5.0) < 0.05, f"expected start at Mach 5, got {mach[0]:.3f}"
    assert mach[i_f] - mach[0] >= 1.5, f"expected >= +1.5 Mach, got {mach[i_f] - mach[0]:.3f}"
    dh = ref.x[i_f, 0] - ref.x[0, 0]
    assert dh >= 3000.0, f"expected >= +3 km, got {dh:.1f} m"
    q_max_kpa = q[final].max() / 1000.0
    assert 110.0 <= q_max_kpa <= 140.0, f"expected nominal q_max in 110-140 kPa, got {q_max_kpa}"
    alpha_deg = np.degrees(ref.u[final, 0])
    throttle = ref.u[final, 1]
    rate_dps = np.abs(np.diff(alpha_deg)) / np.diff(ref.t_s[final])
    # Margins: a fifth of the alpha range and of the throttle range, half the alpha rate.
    assert -3.0 + 4.8 <= alpha_deg.min() and alpha_deg.max() <= 21.0 - 4.8, alpha_deg
    assert 0.0 + 0.2 <= throttle.min() and throttle.max() <= 2.0 - 0.2, (
        throttle.min(),
        throttle.max(),
    )
    assert rate_dps.max() <= 2.5, f"expected |alpha rate| <= 2.5 deg/s, got {rate_dps.max():.3f}"


def test_shipped_reference_is_a_trajectory_of_the_nominal_model(shipped, ghame):
    """Re-flying the stored controls on the nominal model reproduces the stored states."""
    ref = shipped
    mid_controls = ref.control_at(0.5 * (ref.t_s[1:] + ref.t_s[:-1]))
    xs = simulate(ghame, ref.x[0], ref.t_s, np.vstack([mid_controls, mid_controls[-1]]))
    final = ref.t_s <= ref.t_final_s
    err = np.abs(xs[final] - ref.x[final]).max(axis=0)
    # The stored controls are the spline at the grid points; flying their midpoint average is
    # second-order close to the spline's own midpoint, so metres and centimetres per second.
    assert err[0] < 5.0 and err[1] < 0.5 and err[2] < math.radians(0.01), err


def test_shipped_reference_matches_its_recorded_settings():
    scenario = load_scenario(SCENARIOS / "paper_comparison.toml")
    import json

    meta = json.loads((SCENARIOS / "paper_reference.json").read_text())
    settings = settings_from_config(scenario.reference.generator)
    recorded = meta["generator"]
    for key, value in recorded.items():
        mine = getattr(settings, key)
        mine = list(mine) if isinstance(mine, tuple) else mine
        assert mine == pytest.approx(value), f"{key}: scenario gives {mine}, file records {value}"


def test_generator_meets_its_targets_on_a_short_ascent(ghame):
    s = ReferenceSettings(
        duration_s=40.0,
        n_knots=4,
        target_dh_m=200.0,
        target_dmach=0.3,
        q_peak_pa=120_000.0,
        optimiser_dt_s=2.0,
        dt_s=0.5,
        pad_s=4.0,
        max_optimiser_iterations=60,
    )
    ref = generate_reference(ghame, s)
    mach, q = ref.mach_q()
    i_f = int(np.searchsorted(ref.t_s, ref.t_final_s))
    np.testing.assert_allclose(ref.x[i_f, 0] - s.h0_m, s.target_dh_m, atol=15.0)
    np.testing.assert_allclose(mach[i_f] - s.mach0, s.target_dmach, atol=0.01)
    assert q[: i_f + 1].max() <= s.q_peak_pa * 1.005
    assert ref.t_s[-1] >= ref.t_final_s + s.pad_s - 1e-9
