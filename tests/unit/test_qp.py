"""DAQP's C API called from compiled code (guidance/core/qp.py) against the daqp.solve wrapper.

The compiled call must give daqp.solve's numbers to the bit (the closed loop amplifies any
last-bit change), on random QPs and on the real window QPs (43) of T-MPSP, feasible or not.
"""

import itertools
import math

import daqp
import numpy as np
import pytest

from guidance.core import qp as core_qp
from guidance.core import tmpsp as core_tmpsp
from guidance.tmpsp import ControlBounds, TmpspSettings, _weights, rollout, solve_window
from tests.fixtures.windows import assert_same_windows, window_cases

pytestmark = pytest.mark.skipif(
    not core_qp.AVAILABLE, reason=f"compiled DAQP call unavailable: {core_qp.UNAVAILABLE_REASON}"
)

BOUNDS = ControlBounds()


def _wrapper(hess, grad, a, b):
    """What guidance.tmpsp called before: daqp.solve with no lower bounds, all inequalities."""
    z, _, flag, _ = daqp.solve(hess, grad, a, b, np.full(b.size, -1e30), np.zeros(b.size, np.intc))
    return z, flag


def _assert_same(hess, grad, a, b, what):
    z_ref, flag_ref = _wrapper(hess, grad, a, b)
    z, flag = core_qp.solve(hess, grad, a, b, core_qp.SETTINGS)
    assert flag == flag_ref, f"{what}: expected DAQP exit flag {flag_ref}, got {flag}"
    if flag_ref > 0:
        np.testing.assert_array_equal(z, z_ref, err_msg=f"{what}: solution differs from daqp.solve")
    return flag_ref


def test_random_qps_match_daqp_solve_to_the_bit():
    rng = np.random.default_rng(11)
    flags = {}
    for i in range(1500):
        n = int(rng.integers(1, 16))
        m = int(rng.integers(0, 40))
        root = rng.standard_normal((n, n))
        hess = root @ root.T + rng.uniform(1e-3, 1.0) * np.eye(n)
        grad = rng.standard_normal(n) * 10.0 ** rng.uniform(-3, 3)
        a = rng.standard_normal((m, n))
        b = rng.standard_normal(m) * rng.uniform(0.01, 3.0)
        flag = _assert_same(hess, grad, a, b, f"random QP {i} (n={n}, m={m})")
        flags[flag] = flags.get(flag, 0) + 1
    # the draw covers optimal and infeasible problems, so both exits are compared
    assert flags.get(1, 0) > 300 and flags.get(-1, 0) > 100, f"exit flags drawn: {flags}"


def _window_qps(model, rng, count):
    """The QPs (43) of real T-MPSP windows: a rollout near trim, targets off by up to 800 m."""
    settings = TmpspSettings(window_step_s=1.0)
    n = settings.horizon - 1
    q_bar, r_bar = _weights(settings.q_weights, settings.r_weights, n)
    for _ in range(count):
        x1 = np.array(
            [
                rng.uniform(20_500.0, 24_000.0),
                rng.uniform(1500.0, 1900.0),
                math.radians(rng.uniform(-1.0, 2.0)),
                rng.uniform(110_000.0, 136_000.0),
            ]
        )
        u = np.column_stack(
            [
                np.radians(rng.uniform(0.0, 12.0) + rng.normal(0.0, 1.0, n).cumsum()),
                rng.uniform(0.3, 1.5) + rng.normal(0.0, 0.05, n).cumsum(),
            ]
        )
        u = np.clip(u, BOUNDS.u_min, BOUNDS.u_max)
        beta = rng.uniform(-0.1, 0.1, 4)
        x, _, _ = rollout(model, x1, u, beta, 1.0)
        offset = [rng.uniform(-800, 800), rng.uniform(-40, 40), math.radians(rng.uniform(-1, 1))]
        y_ref = np.ascontiguousarray(x[1:, :3] + offset)
        # alpha_prev up to 30 deg away: some start rows cannot be met (an infeasible QP)
        alpha_prev = u[0, 0] + math.radians(rng.uniform(-30.0, 30.0))
        status, _, _, _, hess, grad, a, b = core_tmpsp.window_qp(
            model.arrays, x1, u, beta, 1.0, y_ref, q_bar, r_bar, BOUNDS.u_min, BOUNDS.u_max,
            BOUNDS.alpha_rate_max_radps, True, alpha_prev, rng.uniform(0.2, 1.0),
        )  # fmt: skip
        assert status == 0
        yield hess, grad, a, b


def test_window_qps_match_daqp_solve_to_the_bit(ghame):
    flags = [
        _assert_same(hess, grad, a, b, f"window QP {i}")
        for i, (hess, grad, a, b) in enumerate(_window_qps(ghame, np.random.default_rng(5), 300))
    ]
    assert flags.count(1) > 100 and flags.count(-1) > 10, f"exit flags drawn: {set(flags)}"


