"""Nonlinear MPC on the T-MPSP window, solved to convergence by IPOPT (the ``nmpc`` method).

The optimality and speed reference for the paper's efficiency claim. Same guidance model
(GHAME3 point mass (10) with the EKF's beta, Euler (50) at the window step h), same window
(N_y nodes, N_y - 1 held controls), same constraints (box (38), alpha rate (42) inside the
window, the start row against the alpha applied last), and the cost (35) with the (51) weights,
written on the controls themselves instead of the increment:

    J(U) = 1/2 sum_k (Y*_k - Y_k(U))' Q (Y*_k - Y_k(U)) + 1/2 sum_j (U_j - U0_j)' R (U_j - U0_j),

where U0 is the window's warm start (the previous window shifted, as for T-MPSP). (35) is the
Gauss-Newton model of this J at T-MPSP's first iteration from U0; T-MPSP takes three such steps,
re-centring R on each iterate, whereas IPOPT minimises J itself. Single shooting: the Euler
states are expressions of U, so the NLP has 2 (N_y - 1) variables.

The model inside CasADi is the same equations as :mod:`guidance.dynamics`: the US76 layers as
closed-form expressions, the GHAME3 tables as CasADi ``linear`` interpolants on the same
breakpoints (piecewise linear, the same lookups), the same force and motion equations.
``tests/unit/test_nmpc.py`` checks the derivative against :func:`state_derivative`.

CasADi is an optional dependency (``pip install -e '.[nmpc]'``); importing this module without
it raises :class:`ImportError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from guidance.atmosphere import EARTH_RADIUS_M, G0_MPS2, us76_density_sound
from guidance.laws import Tmpsp
from guidance.tmpsp import ControlBounds, TmpspSettings
from guidance.vehicle import FUEL_AIR_RATIO, GhameModel

# USSA1976 defining constants (the standard's, as in guidance.atmosphere): geopotential radius,
# layer bases [m geopotential] and temperature gradients [K/m]; the layer base densities and
# sound speeds are taken from guidance.atmosphere itself so the two cannot drift apart.
_R0_M = 6_356_766.0
_R_AIR = 8314.32 / 28.9644
_GMR = G0_MPS2 / _R_AIR
_HB = (0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)
_LB = (-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002)
_TB = (288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65)
_DEG_PER_RAD = 180.0 / math.pi


def _density_sound(h):
    """US76 density and speed of sound of a CasADi expression of geometric altitude."""
    h_geop = _R0_M * h / (_R0_M + h)
    rho = a = None
    for i, (hb, lb, tb) in enumerate(zip(_HB, _LB, _TB, strict=True)):
        base_h_m = _R0_M * hb / (_R0_M - hb)  # geometric altitude of the layer base
        rhob, _, ab, _ = us76_density_sound(base_h_m)
        # Each layer's law on its own range only (if_else evaluates both branches, and a
        # gradient layer's power law is NaN far above its top).
        top = _HB[i + 1] if i + 1 < len(_HB) else 86_000.0
        hg = ca.fmin(ca.fmax(h_geop, hb - 1000.0), top + 1000.0)
        if lb == 0.0:
            rho_i = rhob * ca.exp(-(_GMR / tb) * (hg - hb))
            a_i = ab
        else:
            ratio = (tb + lb * (hg - hb)) / tb
            rho_i = rhob * ratio ** (-(1.0 + _GMR / lb))
            a_i = ab * ca.sqrt(ratio)
        if rho is None:
            rho, a = rho_i, a_i
        else:  # layers in increasing altitude: the highest base below h wins
            above = h_geop >= hb
            rho, a = ca.if_else(above, rho_i, rho), ca.if_else(above, a_i, a)
    return rho, a


def _interp1(name: str, table) -> ca.Function:
    return ca.interpolant(name, "linear", [list(table.x)], list(table.y))


def _interp2(name: str, table) -> ca.Function:
    z = np.asarray(table.z, dtype=float)  # z[i][j]: x1 index i, Mach index j
    return ca.interpolant(
        name, "linear", [list(table.x1), list(table.x2)], z.ravel(order="F").tolist()
    )


def casadi_dynamics(model: GhameModel) -> ca.Function:
    """f(x, u, beta) of (10) as a CasADi function ``f(x[4], u[2], beta[4]) -> dx[4]``.

    The same equations as :func:`guidance.dynamics.state_derivative` (force terms (2) with
    the deviations (7), equations of motion (1)); tables as linear interpolants.
    """
    x, u, beta = ca.SX.sym("x", 4), ca.SX.sym("u", 2), ca.SX.sym("beta", 4)
    h, v, gam, m = x[0], x[1], x[2], x[3]
    alpha, throttle = u[0], u[1]
    rho_s, a = _density_sound(h)
    r = EARTH_RADIUS_M + h
    g = G0_MPS2 * (EARTH_RADIUS_M / r) ** 2
    mach = v / a
    alpha_deg = alpha * _DEG_PER_RAD
    cd0 = _interp1("cd0", model.cd0)(mach)
    cl0 = _interp1("cl0", model.cl0)(mach)
    ckk = _interp1("ckk", model.ckk)(mach)
    cla = _interp1("cla", model.cla)(mach)
    cla0 = _interp1("cla0", model.cla0)(mach)
    ct = _interp2("ca", model.ca)(ca.vertcat(alpha_deg, mach))
    isp = _interp2("spi", model.spi)(ca.vertcat(throttle, mach))
    cl_star = cla0 + cla * alpha_deg
    dcl = cl_star - cl0
    cd_star = cd0 + ckk * dcl * dcl
    f_rho, f_t, f_l, f_d = 1.0 + beta[0], 1.0 + beta[1], 1.0 + beta[2], 1.0 + beta[3]
    s = model.s_ref_m2
    qs = 0.5 * rho_s * v * v
    c_thrust = FUEL_AIR_RATIO * G0_MPS2 * model.capture_area_m2
    c_flow = -FUEL_AIR_RATIO * model.capture_area_m2
    thrust = c_thrust * throttle * isp * rho_s * v * ct * f_rho * f_t
    lift = qs * s * cl_star * f_rho * f_l
    drag = qs * s * cd_star * f_rho * f_d
    mdot = c_flow * throttle * rho_s * v * ct * f_rho * f_t
    sg, cg = ca.sin(gam), ca.cos(gam)
    dx = ca.vertcat(
        v * sg,
        (thrust * ca.cos(alpha) - drag) / m - g * sg,
        (thrust * ca.sin(alpha) + lift) / (m * v) - (g / v) * cg + (v / r) * cg,
        mdot,
    )
    return ca.Function("f", [x, u, beta], [dx], ["x", "u", "beta"], ["dx"])


@dataclass
class NmpcSolution:
    """Result of one :meth:`WindowNmpc.solve`.

    Attributes
    ----------
    u : numpy.ndarray, shape (Ny-1, 2)
    cost : float
        J at ``u``.
    success : bool
        IPOPT reported convergence.
    status : str
        IPOPT's return status.
    iterations : int
    """

    u: np.ndarray
    cost: float
    success: bool
    status: str
    iterations: int


class WindowNmpc:
    """The window NLP of one law, built once, solved from a warm start every guidance step.

    Parameters
    ----------
    model : GhameModel
    bounds : ControlBounds
    settings : TmpspSettings
        Horizon, window step and the (51) weights (the treatment is not used).
    period_s : float
        Guidance period (the start row's rate limit).
    tol : float
        IPOPT's convergence tolerance.
    max_iter : int
        IPOPT's iteration limit.
    """

    def __init__(
        self,
        model: GhameModel,
        bounds: ControlBounds,
        settings: TmpspSettings,
        period_s: float,
        tol: float = 1e-8,
        max_iter: int = 200,
    ) -> None:
        self.bounds, self.settings, self.period_s = bounds, settings, period_s
        n = settings.horizon - 1
        self.n = n
        f = casadi_dynamics(model)
        self.f = f
        step = settings.window_step_s
        u = ca.SX.sym("u", 2 * n)
        x1, beta = ca.SX.sym("x1", 4), ca.SX.sym("beta", 4)
        y_ref, u0 = ca.SX.sym("y_ref", 3 * n), ca.SX.sym("u0", 2 * n)
        q_w = np.asarray(settings.q_weights, float)
        r_w = np.asarray(settings.r_weights, float)
        x = x1
        cost = 0
        for j in range(n):
            uj = u[2 * j : 2 * j + 2]
            x = x + step * f(x, uj, beta)
            e = y_ref[3 * j : 3 * j + 3] - x[:3]
            du = uj - u0[2 * j : 2 * j + 2]
            cost += 0.5 * ca.dot(q_w * e, e) + 0.5 * ca.dot(r_w * du, du)
        # Alpha rate inside the window (42) and the start row (alpha_prev is the last element
        # of the parameters; its row is bounded by +-period * rate).
        alpha_prev = ca.SX.sym("alpha_prev")
        g_rows = [u[2 * (j + 1)] - u[2 * j] for j in range(n - 1)] + [u[0] - alpha_prev]
        p = ca.vertcat(x1, beta, y_ref, u0, alpha_prev)
        self._cost = ca.Function("J", [u, p], [cost])
        nlp = {"x": u, "p": p, "f": cost, "g": ca.vertcat(*g_rows)}
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": tol,
            "ipopt.max_iter": max_iter,
        }
        self._solver = ca.nlpsol("nmpc", "ipopt", nlp, opts)
        self._lbx = np.tile(bounds.u_min, n)
        self._ubx = np.tile(bounds.u_max, n)
        rate = bounds.alpha_rate_max_radps
        self._g_window = np.full(n - 1, step * rate)
        self._g_start = period_s * rate

    def _params(self, x1, y_ref, u0, beta, alpha_prev_rad):
        a_prev = 0.0 if alpha_prev_rad is None else float(alpha_prev_rad)
        return np.concatenate(
            [
                np.asarray(x1, float),
                np.asarray(beta, float),
                np.asarray(y_ref, float).reshape(-1),
                np.asarray(u0, float).reshape(-1),
                [a_prev],
            ]
        )

    def cost(
        self,
        u: np.ndarray,
        x1: np.ndarray,
        y_ref: np.ndarray,
        u0: np.ndarray,
        beta: np.ndarray,
    ) -> float:
        """J(u) of the window (the module docstring's cost), for comparing solutions."""
        p = self._params(x1, y_ref, u0, beta, None)
        return float(self._cost(np.asarray(u, float).reshape(-1), p))

    def solve(
        self,
        x1: np.ndarray,
        y_ref: np.ndarray,
        u0: np.ndarray,
        beta: np.ndarray,
        alpha_prev_rad: float | None,
        u_start: np.ndarray | None = None,
    ) -> NmpcSolution:
        """Minimise J over the window from ``u_start`` (default ``u0``, both clipped to the box).

        Parameters
        ----------
        x1 : numpy.ndarray, shape (4,)
        y_ref : numpy.ndarray, shape (Ny-1, 3)
        u0 : numpy.ndarray, shape (Ny-1, 2)
            The R anchor of J (the window's warm start).
        beta : numpy.ndarray, shape (4,)
        alpha_prev_rad : float or None
            Alpha applied last (None: no start row).
        """
        u0 = np.clip(np.asarray(u0, float), self.bounds.u_min, self.bounds.u_max)
        start = u0 if u_start is None else u_start
        start = np.clip(np.asarray(start, float), self.bounds.u_min, self.bounds.u_max)
        g_lim = np.append(self._g_window, self._g_start if alpha_prev_rad is not None else np.inf)
        res = self._solver(
            x0=start.reshape(-1),
            p=self._params(x1, y_ref, u0, beta, alpha_prev_rad),
            lbx=self._lbx,
            ubx=self._ubx,
            lbg=-g_lim,
            ubg=g_lim,
        )
        stats = self._solver.stats()
        return NmpcSolution(
            u=np.array(res["x"]).reshape(self.n, 2),
            cost=float(res["f"]),
            success=bool(stats["success"]),
            status=str(stats["return_status"]),
            iterations=int(stats.get("iter_count", -1)),
        )


class NmpcController(Tmpsp):
    """Receding-horizon NMPC on the T-MPSP window: same nodes, warm start and start row.

    Each guidance step solves :class:`WindowNmpc` from the previous window shifted (the
    T-MPSP warm start, also J's R anchor) and returns the first control. A solve IPOPT does
    not report as converged is still used (its iterate satisfies the bounds) and counted.
    """

    def __init__(
        self,
        model: GhameModel,
        reference,
        bounds: ControlBounds,
        settings: TmpspSettings,
        period_s: float,
    ) -> None:
        super().__init__(model, reference, bounds, settings, period_s)
        self.nlp = WindowNmpc(model, bounds, settings, period_s)
        self.unconverged_steps = 0
        self.iterations: list[int] = []

    def command(self, t_s, x, beta, u_prev):
        """First control of the window problem solved by IPOPT at ``t_s``.

        Same window and warm start as :meth:`guidance.laws.Tmpsp.command`; see
        :meth:`guidance.laws.Controller.command` for the arguments.
        """
        t_nodes = t_s + self._node_offsets
        u_ref = self.reference.control_at(t_nodes[:-1] + 0.5 * self.settings.window_step_s)
        y_ref = self.reference.state_at(t_nodes[1:])[:, :3]
        warm = self._warm_start(t_s, u_ref)
        sol = self.nlp.solve(x, y_ref, warm, beta, None if u_prev is None else float(u_prev[0]))
        if not sol.success:
            self.unconverged_steps += 1
        self.iterations.append(sol.iterations)
        self._prev_t, self._prev_du = t_s, sol.u - u_ref
        self.last_solution = sol
        return sol.u[0].copy()

    def extra_summary(self) -> dict:
        """Controller fields of the run summary: IPOPT's iterations and unconverged steps."""
        it = np.array(self.iterations) if self.iterations else np.array([0])
        return {
            "nmpc_unconverged_steps": self.unconverged_steps,
            "nmpc_iterations": {"median": float(np.median(it)), "max": int(it.max())},
        }
