"""Improved T-MPSP (Section 3.2): sensitivity recursion (33) and the window solve (43)-(49).

A window has ``N_y`` nodes ``t_1 .. t_Ny`` spaced by ``h``; controls ``U_1 .. U_{Ny-1}`` are held
over each interval and the model is discretised by Euler (50). Each iteration linearises the
rollout, forms the output sensitivities ``dY_k = sum_j B^k_j dU_j`` (31)-(33), solves for ``dU``
and sets ``U <- U + dU`` (49), until ``|dU|`` is small or the iteration limit is reached.

Constraint treatments (docs/decisions.md D5):

``none``
    Tracking law (35) only; ``U + dU`` is clipped to the box afterwards (classic T-MPSP).
``paper``
    The unconditional penalties of (44), solved in closed form as (47)-(48). They are added
    whether or not a row is active, so they pull ``U`` to the box centre and every alpha rate
    to zero: a regularised tracking law that does not enforce (5)-(6).
``active_set``
    Exterior penalty on the rows violated at the current solution, re-solved until that set
    no longer changes; the small residual violation of a finite penalty (relative size about
    ``1 / active_set_sigma``) is removed from the box rows by a final projection.
``qp``
    The exact QP (43), solved by DAQP (dual active-set, exact to round-off) via ``qpsolvers``.

The alpha-rate rows include the window's first control against the alpha applied last
(docs/decisions.md D7); the throttle has no rate bound in Table 1, so only alpha has rate rows. The
rate inequalities are the corrected form of (42) (docs/decisions.md D4), summed over k = 1..Ny-2
(D6).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from guidance.dynamics import state_derivative_jacobians
from guidance.names import TREATMENTS
from guidance.vehicle import GhameModel

_N_OUT = 3  # Y = [h, v, gamma]


@dataclass(frozen=True)
class ControlBounds:
    """Control constraints (5)-(6), SI (Table 1 defaults)."""

    alpha_min_rad: float = np.radians(-3.0)
    alpha_max_rad: float = np.radians(21.0)
    throttle_min: float = 0.0
    throttle_max: float = 2.0
    alpha_rate_max_radps: float = np.radians(5.0)

    @property
    def u_min(self) -> np.ndarray:
        return np.array([self.alpha_min_rad, self.throttle_min])

    @property
    def u_max(self) -> np.ndarray:
        return np.array([self.alpha_max_rad, self.throttle_max])

    def limit(self, u: np.ndarray, u_prev: np.ndarray, hold_s: float) -> np.ndarray:
        """``u`` clipped to the box (5) and to the alpha rate (6) from ``u_prev`` over ``hold_s``.

        Returns a new array, shape (2,).
        """
        out = np.clip(np.asarray(u, dtype=float), self.u_min, self.u_max)
        step = self.alpha_rate_max_radps * hold_s
        out[0] = min(max(out[0], u_prev[0] - step), u_prev[0] + step)
        return out


@dataclass(frozen=True)
class TmpspSettings:
    """Settings of one T-MPSP window solve; defaults from (51) in SI with radians."""

    horizon: int = 7
    # h is not given in the paper. 2 s (a 12 s window) rather than 1 s: with 1 s the
    # alpha -> gamma -> h chain is only two Euler steps deep and the law turns sensor noise
    # into period-2 alpha chatter (+-0.1 deg of gamma at the final time).
    window_step_s: float = 2.0
    q_weights: tuple[float, float, float] = (1.11, 1.96, 5000.0)
    r_weights: tuple[float, float] = (1000.0, 90000.0)
    max_iterations: int = 3
    tolerance: float = 1e-4
    treatment: str = "qp"
    sigma: tuple[float, float, float, float] = (1000.0, 1000.0, 1000.0, 1000.0)
    active_set_sigma: float = 1e8
    active_set_max_passes: int = 10

    def __post_init__(self) -> None:
        if self.treatment not in TREATMENTS:
            raise ValueError(f"treatment must be one of {TREATMENTS}, got {self.treatment!r}")
        if self.horizon < 2:
            raise ValueError(f"horizon must be >= 2, got {self.horizon}")


@dataclass
class WindowSolution:
    """Result of :func:`solve_window`.

    Attributes
    ----------
    u : numpy.ndarray, shape (Ny-1, 2)
        The window's controls after the last iteration.
    x : numpy.ndarray, shape (Ny, 4)
        Euler rollout of ``u`` on the guidance model (from the iteration before the last update).
    iterations : int
    converged : bool
        ``max |dU| < tolerance`` was reached before the iteration limit.
    """

    u: np.ndarray
    x: np.ndarray
    iterations: int
    converged: bool
    passes: list[int] = field(default_factory=list)


def rollout(
    model: GhameModel, x1: np.ndarray, u: np.ndarray, beta: np.ndarray, step_s: float
) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """Euler rollout (50) with the discrete Jacobians dF/dX = I + h df/dX, dF/dU = h df/dU.

    Parameters
    ----------
    x1 : numpy.ndarray, shape (4,)
    u : numpy.ndarray, shape (Ny-1, 2)

    Returns
    -------
    x : numpy.ndarray, shape (Ny, 4)
    f_x : list of numpy.ndarray, shape (4, 4), one per interval
    f_u : list of numpy.ndarray, shape (4, 2), one per interval
    """
    n = u.shape[0]
    x = np.empty((n + 1, 4))
    x[0] = x1
    eye = np.eye(4)
    fxs, fus = [], []
    for j in range(n):
        f, f_x, f_u, _ = state_derivative_jacobians(model, x[j], u[j], beta)
        x[j + 1] = x[j] + step_s * f
        fxs.append(eye + step_s * f_x)
        fus.append(step_s * f_u)
    return x, fxs, fus


def sensitivity_matrix(f_x: list[np.ndarray], f_u: list[np.ndarray]) -> np.ndarray:
    """Stacked output sensitivities B^k_j of (32), the products of the recursion (33).

    (33) builds each B^k_j backwards from node k. The same products are formed here forwards,
    one node at a time for all controls at once: with S_k = dX_k/dU (4 x 2(Ny-1)),
    S_{k+1} = dF_k/dX S_k + [0 .. dF_k/dU_k .. 0], and B^k_j = [I_3 0] S_k[:, j]. That is Ny-1
    matrix products instead of (Ny-1)^2; the unit tests check both against finite differences.

    Returns
    -------
    numpy.ndarray, shape (3 (Ny-1), 2 (Ny-1))
        Block (k-2, j-1) is B^k_j for k = 2..Ny, j = 1..k-1 (zero for j >= k), so that the
        stacked ``dY = G dU`` is (31).
    """
    n = len(f_u)
    big_g = np.empty((_N_OUT * n, 2 * n))
    sens = np.zeros((4, 2 * n))
    for k in range(n):
        if k:
            sens = f_x[k] @ sens
        sens[:, 2 * k : 2 * k + 2] = f_u[k]
        big_g[_N_OUT * k : _N_OUT * (k + 1)] = sens[:_N_OUT]
    return big_g


def _alpha_rate_rows(
    u: np.ndarray, bounds: ControlBounds, step_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P of the corrected (42), on the alpha columns, with C3 and C4: P dU <= C3, -P dU <= C4."""
    n = u.shape[0]
    p = np.zeros((n - 1, 2 * n))
    idx = np.arange(n - 1)
    p[idx, 2 * idx] = -1.0
    p[idx, 2 * idx + 2] = 1.0
    du_alpha = np.diff(u[:, 0])
    lim = step_s * bounds.alpha_rate_max_radps
    return p, lim - du_alpha, lim + du_alpha


