"""Acceptance: paper_comparison and four paper_montecarlo cases fly their golden numbers.

Every number and string of each run's ``summary.json`` entry (terminal errors, q_max, the
robustness and its binding requirement, the violation counts, the beta estimate, its sigma and
NEES, a failure's reason with the altitude it names; timing fields apart) must equal
``tests/fixtures/golden.json`` exactly. Exact, because the runs are deterministic on this
machine: one seed per run, kernels summed in index order, S inverted by Gauss-Jordan, one BLAS
thread (measured: two regenerations in separate processes are bit-identical). On another
machine a different libm may move last bits, which the closed loop carries to the end of the
flight (5e-11 relative was the largest such spread measured against the pre-core Python code,
GOLDEN_CHANGELOG.md); there, regenerate with ``python -m tests.fixtures.golden --write``.

This test guards against *unintended* change; whether the numbers are right is decided by
independent oracles elsewhere: Table 1 and the paper's Table 2 (test_paper_comparison.py,
test_campaign_paper.py), CADAC's GHAME6 trajectories (test_cadac_ghame6.py), filterpy for the
estimator (tests/unit/test_ekf_filterpy_oracle.py).

``mpsp_full_step`` is mpsp with ``mpsp_trust_fraction = 0``, Padhi's full step: it dives past
the US76 range and fails. Kept so that the failure path (status, reason) stays pinned too.
"""

from __future__ import annotations

import json

import pytest

from tests.fixtures import golden

GOLDEN = golden.load()["runs"]


def _same(got: dict, want: dict, where: str) -> None:
    diff = golden.differences(json.loads(json.dumps(got)), want)
    assert not diff, f"{where}: {len(diff)} fields differ from golden.json:\n" + "\n".join(
        diff[:20]
    )


@pytest.fixture(scope="module")
def comparison():
    return golden.comparison_runs()


def test_every_method_of_paper_comparison_is_in_the_golden_file(comparison):
    assert set(comparison) == set(GOLDEN["paper_comparison"]), (
        f"flights {sorted(GOLDEN['paper_comparison'])} expected, got {sorted(comparison)}"
    )


@pytest.mark.parametrize("name", sorted(GOLDEN["paper_comparison"]))
def test_paper_comparison_flies_its_golden_numbers(comparison, name):
    _same(comparison[name], GOLDEN["paper_comparison"][name], f"paper_comparison {name}")


def test_the_full_step_mpsp_fails_where_the_air_ends():
    """The pinned failure is the physical one: the prediction leaves US76 above 86 km."""
    run = GOLDEN["paper_comparison"]["mpsp_full_step"]
    assert run["status"] == "failed" and "outside the US76 model range" in run["reason"], run
    assert GOLDEN["paper_comparison"]["mpsp"]["status"] == "ok", "mpsp with its trust region"


@pytest.mark.parametrize("case_id", sorted(GOLDEN["paper_montecarlo"], key=int))
def test_paper_montecarlo_case_flies_its_golden_numbers(case_id):
    _same(
        golden.montecarlo_case(int(case_id)), GOLDEN["paper_montecarlo"][case_id], f"case {case_id}"
    )
