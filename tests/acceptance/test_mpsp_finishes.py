"""Acceptance: with its trust region, the comparison law mpsp flies paper_comparison to the end.

Without it (``mpsp_trust_fraction = 0``, Padhi's full step) its own prediction leaves the
atmosphere model and the run fails; the report tests use that as their real failure. Whether
mpsp then meets Table 1 is a measured finding (docs/results/paper_comparison.md), not asserted here.
"""

import math
from pathlib import Path

import numpy as np

from harness.run.single import prepare
from harness.sim.closed_loop import run_method

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_comparison.toml"


def test_mpsp_flies_paper_comparison_to_the_end():
    scenario, model, ref = prepare(SCENARIO)
    r = run_method("mpsp", scenario, model, ref, np.random.default_rng(scenario.seed))
    assert r.status == "ok", f"expected mpsp to finish, got {r.reason}"
    assert len(r.t_s) == round(ref.t_final_s / scenario.guidance.period_s)
    assert all(math.isfinite(v) for v in r.terminal.values()), r.terminal
