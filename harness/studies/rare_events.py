r"""Rare-event estimation of P(fail): subset simulation and importance sampling (OpenTURNS).

The limit state is a *batch* function ``g(X) -> y`` of robustness values, ``X`` of shape
(n, d) in the physical (file) units of the d dispersed inputs, ``y`` of shape (n,); a point
fails where ``g < 0``. The inputs are independent, each with a marginal of :func:`distribution`.
:func:`estimate` returns P(g(X) < 0) as a :class:`ReliabilityEstimate`.

Methods
-------
``subset``
    Subset simulation (Au & Beck 2001) with OpenTURNS' ``SubsetSampling``: a Monte Carlo level,
    then conditional levels drawn by modified Metropolis chains, each level's threshold the
    ``conditional_probability`` quantile of the previous one, until the threshold reaches 0.
``is``
    Nonparametric adaptive importance sampling (Morio 2011), OpenTURNS' ``NAIS``: a Gaussian
    kernel mixture on the points below the ``quantile_level`` quantile, refined until it
    reaches 0. With ``from_points`` (failing points found elsewhere, e.g. by the falsifier)
    it is cross-entropy importance sampling instead (OpenTURNS'
    ``PhysicalSpaceCrossEntropyImportanceSampling``, Rubinstein & Kroese 2004) whose Gaussian
    proposal starts at those points: NAIS has no initial proposal to set. One Gaussian covers
    one failure region: started on one branch of the four-branch system it finds 41 % of
    P(fail) with a CoV of 6 % (docs/results/rare_events.md). Its CoV cannot see a region it
    never sampled; check a ``from_points`` estimate against ``subset`` or plain NAIS.

All three run in the *standard space*: u ~ N(0, I_d) and x = T^{-1}(u), T^{-1} the marginal
transformation x_j = F_j^{-1}(Phi(u_j)) (``getInverseIsoProbabilisticTransformation``). Every
proposal therefore maps to a point inside each marginal's support (a truncated or uniform input
is never asked outside its range), and kernels and proposals have unit scale in every input.
The proposals reported are in the standard space.

Evaluations
-----------
``g`` is wrapped by a counter that sees every call: the count it reports is the number of rows
``g`` was asked for, and a call that would take the count past ``budget`` is refused (``g`` is
not called) and :class:`BudgetError` is raised. OpenTURNS calls ``g`` in batches
(``PythonFunction`` with ``func_sample``): NAIS and cross-entropy IS one batch of
``samples_per_level`` per iteration; subset simulation batches of
``conditional_probability * samples_per_level`` (one step of every Markov chain: a larger block
would start every step of a chain from its seed, see :func:`_subset`).

Randomness is OpenTURNS' own generator, seeded with ``ot.RandomGenerator.SetSeed(seed)``: the
same ``seed``, settings and ``g`` give the same estimate bit for bit. The generator's state is
restored afterwards, so other OpenTURNS users in the process see no change.

Confidence interval
-------------------
95 % by default (``confidence_level``), from the reported coefficient of variation delta under
a lognormal model of the estimator (subset simulation's estimate is a product of level
fractions, close to lognormal): ``p * exp(-/+ z * s)`` with ``s = sqrt(log(1 + delta^2))``,
``z = Phi^{-1}((1 + level) / 2)``. It stays positive, unlike ``p (1 -/+ z delta)``. It is an
approximation: it is only as good as delta, and it says nothing about a failure region none of
the samples reached.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import openturns as ot

from harness.errors import HarnessError

__all__ = [
    "DISTRIBUTION_PARAMETERS",
    "METHODS",
    "BudgetError",
    "Level",
    "ReliabilityError",
    "ReliabilityEstimate",
    "distribution",
    "estimate",
]

#: Distributions a reliability study takes and their parameters (the key names of
#: ``[campaign.dispersions]``, harness/config/dispersions.py, plus ``lognormal``).
DISTRIBUTION_PARAMETERS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncnorm": ("mean", "std", "low", "high"),
    "lognormal": ("mean", "std"),
}
#: Estimation methods of :func:`estimate`.
METHODS: tuple[str, ...] = ("subset", "is")


class ReliabilityError(HarnessError):
    """A reliability study that cannot run: a bad distribution, setting or limit state."""


class BudgetError(ReliabilityError):
    """The evaluation budget ran out before the estimator reached the failure threshold.

    Attributes
    ----------
    evaluations : int
        Evaluations made (never more than the budget).
    """

    def __init__(self, message: str, evaluations: int) -> None:
        super().__init__(message)
        self.evaluations = evaluations


# ---------------------------------------------------------------------------------------------
# Distributions


def _get(spec: Any, name: str) -> Any:
    if isinstance(spec, Mapping):
        return spec.get(name)
    return getattr(spec, name, None)


def distribution(spec: Mapping[str, Any] | Any) -> ot.Distribution:
    """The OpenTURNS marginal of one dispersion.

    Parameters
    ----------
    spec : mapping or object
        A dispersion table as written in ``[campaign.dispersions]`` (``{dist = "normal",
        mean = 0.0, std = 0.05}``), or any object with the same attributes (a
        ``harness.config.dispersions.Dispersion``). Kinds and parameters:

        - ``normal``: ``mean``, ``std`` -> ``ot.Normal(mean, std)``;
        - ``truncnorm``: ``mean``, ``std``, ``low``, ``high``: a normal of that mean and std
          cut to [low, high] (``mean`` and ``std`` are the parent normal's, as in
          harness/config/dispersions.py and ``scipy.stats.truncnorm``) ->
          ``ot.TruncatedNormal(mean, std, low, high)``;
        - ``lognormal``: ``mean``, ``std`` *of the variable itself* (not of its log) ->
          ``ot.LogNormal(mu_log, sigma_log)`` with ``sigma_log^2 = log(1 + (std/mean)^2)``,
          ``mu_log = log(mean) - sigma_log^2 / 2``. The same keys mean the same thing as for
          ``normal``, so changing ``dist = "normal"`` to ``"lognormal"`` keeps the first two
          moments a user measured or specified and only changes the shape; ``mean > 0``.
        - ``uniform``: ``low``, ``high`` -> ``ot.Uniform(low, high)``.

    Returns
    -------
    openturns.Distribution
        One-dimensional.

    Raises
    ------
    ReliabilityError
        Unknown kind, a missing or non-finite parameter, ``std <= 0``, ``low >= high``,
        a lognormal ``mean <= 0``.
    """
    kind = _get(spec, "dist")
    if kind not in DISTRIBUTION_PARAMETERS:
        raise ReliabilityError(
            f"dist: expected one of {', '.join(DISTRIBUTION_PARAMETERS)}, got {kind!r}"
        )
    p: dict[str, float] = {}
    for name in DISTRIBUTION_PARAMETERS[kind]:
        v = _get(spec, name)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ReliabilityError(f"{kind} {name}: expected a finite number, got {v!r}")
        p[name] = float(v)
    if "std" in p and p["std"] <= 0.0:
        raise ReliabilityError(f"{kind} std: expected a number > 0, got {p['std']!r}")
    if "low" in p and not p["low"] < p["high"]:
        raise ReliabilityError(f"{kind}: low must be < high, got {p['low']!r}, {p['high']!r}")
    if kind == "normal":
        return ot.Normal(p["mean"], p["std"])
    if kind == "truncnorm":
        return ot.TruncatedNormal(p["mean"], p["std"], p["low"], p["high"])
    if kind == "uniform":
        return ot.Uniform(p["low"], p["high"])
    if p["mean"] <= 0.0:
        raise ReliabilityError(f"lognormal mean: expected a number > 0, got {p['mean']!r}")
    sigma_log = math.sqrt(math.log1p((p["std"] / p["mean"]) ** 2))
    mu_log = math.log(p["mean"]) - 0.5 * sigma_log**2
    return ot.LogNormal(mu_log, sigma_log, 0.0)


def _marginal(m: ot.Distribution | Mapping[str, Any] | Any) -> ot.Distribution:
    if isinstance(m, ot.Distribution):
        return m
    if isinstance(m, ot.DistributionImplementation):
        return ot.Distribution(m)
    return distribution(m)


# ---------------------------------------------------------------------------------------------
# Result


@dataclass(frozen=True)
class Level:
    """One level of subset simulation.

    Attributes
    ----------
    threshold : float
        The level's threshold g_i (the last is 0, the failure threshold).
    conditional_probability : float
        Estimate of P(g < g_i | g < g_{i-1}) (the first level: P(g < g_1)).
    probability : float
        Estimate of P(g < g_i), the product of the conditional probabilities so far.
    coefficient_of_variation : float
        Coefficient of variation of `probability` at this level, Au & Beck 2001 eq. (29):
        every level's term, the chains' correlation (OpenTURNS' gamma) included.
    """

    threshold: float
    conditional_probability: float
    probability: float
    coefficient_of_variation: float


@dataclass(frozen=True)
class ReliabilityEstimate:
    """An estimate of P(g(X) < 0) and how it was obtained.

    Attributes
    ----------
    method : str
        ``"subset"`` or ``"is"``; `settings` says which algorithm ran.
    probability : float
        The estimate of P(fail).
    coefficient_of_variation : float
        The estimator's coefficient of variation (std / mean): OpenTURNS' for importance
        sampling; for subset simulation the last level's (:class:`Level`), which adds the
        first level's term OpenTURNS 1.27 leaves out.
    confidence_level : float
        Level of `confidence_interval`, e.g. 0.95.
    confidence_interval : tuple of float
        (low, high): lognormal interval from `coefficient_of_variation` (module docstring).
    evaluations : int
        Rows of ``g`` actually evaluated, counted by the wrapper; never more than `budget`.
    budget : int
        The evaluation budget given.
    seed : int
        OpenTURNS seed.
    settings : dict
        Algorithm and its settings (``algorithm``, ``samples_per_level``, ...).
    levels : tuple of Level
        Subset simulation's levels, first to last; empty for importance sampling.
    proposal : dict or None
        Importance sampling's final auxiliary distribution in the standard space: for NAIS
        ``{"kind": "gaussian_kernel_mixture", "centres_u": (m, d), "bandwidth_u": (d,),
        "weights": (m,)}``; for cross-entropy ``{"kind": "normal", "mean_u": (d,),
        "std_u": (d,)}``. None for subset simulation.
    failing_inputs : numpy.ndarray
        Shape (m, d): every evaluated point with g < 0, physical units, in evaluation order.
    failing_values : numpy.ndarray
        Shape (m,): g at `failing_inputs`.
    batch_sizes : tuple of int
        Rows of every call of ``g``, in order (their sum is `evaluations`).
    """

    method: str
    probability: float
    coefficient_of_variation: float
    confidence_level: float
    confidence_interval: tuple[float, float]
    evaluations: int
    budget: int
    seed: int
    settings: dict[str, Any]
    levels: tuple[Level, ...] = ()
    proposal: dict[str, Any] | None = None
    failing_inputs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    failing_values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    batch_sizes: tuple[int, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict (arrays as nested lists)."""
        out = {
            "method": self.method,
            "probability": self.probability,
            "coefficient_of_variation": self.coefficient_of_variation,
            "confidence_level": self.confidence_level,
            "confidence_interval": list(self.confidence_interval),
            "evaluations": self.evaluations,
            "budget": self.budget,
            "seed": self.seed,
            "settings": dict(self.settings),
            "levels": [asdict(lv) for lv in self.levels],
            "proposal": _tolist(self.proposal),
            "failing_inputs": self.failing_inputs.tolist(),
            "failing_values": self.failing_values.tolist(),
            "batch_sizes": list(self.batch_sizes),
        }
        return out


def _tolist(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _tolist(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj


def lognormal_interval(p: float, cov: float, level: float = 0.95) -> tuple[float, float]:
    """Confidence interval ``p * exp(-/+ z s)``, ``s = sqrt(log(1 + cov^2))``.

    Parameters
    ----------
    p : float
        Estimate.
    cov : float
        Its coefficient of variation.
    level : float
        Two-sided confidence level in (0, 1).

    Returns
    -------
    tuple of float
        (low, high); (0, 0) when ``p == 0``, (0, inf) when `cov` is not finite.
    """
    if p <= 0.0:
        return (0.0, 0.0)
    if not math.isfinite(cov):
        return (0.0, math.inf)
    z = statistics.NormalDist().inv_cdf(0.5 * (1.0 + level))
    s = math.sqrt(math.log1p(cov * cov))
    return (p * math.exp(-z * s), p * math.exp(z * s))


# ---------------------------------------------------------------------------------------------
# The counted limit state


class _BudgetExhausted(Exception):
    pass


class _Counted:
    """g o T^{-1} on standard-space batches, counting rows and refusing to pass the budget."""

    def __init__(
        self,
        g: Callable[[np.ndarray], np.ndarray],
        inverse: ot.Function,
        d: int,
        budget: int,
    ) -> None:
        self.g = g
        self.inverse = inverse
        self.d = d
        self.budget = budget
        self.evaluations = 0
        self.batches: list[int] = []
        self.fail_x: list[np.ndarray] = []
        self.fail_y: list[np.ndarray] = []
        self.refused = 0
        self.error: BaseException | None = None

    def __call__(self, u_sample: Any) -> np.ndarray:
        n = len(u_sample)
        if self.evaluations + n > self.budget:
            self.refused = n
            raise _BudgetExhausted
        x = np.asarray(self.inverse(u_sample), dtype=float).reshape(n, self.d)
        try:
            y = np.asarray(self.g(x), dtype=float)
        except BaseException as exc:  # kept, re-raised by estimate() outside OpenTURNS
            self.error = exc
            raise
        if y.shape != (n,):
            self.error = ReliabilityError(
                f"limit state: expected an array of shape ({n},) for {n} points, got {y.shape}"
            )
            raise self.error
        if not np.all(np.isfinite(y)):
            self.error = ReliabilityError(
                "limit state: returned a value that is not finite (map a failed run to a "
                "finite negative robustness before it reaches the estimator)"
            )
            raise self.error
        self.evaluations += n
        self.batches.append(n)
        bad = y < 0.0
        if bad.any():
            self.fail_x.append(x[bad])
            self.fail_y.append(y[bad])
        return y.reshape(n, 1)


# ---------------------------------------------------------------------------------------------
# Estimators


def _subset(
    event: ot.ThresholdEvent, n: int, p0: float, proposal_range: float
) -> tuple[ot.SubsetSampling, dict[str, Any]]:
    # A level of N = samples_per_level points grows p0 N chains of 1/p0 states each. OpenTURNS
    # stores chain k's state j at index j p0 N + k and builds a block's candidates from the
    # states p0 N indices before, updated only after the block is evaluated: a block larger
    # than p0 N would start several states of a chain from the same, not-yet-moved state, and
    # the level's samples are then far more correlated than its reported CoV says (measured:
    # 10 seeds at P = 1e-5 spread 1.0 against a reported 0.25). Blocks of p0 N keep chains.
    chains_per_level = round(1.0 / p0)
    block = n // chains_per_level
    algo = ot.SubsetSampling(event, proposal_range, p0)
    algo.setMaximumOuterSampling(chains_per_level)
    algo.setBlockSize(block)
    settings = {
        "algorithm": "openturns.SubsetSampling",
        "samples_per_level": block * chains_per_level,
        "conditional_probability": p0,
        "proposal_range": proposal_range,
        "block_size": block,
    }
    return algo, settings


def _levels(algo: ot.SubsetSampling, n: int) -> tuple[Level, ...]:
    """The levels, with the CoV of Au & Beck 2001 eq. (29) summed over *every* level.

    delta_i^2 = sum_{k <= i} (1 + gamma_k) (1 - p_k) / (p_k N), gamma_1 = 0 (the Monte Carlo
    level), gamma_k OpenTURNS' chain-correlation factor. OpenTURNS 1.27 leaves the first
    level's term out of its reported CoV (its per-step CoV is 0 at the first level, and the
    final CoV equals the sum over levels 2.. only): with p0 = 0.1 and N = 1660 that term is
    0.0054, the CoV 0.257 instead of 0.246 at P = 1e-5.
    """
    thresholds = list(algo.getThresholdPerStep())
    probs = list(algo.getProbabilityEstimatePerStep())
    gammas = list(algo.getGammaPerStep())
    out = []
    prev = 1.0
    var = 0.0
    for k, (t, p, gamma) in enumerate(zip(thresholds, probs, gammas, strict=True)):
        pc = float(p / prev) if prev > 0 else 0.0
        if pc > 0.0:
            var += (1.0 + (gamma if k else 0.0)) * (1.0 - pc) / (pc * n)
        cov = math.sqrt(var) if pc > 0.0 else math.inf
        out.append(Level(float(t), pc, float(p), cov))
        prev = p
    return tuple(out)


def _nais_proposal(aux: ot.Distribution) -> dict[str, Any]:
    impl = aux.getImplementation()
    if impl.getClassName() != "Mixture":
        return {"kind": impl.getClassName(), "parameter": list(aux.getParameter())}
    comps = impl.getDistributionCollection()
    centres = np.array([list(c.getMean()) for c in comps])
    bandwidth = np.array(list(comps[0].getStandardDeviation()))
    return {
        "kind": "gaussian_kernel_mixture",
        "centres_u": centres,
        "bandwidth_u": bandwidth,
        "weights": np.array(list(impl.getWeights())),
    }


def _cross_entropy(
    event: ot.ThresholdEvent, u0: np.ndarray, rho: float
) -> tuple[ot.PhysicalSpaceCrossEntropyImportanceSampling, dict[str, Any]]:
    d = u0.shape[1]
    # Start from the standard normal shifted to the points' mean (importance sampling about
    # a failing point, Melchers 1989), unit spread: a proposal narrower than the failure
    # region (the spread of a few points found by an optimiser) misses much of it, and the
    # estimate and its CoV are then both wrong. Cross entropy then moves mean and spread.
    mean0 = u0.mean(axis=0)
    std0 = np.ones(d)
    aux = ot.JointDistribution([ot.Normal(0.0, 1.0)] * d)
    active = list(range(2 * d))
    theta0 = []
    lo, hi = [], []
    for j in range(d):
        theta0 += [float(mean0[j]), float(std0[j])]
        lo += [-12.0, 0.05]
        hi += [12.0, 5.0]
    algo = ot.PhysicalSpaceCrossEntropyImportanceSampling(
        event, aux, active, theta0, ot.Interval(lo, hi), rho
    )
    settings = {
        "algorithm": "openturns.PhysicalSpaceCrossEntropyImportanceSampling (standard space)",
        "initial_mean_u": mean0.tolist(),
        "initial_std_u": std0.tolist(),
        "from_points": len(u0),
    }
    return algo, settings


def estimate(
    g: Callable[[np.ndarray], np.ndarray],
    marginals: Sequence[ot.Distribution | Mapping[str, Any] | Any],
    *,
    method: str,
    budget: int,
    seed: int,
    samples_per_level: int | None = None,
    conditional_probability: float = 0.1,
    proposal_range: float = 2.0,
    quantile_level: float = 0.1,
    from_points: np.ndarray | None = None,
    confidence_level: float = 0.95,
) -> ReliabilityEstimate:
    """Estimate P(g(X) < 0) by subset simulation or adaptive importance sampling.

    Parameters
    ----------
    g : callable
        Batch limit state: ``g(X)`` with X of shape (n, d) in physical units returns the
        robustness values, shape (n,), finite; failure is ``g < 0``.
    marginals : sequence
        The d independent marginals: ``openturns.Distribution`` objects or dispersion specs
        for :func:`distribution`.
    method : {"subset", "is"}
        Subset simulation or importance sampling (NAIS; cross-entropy with `from_points`).
    budget : int
        Most rows of ``g`` that may be evaluated; a call that would exceed it is refused and
        :class:`BudgetError` raised.
    seed : int
        Seed of OpenTURNS' generator (``ot.RandomGenerator.SetSeed``); restored afterwards.
    samples_per_level : int, optional
        Points per level (subset) or per iteration (IS). Default: ``budget // 6`` for subset
        (six levels of p0 = 0.1 reach about 1e-6), ``budget // 5`` for IS; subset rounds it
        down to a multiple of ``1 / conditional_probability``.
    conditional_probability : float
        Subset simulation's p0, the conditional probability of each level; ``1 / p0`` must be
        an integer (0.1, 0.2, 0.25, 0.5).
    proposal_range : float
        Width of subset simulation's uniform random-walk proposal, standard-space units.
    quantile_level : float
        Importance sampling's rho: each iteration's threshold is this quantile of g.
    from_points : numpy.ndarray, optional
        Shape (m, d), physical units: failing points to start an importance-sampling proposal
        from (method ``"is"`` only): cross-entropy IS with a Gaussian proposal in the standard
        space, mean the points' mean, unit standard deviations. Unbiased only if that one
        Gaussian reaches every failure region (module docstring).
    confidence_level : float
        Level of the reported confidence interval.

    Returns
    -------
    ReliabilityEstimate

    Raises
    ------
    ReliabilityError
        Bad settings or marginals, or a limit state returning the wrong shape or non-finite
        values.
    BudgetError
        The budget ran out before the failure threshold was reached.
    """
    if method not in METHODS:
        raise ReliabilityError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ReliabilityError(f"budget: expected an integer >= 1, got {budget!r}")
    if from_points is not None and method != "is":
        raise ReliabilityError("from_points: only importance sampling (method 'is') takes them")
    dists = [_marginal(m) for m in marginals]
    d = len(dists)
    if d == 0:
        raise ReliabilityError("marginals: expected at least one input")
    for j, m in enumerate(dists):
        if m.getDimension() != 1:
            raise ReliabilityError(f"marginals[{j}]: expected a 1-d distribution")
    joint = ot.JointDistribution(dists)
    counted = _Counted(g, joint.getInverseIsoProbabilisticTransformation(), d, budget)
    g_u = ot.PythonFunction(d, 1, func_sample=counted)
    event = ot.ThresholdEvent(
        ot.CompositeRandomVector(g_u, ot.RandomVector(ot.Normal(d))), ot.Less(), 0.0
    )
    if method == "subset":
        chains = 1.0 / conditional_probability if conditional_probability > 0 else 0.0
        if not (0.0 < conditional_probability < 1.0) or abs(chains - round(chains)) > 1e-9:
            raise ReliabilityError(
                "conditional_probability: expected p0 in (0, 1) with 1/p0 an integer, got "
                f"{conditional_probability!r}"
            )
        n = samples_per_level if samples_per_level is not None else budget // 6
    else:
        if not 0.0 < quantile_level < 1.0:
            raise ReliabilityError(f"quantile_level: expected (0, 1), got {quantile_level!r}")
        n = samples_per_level if samples_per_level is not None else budget // 5
    minimum = round(1.0 / conditional_probability) * 10 if method == "subset" else 10
    if n < minimum or n > budget:
        raise ReliabilityError(
            f"samples_per_level: expected {minimum} to the budget ({budget}), got {n} "
            "(raise the budget)"
        )

    state = ot.RandomGenerator.GetState()
    try:
        ot.RandomGenerator.SetSeed(int(seed))
        if method == "subset":
            algo, settings = _subset(event, n, conditional_probability, proposal_range)
        elif from_points is None:
            algo = ot.NAIS(event, quantile_level)
            algo.setMaximumOuterSampling(1)
            algo.setBlockSize(n)
            settings = {"algorithm": "openturns.NAIS (standard space)"}
        else:
            pts = np.asarray(from_points, dtype=float)
            if pts.ndim != 2 or pts.shape[1] != d or len(pts) == 0:
                raise ReliabilityError(
                    f"from_points: expected an array of shape (m >= 1, {d}), got {pts.shape}"
                )
            u0 = np.asarray(joint.getIsoProbabilisticTransformation()(pts), dtype=float)
            if not np.all(np.isfinite(u0)):
                raise ReliabilityError("from_points: a point lies outside a marginal's support")
            algo, settings = _cross_entropy(event, u0, quantile_level)
            algo.setMaximumOuterSampling(1)
            algo.setBlockSize(n)
        if method == "is":
            settings.update({"samples_per_level": n, "quantile_level": quantile_level})
        try:
            algo.run()
        except Exception as exc:
            if counted.error is not None:
                raise counted.error from None
            if counted.refused:
                raise BudgetError(
                    f"budget: {budget} evaluations ran out after {counted.evaluations} "
                    f"before the failure threshold was reached (the next batch needed "
                    f"{counted.refused}); raise the budget or lower samples_per_level",
                    counted.evaluations,
                ) from None
            raise ReliabilityError(f"{settings['algorithm']}: {exc}".splitlines()[0]) from exc
        result = algo.getResult()
    finally:
        ot.RandomGenerator.SetState(state)

    p = float(result.getProbabilityEstimate())
    cov = float(result.getCoefficientOfVariation()) if p > 0 else math.inf
    levels: tuple[Level, ...] = ()
    proposal = None
    if method == "subset":
        levels = _levels(algo, settings["samples_per_level"])
        cov = levels[-1].coefficient_of_variation if p > 0 else math.inf
    elif from_points is None:
        proposal = _nais_proposal(result.getAuxiliaryDistribution())
    else:
        aux = result.getAuxiliaryDistribution()
        par = np.array(list(aux.getParameter()))
        proposal = {"kind": "normal", "mean_u": par[0::2], "std_u": par[1::2]}
    fx = np.concatenate(counted.fail_x) if counted.fail_x else np.zeros((0, d))
    fy = np.concatenate(counted.fail_y) if counted.fail_y else np.zeros(0)
    return ReliabilityEstimate(
        method=method,
        probability=p,
        coefficient_of_variation=cov,
        confidence_level=confidence_level,
        confidence_interval=lognormal_interval(p, cov, confidence_level),
        evaluations=counted.evaluations,
        budget=budget,
        seed=int(seed),
        settings=settings,
        levels=levels,
        proposal=proposal,
        failing_inputs=fx,
        failing_values=fy,
        batch_sizes=tuple(counted.batches),
    )
