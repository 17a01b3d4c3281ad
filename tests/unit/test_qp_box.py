"""Controls leaving the T-MPSP QP (43) are brought onto the box (5) within DAQP's tolerance.

DAQP accepts a point whose rows ``a z <= b`` are violated by up to its primal tolerance (1e-6),
so an optimum on a bound can put a control a little outside the box; the guidance model's tables
end at the box (throttle 0..2), and the next rollout raised ``TableRangeError`` on it (issue 17
item 18: a throttle of -6.35e-7 on jsbsim_nominal with elevator_effectiveness = 0.3). A control
further out than the tolerance is a defect and raises :class:`guidance.errors.SolverError`.
"""

import math
from types import SimpleNamespace

import daqp
import numpy as np
import pytest

from guidance.core import qp as core_qp
from guidance.core import tmpsp as core_tmpsp
from guidance.core.errors import BOX_ALPHA, BOX_THROTTLE, OK
from guidance.errors import SolverError
from guidance.path_constraint import DynamicPressureLimit
from guidance.tmpsp import ControlBounds, TmpspSettings, rollout, solve_window

BOUNDS = ControlBounds()
U_MIN, U_MAX = BOUNDS.u_min, BOUNDS.u_max  # [-3 deg, 0], [21 deg, 2] (Table 1)
BETA = np.array([0.1, -0.05, -0.1, 0.1])
X1 = np.array([21_000.0, 1600.0, math.radians(0.5), 130_000.0])
N_CTRL = 6
SETTINGS = TmpspSettings(window_step_s=1.0, max_iterations=3, tolerance=1e-9)


def _daqp_box(excess: float) -> tuple[np.ndarray, int]:
    """DAQP on ``min 1/2 |z|^2 - [0.3, -excess] . z`` subject to ``z_1 >= 0``."""
    hess, grad = np.eye(2), -np.array([0.3, -excess])
    a, b = np.array([[0.0, -1.0]]), np.zeros(1)
    z, _, flag, _ = daqp.solve(hess, grad, a, b, np.full(1, -1e30), np.zeros(1, dtype=np.intc))
    return z, flag


def test_daqp_accepts_a_point_outside_a_row_by_less_than_its_primal_tolerance():
    # The premise: the unconstrained optimum z_1 = -excess is accepted as feasible while the
    # violation is below primal_tol, and the row is made active (z_1 = 0 exactly) above it.
    assert core_qp.PRIMAL_TOL == 1e-6, f"expected daqp's default 1e-6, got {core_qp.PRIMAL_TOL}"
    z, flag = _daqp_box(5e-7)
    assert flag == 1 and z[1] == -5e-7, f"expected z_1 = -5e-7 returned as optimal, got {z}"
    z, flag = _daqp_box(5e-6)
    assert flag == 1 and z[1] == 0.0, f"expected the row active (z_1 = 0), got {z}"


def _u(alpha_rad: float, throttle: float) -> np.ndarray:
    u = np.tile([math.radians(4.0), 0.8], (3, 1))
    u[1] = alpha_rad, throttle
    return u


@pytest.mark.parametrize(
    ("alpha_rad", "throttle", "expected"),
    [
        (math.radians(4.0), -1e-7, (math.radians(4.0), 0.0)),
        (math.radians(4.0), -6.35473e-07, (math.radians(4.0), 0.0)),
        (math.radians(4.0), 2.0 + 9e-7, (math.radians(4.0), 2.0)),
        (U_MIN[0] - 1e-7, 0.5, (U_MIN[0], 0.5)),
        (U_MAX[0] + 1e-7, 0.5, (U_MAX[0], 0.5)),
    ],
    ids=["throttle-1e-7", "throttle-issue17", "throttle-over-2", "alpha-below", "alpha-above"],
)
def test_project_box_sets_a_control_within_the_tolerance_to_its_bound(
    alpha_rad, throttle, expected
):
    u = _u(alpha_rad, throttle)
    before = u.copy()
    status, value = core_tmpsp.project_box(u, U_MIN, U_MAX, core_qp.BOX_TOL)
    assert (status, value) == (OK, 0.0), f"expected OK, got status {status} value {value}"
    assert tuple(u[1]) == expected, f"expected node 1 = {expected}, got {tuple(u[1])}"
    np.testing.assert_array_equal(u[[0, 2]], before[[0, 2]], err_msg="nodes inside the box moved")


def test_project_box_leaves_controls_inside_the_box_bit_for_bit():
    rng = np.random.default_rng(17)
    u = np.column_stack([rng.uniform(U_MIN[0], U_MAX[0], 50), rng.uniform(0.0, 2.0, 50)])
    u[0], u[1] = U_MIN, U_MAX  # on the bounds exactly
    before = u.copy()
    assert core_tmpsp.project_box(u, U_MIN, U_MAX, core_qp.BOX_TOL) == (OK, 0.0)
    assert u.tobytes() == before.tobytes(), "a control inside the box changed"


