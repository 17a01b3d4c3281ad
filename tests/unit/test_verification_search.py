"""The search logic of the verification studies, on cheap synthetic functions.

Margin bracketing/bisection, the CMA-ES and DE falsifiers, the SALib indices, the robustness
of a run and the TOML writer of worst.toml, each against an analytic answer.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from harness.config.toml_writer import format_toml
from harness.results.contract import FAILED_ROBUSTNESS, ROBUSTNESS_FLOOR, robustness
from harness.studies.engine import Evaluation, Outcome
from harness.studies.falsify import cma_search, de_search
from harness.studies.margin import margin_search
from harness.studies.sensitivity import indices, sample_points

BOUNDS = {"dh_m": 500.0, "dv_mps": 50.0, "dgamma_deg": 0.5, "q_max_kpa": 150.0}


def _row(dh=0.0, dv=0.0, dg=0.0, q=100.0, status="ok", alpha_rate=0):
    return {
        "status": status,
        "terminal": {"dh_m": dh, "dv_mps": dv, "dgamma_deg": dg},
        "q_max_kpa": q,
        "violations": {"commanded": {"alpha": 0, "throttle": 0, "alpha_rate": alpha_rate}},
    }


def _drive(search, robust):
    """Run a search to its end, scoring each evaluation with ``robust(evaluation)``."""
    calls = []
    try:
        batch = search.send(None)
        while True:
            calls.append(batch)
            outcomes = []
            for ev in batch:
                r = robust(ev)
                outcomes.append(Outcome(ev, _row(), r, "q_max_kpa" if r < 0 else "dh_m"))
            batch = search.send(outcomes)
    except StopIteration as stop:
        return stop.value, calls


# ------------------------------------------------------------------------------ robustness


def test_robustness_terms_and_binding():
    r, b = robustness(_row(dh=250.0, dv=10.0, dg=0.1, q=120.0), BOUNDS)
    np.testing.assert_allclose(r, 0.2, err_msg=f"min(0.5, 0.8, 0.8, 0.2) expected, got {r}")
    assert b == "q_max_kpa", f"expected q_max_kpa binding, got {b}"
    r, b = robustness(_row(dv=-75.0), BOUNDS)
    np.testing.assert_allclose(r, -0.5, err_msg="1 - 75/50 = -0.5 expected")
    assert b == "dv_mps"
    r, b = robustness(_row(alpha_rate=3), BOUNDS)
    assert (r, b) == (-3.0, "commanded.alpha_rate"), f"expected -3 alpha_rate, got {(r, b)}"
    assert robustness(_row(dh=1e9), BOUNDS) == (ROBUSTNESS_FLOOR, "dh_m")
    assert robustness(_row(status="failed"), BOUNDS) == (FAILED_ROBUSTNESS, "failed")
    assert robustness(_row(q=math.nan), BOUNDS) == (FAILED_ROBUSTNESS, "failed")


# ---------------------------------------------------------------------------------- margin


def _ramp(threshold_by_seed):
    """Robustness that crosses zero at the seed's threshold: 1 - x / threshold."""
    return lambda ev: 1.0 - dict(ev.values)["x"] / threshold_by_seed[ev.seed]


def test_margin_brackets_the_threshold_to_the_tolerance():
    search = margin_search(lambda x: [{"x": x}], [1], "m", 0.0, 1.0, 0.01)
    res, _ = _drive(search, _ramp({1: 0.37}))
    assert res["last_pass"] < 0.37 <= res["first_fail"], f"0.37 not bracketed: {res}"
    assert res["first_fail"] - res["last_pass"] <= 0.01, f"bracket wider than 0.01: {res}"
    assert res["within_tolerance"] and res["binding"] == "q_max_kpa"
    # from, 1/4, 1/2 (fails), then bisection of [0.25, 0.5] to 0.01: 5 steps.
    assert res["evaluations"] == 3 + 5, f"expected 8 evaluations, got {res['evaluations']}"


def test_margin_is_the_lowest_threshold_over_the_seeds():
    search = margin_search(lambda x: [{"x": x}], [1, 2, 3], "m", 0.0, 1.0, 0.005)
    res, calls = _drive(search, _ramp({1: 0.8, 2: 0.61, 3: 0.9}))
    assert res["last_pass"] < 0.61 <= res["first_fail"], f"expected seed 2's 0.61: {res}"
    assert calls[0] == [Evaluation.of({"x": 0.0}, 1, "m")], "the first seed is tried first"


def test_margin_holds_and_fails_at_start_and_goes_downwards():
    res, _ = _drive(margin_search(lambda x: [{"x": x}], [1], "m", 0.0, 1.0, 0.01), _ramp({1: 5}))
    assert res["first_fail"] is None and res["last_pass"] == 1.0, f"should hold: {res}"
    res, _ = _drive(margin_search(lambda x: [{"x": x}], [1], "m", 0.5, 1.0, 0.01), _ramp({1: 0.2}))
    assert res["first_fail"] == 0.5 and res["last_pass"] is None, f"fails at from: {res}"
    # Going toward negative values: threshold at -0.3.
    res, _ = _drive(
        margin_search(lambda x: [{"x": x}], [1], "m", 0.0, -1.0, 0.01),
        lambda ev: 1.0 + dict(ev.values)["x"] / 0.3,
    )
    assert res["first_fail"] <= -0.3 < res["last_pass"], f"-0.3 not bracketed: {res}"


