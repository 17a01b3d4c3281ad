"""Guidance laws as estimator + controller pairs (the do-mpc split).

A law sees only measurements and its own model. Each guidance instant it

1. updates its estimator with the measurement (Step 2: EKF, or the measured state as is),
2. computes a command with its controller (Steps 3-4),
3. predicts its estimator forward with the control it expects the vehicle to fly: its command
   limited to Table 1 (the guidance's own actuator model, not the plant's).

Law names used in results and the CLI:

``open_loop``               reference controls replayed
``tmpsp_classic``           T-MPSP, clipping only, nominal model, measured state (no EKF)
``mpsp``                    terminal MPSP over the remaining time, nominal model, measured state
``proposed``                EKF + improved T-MPSP with a treatment that honours the bounds
``proposed_paper_penalty``  EKF + improved T-MPSP with the literal penalties of (44)
``proposed_q``              ``proposed`` (QP treatment) plus q <= q_max - margin at every window
                            node (guidance/path_constraint.py; an extension beyond the paper)
``nmpc``                    EKF + the window problem of ``proposed`` solved to convergence by
                            IPOPT (guidance/nmpc.py; CasADi, the ``[nmpc]`` extra)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from guidance.core import ekf as _core_ekf
from guidance.core import tmpsp as _core_tmpsp
from guidance.ekf import ParameterEKF
from guidance.mpsp import solve_terminal
from guidance.path_constraint import DynamicPressureLimit
from guidance.reference import Reference, interp_columns
from guidance.settings import BETA_LIMIT
from guidance.tmpsp import (
    ControlBounds,
    TmpspSettings,
    newton_constants,
    newton_solution,
    qp_constants,
    qp_solution,
    solve_window,
)
from guidance.vehicle import GhameModel

BETA_NAMES = ("drho", "dct", "dcl", "dcd")


_NO_DU = np.zeros((0, 2))  # window_inputs' previous offset when there is none


def _vec(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


class Estimator(Protocol):
    """The estimator half of a law: the state and beta it hands the controller (Step 2)."""

    def update(self, y: np.ndarray, u_prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Measurement update at a guidance instant.

        Parameters
        ----------
        y : numpy.ndarray, shape (7,)
            Measurement.
        u_prev : numpy.ndarray, shape (2,)
            The control [alpha_rad, throttle] the law expects in effect up to now.

        Returns
        -------
        x : numpy.ndarray, shape (4,)
            State estimate [h, v, gamma, m].
        beta : numpy.ndarray, shape (4,)
            Deviation estimate [d_rho, d_CT, d_CL, d_CD] handed to the guidance model.
        """

    def predict(self, u: np.ndarray, dt_s: float) -> None:
        """Time update over ``dt_s`` with the control ``u`` (shape (2,)) the law expects."""


class Controller(Protocol):
    """The controller half of a law: a command from the estimated state (Steps 3-4)."""

    def command(
        self, t_s: float, x: np.ndarray, beta: np.ndarray, u_prev: np.ndarray
    ) -> np.ndarray:
        """Command at ``t_s`` from the estimate.

        Parameters
        ----------
        t_s : float
            Guidance instant.
        x : numpy.ndarray, shape (4,)
            State estimate [h, v, gamma, m].
        beta : numpy.ndarray, shape (4,)
            Deviation estimate [d_rho, d_CT, d_CL, d_CD].
        u_prev : numpy.ndarray, shape (2,) or None
            The control the law expects in effect up to ``t_s``.

        Returns
        -------
        numpy.ndarray, shape (2,)
            The command [alpha_rad, throttle], before any limiting.
        """