def constraint_rows(
    u: np.ndarray,
    bounds: ControlBounds,
    step_s: float,
    alpha_prev_rad: float | None,
    period_s: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Linear inequalities ``A dU <= b`` of (38) and the corrected (42), plus the start row.

    Rows: magnitude upper (C1) and lower (C2) for every control, then alpha rate up (C3) and down
    (C4) for k = 1..Ny-2, then (when ``alpha_prev_rad`` is given) the first alpha against the
    last applied one over one guidance period.

    Returns
    -------
    A : numpy.ndarray, shape (n_rows, 2 (Ny-1))
    b : numpy.ndarray, shape (n_rows,)
    """
    n = u.shape[0]
    nv = 2 * n
    uf = u.reshape(-1)
    u_max = np.tile(bounds.u_max, n)
    u_min = np.tile(bounds.u_min, n)
    eye = np.eye(nv)
    blocks_a = [eye, -eye]
    blocks_b = [u_max - uf, uf - u_min]
    rate = bounds.alpha_rate_max_radps
    if n >= 2:
        p, c3, c4 = _alpha_rate_rows(u, bounds, step_s)
        blocks_a += [p, -p]
        blocks_b += [c3, c4]
    if alpha_prev_rad is not None:
        first = np.zeros((1, nv))
        first[0, 0] = 1.0
        lim = period_s * rate
        blocks_a += [first, -first]
        blocks_b += [
            np.array([alpha_prev_rad + lim - u[0, 0]]),
            np.array([u[0, 0] - (alpha_prev_rad - lim)]),
        ]
    return np.vstack(blocks_a), np.concatenate(blocks_b)


def _paper_penalty(
    u: np.ndarray, bounds: ControlBounds, step_s: float, sigma: tuple[float, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Hessian and linear term that the unconditional penalties of (44) add, as in (47)-(48)."""
    n = u.shape[0]
    nv = 2 * n
    s1, s2, s3, s4 = sigma
    uf = u.reshape(-1)
    c1 = np.tile(bounds.u_max, n) - uf
    c2 = uf - np.tile(bounds.u_min, n)
    hess = (s1 + s2) * np.eye(nv)
    lin = -s1 * c1 + s2 * c2
    if n >= 2:
        p, c3, c4 = _alpha_rate_rows(u, bounds, step_s)
        hess += (s3 + s4) * p.T @ p
        lin += p.T @ (-s3 * c3 + s4 * c4)
    return hess, lin


def solve_increment(
    hess: np.ndarray,
    grad: np.ndarray,
    u: np.ndarray,
    bounds: ControlBounds,
    settings: TmpspSettings,
    alpha_prev_rad: float | None,
    period_s: float,
) -> tuple[np.ndarray, int]:
    """Minimise ``1/2 dU' H dU + g' dU`` under the chosen constraint treatment.

    Returns
    -------
    dU : numpy.ndarray, shape (2 (Ny-1),)
    passes : int
        Re-solves used (active_set), 1 otherwise.
    """
    treatment = settings.treatment
    if treatment in ("none", "paper"):
        if treatment == "paper":
            h_pen, g_pen = _paper_penalty(u, bounds, settings.window_step_s, settings.sigma)
            hess, grad = hess + h_pen, grad + g_pen
        du = np.linalg.solve(hess, -grad)
        if treatment == "none":
            uf = u.reshape(-1)
            du = (
                np.clip(
                    uf + du, np.tile(bounds.u_min, u.shape[0]), np.tile(bounds.u_max, u.shape[0])
                )
                - uf
            )
        return du, 1
    a, b = constraint_rows(u, bounds, settings.window_step_s, alpha_prev_rad, period_s)
    if treatment == "qp":
        import qpsolvers  # deferred: the scenario schema imports this module for its settings

        du = qpsolvers.solve_qp(hess, grad, a, b, solver="daqp")
        if du is None:  # infeasible: only possible with an inconsistent start row
            raise FloatingPointError("T-MPSP window QP (43) is infeasible")
        return du, 1
    # active_set: minimise the exterior-penalty function
    #   phi(dU) = 1/2 dU' H dU + g' dU + sigma/2 sum_i max(0, a_i dU - b_i)^2
    # (convex, piecewise quadratic) by Newton steps on the rows violated at the current point,
    # with backtracking so that the active set cannot cycle; a step ends when the set is
    # unchanged after a full step. Rows a step satisfies leave the set. sigma is raised by
    # decades up to its final value (classic penalty continuation), which keeps each stage
    # well conditioned and its active set close to the previous stage's.
    scale = float(np.trace(hess)) / hess.shape[0]
    du = np.linalg.solve(hess, -grad)
    passes = 1
    if not np.any(a @ du - b > 0.0):
        return du, passes
    sigmas = [10.0**k for k in range(2, 1 + int(np.ceil(np.log10(settings.active_set_sigma))))]
    for sigma_rel in [
        *(x for x in sigmas if x < settings.active_set_sigma),
        settings.active_set_sigma,
    ]:
        sigma = sigma_rel * scale

        def phi(d: np.ndarray, sigma: float = sigma) -> float:
            r = np.maximum(a @ d - b, 0.0)
            return 0.5 * d @ hess @ d + grad @ d + 0.5 * sigma * r @ r

        for _ in range(settings.active_set_max_passes):
            active = a @ du - b > 0.0
            if not active.any():
                break
            aa = a[active]
            slope_vec = hess @ du + grad + sigma * aa.T @ (aa @ du - b[active])
            step = -np.linalg.solve(hess + sigma * aa.T @ aa, slope_vec)
            passes += 1
            t, f0, slope = 1.0, phi(du), float(slope_vec @ step)
            while phi(du + t * step) > f0 + 1e-4 * t * slope and t > 1e-8:
                t *= 0.5
            du = du + t * step
            if t == 1.0 and np.array_equal(a @ du - b > 0.0, active):
                break
    n = u.shape[0]
    uf = u.reshape(-1)
    du = np.clip(uf + du, np.tile(bounds.u_min, n), np.tile(bounds.u_max, n)) - uf
    return du, passes


def solve_window(
    model: GhameModel,
    x1: np.ndarray,
    y_ref: np.ndarray,
    u_init: np.ndarray,
    beta: np.ndarray,
    bounds: ControlBounds,
    settings: TmpspSettings,
    alpha_prev_rad: float | None = None,
    period_s: float | None = None,
    path=None,
) -> WindowSolution:
    """Iterate the T-MPSP update (49) on one window.

    Parameters
    ----------
    model : GhameModel
        Guidance model.
    x1 : numpy.ndarray, shape (4,)
        State at the first node (the estimate at the current guidance instant).
    y_ref : numpy.ndarray, shape (Ny-1, 3)
        Desired outputs Y*_k for k = 2..Ny.
    u_init : numpy.ndarray, shape (Ny-1, 2)
        Warm start.
    beta : numpy.ndarray, shape (4,)
        Deviations used in the guidance model (the EKF estimate, or zeros).
    bounds : ControlBounds
    settings : TmpspSettings
    alpha_prev_rad : float, optional
        Alpha applied last, for the start-of-window rate row.
    period_s : float, optional
        Time between the last applied alpha and the window's first (default
        ``settings.window_step_s``).
    path : guidance.path_constraint.DynamicPressureLimit, optional
        Path-constraint rows solved with the QP instead of :func:`solve_increment`
        (``proposed_q``); it needs the rollout and the sensitivities of each iteration.

    Returns
    -------
    WindowSolution
    """
    period = settings.window_step_s if period_s is None else period_s
    q_bar = np.tile(np.asarray(settings.q_weights, float), y_ref.shape[0])
    r_bar = np.tile(np.asarray(settings.r_weights, float), u_init.shape[0])
    # The model's tables end at the box, so a warm start outside it is brought back first.
    u = np.clip(np.array(u_init, dtype=float), bounds.u_min, bounds.u_max)
    # The paper's penalties do not keep U in the box, but the model's tables end at the box
    # (alpha -3..21 deg, throttle 0..2): its rollout flies the box-limited U, while U itself,
    # the command, is left as the law computed it, so its violations are counted.
    limit_rollout = settings.treatment == "paper"
    converged = False
    passes = []
    x = None
    iterations = 0
    for iterations in range(1, settings.max_iterations + 1):  # noqa: B007
        u_fly = np.clip(u, bounds.u_min, bounds.u_max) if limit_rollout else u
        x, f_x, f_u = rollout(model, x1, u_fly, beta, settings.window_step_s)
        big_g = sensitivity_matrix(f_x, f_u)
        err = (y_ref - x[1:, :_N_OUT]).reshape(-1)  # Delta Y*_k of (34)
        gq = big_g.T * q_bar
        hess = gq @ big_g + np.diag(r_bar)
        grad = -gq @ err
        if path is None:
            du, npass = solve_increment(hess, grad, u, bounds, settings, alpha_prev_rad, period)
        else:
            du, npass = path.solve_increment(
                hess, grad, u, x, big_g, beta, bounds, settings, alpha_prev_rad, period
            )
        passes.append(npass)
        u = u + du.reshape(u.shape)
        if np.max(np.abs(du)) < settings.tolerance:
            converged = True
            break
    return WindowSolution(u=u, x=x, iterations=iterations, converged=converged, passes=passes)
