"""The reference generator's check of its result (guidance.reference.check_reference).

A synthetic reference meets every limit and target of its settings; each case changes one thing
and expects the finding that names it (issue 17 item 19: a 24 km start reached Mach 9.06 for a
Mach 7 target without a word).
"""

import dataclasses
import math

import numpy as np
import pytest

from guidance.atmosphere import us76
from guidance.reference import Reference, check_reference
from guidance.settings import ReferenceSettings

SETTINGS = ReferenceSettings(
    h0_m=20_000.0,
    mach0=5.0,
    duration_s=100.0,
    target_dh_m=1000.0,
    target_dmach=2.0,
    q_peak_pa=1e9,  # out of the way except where a case sets it
    pad_s=10.0,
    dt_s=1.0,
)
T_S = np.arange(0.0, 111.0, 1.0)
RAMP = np.minimum(T_S, 100.0) / 100.0  # 0 -> 1 over the flight, held over the pad


def _reference(mach=None, h_m=None, gamma_deg=None, alpha_deg=None, throttle=None) -> Reference:
    """A straight climb 20 -> 21 km and Mach 5 -> 7 over 100 s, held over a 10 s pad."""
    ramp = np.minimum(T_S, 100.0) / 100.0
    h = 20_000.0 + 1000.0 * ramp if h_m is None else h_m
    m = 5.0 + 2.0 * ramp if mach is None else mach
    v = m * np.array([us76(float(hk))[3] for hk in h])
    gamma = np.zeros_like(T_S) if gamma_deg is None else np.radians(gamma_deg)
    x = np.column_stack([h, v, gamma, np.full_like(T_S, 130_000.0)])
    alpha = np.full_like(T_S, 4.0) if alpha_deg is None else alpha_deg
    p = np.full_like(T_S, 0.8) if throttle is None else throttle
    return Reference(t_s=T_S, x=x, u=np.column_stack([np.radians(alpha), p]), t_final_s=100.0)


def _base(name: str) -> np.ndarray:
    ref = _reference()
    return {
        "mach": ref.x[:, 1] / np.array([us76(float(h))[3] for h in ref.x[:, 0]]),
        "h_m": ref.x[:, 0].copy(),
        "gamma_deg": np.zeros_like(T_S),
        "alpha_deg": np.full_like(T_S, 4.0),
        "throttle": np.full_like(T_S, 0.8),
    }[name]


def _with(name: str, i: int, value: float) -> dict:
    arr = _base(name)
    arr[i] = value
    return {name: arr}


def test_a_reference_that_meets_its_settings_has_no_findings():
    ref = _reference()
    assert check_reference(ref, SETTINGS) == []
    assert check_reference(ref, dataclasses.replace(SETTINGS, monotonic_altitude=True)) == []


@pytest.mark.parametrize(
    ("change", "settings", "expected"),
    [
        # Mach 8 at t = 50 s for a Mach 7 target: 1.0 above, past the default 0.5
        (_with("mach", 50, 8.0), {}, {"mach_overshoot": (50.0, 8.0, 7.0)}),
        # alpha ramps to 15.5 deg (bound 15) and to -1 deg (bound 0) at the final time
        ({"alpha_deg": 14.0 + 1.5 * RAMP}, {}, {"alpha": (100.0, 15.5, 15.0)}),
        ({"alpha_deg": 1.0 - 2.0 * RAMP}, {}, {"alpha": (100.0, -1.0, 0.0)}),
        (_with("throttle", 70, 1.9), {}, {"throttle": (70.0, 1.9, 1.8)}),
        (_with("throttle", 70, 0.1), {}, {"throttle": (70.0, 0.1, 0.2)}),
        (_with("gamma_deg", 20, -3.0), {}, {"gamma": (20.0, -3.0, 2.0)}),
        # an alpha step of 3 deg over the second from t = 10 s (limit 2.5 deg/s)
        ({"alpha_deg": np.where(T_S > 10.0, 7.0, 4.0)}, {}, {"alpha_rate": (10.0, 3.0, 2.5)}),
        # the terminal targets, missed by more than a tenth of Table 1's tolerances
        ({}, {"target_dh_m": 1100.0}, {"terminal_h": (100.0, 21_000.0, 21_100.0)}),
        ({}, {"target_dmach": 2.05}, {"terminal_mach": (100.0, 7.0, 7.05)}),
        ({}, {"target_gamma_f_rad": math.radians(0.1)}, {"terminal_gamma": (100.0, 0.0, 0.1)}),
        # an altitude 5 m below the highest so far, where monotonic altitude is asked
        (
            _with("h_m", 60, 20_590.0 - 5.0),
            {"monotonic_altitude": True},
            {"altitude_drop": (60.0, 5.0, 1.0)},
        ),
    ],
    ids=[
        "mach",
        "alpha_high",
        "alpha_low",
        "throttle_high",
        "throttle_low",
        "gamma",
        "alpha_rate",
        "terminal_h",
        "terminal_mach",
        "terminal_gamma",
        "altitude_drop",
    ],
)
def test_each_limit_or_target_missed_is_one_finding(change, settings, expected):
    found = check_reference(_reference(**change), dataclasses.replace(SETTINGS, **settings))
    got = {f.check: (f.t_s, f.value, f.limit) for f in found}
    assert set(got) == set(expected), f"expected findings {set(expected)}, got {found}"
    for check, (t_s, value, limit) in expected.items():
        np.testing.assert_allclose(
            got[check], (t_s, value, limit), rtol=1e-9, atol=1e-9, err_msg=f"{check}: {found}"
        )
    for f in found:
        assert f.message and "\n" not in f.message, f"expected one line, got {f.message!r}"


def test_q_above_q_peak_is_a_finding_with_the_formula_value():
    ref = _reference()
    # q = 1/2 rho v^2 by the US76 table, worst at the end of the climb (Mach 7, 21 km)
    rho, a = us76(21_000.0)[2], us76(21_000.0)[3]
    q_end = 0.5 * rho * (7.0 * a) ** 2
    found = check_reference(ref, dataclasses.replace(SETTINGS, q_peak_pa=q_end - 1000.0))
    assert [f.check for f in found] == ["q_max"], found
    np.testing.assert_allclose(found[0].value, q_end / 1000.0, rtol=1e-9)
    np.testing.assert_allclose(found[0].limit, q_end / 1000.0 - 1.0, rtol=1e-12)
    # 50 Pa over is inside the check's 100 Pa tolerance (the output grid between SLSQP's points)
    assert check_reference(ref, dataclasses.replace(SETTINGS, q_peak_pa=q_end - 50.0)) == []


def test_small_overshoots_and_the_pad_are_not_findings():
    # Mach 7.4 is 0.4 above the target (default allowance 0.5); Mach 9 in the pad is not flown
    mach = _base("mach")
    mach[50], mach[105] = 7.4, 9.0
    assert check_reference(_reference(mach=mach), SETTINGS) == []
    # an altitude dip is reported only where monotonic altitude is asked
    assert check_reference(_reference(**_with("h_m", 60, 20_585.0)), SETTINGS) == []
    strict = dataclasses.replace(SETTINGS, mach_overshoot_max=0.2)
    assert [f.check for f in check_reference(_reference(mach=mach), strict)] == ["mach_overshoot"]
