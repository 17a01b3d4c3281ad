"""Improved T-MPSP (Section 3.2): sensitivity recursion (33) and the window solve (43)-(49).

A window has ``N_y`` nodes ``t_1 .. t_Ny`` spaced by ``h``; controls ``U_1 .. U_{Ny-1}`` are held
over each interval and the model is discretised by Euler (50). Each iteration linearises the
rollout, forms the output sensitivities ``dY_k = sum_j B^k_j dU_j`` (31)-(33), solves for ``dU``
and sets ``U <- U + dU`` (49), until ``|dU|`` is small or the iteration limit is reached.

Constraint treatments (docs/method/decisions.md D5):

``none``
    Tracking law (35) only; ``U + dU`` is clipped to the box afterwards (classic T-MPSP).
    Without path rows the whole window iteration (this and ``paper``) is one compiled call whose
    Newton step calls numpy's own dgesv (:mod:`guidance.core.lapack`; ``np.linalg.solve``'s
    numbers to the bit).
``paper``
    The unconditional penalties of (44), solved in closed form as (47)-(48). They are added
    whether or not a row is active, so they pull ``U`` to the box centre and every alpha rate
    to zero: a regularised tracking law that does not enforce (5)-(6).
``active_set``
    Exterior penalty on the rows violated at the current solution, re-solved until that set
    no longer changes; the small residual violation of a finite penalty (relative size about
    ``1 / active_set_sigma``) is removed from the box rows by a final projection.
``qp``
    The exact QP (43), solved by DAQP (dual active-set, exact to round-off), called directly:
    the ``qpsolvers`` wrapper's checks cost more than the solve at this size. Without path rows
    the whole window iteration is one compiled call that calls DAQP's C API
    (:mod:`guidance.core.qp`; ``daqp.solve``'s numbers to the bit), or ``daqp.solve`` when the
    installed daqp is not the tested one. DAQP holds the box rows to its primal tolerance
    (1e-6), so each ``U + dU`` is brought onto the box when it lies outside by no more than
    that, before the next rollout's tables see it; a control further out raises
    :class:`~guidance.errors.SolverError` (:func:`guidance.core.tmpsp.project_box`).

The alpha-rate rows include the window's first control against the alpha applied last
(docs/method/decisions.md D7); the throttle has no rate bound in Table 1, so only alpha has rate
rows. The rate inequalities are the corrected form of (42) (docs/method/decisions.md D4), summed
over k = 1..Ny-2 (D6).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import daqp
import numpy as np

from guidance.core import lapack as _lapack
from guidance.core import qp as _qp
from guidance.core import tmpsp as _core
from guidance.core.errors import raise_status
from guidance.settings import ControlBounds, TmpspSettings
from guidance.vehicle import GhameModel

_N_OUT = 3  # Y = [h, v, gamma]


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
    status, bad, x, fxs, fus = _core.rollout(
        model.arrays, _vec(x1), _vec(u), _vec(beta), float(step_s)
    )
    raise_status(status, bad, model)
    return x, list(fxs), list(fus)


def _vec(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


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
    return _core.sensitivity_matrix(np.array(f_x, dtype=float), np.array(f_u, dtype=float))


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
    return _core.constraint_rows(
        _vec(u),
        bounds.u_min,
        bounds.u_max,
        float(bounds.alpha_rate_max_radps),
        float(step_s),
        alpha_prev_rad is not None,
        0.0 if alpha_prev_rad is None else float(alpha_prev_rad),
        float(period_s),
    )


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


@lru_cache(maxsize=32)
def _weights(
    q_weights: tuple[float, ...], r_weights: tuple[float, ...], n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Diagonals of Q and R over a window of ``n`` controls (cached: the same every step)."""
    q_bar = np.tile(np.asarray(q_weights, float), n)
    r_bar = np.tile(np.asarray(r_weights, float), n)
    q_bar.flags.writeable = r_bar.flags.writeable = False
    return q_bar, r_bar


@lru_cache(maxsize=32)
def _box(bounds: ControlBounds) -> tuple[np.ndarray, np.ndarray]:
    """``bounds.u_min, bounds.u_max`` (cached, read-only)."""
    u_min, u_max = bounds.u_min, bounds.u_max
    u_min.flags.writeable = u_max.flags.writeable = False
    return u_min, u_max


@lru_cache(maxsize=32)
def _daqp_lower(n_rows: int) -> tuple[np.ndarray, np.ndarray]:
    """DAQP's lower bounds (none: -1e30) and senses (inequality) for ``n_rows`` rows, cached."""
    return np.full(n_rows, -1e30), np.zeros(n_rows, dtype=np.intc)


