"""Attitude autopilot of the JSBSim plant: alpha tracking with the elevator, wings level and
beta ~ 0 with aileron and rudder. Runs at the JSBSim rate inside ``JsbsimPlant.advance``.

Pitch. The guidance commands alpha; the elevator command (deg) is

    de = de_ff(alpha_c) + K_a (alpha_c - alpha) - K_q q + K_i integral(alpha_c - alpha) dt

with ``de_ff`` the elevator that zeroes the nominal pitching moment C_m(alpha_c, M) of the
GHAME6 tables (feedforward of the trim), and the gains placed on the nominal short-period model

    alpha' = Z_a alpha + q,    q' = M_a alpha + M_q q + M_de de

so that the closed loop has the poles ``s^2 + 2 zeta w s + w^2`` and ``s + w`` (the integral
pole). The characteristic polynomial of the loop is
``s^3 - (Z_a + M_q - M_de K_q) s^2 + (Z_a (M_q - M_de K_q) - M_a + M_de K_a) s + M_de K_i``;
matching coefficients gives K_q, K_a, K_i in closed form (:func:`pitch_gains`). The design model
uses the *nominal* vehicle (tables, the README's inertia law, no mismatch): mismatched
elevator effectiveness, inertia or CG is felt by the loop, not designed away. The gains are
scheduled on the flight condition: re-computed from (alpha_c, M, qbar, V, m, I_yy, T) at each
guidance step. The integrator stops while the elevator command is beyond the +-20 deg stop
(conditional integration, no wind-up).

Lateral-directional. ``da = -(K_phi phi + K_p p)`` on the roll subsidence
``phi'' = L_p p + L_da da`` and ``dr = K_r r + K_b beta`` on the Dutch roll
``beta' = -r, r' = N_b beta + N_r r + N_dr dr``, each placed at ``w_lat``, ``zeta_lat``
(Ixz and the cross derivatives are left out of the design model). Sign conventions of the
lateral derivatives are CADAC's (see ``tests/aircraft``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from guidance.ghame_constants import CHORD_M, S_REF_M2, SPAN_M, SURFACE_LIMIT_DEG
from guidance.tables import Table2D, parse_deck
from harness.vehicle_data import deck_text

RAD_TO_DEG = 180.0 / math.pi

_TABLES = (
    "cm0", "cma", "cmde", "cmq", "cl0", "cla",
    "cllda", "cllp", "clnb", "clnr", "clndr",
)  # fmt: skip


@dataclass(frozen=True)
class NominalTables:
    """The GHAME6 tables the autopilot designs on, in (alpha_deg, Mach)."""

    tables: dict[str, Table2D]

    @classmethod
    def load(cls) -> NominalTables:
        """Read the shipped GHAME6 aero deck."""
        deck = parse_deck(deck_text("ghame6_aero_deck.asc"))
        return cls({name: deck[f"{name}_vs_alpha_mach"] for name in _TABLES})

    def __call__(self, name: str, alpha_deg: float, mach: float) -> float:
        a = min(max(alpha_deg, -3.0), 21.0)  # the tables' alpha range: hold the end values
        m = min(max(mach, 0.4), 24.0)
        return self.tables[name](a, m)

    def cm_static(self, alpha_deg: float, mach: float) -> float:
        """Nominal C_m(alpha, M) at zero elevator and zero pitch rate."""
        return self("cm0", alpha_deg, mach) + self("cma", alpha_deg, mach) * alpha_deg

    def cl_static(self, alpha_deg: float, mach: float) -> float:
        """Nominal GHAME6 C_L(alpha, M) at zero elevator."""
        return self("cl0", alpha_deg, mach) + self("cla", alpha_deg, mach) * alpha_deg


@dataclass(frozen=True)
class FlightCondition:
    """What the gain schedule needs, SI (alpha in rad)."""

    alpha_rad: float
    mach: float
    qbar_pa: float
    v_mps: float
    mass_kg: float
    ixx_kgm2: float
    iyy_kgm2: float
    izz_kgm2: float
    thrust_n: float


@dataclass
class Gains:
    """Scheduled gains: elevator, aileron, rudder in deg per rad, rad/s, rad s."""

    de_ff_deg: float = 0.0
    k_alpha: float = 0.0
    k_q: float = 0.0
    k_i: float = 0.0
    k_phi: float = 0.0
    k_p: float = 0.0
    k_r: float = 0.0
    k_beta: float = 0.0


def pitch_gains(
    z_a: float, m_a: float, m_q: float, m_de: float, w: float, zeta: float
) -> tuple[float, float, float]:
    """Pole placement of the alpha loop: ``(K_a, K_q, K_i)`` for poles (w, zeta) and -w.

    Parameters
    ----------
    z_a, m_a, m_q : float
        Short-period derivatives [1/s, 1/s^2, 1/s] (alpha in rad).
    m_de : float
        Pitch acceleration per degree of elevator [rad/s^2/deg].
    w, zeta : float
        Desired natural frequency [rad/s] and damping of the complex pair.

    Returns
    -------
    tuple of float
        K_a [deg/rad], K_q [deg/(rad/s)], K_i [deg/(rad s)].
    """
    p = w  # integral pole
    c2 = 2.0 * zeta * w + p
    c1 = w * w + 2.0 * zeta * w * p
    c0 = w * w * p
    b = -c2 - z_a  # = M_q - M_de K_q
    k_q = (m_q - b) / m_de
    a = z_a * b - c1  # = M_a - M_de K_a
    k_a = (m_a - a) / m_de
    k_i = c0 / m_de
    return k_a, k_q, k_i


class AttitudeAutopilot:
    """Alpha tracking and wings-level / zero-sideslip hold (module docstring).

    Parameters
    ----------
    tables : NominalTables
        Design model.
    bandwidth_radps, damping : float
        Closed-loop natural frequency and damping of the alpha loop.
    dt_s : float
        Step at which :meth:`elevator` is called (the JSBSim step).
    lateral_bandwidth_radps, lateral_damping : float
        Roll and Dutch-roll closed-loop poles.
    """

    def __init__(
        self,
        tables: NominalTables,
        bandwidth_radps: float,
        damping: float,
        dt_s: float,
        lateral_bandwidth_radps: float = 3.0,
        lateral_damping: float = 0.7,
    ) -> None:
        self.tables = tables
        self.w, self.zeta = bandwidth_radps, damping
        self.w_lat, self.zeta_lat = lateral_bandwidth_radps, lateral_damping
        self.dt_s = dt_s
        self.gains = Gains()
        self.integral = 0.0  # integral of alpha error [rad s]

    def trim_elevator_deg(self, alpha_deg: float, mach: float, q_hat: float = 0.0) -> float:
        """Elevator zeroing the nominal C_m at (alpha, M) and normalised pitch rate q c/2V."""
        t = self.tables
        cm = t.cm_static(alpha_deg, mach) + t("cmq", alpha_deg, mach) * q_hat
        return -cm / t("cmde", alpha_deg, mach)

    def schedule(self, alpha_cmd_rad: float, fc: FlightCondition) -> Gains:
        """Re-compute the gains and the feedforward for ``alpha_cmd_rad`` at ``fc``."""
        t = self.tables
        a_deg, mach = alpha_cmd_rad * RAD_TO_DEG, fc.mach
        qs = fc.qbar_pa * S_REF_M2
        k_pitch = qs * CHORD_M / fc.iyy_kgm2
        h = 0.5  # deg, central differences of the static curves
        cm_a = (t.cm_static(a_deg + h, mach) - t.cm_static(a_deg - h, mach)) / (2 * h)
        cl_a = (t.cl_static(a_deg + h, mach) - t.cl_static(a_deg - h, mach)) / (2 * h)
        m_a = k_pitch * cm_a * RAD_TO_DEG
        m_q = k_pitch * t("cmq", a_deg, mach) * CHORD_M / (2.0 * fc.v_mps)
        m_de = k_pitch * t("cmde", a_deg, mach)
        z_a = -(qs * cl_a * RAD_TO_DEG + fc.thrust_n) / (fc.mass_kg * fc.v_mps)
        g = self.gains
        g.k_alpha, g.k_q, g.k_i = pitch_gains(z_a, m_a, m_q, m_de, self.w, self.zeta)
        g.de_ff_deg = self.trim_elevator_deg(a_deg, mach)
        # lateral-directional
        k_roll = qs * SPAN_M / fc.ixx_kgm2
        k_yaw = qs * SPAN_M / fc.izz_kgm2
        b2v = SPAN_M / (2.0 * fc.v_mps)
        l_p = k_roll * t("cllp", a_deg, mach) * b2v
        l_da = k_roll * t("cllda", a_deg, mach)
        n_b = k_yaw * t("clnb", a_deg, mach) * RAD_TO_DEG
        n_r = k_yaw * t("clnr", a_deg, mach) * b2v
        n_dr = k_yaw * t("clndr", a_deg, mach)
        w, z = self.w_lat, self.zeta_lat
        g.k_phi = w * w / l_da
        g.k_p = (2.0 * z * w + l_p) / l_da
        g.k_r = -(2.0 * z * w + n_r) / n_dr
        g.k_beta = (w * w - n_b) / n_dr
        return g

    def initialise(self, de_trim_deg: float) -> None:
        """Start in equilibrium: the integrator holds ``de_trim - de_ff`` at zero error."""
        g = self.gains
        self.integral = (de_trim_deg - g.de_ff_deg) / g.k_i if g.k_i else 0.0

    def elevator(self, alpha_cmd: float, alpha: float, q: float) -> float:
        """Elevator command [deg] from alpha command, alpha [rad] and pitch rate [rad/s]."""
        g = self.gains
        err = alpha_cmd - alpha
        de = g.de_ff_deg + g.k_alpha * err - g.k_q * q + g.k_i * self.integral
        if -SURFACE_LIMIT_DEG < de < SURFACE_LIMIT_DEG or (de > 0.0) != (err * g.k_i > 0.0):
            self.integral += err * self.dt_s
        return de

    def aileron(self, phi: float, p: float) -> float:
        """Aileron command [deg] holding wings level."""
        return -(self.gains.k_phi * phi + self.gains.k_p * p)

    def rudder(self, beta: float, r: float) -> float:
        """Rudder command [deg] holding zero sideslip (yaw damper plus beta feedback)."""
        return self.gains.k_r * r + self.gains.k_beta * beta
