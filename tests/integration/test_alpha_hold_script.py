"""The aircraft's own autopilot in stock JSBSim: ``aircraft/ghame/scripts/alpha_hold.xml``
flown through the jsbsim package alone (no harness code), from the CADAC runs' trimmed start.

Limits: before the step the feedforward trim holds alpha to 0.002 deg (the nominal vehicle is
the design model, so only the pitch-rate term moves it); after the 1 deg step (slewed at
5 deg/s) the step-response limits of the harness test: overshoot <= 25 %, error over the last
5 s <= 0.01 deg (1 % of the step).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

AIRCRAFT = Path(__file__).resolve().parents[2] / "aircraft"
ALPHA0_DEG, STEP_DEG, T_STEP_S, T_END_S = 4.305896, 1.0, 5.0, 15.0


@pytest.mark.jsbsim
def test_alpha_hold_script_settles_on_the_command():
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(AIRCRAFT))
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(".")
    assert fdm.load_script("ghame/scripts/alpha_hold.xml"), "load_script returned False"
    assert fdm.run_ic(), "run_ic failed"
    t, alpha, cmd = [], [], []
    while fdm.run():
        t.append(fdm["simulation/sim-time-sec"])
        alpha.append(fdm["aero/alpha-deg"])
        cmd.append(math.degrees(fdm["ghame/ap/alpha-cmd-rad"]))
    t, alpha = np.array(t), np.array(alpha)
    assert t[-1] >= T_END_S - 0.02, f"expected the script to run to {T_END_S} s, got {t[-1]}"
    hold = alpha[t < T_STEP_S]
    np.testing.assert_allclose(
        hold, ALPHA0_DEG, atol=2e-3, err_msg="trimmed start: alpha vs its command"
    )
    np.testing.assert_allclose(cmd[-1], ALPHA0_DEG + STEP_DEG, atol=1e-9, err_msg="command")
    after = alpha[t > T_STEP_S] - ALPHA0_DEG
    overshoot = (after.max() - STEP_DEG) / STEP_DEG * 100.0
    assert overshoot <= 25.0, f"expected overshoot <= 25 %, got {overshoot:.1f} %"
    np.testing.assert_allclose(
        alpha[t > T_END_S - 5.0], ALPHA0_DEG + STEP_DEG, atol=0.01,
        err_msg="alpha vs the stepped command over the last 5 s",
    )  # fmt: skip
    assert np.max(np.abs([fdm["attitude/phi-deg"], fdm["aero/beta-deg"]])) < 1e-3
