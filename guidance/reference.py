"""Reference-ascent generator: an optimised, smooth nominal control history on the nominal model.

The paper gives no reference trajectory, initial or terminal conditions (docs/method/decisions.md
D15). This module builds one: alpha(t) and throttle(t) are natural cubic splines through
``n_knots`` equally spaced knots; SLSQP chooses the knots to

* fly close to the design dynamic pressure ``q_peak_pa`` (the constant-q climb of an
  air-breathing ascent: most thrust per unit drag and heating budget) with smooth controls:
  minimise the mean squared relative q shortfall plus a small knot-curvature penalty,
* subject to the terminal altitude, Mach and flight-path angle targets (equalities),
* dynamic pressure at most ``q_peak_pa`` everywhere, so the nominal q_max sits at the design
  value with margin below Table 1's 150 kPa,
* |alpha rate| below ``alpha_rate_limit_radps`` and alpha, throttle inside margins of Table 1,
* |gamma| below ``gamma_max_rad``, which keeps the ascent shallow.

The trajectory is integrated with RK4 on the nominal model (beta = 0). It is extended by
``pad_s`` seconds past the final time with the controls held, so that a receding-horizon window
near the end still has a reference to look at.

The optimiser meets its constraints on its own coarse grid and at the final time only, so the
reference it returns can still leave them between: :func:`check_reference` checks the output
grid up to the final time (Mach overshoot, q, alpha and its rate, throttle, gamma, the terminal
targets, and a monotonic altitude where asked) and returns what it finds as data.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from guidance.settings import ReferenceSettings

# scipy and the compiled core are imported where they are used: a campaign's driver reads
# and checks a reference (this module's data class) without loading either (issue 21).
if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

    from guidance.vehicle import GhameModel

_ZERO_BETA = np.zeros(4)


@dataclass(frozen=True)
class Reference:
    """A reference trajectory sampled on a uniform grid.

    Parameters
    ----------
    t_s : numpy.ndarray, shape (N,)
    x : numpy.ndarray, shape (N, 4)
        ``[h_m, v_mps, gamma_rad, m_kg]``.
    u : numpy.ndarray, shape (N, 2)
        ``[alpha_rad, throttle]``.
    t_final_s : float
        The tracking problem's final time; samples beyond it are the hold-control pad.
    """

    t_s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    t_final_s: float
    settings: dict = field(default_factory=dict)

    def state_at(self, t_s: float | np.ndarray) -> np.ndarray:
        """Linearly interpolated state(s), shape (4,) or (len(t), 4)."""
        return interp_columns(t_s, self.t_s, self.x)

    def control_at(self, t_s: float | np.ndarray) -> np.ndarray:
        """Linearly interpolated control(s), shape (2,) or (len(t), 2)."""
        return interp_columns(t_s, self.t_s, self.u)

    @property
    def final_state(self) -> np.ndarray:
        """State at ``t_final_s``, the target of the terminal deviations."""
        return self.state_at(self.t_final_s)

    def mach_q(self) -> tuple[np.ndarray, np.ndarray]:
        """Mach number and dynamic pressure [Pa] at every sample."""
        rho, a = _density_sound_profile(self.x[:, 0])
        return self.x[:, 1] / a, 0.5 * rho * self.x[:, 1] ** 2


def interp_columns(t: float | np.ndarray, grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linear interpolation of every column of ``values`` (shape (N, k)) on ``grid`` at ``t``."""
    # One compiled call (guidance.core.tables.interp_columns) computing np.interp's numbers.
    from guidance.core import tables as _core_tables

    if isinstance(t, (float, int)):  # the common scalar case without numpy's conversions
        return _core_tables.interp_columns(np.array([float(t)]), _vec(grid), _vec(values))[0]
    scalar = np.ndim(t) == 0
    out = _core_tables.interp_columns(
        np.atleast_1d(np.asarray(t, dtype=float)), _vec(grid), _vec(values)
    )
    return out[0] if scalar else out


