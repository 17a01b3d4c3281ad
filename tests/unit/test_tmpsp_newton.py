"""The compiled ``none`` / ``paper`` T-MPSP iteration (guidance/core/tmpsp.py, core/lapack.py).

The compiled iteration must give the Python iteration's numbers to the bit (the closed loop
amplifies any last-bit change): numpy's dgesv called from the kernel against ``np.linalg.solve``,
the closed-form paper penalty against ``guidance.tmpsp._paper_penalty``, and whole windows
against ``solve_window``'s Python loop.
"""

import itertools
import math

import numpy as np
import pytest

from guidance.core import lapack
from guidance.core import tmpsp as core_tmpsp
from guidance.tmpsp import ControlBounds, TmpspSettings, _paper_penalty, rollout, solve_window
from tests.fixtures.windows import assert_same_windows, window_cases

pytestmark = pytest.mark.skipif(
    not lapack.AVAILABLE, reason=f"numpy's dgesv not callable: {lapack.UNAVAILABLE_REASON}"
)

BOUNDS = ControlBounds()


def _window_hessians(model, rng, count):
    """H, g of real windows (35) (the weights of paper_comparison), some far from converged."""
    q_bar, r_bar = np.tile([1.11, 1.96, 5e3], 6), np.tile([1e3, 9e4], 6)
    for _ in range(count):
        x1 = np.array([rng.uniform(21_000.0, 23_000.0), rng.uniform(1550.0, 1800.0), 0.005, 1.3e5])
        u = np.column_stack([np.radians(rng.uniform(3.0, 7.0, 6)), rng.uniform(0.4, 1.6, 6)])
        y_ref = rollout(model, x1, u, np.zeros(4), 2.0)[0][1:, :3] + [rng.normal(0, 300), 20, 0]
        st, _, _, _, hess, grad = core_tmpsp.window_objective(
            model.arrays, x1, u, rng.uniform(-0.1, 0.1, 4), 2.0, y_ref, q_bar, r_bar
        )
        assert st == 0, f"window left the tables (status {st})"
        yield hess, grad


def test_dgesv_is_numpy_solve_to_the_bit(ghame):
    """Window Hessians, random SPD 12 x 12 and random square systems: np.linalg.solve's bits."""
    rng = np.random.default_rng(5)
    systems = [(h, -g) for h, g in _window_hessians(ghame, rng, 100)]
    for _ in range(300):
        m = rng.standard_normal((12, 12))
        systems.append((m @ m.T + 0.1 * np.eye(12), rng.standard_normal(12)))
    for n in rng.integers(1, 25, 100):
        systems.append((rng.standard_normal((n, n)), rng.standard_normal(n)))
    for i, (a, b) in enumerate(systems):
        x, info = lapack.solve(a, b)
        assert info == 0, f"system {i}: dgesv info {info} on a regular matrix"
        np.testing.assert_array_equal(x, np.linalg.solve(a, b), err_msg=f"system {i}")
    # the non-symmetric systems tell A from A' (a transposed copy would solve A' x = b)
    a, b = systems[-1]
    assert not np.array_equal(lapack.solve(np.ascontiguousarray(a.T), b)[0], lapack.solve(a, b)[0])


def test_dgesv_reports_a_singular_matrix():
    a = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]])  # row 2 = 2 row 1
    _, info = lapack.solve(a, np.ones(3))
    assert info > 0, f"expected dgesv info > 0 (U exactly singular), got {info}"
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        np.linalg.solve(a, np.ones(3))


@pytest.mark.parametrize("n", [1, 2, 3, 6, 9])
def test_paper_penalty_is_the_python_one_to_the_bit(n):
    """add_paper_penalty = H + _paper_penalty's Hessian, g + its linear term, bit for bit."""
    rng = np.random.default_rng(n)
    for _ in range(50):
        u = np.column_stack([rng.uniform(-0.1, 0.4, n), rng.uniform(-0.5, 2.5, n)])
        sigma = tuple(10.0 ** rng.uniform(-2, 4, 4))
        step_s = float(rng.uniform(0.5, 3.0))
        hess = rng.standard_normal((2 * n, 2 * n))
        grad = rng.standard_normal(2 * n)
        h_pen, g_pen = _paper_penalty(u, BOUNDS, step_s, sigma)
        got_h, got_g = hess.copy(), grad.copy()
        rate_lim = step_s * float(BOUNDS.alpha_rate_max_radps)
        core_tmpsp.add_paper_penalty(
            got_h, got_g, u, BOUNDS.u_min, BOUNDS.u_max, rate_lim, np.array(sigma)
        )
        np.testing.assert_array_equal(got_h, hess + h_pen, err_msg=f"n={n}: Hessian")
        np.testing.assert_array_equal(got_g, grad + g_pen, err_msg=f"n={n}: linear term")


@pytest.mark.parametrize("treatment", ["none", "paper"])
def test_compiled_window_iteration_is_the_python_one(ghame, monkeypatch, treatment):
    """solve_window through the compiled iteration equals its Python loop, bit for bit."""
    settings = [
        TmpspSettings(
            window_step_s=2.0,
            q_weights=(1.11, 1.96, 5e3),
            r_weights=(1e3, 9e4),
            max_iterations=12,
            tolerance=tol,
            treatment=treatment,
        )
        for tol in (1e-4, 3e-3)
    ]
    cases = list(window_cases(ghame, np.random.default_rng(9), 40))

    def solve_all():
        out = []
        for (x1, y_ref, u0, beta, _), st in itertools.product(cases, settings):
            try:
                out.append(solve_window(ghame, x1, y_ref, u0, beta, BOUNDS, st, 0.07, 1.0))
            except (ArithmeticError, ValueError) as exc:  # a window that leaves the tables
                out.append(f"{type(exc).__name__}: {exc}")
        return out

    compiled = solve_all()
    monkeypatch.setattr(lapack, "AVAILABLE", False)  # the Python loop: np.linalg.solve
    python = assert_same_windows(compiled, solve_all())
    if treatment == "none":  # the clip after the step keeps U in the box
        assert all(np.all(s.u >= BOUNDS.u_min) and np.all(s.u <= BOUNDS.u_max) for s in python)


def test_compiled_window_raises_numpys_error_on_a_singular_hessian(ghame, monkeypatch):
    """No weights at all: H = 0, and both paths raise np.linalg.solve's LinAlgError."""
    x1 = np.array([22_000.0, 1650.0, 0.005, 1.3e5])
    u0 = np.column_stack([np.full(6, math.radians(4.0)), np.full(6, 0.8)])
    x, _, _ = rollout(ghame, x1, u0, np.zeros(4), 2.0)
    settings = TmpspSettings(q_weights=(0.0, 0.0, 0.0), r_weights=(0.0, 0.0), treatment="none")
    for available in (True, False):
        monkeypatch.setattr(lapack, "AVAILABLE", available)
        with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
            solve_window(ghame, x1, x[1:, :3], u0, np.zeros(4), BOUNDS, settings)
