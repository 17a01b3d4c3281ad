"""Rare-event estimators (harness/studies/rare_events.py) on limit states with known answers.

Independent numbers: P(fail) = Phi(-beta) for a linear limit state in standard normals, the
four-branch series system by one-dimensional quadrature (below), scipy.stats for every
distribution. Each estimate must lie within 3 of its own reported coefficients of variation of
the known value, |log(p_hat / p)| <= 3 CoV, on a few fixed seeds and a small budget.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import openturns as ot
import pytest
from scipy import stats

from harness.config.dispersions import parse_dispersion
from harness.studies.rare_events import (
    BudgetError,
    ReliabilityError,
    distribution,
    estimate,
)
from tests.fixtures.limit_states import four_branch, four_branch_exact, linear

D = 4
NORMALS = [{"dist": "normal", "mean": 0.0, "std": 1.0}] * D
SEEDS = (0, 1, 2)


def assert_within_cov(r, p_true: float, n_cov: float = 3.0) -> None:
    err = abs(math.log(r.probability / p_true))
    assert err <= n_cov * r.coefficient_of_variation, (
        f"{r.method} seed {r.seed}: expected P = {p_true:.4g}, got {r.probability:.4g} "
        f"(|log ratio| {err:.3f} > {n_cov} x CoV {r.coefficient_of_variation:.3f})"
    )


# --- distributions ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "ref"),
    [
        ({"dist": "normal", "mean": 0.3, "std": 0.05}, stats.norm(0.3, 0.05)),
        (
            {"dist": "truncnorm", "mean": 1.0, "std": 2.0, "low": -0.5, "high": 4.0},
            stats.truncnorm((-0.5 - 1.0) / 2.0, (4.0 - 1.0) / 2.0, loc=1.0, scale=2.0),
        ),
        ({"dist": "uniform", "low": -0.1, "high": 0.3}, stats.uniform(-0.1, 0.4)),
        (
            # mean 2, std 0.5 of the variable: sigma_log^2 = log(1 + 1/16)
            {"dist": "lognormal", "mean": 2.0, "std": 0.5},
            stats.lognorm(
                s=math.sqrt(math.log(1 + 1 / 16)),
                scale=2.0 / math.sqrt(1 + 1 / 16),
            ),
        ),
    ],
)
def test_distribution_matches_scipy(spec, ref):
    dist = distribution(spec)
    np.testing.assert_allclose(dist.getMean()[0], ref.mean(), rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(dist.getStandardDeviation()[0], ref.std(), rtol=1e-9)
    lo, hi = ref.ppf(0.001), ref.ppf(0.999)
    xs = np.linspace(lo, hi, 9)
    got = np.array([dist.computeCDF(float(x)) for x in xs])
    np.testing.assert_allclose(got, ref.cdf(xs), rtol=1e-9, atol=1e-12)
    qs = np.array([dist.computeQuantile(q)[0] for q in (0.01, 0.5, 0.99)])
    np.testing.assert_allclose(qs, ref.ppf([0.01, 0.5, 0.99]), rtol=1e-8)


def test_lognormal_keeps_the_given_mean_and_std():
    dist = distribution({"dist": "lognormal", "mean": 1.5, "std": 0.9})
    np.testing.assert_allclose(
        [dist.getMean()[0], dist.getStandardDeviation()[0]], [1.5, 0.9], rtol=1e-12
    )


def test_distribution_takes_a_parsed_dispersion():
    disp = parse_dispersion(
        "deviations.drho", {"dist": "truncnorm", "mean": 0.0, "std": 0.1, "low": -0.2, "high": 0.1}
    )
    dist = distribution(disp)
    ref = stats.truncnorm(-2.0, 1.0, loc=0.0, scale=0.1)
    np.testing.assert_allclose(dist.computeCDF(0.05), ref.cdf(0.05), rtol=1e-10)


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ({"dist": "gauss", "mean": 0.0, "std": 1.0}, "dist"),
        ({"dist": "normal", "mean": 0.0, "std": 0.0}, "std"),
        ({"dist": "normal", "mean": 0.0}, "std"),
        ({"dist": "uniform", "low": 1.0, "high": 1.0}, "low must be < high"),
        ({"dist": "lognormal", "mean": -1.0, "std": 1.0}, "mean"),
        ({"dist": "normal", "mean": float("nan"), "std": 1.0}, "finite"),
    ],
)
def test_distribution_rejects_bad_specs(spec, words):
    with pytest.raises(ReliabilityError, match=words):
        distribution(spec)


# --- accuracy on known answers --------------------------------------------------------------


@pytest.mark.parametrize("beta", [3.0, 4.0, 4.5])
@pytest.mark.parametrize("method", ["subset", "is"])
def test_linear_limit_state(method, beta):
    p_true = stats.norm.cdf(-beta)
    for seed in SEEDS:
        r = estimate(linear(beta), NORMALS, method=method, budget=4000, seed=seed)
        assert r.evaluations <= 4000
        assert_within_cov(r, p_true)
        lo, hi = r.confidence_interval
        assert lo < r.probability < hi


@pytest.mark.parametrize("method", ["subset", "is"])
def test_four_branch_series_system(method):
    p_true = four_branch_exact()
    np.testing.assert_allclose(p_true, 2.2228e-3, rtol=1e-4, err_msg="quadrature vs published")
    marg = [{"dist": "normal", "mean": 0.0, "std": 1.0}] * 2
    for seed in SEEDS:
        r = estimate(four_branch, marg, method=method, budget=5000, seed=seed)
        assert_within_cov(r, p_true)


def test_non_normal_marginals_through_the_standard_space():
    # g(x) = beta - sum(Phi^-1(F_j(x_j))) / 2: a linear limit state in the standard space of
    # four different marginals, P = Phi(-beta) again; F_j from scipy, not from the module.
    specs = [
        {"dist": "uniform", "low": -0.1, "high": 0.3},
        {"dist": "truncnorm", "mean": 0.0, "std": 1.0, "low": -1.0, "high": 2.5},
        {"dist": "lognormal", "mean": 2.0, "std": 0.5},
        {"dist": "normal", "mean": 10.0, "std": 3.0},
    ]
    cdfs = [
        stats.uniform(-0.1, 0.4).cdf,
        stats.truncnorm(-1.0, 2.5, loc=0.0, scale=1.0).cdf,
        stats.lognorm(s=math.sqrt(math.log(1 + 1 / 16)), scale=2.0 / math.sqrt(1 + 1 / 16)).cdf,
        stats.norm(10.0, 3.0).cdf,
    ]
    beta = 3.5

    def g(x):
        u = np.column_stack([stats.norm.ppf(c(x[:, j])) for j, c in enumerate(cdfs)])
        return beta - u.sum(axis=1) / 2.0

    for method in ("subset", "is"):
        r = estimate(g, specs, method=method, budget=4000, seed=5)
        assert_within_cov(r, stats.norm.cdf(-beta))
        x = r.failing_inputs
        assert len(x) > 0
        assert np.all((x[:, 0] >= -0.1) & (x[:, 0] <= 0.3)), "uniform input outside its range"
        assert np.all((x[:, 1] >= -1.0) & (x[:, 1] <= 2.5)), "truncnorm input outside its range"
        assert np.all(x[:, 2] > 0.0), "lognormal input <= 0"


def test_is_from_failing_points():
    beta = 4.265
    # two failing points near the design point u* = beta / 2 (1, 1, 1, 1)
    pts = np.array([[2.2, 2.1, 2.0, 2.3], [2.0, 2.2, 2.1, 2.4]])
    assert np.all(linear(beta)(pts) < 0)
    for seed in SEEDS:
        r = estimate(linear(beta), NORMALS, method="is", budget=3000, seed=seed, from_points=pts)
        assert "CrossEntropy" in r.settings["algorithm"]
        assert r.proposal["kind"] == "normal"
        assert_within_cov(r, stats.norm.cdf(-beta))


# --- budget, batches, bookkeeping -----------------------------------------------------------


class Spy:
    """Counts the rows and calls independently of the estimator."""

    def __init__(self, g):
        self.g = g
        self.shapes: list[tuple[int, ...]] = []

    def __call__(self, x):
        self.shapes.append(x.shape)
        return self.g(x)


@pytest.mark.parametrize("method", ["subset", "is"])
def test_evaluations_are_counted_and_batched(method):
    spy = Spy(linear(3.0))
    r = estimate(spy, NORMALS, method=method, budget=3000, seed=1)
    rows = sum(s[0] for s in spy.shapes)
    assert r.evaluations == rows == sum(r.batch_sizes)
    assert rows <= 3000
    assert all(len(s) == 2 and s[1] == D for s in spy.shapes)
    expected_batch = 50 if method == "subset" else 600  # p0 N with N = 3000 // 6; 3000 // 5
    assert {s[0] for s in spy.shapes} == {expected_batch}


@pytest.mark.parametrize("method", ["subset", "is"])
def test_budget_is_never_exceeded(method):
    # P = Phi(-4.5) needs 6 subset levels or about 5 NAIS iterations: not in a budget of 3
    spy = Spy(linear(4.5))
    n = 600
    with pytest.raises(BudgetError, match="budget") as info:
        estimate(spy, NORMALS, method=method, budget=3 * n, seed=0, samples_per_level=n)
    rows = sum(s[0] for s in spy.shapes)
    assert rows <= 3 * n
    assert info.value.evaluations == rows


def test_reproducible_with_a_seed_and_global_state_restored():
    ot.RandomGenerator.SetSeed(123)
    expected_next = ot.RandomGenerator.Generate()
    ot.RandomGenerator.SetSeed(123)
    a = estimate(linear(3.5), NORMALS, method="subset", budget=3000, seed=7)
    assert ot.RandomGenerator.Generate() == expected_next, "OpenTURNS' generator not restored"
    b = estimate(linear(3.5), NORMALS, method="subset", budget=3000, seed=7)
    c = estimate(linear(3.5), NORMALS, method="subset", budget=3000, seed=8)
    assert a.probability == b.probability
    np.testing.assert_array_equal(a.failing_inputs, b.failing_inputs)
    assert a.probability != c.probability
    d = estimate(linear(3.5), NORMALS, method="is", budget=3000, seed=7)
    e = estimate(linear(3.5), NORMALS, method="is", budget=3000, seed=7)
    assert d.probability == e.probability


def test_subset_levels_and_failing_points():
    g = linear(4.0)
    r = estimate(g, NORMALS, method="subset", budget=6000, seed=0)
    thresholds = [lv.threshold for lv in r.levels]
    assert thresholds[-1] == 0.0
    assert all(a > b for a, b in zip(thresholds, thresholds[1:], strict=False))
    for lv in r.levels[:-1]:
        np.testing.assert_allclose(lv.conditional_probability, 0.1, rtol=1e-9)
    np.testing.assert_allclose(
        math.prod(lv.conditional_probability for lv in r.levels), r.probability, rtol=1e-12
    )
    np.testing.assert_allclose(r.levels[-1].probability, r.probability, rtol=1e-12)
    # the first level is plain Monte Carlo of N = 1000 points: CoV sqrt((1 - p0) / (p0 N))
    n = r.settings["samples_per_level"]
    assert n == 1000
    np.testing.assert_allclose(r.levels[0].coefficient_of_variation, math.sqrt(0.9 / 100.0))
    covs = [lv.coefficient_of_variation for lv in r.levels]
    assert all(a < b for a, b in zip(covs, covs[1:], strict=False)), covs
    assert r.coefficient_of_variation == covs[-1]
    assert len(r.failing_values) > 0
    assert np.all(r.failing_values < 0)
    np.testing.assert_allclose(g(r.failing_inputs), r.failing_values, rtol=0, atol=0)
    json_ready = r.to_dict()
    assert json_ready["levels"][-1]["threshold"] == 0.0
    assert len(json_ready["failing_inputs"]) == len(r.failing_values)


def test_nais_reports_its_proposal():
    r = estimate(linear(3.0), NORMALS, method="is", budget=3000, seed=0)
    prop = r.proposal
    assert prop["kind"] == "gaussian_kernel_mixture"
    assert prop["centres_u"].shape[1] == D
    np.testing.assert_allclose(prop["weights"].sum(), 1.0, rtol=1e-12)
    # the kernels sit on the failure side of the design point u* = 1.5 (1, 1, 1, 1)
    centre = np.average(prop["centres_u"], axis=0, weights=prop["weights"])
    assert np.all(centre > 1.0), f"expected the proposal near u = 1.5, got {centre}"
    back = json.loads(json.dumps(r.to_dict()))
    assert back["proposal"]["kind"] == "gaussian_kernel_mixture"
    np.testing.assert_allclose(back["proposal"]["centres_u"], prop["centres_u"])
    assert back["probability"] == r.probability


def test_bad_limit_states_and_settings():
    with pytest.raises(ReliabilityError, match="not finite"):
        estimate(lambda x: np.full(len(x), np.nan), NORMALS, method="is", budget=1000, seed=0)
    with pytest.raises(ReliabilityError, match="shape"):
        estimate(lambda x: np.zeros((len(x), 2)), NORMALS, method="is", budget=1000, seed=0)
    with pytest.raises(ReliabilityError, match="method"):
        estimate(linear(3.0), NORMALS, method="mc", budget=1000, seed=0)
    with pytest.raises(ReliabilityError, match="conditional_probability"):
        estimate(
            linear(3.0), NORMALS, method="subset", budget=1000, seed=0, conditional_probability=0.3
        )
    with pytest.raises(ReliabilityError, match="from_points"):
        estimate(linear(3.0), NORMALS, method="subset", budget=1000, seed=0, from_points=[[0] * 4])


def test_imports_only_numpy_openturns_and_harness_errors():
    code = (
        "import sys, harness.studies.rare_events; "
        "print(sorted(m for m in sys.modules if m.startswith(('harness', 'scipy', 'guidance'))))"
    )
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(root)),
        check=True,
    )
    loaded = set(eval(out.stdout))  # noqa: S307 - our own subprocess prints a list of names
    allowed = {"harness", "harness.errors", "harness.studies", "harness.studies.rare_events"}
    assert loaded <= allowed, f"expected only {sorted(allowed)}, got {sorted(loaded)}"
