"""Campaign figures at scale: a scatter of many cases stops growing with the cases (issue 21)."""

from __future__ import annotations

import numpy as np

from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.results.contract import RESULTS, flatten, write_results_csv, write_summary
from harness.sim.closed_loop import RunResult
from reports import campaign_figures
from reports.html import figure_svg
from reports.load import load_results

SCENARIO = scenario_from_dict({}, "defaults.toml", require_reference=False)
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}


def _campaign(tmp_path, n: int):
    row = RunResult(
        method="proposed",
        status="ok",
        reason="",
        terminal={"dh_m": 1.0, "dv_mps": 0.1, "dgamma_deg": 0.01},
        q_max_pa=140e3,
        violations={"commanded": dict(ZERO), "applied": dict(ZERO)},
        step_ms=[1.0],
    ).summary(SCENARIO.bounds)
    flat = flatten(row)
    rng = np.random.default_rng(1)
    cells = []
    for i in range(n):
        f = dict(flat)
        dh, dv, dg = (float(x) for x in rng.normal(0, (100, 10, 0.1)))
        f["terminal.dh_m"], f["terminal.dv_mps"], f["terminal.dgamma_deg"] = dh, dv, dg
        cells.append([i, *f.values()])
    write_results_csv(tmp_path / RESULTS, ["case_id", *flat], cells)
    write_summary(
        tmp_path,
        {"kind": "campaign", "scenario": {}, "bounds": bounds_dict(SCENARIO.bounds),
         "methods": {"proposed": {"n_cases": n}}},
    )  # fmt: skip
    return load_results(tmp_path)


def _svg_bytes(res) -> int:
    from reports.document import Figure

    fig = campaign_figures.campaign_scatter([res], "proposed")
    return len(figure_svg(Figure("scatter", fig)))


def test_a_scatter_of_many_cases_does_not_grow_with_them(tmp_path):
    small = _svg_bytes(_campaign(tmp_path / "a", 2 * campaign_figures.RASTER_ABOVE + 1))
    large = _svg_bytes(_campaign(tmp_path / "b", 8 * campaign_figures.RASTER_ABOVE))
    assert large < 1.5 * small, f"expected a flat size, got {small} -> {large} bytes (x4 cases)"
    assert large < 2_000_000, f"expected under 2 MB, got {large} bytes"


def test_a_few_cases_stay_vector_marks():
    assert not campaign_figures.dense(campaign_figures.RASTER_ABOVE)
    assert campaign_figures.dense(campaign_figures.RASTER_ABOVE + 1)
