"""The console comparison table: an ``n/a`` cell takes the width of a number."""

from __future__ import annotations

import math

from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.run.single import format_table
from harness.sim.closed_loop import RunResult

SCENARIO = scenario_from_dict({}, "defaults.toml", require_reference=False)
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}


def _row(method: str, status: str, x: float) -> dict:
    return RunResult(
        method=method,
        status=status,
        reason="" if status == "ok" else "plant: EnvelopeError: test",
        terminal=dict.fromkeys(("dh_m", "dv_mps", "dgamma_deg"), x),
        q_max_pa=x * 1000.0,
        violations={"commanded": dict(ZERO), "applied": dict(ZERO)},
        step_ms=[1.0],
    ).summary(SCENARIO.bounds)


def test_na_cells_are_as_wide_as_numbers():
    summary = {
        "bounds": bounds_dict(SCENARIO.bounds),
        "runs": [_row("proposed", "ok", 0.1), _row("mpsp", "failed", math.nan)],
    }
    lines = format_table(summary, paper=False).splitlines()
    ok, failed = lines[3], lines[4]
    assert len(ok) == len(failed), f"rows of different widths:\n{ok}\n{failed}"
    assert ok.index("PASS") == failed.index("FAIL"), f"verdict columns differ:\n{ok}\n{failed}"
    assert failed.count("n/a") == 4
