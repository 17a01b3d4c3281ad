"""The control bounds (5)-(6) as the plants and the laws apply them, and as the runner counts
their violations; the open loop's replay of the reference controls.

``ControlBounds.limit`` is scalar code spelled out for speed: it must give np.clip's numbers (box
first, then the alpha-rate band around the previous alpha), NaN kept.
"""

import math

import numpy as np

from guidance.laws import OpenLoop
from guidance.reference import Reference
from guidance.settings import ControlBounds
from harness.sim.closed_loop import VIOLATION_TOL, violation_counts

BOUNDS = ControlBounds()


def _clip(u, u_prev, hold_s, b=BOUNDS):
    u = np.clip(u, b.u_min, b.u_max)
    step = b.alpha_rate_max_radps * hold_s
    return np.array([np.clip(u[0], u_prev[0] - step, u_prev[0] + step), u[1]])


def test_limit_gives_np_clips_numbers_box_then_rate():
    rng = np.random.default_rng(4)
    for k in range(5000):
        u = np.array([rng.normal(0.1, 0.3), rng.normal(1.0, 1.2)])
        u_prev = np.array([rng.normal(0.1, 0.3), rng.normal(1.0, 1.2)])
        hold = float(rng.choice([0.1, 1.0, 2.0]))
        if k % 17 == 0:
            u[k % 2] = np.nan
        np.testing.assert_array_equal(
            BOUNDS.limit(u, u_prev, hold), _clip(u, u_prev, hold), err_msg=f"{u}, {u_prev}"
        )


def test_limit_holds_the_bounds_of_its_own_instance():
    """A scenario's tighter bounds, not the defaults (the float copy is per instance)."""
    tight = ControlBounds(alpha_max_rad=math.radians(10.0), throttle_max=1.0)
    u, u_prev = np.array([0.3, 1.7]), np.array([math.radians(10.5), 0.0])
    np.testing.assert_array_equal(
        tight.limit(u, u_prev, 1.0), [math.radians(10.0), 1.0], err_msg="tight box"
    )
    np.testing.assert_array_equal(
        BOUNDS.limit(u, u_prev, 1.0), [math.radians(15.5), 1.7], err_msg="default box, rate"
    )


def test_violation_counts_count_each_kind_within_the_tolerance():
    d = math.radians(5.0)  # the default alpha rate over a 1 s period
    lo, hi = BOUNDS.alpha_min_rad, BOUNDS.alpha_max_rad
    u = np.array(
        [
            [lo - 2 * VIOLATION_TOL, 1.0],  # alpha below the box
            [lo - 0.5 * VIOLATION_TOL, 2.0 + 2 * VIOLATION_TOL],  # alpha inside tol; throttle
            [hi + 2 * VIOLATION_TOL, -2 * VIOLATION_TOL],  # alpha above; throttle below
            [0.0, 1.0],  # from hi: a rate violation
            [0.0 + d, 1.0],  # exactly the rate: none
        ]
    )
    prev = np.concatenate(([lo], u[:-1, 0]))
    got = violation_counts(u, prev, BOUNDS, 1.0)
    # rate: row 2 (lo -> hi) and row 3 (hi -> 0) break it; rows 0, 1, 4 do not
    assert got == {"alpha": 2, "throttle": 2, "alpha_rate": 2}, f"got {got}"


def test_open_loop_replays_the_reference_control_at_mid_period():
    t = np.arange(0.0, 20.05, 0.1)
    u = np.column_stack([0.05 + 0.01 * np.sin(t), 0.8 + 0.1 * np.cos(t)])
    ref = Reference(t_s=t, x=np.zeros((t.size, 4)), u=u, t_final_s=18.0)
    law = OpenLoop(ref, 1.0)
    for t_s in [0.0, 1.0, 7.0, 19.0, 0.25, 19.5]:  # on the period grid, and off it
        want = np.array([np.interp(t_s + 0.5, t, u[:, 0]), np.interp(t_s + 0.5, t, u[:, 1])])
        got = law.command(t_s, None, None, None)
        np.testing.assert_array_equal(got, want, err_msg=f"control at t = {t_s} s")
        got[0] = -1.0  # the caller's copy
        assert law.command(t_s, None, None, None)[0] != -1.0, "command must return a copy"
