"""The MPSP trust region: each iteration's control change stays inside it, direction kept."""

import math

import numpy as np
import pytest

from guidance.mpsp import solve_terminal
from guidance.tmpsp import ControlBounds, rollout
from harness.config.vehicle_data import load_ghame3

BOUNDS = ControlBounds()
X1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
N_SEG = 6
SEGMENT_OF_STEP = np.repeat(np.arange(N_SEG), 10)
U_REF = np.column_stack(
    [np.radians([3.7, 3.9, 4.0, 4.1, 4.0, 3.8]), [0.8, 0.85, 0.9, 0.9, 0.85, 0.8]]
)
R_WEIGHTS = (1000.0, 90000.0)


@pytest.fixture(scope="module")
def ghame():
    return load_ghame3()


def _solve(ghame, y_final, iterations, trust_fraction, u_init=U_REF):
    return solve_terminal(
        ghame,
        X1,
        y_final,
        u_init,
        U_REF,
        np.zeros(4),
        1.0,
        SEGMENT_OF_STEP,
        R_WEIGHTS,
        BOUNDS,
        iterations,
        1e-10,
        trust_fraction=trust_fraction,
    )


def test_one_iteration_moves_no_control_further_than_the_trust_region(ghame):
    x_ref, _, _ = rollout(ghame, X1, U_REF[SEGMENT_OF_STEP], np.zeros(4), 1.0)
    # 2 km higher at the end: Padhi's full step moves alpha by degrees
    y_final = x_ref[-1, :3] + np.array([2000.0, 0.0, 0.0])
    full = _solve(ghame, y_final, 1, None) - U_REF
    span = BOUNDS.u_max - BOUNDS.u_min
    assert np.max(np.abs(full) / span) > 0.05, f"the full step should exceed 5 %: {full}"
    limited = _solve(ghame, y_final, 1, 0.05) - U_REF
    np.testing.assert_allclose(
        np.max(np.abs(limited) / span),
        0.05,
        rtol=1e-9,
        err_msg="the binding component of the step should sit on the trust region",
    )
    # the same direction, scaled (no clipping happened: both are inside the box)
    scale = np.max(np.abs(full) / span) / 0.05
    np.testing.assert_allclose(limited * scale, full, rtol=1e-9, atol=1e-12)


def test_a_step_inside_the_trust_region_is_padhis_step(ghame):
    x_ref, _, _ = rollout(ghame, X1, U_REF[SEGMENT_OF_STEP], np.zeros(4), 1.0)
    y_final = x_ref[-1, :3] + np.array([5.0, 0.1, 0.0])
    np.testing.assert_array_equal(_solve(ghame, y_final, 3, 0.1), _solve(ghame, y_final, 3, None))


def test_a_warm_start_out_of_the_envelope_restarts_from_the_reference(ghame):
    x_ref, _, _ = rollout(ghame, X1, U_REF[SEGMENT_OF_STEP], np.zeros(4), 1.0)
    y_final = x_ref[-1, :3]
    u_bad = U_REF.copy()
    u_bad[:] = [BOUNDS.alpha_max_rad, 2.0]  # 21 deg at full throttle: the flight climbs past 86 km
    with pytest.raises(Exception, match="outside"):
        _solve(ghame, y_final, 1, None, u_init=u_bad)
    u = _solve(ghame, y_final, 3, 0.1, u_init=u_bad)
    # the target is the reference's own end: from the reference start, nothing to change
    np.testing.assert_allclose(u, U_REF, atol=1e-6, err_msg="expected the reference controls")
