"""Acceptance: the compiled core (guidance/core) flies the same numbers as the Python code did.

The stored values (``data/numbers_2dab1f6.json``) are the terminal figures written by the
harness at commit 2dab1f6, before the core: the ``paper_comparison`` run's summary and four
cases of the 20-case ``paper_montecarlo`` campaign. Every terminal figure, q_max and beta
estimate must agree to 1e-9 relative.

Why 1e-9 and not equality: the kernels keep the Python code's order of operations for the
scalar arithmetic (atmosphere, tables, forces, RK4 are bit-identical), but the small matrix
products (sensitivities (33), the EKF's prediction and update) are now summed in index order
instead of by BLAS, and S is inverted by Gauss-Jordan instead of LAPACK. Those change last bits
(1e-16 relative), which the closed loop carries to the end of the flight. Measured: the largest
relative difference over these figures is 5.1e-11 (case 13, ``tmpsp_classic``; 5e-12 on the
``paper_comparison`` run). 1e-9 is twenty times that, so it does not flag round-off grown over
250 guidance steps, and it is far below anything physical: the
sensors' own noise is 5 m in altitude and 0.1 m/s in speed (relative 2e-4 and 5e-5), and a real
change of the law or the model moves these figures by 1e-6 relative or more.

One deliberate change since 2dab1f6: mpsp now flies with a trust region on its control change
(``[guidance] mpsp_trust_fraction``, default 0.1) and finishes paper_comparison, where the stored
run failed. The stored failure is Padhi's full step, so mpsp is flown here with
``mpsp_trust_fraction = 0`` (the old behaviour) and must fail with the same reason and numbers.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from harness.config.scenario import load_scenario, scenario_from_dict
from harness.run.campaign import build_cases, case_scenario_dict, run_case
from harness.run.single import prepare
from harness.sim.closed_loop import run_method

ROOT = Path(__file__).resolve().parents[2]
DATA = json.loads((Path(__file__).parent / "data" / "numbers_2dab1f6.json").read_text())
RTOL = 1e-9
MC_METHODS = ("proposed", "tmpsp_classic", "open_loop")


def _figures(entry: dict) -> dict[str, float]:
    """The judged figures of one run entry, flattened: terminal, q_max and beta estimates.

    A failed run's terminal figures are NaN in memory and null in summary.json: both left out.
    """
    out = {
        f"terminal.{k}": v
        for k, v in entry["terminal"].items()
        if v is not None and not math.isnan(v)
    }
    out["q_max_kpa"] = entry["q_max_kpa"]
    for k, v in (entry.get("beta_estimate") or {}).items():
        out[f"beta_estimate.{k}"] = v
    return out


def _assert_same(got: dict, want: dict, where: str) -> float:
    """Assert status and figures agree; return the largest relative difference."""
    assert got["status"] == want["status"], f"{where}: status {want['status']} expected, got {got}"
    g, w = _figures(got), _figures(want)
    assert set(g) == set(w), f"{where}: figures {sorted(w)} expected, got {sorted(g)}"
    worst = 0.0
    for key, value in w.items():
        np.testing.assert_allclose(
            g[key], value, rtol=RTOL, atol=0, err_msg=f"{where} {key}: {value!r} before the core"
        )
        worst = max(worst, abs(g[key] - value) / abs(value))
    return worst


# Settings that restore the behaviour of 2dab1f6 where main changed a default on purpose.
OLD_BEHAVIOUR = {"mpsp": {"mpsp_trust_fraction": 0.0}}


@pytest.fixture(scope="module")
def comparison():
    path = ROOT / "scenarios" / "paper_comparison.toml"
    scenario, model, ref = prepare(path)
    out = {}
    for m in DATA["paper_comparison"]:
        s = scenario
        if m in OLD_BEHAVIOUR:
            data = scenario.to_dict()
            data["guidance"].update(OLD_BEHAVIOUR[m])
            s = scenario_from_dict(data, path)
        out[m] = run_method(m, s, model, ref, np.random.default_rng(s.seed)).summary(s.bounds)
    return out


@pytest.mark.parametrize("method", list(DATA["paper_comparison"]))
def test_paper_comparison_unchanged(comparison, method):
    want = DATA["paper_comparison"][method]
    got = comparison[method]
    _assert_same(got, want, f"paper_comparison {method}")
    if want["status"] == "failed":
        # The failure reason names the altitude the prediction reached: same text, same number.
        number = re.compile(r"-?\d+\.\d+(?:e-?\d+)?")
        assert number.sub("#", got["reason"]) == number.sub("#", want["reason"]), (
            f"reason {want['reason']!r} expected, got {got['reason']!r}"
        )
        for a, b in zip(number.findall(got["reason"]), number.findall(want["reason"]), strict=True):
            assert math.isclose(float(a), float(b), rel_tol=RTOL), f"{a} in the reason, {b} before"


@pytest.mark.parametrize("case_id", sorted(DATA["paper_montecarlo_cases"], key=int))
def test_paper_montecarlo_cases_unchanged(case_id):
    scenario = load_scenario(ROOT / "scenarios" / "paper_montecarlo.toml")
    cases = build_cases(scenario, DATA["paper_montecarlo_samples"])
    i = int(case_id)
    want = DATA["paper_montecarlo_cases"][case_id]
    seed = int(cases.seeds[i])
    assert seed == want["seed"], f"case {i}: seed {want['seed']} expected, got {seed}"
    values = cases.row(i)
    for key, value in want["values"].items():
        assert values[key] == value, f"case {i} {key}: {value!r} expected, got {values[key]!r}"
    result = run_case(
        {
            "case_id": i,
            "seed": seed,
            "path": str(scenario.path),
            "scenario": case_scenario_dict(scenario.to_dict(), values, seed),
            "methods": MC_METHODS,
            "timeout_s": 600.0,
            "histories": None,
        }
    )
    for row in result["rows"]:
        _assert_same(row, want["runs"][row["method"]], f"paper_montecarlo case {i} {row['method']}")
