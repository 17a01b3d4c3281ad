"""The process executor's workers start warm: forked from a forkserver that preloaded them."""

from __future__ import annotations

import os
import sys

from harness.run.executors import make_executor

# What a campaign case imports on its first run (harness.sim.closed_loop and the point-mass plant
# pull
# in the guidance laws, numba and pandas): ~1.5 s a worker if each imported them itself.
WARM = (
    "harness.sim.closed_loop",
    "harness.sim.plants.point_mass",
    "harness.config.reference_io",
    "guidance.laws",
)


def _modules_at_start(task: dict) -> dict:
    """A task: which of WARM the worker process had imported before running anything."""
    return {"pid": os.getpid(), "loaded": [m for m in WARM if m in sys.modules]}


def test_process_workers_start_with_the_case_modules_already_imported():
    pool = make_executor("process", 2)
    pool.start()
    results = [r for _, r in pool.run(_modules_at_start, ({"i": i} for i in range(4)))]
    assert len(results) == 4, f"expected 4 results, got {results}"
    assert all(os.getpid() != r["pid"] for r in results), "expected worker processes"
    for r in results:
        assert r["loaded"] == list(WARM), f"expected {WARM} preloaded, worker had {r['loaded']}"