def test_clip_box_is_numpy_clip_to_the_bit():
    rng = np.random.default_rng(3)
    u = rng.uniform(-1.0, 3.0, (200, 2))
    u[::7] = BOUNDS.u_min  # on the bounds, and the sign of zero on a tie
    u[1::7] = BOUNDS.u_max
    u[2::7, 1] = -0.0
    u[3::7] = np.nan
    got = core_tmpsp.clip_box(u, BOUNDS.u_min, BOUNDS.u_max)
    want = np.clip(u, BOUNDS.u_min, BOUNDS.u_max)
    np.testing.assert_array_equal(got, want, err_msg="clip_box differs from np.clip")
    np.testing.assert_array_equal(np.signbit(got), np.signbit(want), err_msg="sign of zero")


def test_compiled_window_iteration_is_the_python_one(ghame, monkeypatch):
    """solve_window through the compiled iteration equals its daqp.solve loop, bit for bit."""
    # the weights of scenarios/paper_comparison.toml; the looser tolerance stops early
    settings = [
        TmpspSettings(
            window_step_s=2.0,
            q_weights=(1.11, 1.96, 5e3),
            r_weights=(1e3, 9e4),
            max_iterations=12,
            tolerance=tol,
        )
        for tol in (1e-4, 3e-3)
    ]
    cases = list(window_cases(ghame, np.random.default_rng(8), 40))

    def solve_all():
        out = []
        for (x1, y_ref, u0, beta, alpha_prev), period, st in itertools.product(
            cases, (1.0, 2.0), settings
        ):
            try:
                out.append(solve_window(ghame, x1, y_ref, u0, beta, BOUNDS, st, alpha_prev, period))
            except (ArithmeticError, ValueError) as exc:  # a table left by DAQP's tolerance
                out.append(f"{type(exc).__name__}: {exc}")
        return out

    compiled = solve_all()
    monkeypatch.setattr(core_qp, "AVAILABLE", False)  # the fallback: daqp.solve per iteration
    assert_same_windows(compiled, solve_all())


def test_compiled_window_reports_an_infeasible_start_row(ghame):
    x1 = np.array([22_000.0, 1650.0, 0.005, 1.3e5])
    u0 = np.column_stack([np.full(6, math.radians(4.0)), np.full(6, 0.8)])
    x, _, _ = rollout(ghame, x1, u0, np.zeros(4), 1.0)
    settings = TmpspSettings(window_step_s=1.0)
    # the last alpha 40 deg: 35 deg above the box top, out of reach of 5 deg/s in 1 s
    with pytest.raises(FloatingPointError, match=r"window QP \(43\) is infeasible"):
        solve_window(ghame, x1, x[1:, :3], u0, np.zeros(4), BOUNDS, settings, math.radians(40.0))


def test_abi_guard_refuses_another_daqp_series(monkeypatch):
    monkeypatch.setattr(core_qp.metadata, "version", lambda name: "0.12.0")
    settings, function, reason = core_qp._bind()
    assert settings is None and function is None
    assert reason == "daqp 0.12.0 is not the tested 0.11 series", reason


def test_abi_guard_checks_the_settings_against_the_wrapper(monkeypatch):
    """A struct whose fields do not hold daqp.solve's defaults is refused (layout changed)."""
    fields = list(core_qp.SETTINGS_FIELDS)
    fields[5], fields[6] = fields[6], fields[5]  # iter_limit where cycle_tol is
    monkeypatch.setattr(core_qp, "SETTINGS_FIELDS", tuple(fields))
    settings, _, reason = core_qp._bind()
    assert settings is None
    assert "DAQPSettings.iter_limit differs from daqp.solve's" in reason, reason


def test_settings_are_the_wrappers_defaults():
    """The buffer holds daqp.solve's default settings, field by field, at the 0.11 offsets."""
    offsets, size = core_qp._settings_offsets()
    assert size == core_qp.SETTINGS.nbytes == 136
    raw = core_qp.SETTINGS.view(np.uint8)
    expected = {"primal_tol": 1e-6, "dual_tol": 1e-12, "iter_limit": 10000, "fval_bound": 1e30}
    expected.update(eps_prox=-1e-6, sing_tol=3.7e-11, eq_reduction=0, presolve=1)
    for (name, kind), off in zip(core_qp.SETTINGS_FIELDS, offsets, strict=True):
        if name in expected:
            dtype, width = (np.float64, 8) if kind == "d" else (np.int32, 4)
            got = raw[off : off + width].view(dtype)[0]
            assert got == expected[name], f"{name}: expected {expected[name]}, got {got}"