def solve_qp(hess: np.ndarray, grad: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``min 1/2 z' H z + g' z`` subject to ``A z <= b`` by DAQP; ``None`` when infeasible.

    The call ``qpsolvers.solve_qp(hess, grad, a, b, solver="daqp")`` makes, without its checks
    (sense as np.intc, which is ctypes' c_int: converting c_int costs more than the solve).
    """
    z, _, exitflag, _ = daqp.solve(hess, grad, a, b, *_daqp_lower(b.size))
    return z if exitflag > 0 else None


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
        du = solve_qp(hess, grad, a, b)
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
    constants = None if path is not None else qp_constants(model, bounds, settings, u_init.shape[0])
    if constants is not None:
        return _solve_window_qp(model, x1, y_ref, u_init, beta, constants, alpha_prev_rad, period)
    newton = (
        None if path is not None else newton_constants(model, bounds, settings, u_init.shape[0])
    )
    if newton is not None:
        return _solve_window_newton(model, x1, y_ref, u_init, beta, newton)
    n = u_init.shape[0]
    q_bar, r_bar = _weights(settings.q_weights, settings.r_weights, n)
    u_min, u_max = _box(bounds)
    # The model's tables end at the box, so a warm start outside it is brought back first.
    u = np.clip(np.array(u_init, dtype=float), u_min, u_max)
    # The paper's penalties do not keep U in the box, but the model's tables end at the box
    # (alpha -3..21 deg, throttle 0..2): its rollout flies the box-limited U, while U itself,
    # the command, is left as the law computed it, so its violations are counted.
    limit_rollout = settings.treatment == "paper"
    converged = False
    passes = []
    x = None
    iterations = 0
    # QP (43) of the plain qp treatment without the compiled DAQP call (guidance.core.qp):
    # daqp.solve on the kernel's A, b (what solve_increment does)
    direct_qp = path is None and settings.treatment == "qp"
    # the QP's U + dU is in the box only to DAQP's tolerance (guidance.core.tmpsp.project_box)
    project = settings.treatment == "qp"
    has_prev = alpha_prev_rad is not None
    alpha_prev = float(alpha_prev_rad) if has_prev else 0.0
    y_ref = _vec(y_ref)
    x1, beta = _vec(x1), _vec(beta)
    tab, step_s, tol = model.arrays, float(settings.window_step_s), settings.tolerance
    rate_max, period = float(bounds.alpha_rate_max_radps), float(period)
    for iterations in range(1, settings.max_iterations + 1):  # noqa: B007
        u_fly = np.clip(u, u_min, u_max) if limit_rollout else u
        # rollout, G, H = G'QG + R, g = -G'Q Delta Y* ((34)) and the rows A dU <= b in one call
        status, bad, x, big_g, hess, grad, a, b = _core.window_qp(
            tab, x1, u_fly, beta, step_s, y_ref, q_bar, r_bar, u_min, u_max, rate_max,
            has_prev, alpha_prev, period,
        )  # fmt: skip
        if status:
            raise_status(status, bad, model)
        if direct_qp:  # solve_qp inlined
            du, _, exitflag, _ = daqp.solve(hess, grad, a, b, *_daqp_lower(b.size))
            if exitflag <= 0:  # infeasible: only possible with an inconsistent start row
                raise FloatingPointError("T-MPSP window QP (43) is infeasible")
            npass = 1
        elif path is None:
            du, npass = solve_increment(hess, grad, u, bounds, settings, alpha_prev_rad, period)
        else:
            du, npass = path.solve_increment(
                hess, grad, u, x, big_g, beta, bounds, settings, alpha_prev_rad, period
            )
        passes.append(npass)
        u = u + du.reshape(u.shape)
        if project:  # DAQP's round-off onto the box before the next rollout's tables see it
            raise_status(*_core.project_box(u, u_min, u_max, _qp.BOX_TOL), model)
        if np.abs(du).max() < tol:
            converged = True
            break
    return WindowSolution(u=u, x=x, iterations=iterations, converged=converged, passes=passes)


def qp_constants(
    model: GhameModel, bounds: ControlBounds, settings: TmpspSettings, n: int
) -> tuple | None:
    """The arguments of the compiled ``qp`` iteration that are fixed per law, in kernel order.

    ``(tab, step_s, q_bar, r_bar, u_min, u_max, rate_max)`` then ``(max_iterations, tolerance,
    SETTINGS)``; ``None`` when :func:`solve_window` would not use it (another treatment, DAQP's
    C API not available, no iteration).
    """
    if settings.treatment != "qp" or not _qp.AVAILABLE or settings.max_iterations < 1:
        return None
    return (
        _kernel_head(model, bounds, settings, n),
        (int(settings.max_iterations), float(settings.tolerance), _qp.SETTINGS),
    )


def _kernel_head(
    model: GhameModel, bounds: ControlBounds, settings: TmpspSettings, n: int
) -> tuple:
    """``(tab, step_s, q_bar, r_bar, u_min, u_max, rate_max)``: both compiled iterations' first."""
    q_bar, r_bar = _weights(settings.q_weights, settings.r_weights, n)
    u_min, u_max = _box(bounds)
    return (
        model.arrays, float(settings.window_step_s), q_bar, r_bar, u_min, u_max,
        float(bounds.alpha_rate_max_radps),
    )  # fmt: skip


def qp_solution(
    model: GhameModel, status: int, bad: float, flag: int, u, x, iterations: int, converged: bool
) -> WindowSolution:
    """The compiled ``qp`` iteration's result as :func:`solve_window` returns or raises it."""
    if not status and flag <= 0:  # infeasible: only possible with an inconsistent start row
        raise FloatingPointError("T-MPSP window QP (43) is infeasible")
    return _kernel_solution(model, status, bad, u, x, iterations, converged)


def _kernel_solution(
    model: GhameModel, status: int, bad: float, u, x, iterations: int, converged: bool
) -> WindowSolution:
    """A compiled window iteration's result (one pass per iteration), or its status raised."""
    if status:
        raise_status(status, bad, model)
    return WindowSolution(
        u=u, x=x, iterations=iterations, converged=converged, passes=[1] * iterations
    )


def _solve_window_qp(
    model: GhameModel,
    x1: np.ndarray,
    y_ref: np.ndarray,
    u_init: np.ndarray,
    beta: np.ndarray,
    constants: tuple,
    alpha_prev_rad: float | None,
    period_s: float,
) -> WindowSolution:
    """:func:`solve_window` for the plain ``qp`` treatment: the iteration in one compiled call."""
    (tab, step_s, q_bar, r_bar, u_min, u_max, rate_max), tail = constants
    has_prev = alpha_prev_rad is not None
    out = _core.window_solve_qp(
        tab, _vec(x1), _vec(u_init), _vec(beta), step_s, _vec(y_ref), q_bar, r_bar, u_min, u_max,
        rate_max, has_prev, float(alpha_prev_rad) if has_prev else 0.0, float(period_s), *tail,
    )  # fmt: skip
    return qp_solution(model, *out)


def newton_constants(
    model: GhameModel, bounds: ControlBounds, settings: TmpspSettings, n: int
) -> tuple | None:
    """The arguments of the compiled ``none`` / ``paper`` iteration fixed per law, in kernel order.

    ``(tab, step_s, q_bar, r_bar, u_min, u_max, rate_max)`` then ``(paper, sigma,
    max_iterations, tolerance)``; ``None`` when :func:`solve_window` would not use it (another
    treatment, numpy's dgesv not callable, no iteration).
    """
    if (
        settings.treatment not in ("none", "paper")
        or not _lapack.AVAILABLE
        or settings.max_iterations < 1
    ):
        return None
    return (
        _kernel_head(model, bounds, settings, n),
        (settings.treatment == "paper", _sigma(tuple(settings.sigma)), int(settings.max_iterations),
         float(settings.tolerance)),
    )  # fmt: skip


@lru_cache(maxsize=32)
def _sigma(sigma: tuple[float, ...]) -> np.ndarray:
    """The penalty weights of (44) as a read-only array (cached)."""
    out = np.array(sigma, dtype=float)
    out.flags.writeable = False
    return out


def newton_solution(
    model: GhameModel, status: int, bad: float, info: int, u, x, iterations: int, converged: bool
) -> WindowSolution:
    """The compiled ``none`` / ``paper`` iteration's result as :func:`solve_window` gives it."""
    if not status and info:  # what np.linalg.solve raises on the same dgesv result
        raise np.linalg.LinAlgError("Singular matrix")
    return _kernel_solution(model, status, bad, u, x, iterations, converged)


def _solve_window_newton(
    model: GhameModel,
    x1: np.ndarray,
    y_ref: np.ndarray,
    u_init: np.ndarray,
    beta: np.ndarray,
    constants: tuple,
) -> WindowSolution:
    """:func:`solve_window` for the ``none`` / ``paper`` treatments in one compiled call."""
    head, tail = constants
    tab, step_s, q_bar, r_bar, u_min, u_max, rate_max = head
    out = _core.window_solve_newton(
        tab, _vec(x1), _vec(u_init), _vec(beta), step_s, _vec(y_ref), q_bar, r_bar, u_min,
        u_max, rate_max, *tail,
    )  # fmt: skip
    return newton_solution(model, *out)
