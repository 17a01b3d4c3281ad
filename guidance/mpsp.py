"""Padhi's terminal MPSP over the remaining time (the comparison law of Table 2).

Model predictive static programming (Padhi & Kothari 2009): the horizon is the whole remaining
flight, discretised by Euler (50) on a fine grid; the control is piecewise constant over
``n_segments`` segments of that grid (each segment's sensitivity is the sum of its intervals'
B^N_j). Only the terminal output is constrained,
``dY_N = sum_j B^N_j dU_j = Y*_f - Y_N`` (the k = N row of (31)), and the cost keeps
the controls close to the reference controls, ``1/2 sum (U_j + dU_j - U*_j)' R (...)``, which
has the closed-form solution used below. Controls are clipped to the box afterwards, and an
update whose predicted flight leaves the model's envelope is halved until it does not.

Trust region (an addition to Padhi's update; docs/method/paper-to-code.md, *MPSP and its trust
region*): the closed-form step
is the minimum-norm solution of a linearisation over the whole remaining flight, so far from
the solution it can be many degrees of alpha, and the nonlinear flight it predicts leaves the
atmosphere. With ``trust_fraction`` set, each iteration's control change is scaled down (its
direction kept) so that no component moves by more than ``trust_fraction`` times that
control's range ``u_max - u_min``: the step stays where the linearisation means something.
"""

from __future__ import annotations

import numpy as np

from guidance.core import tmpsp as _core
from guidance.errors import EnvelopeError
from guidance.tmpsp import ControlBounds, rollout

_N_OUT = 3
_MAX_HALVINGS = 8


def terminal_sensitivity(f_x: list[np.ndarray], f_u: list[np.ndarray]) -> np.ndarray:
    """B^N_j for j = 1..N-1 stacked side by side, shape (3, 2 (N-1)), by recursion (33)."""
    return _core.terminal_sensitivity(np.array(f_x, dtype=float), np.array(f_u, dtype=float))


def solve_terminal(
    model,
    x1: np.ndarray,
    y_final: np.ndarray,
    u_init: np.ndarray,
    u_ref: np.ndarray,
    beta: np.ndarray,
    step_s: float,
    segment_of_step: np.ndarray,
    r_weights: tuple[float, float],
    bounds: ControlBounds,
    max_iterations: int,
    tolerance: float,
    trust_fraction: float | None = None,
) -> np.ndarray:
    """Iterate the MPSP update until ``max |dU| < tolerance`` or the iteration limit.

    Parameters
    ----------
    x1 : numpy.ndarray, shape (4,)
    y_final : numpy.ndarray, shape (3,)
        Desired terminal output ``[h, v, gamma]``.
    u_init, u_ref : numpy.ndarray, shape (S, 2)
        Warm start and the reference controls of the S segments.
    step_s : float
        Euler step of the fine grid.
    segment_of_step : numpy.ndarray of int, shape (n_steps,)
        Segment index of every fine step (non-decreasing, covering 0..S-1).
    trust_fraction : float, optional
        Trust region: largest change of a control per iteration, as a fraction of its range
        (``None``: Padhi's full step).

    Returns
    -------
    numpy.ndarray, shape (S, 2)
    """
    u = np.clip(np.array(u_init, dtype=float), bounds.u_min, bounds.u_max)
    n_seg = u.shape[0]
    r_inv = 1.0 / np.tile(np.asarray(r_weights, float), n_seg)
    try:
        lin = rollout(model, x1, u[segment_of_step], beta, step_s)
    except EnvelopeError:
        if trust_fraction is None:
            raise
        # The warm start (last step's solution) predicts a flight out of the envelope from
        # today's state: start again from the reference controls.
        u = np.clip(np.array(u_ref, dtype=float), bounds.u_min, bounds.u_max)
        lin = rollout(model, x1, u[segment_of_step], beta, step_s)
    for _ in range(max_iterations):
        x, f_x, f_u = lin
        g_fine = terminal_sensitivity(f_x, f_u).reshape(_N_OUT, -1, 2)
        g = np.zeros((_N_OUT, n_seg, 2))
        np.add.at(g, (slice(None), segment_of_step), g_fine)
        g = g.reshape(_N_OUT, -1)
        a = (u_ref - u).reshape(-1)
        err = y_final - x[-1, :_N_OUT]
        gr = g * r_inv
        lam = np.linalg.solve(gr @ g.T, err - g @ a)
        du = a + gr.T @ lam
        if trust_fraction is not None:
            du = _trust_scaled(du, bounds, n_seg, trust_fraction)
        u_new = np.clip(u + du.reshape(u.shape), bounds.u_min, bounds.u_max)
        # Backtrack when the linearised update predicts a flight outside the model's
        # envelope (the remaining-time horizon is long, so a full step can overshoot wildly).
        for _halving in range(_MAX_HALVINGS):
            try:
                lin = rollout(model, x1, u_new[segment_of_step], beta, step_s)
                break
            except EnvelopeError:
                u_new = 0.5 * (u + u_new)
        else:
            return u
        step = np.max(np.abs(u_new - u))
        u = u_new
        if step < tolerance:
            break
    return u


def _trust_scaled(
    du: np.ndarray, bounds: ControlBounds, n_seg: int, trust_fraction: float
) -> np.ndarray:
    """``du`` scaled so that every |du_i| <= trust_fraction (u_max - u_min)_i, direction kept."""
    radius = trust_fraction * np.tile(bounds.u_max - bounds.u_min, n_seg)
    ratio = float(np.max(np.abs(du) / radius))
    return du / ratio if ratio > 1.0 else du