class MeasuredState:
    """No estimator: the measured state, with the nominal model (beta = 0)."""

    def update(self, y: np.ndarray, u_prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The measured [h, v, gamma, m] (``y[:4]``) and beta = 0."""
        return np.array(y[:4], dtype=float), np.zeros(4)

    def predict(self, u: np.ndarray, dt_s: float) -> None:
        """Nothing to predict: the next measurement replaces the state."""
        return None


class EkfEstimator:
    """The EKF of Section 3.1, initialised from the first measurement with beta = 0.

    The beta handed to the controller is the filter's clipped to ``+-beta_limit``; the guidance
    steps at the clip are counted per parameter (``clipped_steps``; the runner warns about
    them): an estimate at the clip is not an estimate.
    """

    def __init__(
        self,
        model: GhameModel,
        p0: np.ndarray,
        process_cov: np.ndarray,
        meas_cov: np.ndarray,
        beta_limit: float = BETA_LIMIT,
        first_update_iterations: int = 1,
    ):
        self._args = (model, p0, process_cov, meas_cov)
        self.first_update_iterations = first_update_iterations
        self._n_updates = 0
        self.ekf: ParameterEKF | None = None
        self.beta_limit = beta_limit
        self.clipped_steps = np.zeros(4, dtype=int)

    def update(self, y: np.ndarray, u_prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """EKF measurement update (17)-(20); the first call only initialises the filter from ``y``.

        Returns the state estimate [h, v, gamma, m] and beta clipped to ``+-beta_limit`` (see
        :meth:`Estimator.update`). The first measurement update may be iterated
        (``first_update_iterations``).
        """
        if self.ekf is None:
            model, p0, qc, rc = self._args
            self.ekf = ParameterEKF(model, np.concatenate([y[:4], np.zeros(4)]), p0, qc, rc)
        elif self._n_updates == 0 and self.first_update_iterations > 1:
            self.ekf.update_measurement_iterated(y, u_prev, self.first_update_iterations)
            self._n_updates += 1
        else:  # the update and the clipped estimate in one compiled call
            x, beta, self.beta_std = self.ekf.update_measurement_clipped(
                y, u_prev, self.beta_limit, self.clipped_steps
            )
            self._n_updates += 1
            return x, beta
        x, beta, self.beta_std = _core_ekf.clipped_estimate(
            self.ekf.x, self.ekf.P, float(self.beta_limit), self.clipped_steps
        )
        return x, beta

    def extra_summary(self) -> dict:
        """Estimator fields of the run summary: the clip and the steps spent at it."""
        return {
            "beta_limit": self.beta_limit,
            "beta_clipped_steps": dict(zip(BETA_NAMES, self.clipped_steps.tolist(), strict=True)),
        }

    def predict(self, u: np.ndarray, dt_s: float) -> None:
        """EKF prediction (15)-(16) over ``dt_s`` with the control the law expects."""
        self.ekf.predict(u, dt_s)


class OpenLoop:
    """Replay the reference control, sampled at mid-period like the reference's own hold."""

    def __init__(self, reference: Reference, period_s: float):
        self.reference, self.period_s = reference, period_s
        # The controls of the periods k * period_s over the reference, in one interpolation:
        # the numbers control_at(t + 0.5 period_s) gives for t = k * period_s.
        t = np.arange(int(reference.t_s[-1] / period_s) + 1) * period_s
        self._at = dict(zip(t.tolist(), reference.control_at(t + 0.5 * period_s), strict=True))

    def command(self, t_s, x, beta, u_prev):
        """The reference control at the middle of the period starting at ``t_s``."""
        u = self._at.get(t_s)
        if u is None:
            return self.reference.control_at(t_s + 0.5 * self.period_s)
        return u.copy()


class Tmpsp:
    """Receding-horizon T-MPSP; warm-starts each window from the previous solution's offset."""

    def __init__(
        self,
        model: GhameModel,
        reference: Reference,
        bounds: ControlBounds,
        settings: TmpspSettings,
        period_s: float,
        path: DynamicPressureLimit | None = None,
    ):
        self.model, self.reference, self.bounds = model, reference, bounds
        self.settings, self.period_s = settings, period_s
        self.path = path
        n = settings.horizon
        self._node_offsets = np.arange(n) * settings.window_step_s
        self._prev_t: float | None = None
        self._prev_du: np.ndarray | None = None
        self.last_solution = None
        self._key: tuple | None = None  # what _constants' result was found for

    def _warm_start(self, t_s: float, u_ref: np.ndarray) -> np.ndarray:
        if self._prev_du is None:
            return u_ref.copy()
        # Shift the previous window: keep its offset from the reference, hold the last one.
        t_prev = self._prev_t + self._node_offsets[:-1]
        t_new = t_s + self._node_offsets[:-1]
        du = interp_columns(t_new, t_prev, self._prev_du)
        return u_ref + du

    def command(self, t_s, x, beta, u_prev):
        """First control of the T-MPSP window solved at ``t_s`` (Steps 3-4, (31)-(49)).

        The window's nodes are ``horizon`` points ``window_step_s`` apart from ``t_s``; the
        outputs [h, v, gamma] track the reference at the nodes after the first. See
        :meth:`Controller.command` for the arguments.
        """
        has_prev = self._prev_du is not None
        prev_t = float(self._prev_t) if has_prev else 0.0
        prev_du = self._prev_du if has_prev else _NO_DU
        alpha_prev = None if u_prev is None else float(u_prev[0])
        ref_arrays, constants, newton = self._constants()
        if constants is not None:
            # the plain qp treatment: window inputs, solve_window's iteration and the offset
            # for the next warm start in one compiled call
            (tab, step_s, q_bar, r_bar, u_min, u_max, rate_max), tail = constants
            *out, du = _core_tmpsp.command_qp(
                float(t_s), self._node_offsets, 0.5 * step_s, *ref_arrays, has_prev, prev_t,
                prev_du, tab, _vec(x), _vec(beta), step_s, q_bar, r_bar, u_min, u_max, rate_max,
                alpha_prev is not None, 0.0 if alpha_prev is None else alpha_prev,
                float(self.period_s), *tail,
            )  # fmt: skip
            sol = qp_solution(self.model, *out)
        elif newton is not None:
            # the none / paper treatments: the same, with the Newton step by numpy's dgesv
            (tab, step_s, q_bar, r_bar, u_min, u_max, rate_max), tail = newton
            *out, du = _core_tmpsp.command_newton(
                float(t_s), self._node_offsets, 0.5 * step_s, *ref_arrays, has_prev, prev_t,
                prev_du, tab, _vec(x), _vec(beta), step_s, q_bar, r_bar, u_min, u_max, rate_max,
                *tail,
            )  # fmt: skip
            sol = newton_solution(self.model, *out)
        else:
            # Reference at the nodes and the warm start (_warm_start's numbers) in one call
            u_ref, y_ref, u_init = _core_tmpsp.window_inputs(
                float(t_s),
                self._node_offsets,
                0.5 * self.settings.window_step_s,
                *ref_arrays,
                has_prev,
                prev_t,
                prev_du,
            )
            if self.path is not None:
                self.path.begin_step()
            sol = solve_window(
                self.model,
                x,
                y_ref,
                u_init,
                beta,
                self.bounds,
                self.settings,
                alpha_prev_rad=alpha_prev,
                period_s=self.period_s,
                path=self.path,
            )
            if self.path is not None:
                self.path.end_step()
            du = sol.u - u_ref
        self._prev_t, self._prev_du = t_s, du
        self.last_solution = sol
        return sol.u[0].copy()

    def _constants(self) -> tuple[tuple, tuple | None, tuple | None]:
        """The reference arrays and the compiled qp, none / paper steps' constants (or None).

        At most one of the two is not None; both None: :func:`solve_window`.

        Found once and kept while the model, reference, bounds, settings and path are the same
        objects.
        """
        key = self._key
        if (
            key is None
            or key[0] is not self.model
            or key[1] is not self.reference
            or key[2] is not self.bounds
            or key[3] is not self.settings
            or key[4] is not self.path
        ):
            ref = self.reference
            constants = newton = None
            if self.path is None:
                n = self.settings.horizon - 1
                constants = qp_constants(self.model, self.bounds, self.settings, n)
                newton = newton_constants(self.model, self.bounds, self.settings, n)
            self._cached = ((_vec(ref.t_s), _vec(ref.x), _vec(ref.u)), constants, newton)
            self._key = (self.model, ref, self.bounds, self.settings, self.path)
        return self._cached

    def extra_summary(self) -> dict:
        """Controller fields of the run summary: with q rows, the steps that needed the slack."""
        if self.path is None:
            return {}
        return {"q_slack_steps": self.path.slack_steps}


class Mpsp:
    """Terminal MPSP re-solved every guidance step over the remaining time."""

    def __init__(
        self,
        model: GhameModel,
        reference: Reference,
        bounds: ControlBounds,
        n_nodes: int,
        r_weights: tuple[float, float],
        max_iterations: int,
        tolerance: float,
        period_s: float,
        trust_fraction: float | None = None,
    ):
        self.model, self.reference, self.bounds = model, reference, bounds
        self.trust_fraction = trust_fraction
        self.n_nodes, self.r_weights = n_nodes, r_weights
        self.max_iterations, self.tolerance, self.period_s = max_iterations, tolerance, period_s
        self._prev: tuple[np.ndarray, np.ndarray] | None = None

    def command(self, t_s, x, beta, u_prev):
        """First control of the terminal MPSP solved from ``t_s`` to the final time.

        The remaining time is cut into at most ``n_nodes - 1`` control segments of whole
        guidance periods; with fewer than two segments left the previous command is held. See
        :meth:`Controller.command` for the arguments.
        """
        remaining = self.reference.t_final_s - t_s
        n_steps = int(np.floor(remaining / self.period_s + 1e-9))
        n_seg = min(self.n_nodes - 1, n_steps)
        if n_seg < 2:  # fewer controls than terminal conditions: hold the last command
            return np.array(u_prev, dtype=float)
        step = remaining / n_steps
        segment_of_step = (np.arange(n_steps) * n_seg) // n_steps
        seg_start = t_s + step * np.searchsorted(segment_of_step, np.arange(n_seg))
        seg_end = np.append(seg_start[1:], self.reference.t_final_s)
        u_ref = self.reference.control_at(0.5 * (seg_start + seg_end))
        u_init = u_ref.copy()
        if self._prev is not None:
            t_prev, du_prev = self._prev
            u_init += interp_columns(seg_start, t_prev, du_prev)
        y_final = self.reference.final_state[:3]
        u = solve_terminal(
            self.model,
            x,
            y_final,
            u_init,
            u_ref,
            beta,
            step,
            segment_of_step,
            self.r_weights,
            self.bounds,
            self.max_iterations,
            self.tolerance,
            trust_fraction=self.trust_fraction,
        )
        self._prev = (seg_start, u - u_ref)
        return u[0].copy()


@dataclass
class GuidanceLaw:
    """An estimator and a controller run at the guidance period."""

    name: str
    estimator: Estimator
    controller: Controller
    bounds: ControlBounds
    period_s: float
    u_prev: np.ndarray | None = None

    def step(self, t_s: float, y: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """Estimate, command and predict for one guidance instant.

        Parameters
        ----------
        t_s : float
        y : numpy.ndarray, shape (7,)
            Measurement at ``t_s``.
        u_prev : numpy.ndarray, shape (2,)
            The control the law expects to be in effect up to ``t_s`` (its own last limited
            command, or the initial trim control).

        Returns
        -------
        numpy.ndarray, shape (2,)
            The command, before any plant limiting.
        """
        x_hat, beta_hat = self.estimator.update(y, u_prev)
        self.x_hat, self.beta_hat = x_hat, beta_hat
        u_cmd = np.asarray(self.controller.command(t_s, x_hat, beta_hat, u_prev), dtype=float)
        self.u_expected = self.bounds.limit(u_cmd, u_prev, self.period_s)
        self.estimator.predict(self.u_expected, self.period_s)
        return u_cmd


def tmpsp_settings_for(method: str, base: TmpspSettings) -> TmpspSettings:
    """The T-MPSP settings a method uses: classic clips only; the paper variant uses (44)."""
    if method == "tmpsp_classic":
        return replace(base, treatment="none")
    if method == "proposed_paper_penalty":
        return replace(base, treatment="paper")
    if method in ("proposed_q", "nmpc"):  # the q rows are QP rows; nmpc's start is the QP's
        return replace(base, treatment="qp")
    return base
