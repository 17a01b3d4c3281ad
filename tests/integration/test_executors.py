"""Executor workers start warm (the process pool from a preloaded forkserver, Dask workers with
a preload module), process workers watch the driver, and the execution options are one
validated, frozen dataclass."""

from __future__ import annotations

import dataclasses
import os
import sys
import threading

import pytest

from harness.errors import HarnessError
from harness.run.executors import make_executor
from harness.run.options import ExecutionOptions

# What a campaign case imports on its first run (harness.sim.closed_loop and the point-mass
# plant pull in the guidance laws, numba and pandas): ~1.5 s a worker if each imported them.
WARM = (
    "harness.sim.closed_loop",
    "harness.sim.plants.point_mass",
    "harness.config.reference_io",
    "guidance.laws",
)


def _modules_at_start(task: dict) -> dict:
    """A task: which of WARM the worker process had imported before running anything."""
    return {"pid": os.getpid(), "loaded": [m for m in WARM if m in sys.modules]}


@pytest.mark.parametrize("executor", ["process", "dask"])
def test_workers_start_with_the_case_modules_already_imported(executor):
    pool = make_executor(executor, 2)
    pool.start()
    results = [r for _, r in pool.run(_modules_at_start, ({"i": i} for i in range(4)))]
    assert len(results) == 4, f"expected 4 results, got {results}"
    assert all(os.getpid() != r["pid"] for r in results), "expected worker processes"
    for r in results:
        assert r["loaded"] == list(WARM), f"expected {WARM} preloaded, worker had {r['loaded']}"


def _dask_profiling(task: dict) -> bool:
    """A Dask task: whether its worker runs Dask's statistical profiler."""
    from distributed import get_worker

    return "profile" in get_worker().periodic_callbacks


def test_dask_workers_do_not_profile_the_cases():
    # the profiler takes the GIL from the case every 10 ms: 7 % of a campaign's throughput
    pool = make_executor("dask", 2)
    pool.start()
    profiling = [r for _, r in pool.run(_dask_profiling, ({"i": i} for i in range(4)))]
    assert profiling == [False] * 4, profiling


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "--workers: expected an integer >= 1, got 0"),
        ({"batch": 0}, "--batch: expected an integer >= 1, got 0"),
        ({"executor": "threads"}, "--executor: expected one of serial, process, dask"),
        ({"scheduler": "tcp://x:1"}, "--scheduler: only with --executor dask, not 'process'"),
        ({"timeout_s": 0.0}, "--timeout: expected a number of seconds > 0, got 0.0"),
    ],
)
def test_execution_options_refuse_bad_values_in_one_line(kwargs, message):
    with pytest.raises(HarnessError) as info:
        ExecutionOptions(**kwargs)
    assert str(info.value).startswith(message) and "\n" not in str(info.value), str(info.value)


def test_execution_options_are_frozen_and_name_their_executor():
    options = ExecutionOptions(executor="dask", workers=3, scheduler="tcp://10.0.0.5:8786")
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.workers = 4  # type: ignore[misc]
    pool = options.make_executor()
    assert (pool.name, pool.workers, pool.scheduler) == ("dask", 3, "tcp://10.0.0.5:8786")
    assert ExecutionOptions().make_executor().name == "process"


def _parent_pid(task: dict) -> dict:
    return {"pid": os.getpid(), "threads": [t.name for t in threading.enumerate()]}


def test_process_workers_watch_the_driver():
    """Each worker runs the watchdog that ends it when the driver dies (kill -9 itself is
    tested end to end in test_campaign_processes.py)."""
    pool = make_executor("process", 2)
    results = [r for _, r in pool.run(_parent_pid, ({"i": i} for i in range(2)))]
    assert all("die-with-driver" in r["threads"] for r in results), results
