"""The default requirement set against ``contract.robustness`` on 100 paper_montecarlo cases.

Every (case, method) run of the first 100 cases of the shipped Monte Carlo (proposed,
tmpsp_classic, open_loop; point mass) is judged both ways: the numpy default set must give the
summary's robustness and binding bit for bit and the same verdict; RTAMT, on the first ten
cases, the same binding and the robustness to 1e-12. About 15 s.
"""

from __future__ import annotations

import numpy as np

from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.results import requirements as R
from harness.results.contract import judge, robustness
from harness.run.campaign import build_cases, case_scenario_dict
from harness.run.single import prepare
from harness.sim.closed_loop import run_method
from tests.fixtures.scenarios import REPO_ROOT

SCENARIO = REPO_ROOT / "scenarios" / "paper_montecarlo.toml"


def test_default_set_is_identical_to_the_summary_on_100_montecarlo_cases():
    base, model, ref = prepare(SCENARIO)
    table = build_cases(base, samples=100)
    data = base.to_dict()
    bindings: dict[str, int] = {}
    for i in range(len(table.case_ids)):
        values = dict(zip(table.keys, table.values[i].tolist(), strict=True))
        sc = scenario_from_dict(case_scenario_dict(data, values, int(table.seeds[i])), SCENARIO)
        bounds = bounds_dict(sc.bounds)
        reqs = R.default_requirements(bounds, plant="point_mass")
        for method in base.campaign.methods:
            rng = np.random.default_rng(sc.seed)
            res = run_method(method, sc, model, ref, rng, warn_clip=False)
            row = res.summary(sc.bounds)
            sig = R.requirement_signals(
                res.signal_history(), beta_limit=sc.ekf.beta_limit, bounds=bounds
            )
            fast = R.evaluate_default(reqs, sig, t_s=sig["t_s"], bounds=bounds)
            want = robustness(row, bounds)
            what = f"case {table.case_ids[i]} {method}"
            assert R.aggregate(fast, status=res.status) == want, what
            verdict = all(r.satisfied for r in fast if r.severity == "fail")
            assert verdict == judge(row, bounds), what
            bindings[want[1]] = bindings.get(want[1], 0) + 1
            if i < 10 and res.status == "ok":
                got = R.aggregate(R.evaluate(reqs, sig, t_s=sig["t_s"]), status=res.status)
                np.testing.assert_allclose(got[0], want[0], rtol=0, atol=1e-12, err_msg=what)
                assert got[1] == want[1], what
    assert sum(bindings.values()) == 300
    assert len(bindings) >= 3, f"the cases should bind on several terms, got {bindings}"
