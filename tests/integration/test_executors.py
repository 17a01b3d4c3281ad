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
from harness.run.executors import LOCAL_CLUSTER_SETTINGS, make_executor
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


def _dask_worker_settings(task: dict) -> dict:
    """A Dask task: whether its worker profiles, and how often it polls (ms)."""
    from distributed import get_worker

    callbacks = get_worker().periodic_callbacks
    polls = {name: callbacks[name].callback_time for name in POLLS if name in callbacks}
    return {"profiling": "profile" in callbacks, **polls}


#: The worker's periodic callbacks that LOCAL_CLUSTER_SETTINGS slow down, by setting.
POLLS = {
    "tick": "distributed.admin.tick.interval",
    "monitor": "distributed.admin.system-monitor.interval",
    "memory_monitor": "distributed.worker.memory.monitor-interval",
}


def _ms(duration: str) -> float:
    from dask.utils import parse_timedelta

    return parse_timedelta(duration) * 1000


def test_dask_workers_neither_profile_nor_poll_at_dashboard_rates():
    # the profiler takes the GIL from the case every 10 ms (7 % of a campaign's throughput);
    # the 20 ms tick and the 0.1-0.5 s monitors cost a few % more
    pool = make_executor("dask", 2)
    pool.start()
    seen = [r for _, r in pool.run(_dask_worker_settings, ({"i": i} for i in range(4)))]
    expected = {name: _ms(LOCAL_CLUSTER_SETTINGS[key]) for name, key in POLLS.items()}
    assert seen == [{"profiling": False, **expected}] * 4, seen
    assert expected == {"tick": 200.0, "monitor": 2000.0, "memory_monitor": 1000.0}


def test_a_dask_setting_the_user_made_wins():
    import dask

    with dask.config.set({"distributed.admin.tick.interval": "50ms"}):
        pool = make_executor("dask", 1)
        pool.start()
        seen = [r for _, r in pool.run(_dask_worker_settings, [{"i": 0}])]
    assert seen[0]["tick"] == 50.0, seen
    assert seen[0]["monitor"] == _ms(LOCAL_CLUSTER_SETTINGS[POLLS["monitor"]]), seen


def test_dask_defaults_set_in_the_environment_are_kept(monkeypatch):
    from harness.run.executors import unset_by_user

    def local_cluster_settings() -> dict:
        return unset_by_user(LOCAL_CLUSTER_SETTINGS)

    assert local_cluster_settings() == LOCAL_CLUSTER_SETTINGS
    # Dask's own default, asked for by name: the user's word, not the harness's
    monkeypatch.setenv("DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL", "20ms")
    monkeypatch.setenv("DASK_DISTRIBUTED__WORKER__MEMORY__MONITOR_INTERVAL", "3s")
    kept = {k: v for k, v in LOCAL_CLUSTER_SETTINGS.items() if "system-monitor" in k}
    assert local_cluster_settings() == kept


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
