"""Dynamic-pressure path constraint for the T-MPSP window (``proposed_q``, beyond the paper).

Table 1 bounds q along the whole flight, but the law of Ou et al. 2023 only tracks the
reference: with denser air, tracking h and v exactly gives q = (1 + d_rho) q_ref. The EKF knows
d_rho, so ``proposed_q`` adds one row per window node k = 2..Ny to the exact QP (43),

    q_k + dq_k/dh dh_k + dq_k/dv dv_k <= q_max - margin + s_k,     s_k >= 0,

with q_k = 1/2 rho(h_k) (1 + d_rho) v_k^2 on the rollout and dh_k, dv_k = [G dU]_k through the
same sensitivities (33) as the outputs. The slack s_k [kPa] carries a heavy linear and
quadratic weight, so the rows hold exactly whenever the box, rate and start rows allow, and the
QP stays feasible when they do not (for instance when the first node is already over the limit
and the alpha rate cannot bring it back in time). The margin keeps the plant's q between nodes
and the effect of the estimate's error below the bound.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from guidance.atmosphere import us76_density_sound
from guidance.tmpsp import ControlBounds, TmpspSettings, constraint_rows, solve_qp

_N_OUT = 3
_PA_PER_KPA = 1000.0
# Exact-penalty weights of the slack, per kPa: far above the tracking cost (35) a kPa buys
# (1 kPa at 125 kPa is ~50 m of altitude with a ~6.5 km density scale height, 1.11 * 50^2 ~ 3e3).
SLACK_WEIGHT_LINEAR = 1e7
SLACK_WEIGHT_QUADRATIC = 1e7
# A slack below this [kPa] is round-off of the QP, not a softened row.
SLACK_TOL_KPA = 1e-6


def node_dynamic_pressure(x: np.ndarray, drho: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dynamic pressure q = 1/2 rho(h) (1 + drho) v^2 at each row of ``x``, its h and v partials.

    Parameters
    ----------
    x : numpy.ndarray, shape (n, 4)
        States ``[h_m, v_mps, gamma_rad, m_kg]``.
    drho : float
        Density deviation of (7) used by the model.

    Returns
    -------
    q_pa, dq_dh, dq_dv : numpy.ndarray, shape (n,)
        Pa, Pa/m, Pa/(m/s).
    """
    q, q_h, q_v = (np.empty(x.shape[0]) for _ in range(3))
    for k, (h, v) in enumerate(x[:, :2]):
        rho, rho_h, _, _ = us76_density_sound(float(h))
        f = 1.0 + drho
        q[k] = 0.5 * rho * f * v * v
        q_h[k] = 0.5 * rho_h * f * v * v
        q_v[k] = rho * f * v
    return q, q_h, q_v


@dataclass
class DynamicPressureLimit:
    """The q rows of one law; counts the guidance steps whose solve needed the slack.

    Parameters
    ----------
    q_limit_pa : float
        ``q_max - margin``: the value the window nodes are held to.
    """

    q_limit_pa: float
    slack_steps: int = 0
    last_slack_kpa: float = 0.0
    _step_needed: bool = field(default=False, repr=False)

    def begin_step(self) -> None:
        """Start a guidance step (its window's iterations count once)."""
        self._step_needed = False

    def end_step(self) -> None:
        """Close a guidance step: count it if its last iteration needed the slack."""
        if self.last_slack_kpa > SLACK_TOL_KPA:
            self.slack_steps += 1

    def solve_increment(
        self,
        hess: np.ndarray,
        grad: np.ndarray,
        u: np.ndarray,
        x: np.ndarray,
        big_g: np.ndarray,
        beta: np.ndarray,
        bounds: ControlBounds,
        settings: TmpspSettings,
        alpha_prev_rad: float | None,
        period_s: float,
    ) -> tuple[np.ndarray, int]:
        """The QP (43) of one iteration with the softened q rows; returns (dU, 1).

        Parameters
        ----------
        hess, grad : numpy.ndarray, shapes (2 (Ny-1), 2 (Ny-1)) and (2 (Ny-1),)
            The tracking cost (35) in dU.
        u : numpy.ndarray, shape (Ny-1, 2)
        x : numpy.ndarray, shape (Ny, 4)
            Rollout of ``u`` (row 0 is the first node, not controllable).
        big_g : numpy.ndarray, shape (3 (Ny-1), 2 (Ny-1))
            Output sensitivities (32); rows 0 and 1 of each block are h and v.
        beta : numpy.ndarray, shape (4,)
            Model deviations (beta[0] scales the density).
        """
        a_box, b_box = constraint_rows(u, bounds, settings.window_step_s, alpha_prev_rad, period_s)
        n_nodes = u.shape[0]
        nv = hess.shape[0]
        q, q_h, q_v = node_dynamic_pressure(x[1:], float(beta[0]))
        g_h = big_g[0::_N_OUT]
        g_v = big_g[1::_N_OUT]
        a_q = (q_h[:, None] * g_h + q_v[:, None] * g_v) / _PA_PER_KPA
        b_q = (self.q_limit_pa - q) / _PA_PER_KPA
        # z = [dU, s]: the box/rate rows do not see s; q rows get -s; s >= 0.
        zeros = np.zeros((a_box.shape[0], n_nodes))
        eye = np.eye(n_nodes)
        a = np.block([[a_box, zeros], [a_q, -eye], [np.zeros((n_nodes, nv)), -eye]])
        b = np.concatenate([b_box, b_q, np.zeros(n_nodes)])
        h_z = np.zeros((nv + n_nodes, nv + n_nodes))
        h_z[:nv, :nv] = hess
        h_z[nv:, nv:] = SLACK_WEIGHT_QUADRATIC * eye
        g_z = np.concatenate([grad, np.full(n_nodes, SLACK_WEIGHT_LINEAR)])
        z = solve_qp(h_z, g_z, a, b)
        if z is None:  # the slack makes the q rows always feasible: only the start row can fail
            raise FloatingPointError("T-MPSP window QP (43) with q rows is infeasible")
        self.last_slack_kpa = float(np.max(z[nv:]))
        return z[:nv], 1