def initial_state(model: GhameModel, s: ReferenceSettings) -> np.ndarray:
    """Start state ``[h, v, gamma, m]`` from the settings (v from Mach at h0)."""
    from guidance.atmosphere import us76

    return np.array([s.h0_m, s.mach0 * us76(s.h0_m)[3], s.gamma0_rad, s.m0_kg])


def rk4_step(model: GhameModel, x: np.ndarray, u: np.ndarray, beta: np.ndarray, dt: float):
    """One classical Runge-Kutta step of (10) with the control held over the step.

    Computed by the compiled kernel :func:`guidance.core.plant.rk4_step`.
    """
    from guidance.core import plant as _core
    from guidance.core.errors import raise_status

    status, bad, x_new = _core.rk4_step(
        model.arrays,
        *(float(c) for c in x[:4]),
        float(u[0]),
        float(u[1]),
        *(float(c) for c in beta[:4]),
        float(dt),
    )
    raise_status(status, bad, model)
    return np.array(x_new)


def _splines(knots: np.ndarray, s: ReferenceSettings) -> tuple[CubicSpline, CubicSpline]:
    from scipy.interpolate import CubicSpline

    t_knots = np.linspace(0.0, s.duration_s, s.n_knots)
    alpha = CubicSpline(t_knots, knots[: s.n_knots], bc_type="natural")
    throttle = CubicSpline(t_knots, knots[s.n_knots :], bc_type="natural")
    return alpha, throttle


def _controls(knots: np.ndarray, s: ReferenceSettings, t: np.ndarray) -> np.ndarray:
    alpha, throttle = _splines(knots, s)
    tc = np.minimum(t, s.duration_s)  # hold the final controls over the pad
    return np.column_stack([alpha(tc), throttle(tc)])


def _held_controls(knots: np.ndarray, s: ReferenceSettings, t: np.ndarray) -> np.ndarray:
    # Hold the spline's interval-midpoint value: second-order accurate, so the coarse optimiser
    # grid and the fine output grid fly (almost) the same trajectory.
    mid = np.append(0.5 * (t[1:] + t[:-1]), t[-1])
    return _controls(knots, s, mid)


def simulate(
    model: GhameModel, x0: np.ndarray, t: np.ndarray, u: np.ndarray, beta: np.ndarray = _ZERO_BETA
) -> np.ndarray:
    """RK4 on grid ``t`` with control ``u[k]`` held over [t[k], t[k+1]]; returns shape (N, 4)."""
    from guidance.core import plant as _core
    from guidance.core.errors import raise_status

    status, bad, xs = _core.simulate(model.arrays, _vec(x0), _vec(t), _vec(u), _vec(beta))
    raise_status(status, bad, model)
    return xs