@pytest.mark.parametrize(
    ("alpha_rad", "throttle", "status", "value"),
    [
        (math.radians(4.0), -1.1e-6, BOX_THROTTLE, -1.1e-6),
        (math.radians(4.0), 2.0 + 1e-5, BOX_THROTTLE, 2.0 + 1e-5),
        (U_MAX[0] + 2e-6, 0.5, BOX_ALPHA, U_MAX[0] + 2e-6),
    ],
    ids=["throttle-below", "throttle-above", "alpha-above"],
)
def test_project_box_refuses_a_control_beyond_the_tolerance(alpha_rad, throttle, status, value):
    u = _u(alpha_rad, throttle)
    got = core_tmpsp.project_box(u, U_MIN, U_MAX, core_qp.BOX_TOL)
    assert got == (status, value), f"expected ({status}, {value}), got {got}"


def test_project_box_leaves_nan_to_the_rollout():
    u = _u(math.radians(4.0), float("nan"))
    assert core_tmpsp.project_box(u, U_MIN, U_MAX, core_qp.BOX_TOL) == (OK, 0.0)
    assert math.isnan(u[1, 1]), "NaN was replaced"


# ---------------------------------------------------------------- solve_window, end to end


def _shift_first_solve(excess: float):
    """A QP wrapper whose first solution puts node 0's throttle ``excess`` below 0.

    The box rows come first (upper then lower, one per control), so ``b[nv + 1]`` is node 0's
    throttle minus its lower bound 0: ``dU_1 = -b[nv + 1] - excess`` lands ``excess`` outside.
    """
    calls = []

    def shifted(z: np.ndarray, b: np.ndarray, nv: int) -> np.ndarray:
        calls.append(1)
        if len(calls) == 1:
            z = z.copy()
            z[1] = -b[nv + 1] - excess
        return z

    return shifted


def _window_inputs(ghame):
    u_hold = np.tile([math.radians(3.7), 0.8], (N_CTRL, 1))
    x_hold, _, _ = rollout(ghame, X1, u_hold, BETA, SETTINGS.window_step_s)
    return x_hold[1:, :3] + np.array([50.0, 5.0, 0.0]), u_hold


def _solve_path(ghame, monkeypatch, excess):
    """``proposed_q``'s route: the q rows' QP (guidance.path_constraint.solve_qp) shifted."""
    import guidance.path_constraint as pc

    shift, real = _shift_first_solve(excess), pc.solve_qp
    nv = 2 * N_CTRL
    monkeypatch.setattr(pc, "solve_qp", lambda h, g, a, b: shift(real(h, g, a, b), b, nv))
    y_ref, u_init = _window_inputs(ghame)
    path = DynamicPressureLimit(1e9)  # far above: the q rows stay inactive
    return solve_window(ghame, X1, y_ref, u_init, BETA, BOUNDS, SETTINGS, path=path)


def _solve_direct(ghame, monkeypatch, excess):
    """The plain ``qp`` route through ``daqp.solve`` (DAQP's C API taken as unavailable)."""
    import guidance.tmpsp as tm

    shift, real = _shift_first_solve(excess), daqp.solve

    def solve(h, g, a, b, *rest):
        z, *tail = real(h, g, a, b, *rest)
        return (shift(z, b, 2 * N_CTRL), *tail)

    monkeypatch.setattr(tm, "qp_constants", lambda *args: None)
    monkeypatch.setattr(tm, "daqp", SimpleNamespace(solve=solve))
    y_ref, u_init = _window_inputs(ghame)
    return solve_window(ghame, X1, y_ref, u_init, BETA, BOUNDS, SETTINGS)


def _solve_compiled(ghame, monkeypatch, excess):
    """The plain ``qp`` route's compiled iteration, run as Python around the compiled QP call.

    ``window_solve_qp.py_func`` is the kernel's own source; it calls ``qp.solve`` (compiled,
    shifted here), ``window_qp`` and ``project_box`` (compiled) as the kernel does.
    """
    import guidance.tmpsp as tm

    assert core_qp.AVAILABLE, "DAQP's C API is not available: the compiled route is not used"
    shift, real = _shift_first_solve(excess), core_qp.solve

    def solve(h, g, a, b, settings):
        z, flag = real(h, g, a, b, settings)
        return shift(z, b, 2 * N_CTRL), flag

    monkeypatch.setattr(core_qp, "solve", solve)
    monkeypatch.setattr(tm._core, "window_solve_qp", core_tmpsp.window_solve_qp.py_func)
    y_ref, u_init = _window_inputs(ghame)
    return solve_window(ghame, X1, y_ref, u_init, BETA, BOUNDS, SETTINGS)


ROUTES = pytest.mark.parametrize(
    "route", [_solve_path, _solve_direct, _solve_compiled], ids=["q_rows", "daqp", "compiled"]
)


@ROUTES
def test_aqp_solution_1e7_outside_the_box_is_projected_before_the_next_rollout(
    ghame, monkeypatch, route
):
    # Before the fix the second iteration's rollout raised TableRangeError (throttle -1e-07).
    sol = route(ghame, monkeypatch, 1e-7)
    assert sol.iterations == SETTINGS.max_iterations or sol.converged, sol
    assert np.all(sol.u >= U_MIN) and np.all(sol.u <= U_MAX), (
        f"expected the window's controls inside the box, got {sol.u}"
    )


@ROUTES
def test_aqp_solution_beyond_the_tolerance_raises_solver_error(ghame, monkeypatch, route):
    with pytest.raises(SolverError, match=r"throttle = -1e-05, outside the control box"):
        route(ghame, monkeypatch, 1e-5)