def test_margin_tries_toward_exactly():
    # 1 + 1.0 * (0.2 - 1) is 0.19999999999999996, outside a key whose range starts at 0.2.
    _, calls = _drive(margin_search(lambda x: [{"x": x}], [1], "m", 1.0, 0.2, 0.1), _ramp({1: 9}))
    tried = [dict(b[0].values)["x"] for b in calls]
    assert tried[-1] == 0.2, f"expected the last value tried to be 0.2 exactly, got {tried}"


def test_box_scale_fails_when_any_corner_fails():
    # Two keys, box [-1, 1]^2; only the (+, +) corner fails, when a + b > 1.2 (k > 0.6).
    def corners(k):
        return [{"a": sa * k, "b": sb * k} for sa in (-1, 1) for sb in (-1, 1)]

    def robust(ev):
        v = dict(ev.values)
        return 1.2 - (v["a"] + v["b"])

    res, _ = _drive(margin_search(corners, [1], "m", 0.0, 2.0, 0.01), robust)
    assert res["last_pass"] < 0.6 <= res["first_fail"], f"k = 0.6 not bracketed: {res}"


# --------------------------------------------------------------------------------- falsify


def _score(ev):  # minimum -1 at the box corner u = (1, 0, 1), unit-box coordinates
    u = np.array([v for _, v in ev.values])
    return float(np.sum((u - np.array([1.0, 0.0, 1.0])) ** 2) - 1.0)


def _unit_eval(u, i):
    return Evaluation.of({f"k{j}": float(x) for j, x in enumerate(np.clip(u, 0, 1))}, i, "m")


@pytest.mark.parametrize("search", [cma_search, de_search])
def test_falsifiers_beat_random_sampling_on_a_corner_minimum(search):
    budget = 120
    outcomes, calls = _drive(search(3, budget, 5, _unit_eval), _score)
    n = sum(len(c) for c in calls)
    assert n == budget == len(outcomes), f"expected {budget} evaluations, got {n}"
    best = min(o.robustness for o in outcomes)
    rng = np.random.default_rng(0)
    lhs_best = min(float(np.sum((u - [1, 0, 1]) ** 2) - 1) for u in rng.random((budget, 3)))
    assert best <= lhs_best, f"{search.__name__}: best {best} > random sampling's {lhs_best}"
    assert best < -0.95, f"{search.__name__}: expected near the minimum -1, got {best}"


def test_falsifier_is_deterministic():
    a, _ = _drive(cma_search(3, 30, 7, _unit_eval), _score)
    b, _ = _drive(cma_search(3, 30, 7, _unit_eval), _score)
    assert [o.evaluation for o in a] == [o.evaluation for o in b], "same seed, other points"


# ----------------------------------------------------------------------------- sensitivity


def test_morris_ranks_an_analytic_function():
    ends = {"a": (0.0, 1.0), "b": (0.0, 1.0), "c": (-1.0, 1.0)}
    x = sample_points("morris", ends, 20, 3)
    y = 10.0 * x[:, 0] + x[:, 1]  # c has no effect
    res = indices("morris", ends, x, y, 3)
    np.testing.assert_allclose(res["a"]["mu_star"], 10.0, rtol=1e-9, err_msg="linear: mu* = 10")
    np.testing.assert_allclose(res["b"]["mu_star"], 1.0, rtol=1e-9, err_msg="linear: mu* = 1")
    np.testing.assert_allclose(res["c"]["mu_star"], 0.0, atol=1e-12, err_msg="no effect")


def test_sobol_indices_of_an_additive_function():
    ends = {"a": (0.0, 1.0), "b": (0.0, 1.0)}
    x = sample_points("sobol", ends, 1024, 3)
    y = 2.0 * x[:, 0] + x[:, 1]  # variances 4/12 and 1/12: S1 = 0.8, 0.2
    res = indices("sobol", ends, x, y, 3)
    np.testing.assert_allclose(res["a"]["S1"], 0.8, atol=0.05, err_msg="S1 of a")
    np.testing.assert_allclose(res["b"]["ST"], 0.2, atol=0.05, err_msg="ST of b")


# ------------------------------------------------------------------------------------ TOML


def test_format_toml_round_trips_a_scenario_dict():
    data = {
        "name": "x",
        "seed": 4056080899,
        "methods": ["proposed"],
        "deviations": {"drho": 0.09999731234567891, "dct": -0.05},
        "reference": {"file": "/a b/ref.csv", "generator": {"h0_m": 20000.0}},
        "campaign": {"dispersions": {"deviations.drho": {"dist": "uniform", "low": -0.1}}},
    }
    assert tomllib.loads(format_toml(data, "a header")) == data