def _vec(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def _density_sound_profile(h_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """US76 density and speed of sound along ``h_m`` (one compiled call)."""
    from guidance.atmosphere import range_error
    from guidance.core import atmosphere as _core_atmosphere

    status, bad, rho, a = _core_atmosphere.density_profile(_vec(h_m))
    if status:
        raise range_error(bad)
    return rho, a


class _Counter:
    def __init__(self, fn: Callable[[int], None]) -> None:
        self.fn, self.n = fn, 0

    def __call__(self, _xk: np.ndarray) -> None:
        self.n += 1
        self.fn(self.n)


def generate_reference(
    model: GhameModel,
    settings: ReferenceSettings,
    callback: Callable[[int], None] | None = None,
) -> Reference:
    """Optimise the control knots and return the reference sampled every ``settings.dt_s``.

    ``callback(iteration)`` is called after every SLSQP iteration (for progress display).

    Raises
    ------
    RuntimeError
        If SLSQP does not meet the constraints.
    """
    from scipy.optimize import minimize

    from guidance.atmosphere import us76

    s = settings
    x0 = initial_state(model, s)
    h_target = s.h0_m + s.target_dh_m
    mach_target = s.mach0 + s.target_dmach
    t_opt = np.arange(0.0, s.duration_s + 0.5 * s.optimiser_dt_s, s.optimiser_dt_s)
    n = s.n_knots
    # Scale alpha knots to degrees/10 so both halves of the decision vector are O(1).
    scale = np.concatenate([np.full(n, math.radians(10.0)), np.ones(n)])
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def run(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = z.tobytes()
        if key not in cache:
            knots = z * scale
            u = _held_controls(knots, s, t_opt)
            try:
                xs = simulate(model, x0, t_opt, u)
            except ValueError:  # left the tables: make the point unattractive, not fatal
                xs = np.full((len(t_opt), 4), np.nan)
            cache.clear()
            cache[key] = (xs, u)
        return cache[key]

    def objective(z: np.ndarray) -> float:
        xs, _ = run(z)
        if not np.all(np.isfinite(xs)):
            return 1e6
        knots = z * scale
        curvature = np.sum(np.diff(knots[:n] / math.radians(1.0), 2) ** 2) + np.sum(
            np.diff(knots[n:], 2) ** 2
        )
        q = 0.5 * _density_sound_profile(xs[:, 0])[0] * xs[:, 1] * xs[:, 1]
        shortfall = np.mean(((q - s.q_peak_pa) / s.q_peak_pa) ** 2)
        return float(100.0 * shortfall + 0.05 * curvature)

    def equalities(z: np.ndarray) -> np.ndarray:
        xs, _ = run(z)
        hf, vf, gf = xs[-1, 0], xs[-1, 1], xs[-1, 2]
        if not np.isfinite(hf):
            return np.full(3, 1e3)
        return np.array(
            [
                (hf - h_target) / 1000.0,
                vf / us76(hf)[3] - mach_target,
                (gf - s.target_gamma_f_rad) / math.radians(1.0),
            ]
        )

    def inequalities(z: np.ndarray) -> np.ndarray:
        xs, u = run(z)
        if not np.all(np.isfinite(xs)):
            return np.full(3 * len(t_opt) - 1, -1.0)
        rho = _density_sound_profile(xs[:, 0])[0]
        q = 0.5 * rho * xs[:, 1] ** 2
        rate = np.diff(u[:, 0]) / np.diff(t_opt)
        return np.concatenate(
            [
                (s.q_peak_pa - q) / 1000.0,
                (s.alpha_rate_limit_radps - np.abs(rate)) / math.radians(1.0),
                (s.gamma_max_rad - np.abs(xs[:, 2])) / math.radians(1.0),
            ]
        )

    z0 = np.concatenate([np.full(n, s.alpha_init_rad), np.full(n, s.throttle_init)]) / scale
    bounds = [
        (b[0] / sc, b[1] / sc)
        for b, sc in zip([s.alpha_bounds_rad] * n + [s.throttle_bounds] * n, scale, strict=True)
    ]
    result = minimize(
        objective,
        z0,
        method="SLSQP",
        bounds=bounds,
        constraints=[
            {"type": "eq", "fun": equalities},
            {"type": "ineq", "fun": inequalities},
        ],
        options={"maxiter": s.max_optimiser_iterations, "ftol": 1e-7},
        callback=None if callback is None else _Counter(callback),
    )
    eq = equalities(result.x)
    ineq = inequalities(result.x)
    if np.max(np.abs(eq)) > 1e-2 or np.min(ineq) < -1e-3:
        raise RuntimeError(
            f"reference optimisation did not converge ({result.message}); "
            f"terminal residuals {eq}, worst inequality {np.min(ineq):.3g}"
        )
    knots = result.x * scale
    t = np.round(np.arange(0.0, s.duration_s + s.pad_s + 0.5 * s.dt_s, s.dt_s), 9)
    u = _controls(knots, s, t)
    xs = simulate(model, x0, t, _held_controls(knots, s, t))
    meta = {
        "knots_alpha_rad": knots[:n].tolist(),
        "knots_throttle": knots[n:].tolist(),
        "optimiser": {"message": str(result.message), "iterations": int(result.nit)},
    }
    return Reference(t_s=t, x=xs, u=u, t_final_s=s.duration_s, settings=meta)


# How far the output grid may pass a limit before check_reference reports it: the optimiser
# holds its inequalities to 1 Pa / 1e-3 deg on its own grid, and the output grid samples the
# same splines between those points (the shipped reference peaks at 125.002 kPa for 125 kPa).
Q_TOL_PA = 100.0
ANGLE_TOL_RAD = math.radians(0.05)
RATE_TOL_RADPS = math.radians(0.05)
THROTTLE_TOL = 1e-3
# Terminal tolerances, a tenth of Table 1's (500 m, 50 m/s ~ Mach 0.17, 0.5 deg): the optimiser
# meets the targets to 10 m, Mach 0.01 and 0.01 deg on its grid.
TERMINAL_DH_TOL_M = 50.0
TERMINAL_DMACH_TOL = 0.02
TERMINAL_DGAMMA_TOL_RAD = math.radians(0.05)
ALTITUDE_DROP_TOL_M = 1.0


@dataclass(frozen=True)
class ReferenceFinding:
    """One limit or target a reference misses (:func:`check_reference`).

    Attributes
    ----------
    check : str
        Which check: ``mach_overshoot``, ``q_max``, ``alpha``, ``alpha_rate``, ``throttle``,
        ``gamma``, ``terminal_h``, ``terminal_mach``, ``terminal_gamma``, ``altitude_drop``.
    t_s : float
        Where it is worst.
    value, limit : float
        The worst value and the limit or target it passes, in the units of ``message``
        (Mach, kPa, deg, deg/s, throttle, m).
    message : str
        One line saying it, for people.
    """

    check: str
    t_s: float
    value: float
    limit: float
    message: str

    def to_dict(self) -> dict:
        """The finding as a JSON-ready dict."""
        return asdict(self)


def check_reference(ref: Reference, settings: ReferenceSettings) -> list[ReferenceFinding]:
    """Check a generated reference against its generator's limits and targets.

    Over ``0 <= t <= t_final_s`` (the pad is not checked): Mach at most ``mach_overshoot_max``
    above the larger of the start and target Mach, q at most ``q_peak_pa``, alpha and throttle
    inside ``alpha_bounds_rad`` / ``throttle_bounds``, |alpha rate| at most
    ``alpha_rate_limit_radps``, |gamma| at most ``gamma_max_rad`` (each with the small
    tolerance of this module's ``*_TOL`` constants); the state at ``t_final_s`` within
    ``TERMINAL_*_TOL`` of the altitude, Mach and gamma targets; and, with
    ``monotonic_altitude``, no fall of more than ``ALTITUDE_DROP_TOL_M`` below the highest
    altitude reached so far.

    Parameters
    ----------
    ref : Reference
        The reference, as :func:`generate_reference` returns it.
    settings : ReferenceSettings
        The settings it was generated with.

    Returns
    -------
    list of ReferenceFinding
        Empty when the reference meets everything.
    """
    s = settings
    keep = ref.t_s <= ref.t_final_s + 1e-9
    t, x, u = ref.t_s[keep], ref.x[keep], ref.u[keep]
    mach, q = (v[keep] for v in ref.mach_q())
    found: list[ReferenceFinding] = []

    def add(check: str, i: int, value: float, limit: float, message: str) -> None:
        found.append(ReferenceFinding(check, float(t[i]), float(value), float(limit), message))

    mach_target = s.mach0 + s.target_dmach
    ceiling = max(float(mach[0]), mach_target) + s.mach_overshoot_max
    i = int(np.argmax(mach))
    if mach[i] > ceiling:
        add(
            "mach_overshoot", i, mach[i], mach_target,
            f"Mach {mach[i]:.2f} at t = {t[i]:.1f} s overshoots the target Mach "
            f"{mach_target:g} by {mach[i] - mach_target:.2f} (more than mach_overshoot_max "
            f"{s.mach_overshoot_max:g})",
        )  # fmt: skip
    i = int(np.argmax(q))
    if q[i] > s.q_peak_pa + Q_TOL_PA:
        add(
            "q_max", i, q[i] / 1000.0, s.q_peak_pa / 1000.0,
            f"q {q[i] / 1000.0:.2f} kPa at t = {t[i]:.1f} s exceeds q_peak "
            f"{s.q_peak_pa / 1000.0:g} kPa",
        )  # fmt: skip
    lo, hi = s.alpha_bounds_rad
    for i, bound, word in (
        (int(np.argmin(u[:, 0])), lo, "below"),
        (int(np.argmax(u[:, 0])), hi, "above"),
    ):
        a = u[i, 0]
        if (a < lo - ANGLE_TOL_RAD) if word == "below" else (a > hi + ANGLE_TOL_RAD):
            add(
                "alpha", i, math.degrees(a), math.degrees(bound),
                f"alpha {math.degrees(a):.2f} deg at t = {t[i]:.1f} s is {word} the generator's "
                f"bound {math.degrees(bound):g} deg",
            )  # fmt: skip
    lo, hi = s.throttle_bounds
    for i, bound, word in (
        (int(np.argmin(u[:, 1])), lo, "below"),
        (int(np.argmax(u[:, 1])), hi, "above"),
    ):
        p = u[i, 1]
        if (p < lo - THROTTLE_TOL) if word == "below" else (p > hi + THROTTLE_TOL):
            add(
                "throttle", i, p, bound,
                f"throttle {p:.3f} at t = {t[i]:.1f} s is {word} the generator's bound {bound:g}",
            )  # fmt: skip
    if len(t) > 1:
        rate = np.abs(np.diff(u[:, 0]) / np.diff(t))
        i = int(np.argmax(rate))
        if rate[i] > s.alpha_rate_limit_radps + RATE_TOL_RADPS:
            add(
                "alpha_rate", i, math.degrees(rate[i]), math.degrees(s.alpha_rate_limit_radps),
                f"|alpha rate| {math.degrees(rate[i]):.2f} deg/s at t = {t[i]:.1f} s exceeds "
                f"{math.degrees(s.alpha_rate_limit_radps):g} deg/s",
            )  # fmt: skip
    i = int(np.argmax(np.abs(x[:, 2])))
    if abs(x[i, 2]) > s.gamma_max_rad + ANGLE_TOL_RAD:
        add(
            "gamma", i, math.degrees(x[i, 2]), math.degrees(s.gamma_max_rad),
            f"|gamma| {abs(math.degrees(x[i, 2])):.2f} deg at t = {t[i]:.1f} s exceeds "
            f"gamma_max {math.degrees(s.gamma_max_rad):g} deg",
        )  # fmt: skip
    xf = ref.final_state
    i = len(t) - 1
    h_target = s.h0_m + s.target_dh_m
    if abs(xf[0] - h_target) > TERMINAL_DH_TOL_M:
        add(
            "terminal_h", i, xf[0], h_target,
            f"final altitude {xf[0]:.0f} m misses the target {h_target:.0f} m by "
            f"{xf[0] - h_target:+.0f} m",
        )  # fmt: skip
    mach_f = float(xf[1] / _density_sound_profile(np.array([xf[0]]))[1][0])
    if abs(mach_f - mach_target) > TERMINAL_DMACH_TOL:
        add(
            "terminal_mach", i, mach_f, mach_target,
            f"final Mach {mach_f:.3f} misses the target {mach_target:g} by "
            f"{mach_f - mach_target:+.3f}",
        )  # fmt: skip
    if abs(xf[2] - s.target_gamma_f_rad) > TERMINAL_DGAMMA_TOL_RAD:
        add(
            "terminal_gamma", i, math.degrees(xf[2]), math.degrees(s.target_gamma_f_rad),
            f"final gamma {math.degrees(xf[2]):.3f} deg misses the target "
            f"{math.degrees(s.target_gamma_f_rad):g} deg",
        )  # fmt: skip
    if s.monotonic_altitude:
        drop = np.maximum.accumulate(x[:, 0]) - x[:, 0]
        i = int(np.argmax(drop))
        if drop[i] > ALTITUDE_DROP_TOL_M:
            add(
                "altitude_drop", i, drop[i], ALTITUDE_DROP_TOL_M,
                f"altitude falls {drop[i]:.1f} m below its highest so far at t = {t[i]:.1f} s "
                "(monotonic_altitude asked)",
            )  # fmt: skip
    return found
