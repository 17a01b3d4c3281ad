"""The effective deviations of (7): what a plant flew over a guidance step, as four numbers.

The four numbers with which the guidance model reproduces what a plant flew over one guidance
step (issue 19, section 2; ``docs/method/effective_truth.md``).

The guidance model (:func:`guidance.dynamics.force_terms`) scales its nominal forces at a state
``(h, V)`` and control ``(alpha, throttle)`` as

    rho = rho_76(h) (1 + d_rho),  T = T0 (1 + d_rho)(1 + d_CT),
    L = L0 (1 + d_rho)(1 + d_CL),  D = D0 (1 + d_rho)(1 + d_CD),

with ``T0, L0, D0`` the nominal (beta = 0) thrust, lift and drag at ``rho_76(h)``. Over a step
the EKF and the law hold beta constant while the forces change, so the effective deviations of a
step are the constant beta whose model forces, evaluated along the path flown with the step's
control, give the plant's *impulse* over the step (the integral of each force) and its mean
density. With the step's samples ``j`` (equally spaced in time, so the integrals are sums):

    1 + d_rho = sum rho_flown / sum rho_76(h_j)
    1 + d_CT  = sum T_flown / ((1 + d_rho) sum T0(h_j, V_j, u))          (L, D alike)

On the point-mass plant this is the plant's own beta. A component is NaN where the nominal force
summed over the step is zero (throttle 0: no d_CT changes a zero thrust; C_L* = 0: no d_CL
changes a zero lift), or where the model cannot be evaluated at a sample (outside its
atmosphere or tables): there no number reproduces the plant.
"""

from __future__ import annotations

import math

import numpy as np

from guidance.atmosphere import us76_density_sound
from guidance.dynamics import force_terms
from guidance.errors import EnvelopeError
from guidance.vehicle import GhameModel

#: History columns of the effective deviations, in the order of beta (7).
EFFECTIVE_COLUMNS = ("drho_eff", "dct_eff", "dcl_eff", "dcd_eff")
#: Force samples per guidance step on the JSBSim plant (midpoints of equal chunks of frames).
SAMPLES_PER_STEP = 10
_ZERO_BETA = (0.0, 0.0, 0.0, 0.0)


def sample_frames(n_frames: int, samples: int = SAMPLES_PER_STEP) -> tuple[int, ...]:
    """The frames of a step at which the forces are sampled: the midpoints of equal chunks.

    Parameters
    ----------
    n_frames : int
        Integration frames in the step, >= 1. Frame ``j`` (0 .. n - 1) is the state after ``j``
        frames of the step (0: its start), whose forces drive the next frame.
    samples : int
        Wanted samples; at most one per frame.

    Returns
    -------
    tuple of int
        Increasing frame indices in ``[0, n_frames - 1]``, ``min(samples, n_frames)`` of them.
    """
    m = max(1, min(samples, n_frames))
    return tuple(int((i + 0.5) * n_frames / m) for i in range(m))


def effective_deviations(
    model: GhameModel,
    u: np.ndarray,
    h_m: np.ndarray,
    v_mps: np.ndarray,
    rho_kgpm3: np.ndarray,
    thrust_n: np.ndarray,
    lift_n: np.ndarray,
    drag_n: np.ndarray,
) -> np.ndarray:
    """Effective deviations ``[d_rho, d_CT, d_CL, d_CD]`` of one step from its samples.

    Parameters
    ----------
    model : GhameModel
        The guidance model (GHAME3 polar and propulsion deck).
    u : numpy.ndarray, shape (2,)
        The step's control ``[alpha_rad, throttle]`` (the applied command).
    h_m, v_mps : numpy.ndarray, shape (n,)
        The plant's state at each sample (the ``h`` and ``V`` the guidance model sees).
    rho_kgpm3 : numpy.ndarray, shape (n,)
        Density flown at each sample.
    thrust_n, lift_n, drag_n : numpy.ndarray, shape (n,)
        Thrust (magnitude), lift and drag (aerodynamic force in wind axes) flown at each sample.

    Returns
    -------
    numpy.ndarray, shape (4,)
        NaN where undefined (module docstring); all NaN without samples.
    """
    out = np.full(4, math.nan)
    n = len(h_m)
    if n == 0:
        return out
    rho_nom = t_nom = l_nom = d_nom = 0.0
    alpha, throttle = float(u[0]), float(u[1])
    try:
        for j in range(n):
            ft = force_terms(model, h_m[j], v_mps[j], alpha, throttle, _ZERO_BETA)
            rho_nom += us76_density_sound(float(h_m[j]))[0]
            t_nom += ft.thrust_n
            l_nom += ft.lift_n
            d_nom += ft.drag_n
    except EnvelopeError:
        return out
    f_rho = float(np.sum(rho_kgpm3)) / rho_nom
    out[0] = f_rho - 1.0
    for i, (flown, nominal) in enumerate(
        ((thrust_n, t_nom), (lift_n, l_nom), (drag_n, d_nom)), start=1
    ):
        if nominal != 0.0:
            out[i] = float(np.sum(flown)) / (f_rho * nominal) - 1.0
    return out


def weighted_means(weight: np.ndarray, *values: np.ndarray) -> tuple[float, ...]:
    """Means of ``values`` over a step's samples, weighted by ``weight`` (the dynamic pressure).

    A coefficient linear in alpha (or the elevator) at a fixed Mach number, times q, summed over
    the samples, equals the summed q times the coefficient at the q-weighted mean alpha: the
    flown alpha that the effective deviations of the step see. NaN without samples.
    """
    w = np.asarray(weight, dtype=float)
    total = float(np.sum(w))
    if len(w) == 0 or total == 0.0:
        return tuple(math.nan for _ in values)
    return tuple(float(np.dot(w, v)) / total for v in values)
