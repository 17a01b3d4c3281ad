"""Campaign processes: a killed driver leaves no pool behind; Dask workers in another folder, and
one killed in the middle of a case.

Both start real processes (a campaign driver; a ``dask scheduler`` and ``dask worker``) and hold
cases at a file lock (:class:`tests.fixtures.hold.Gate`) instead of racing them.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from harness.config.scenario import load_scenario
from harness.run.campaign import HOLD_ENV, run_campaign
from harness.run.options import ExecutionOptions
from tests.fixtures.hold import Gate, alive, descendants

ROOT = Path(__file__).resolve().parents[2]
TIMING_COLUMNS = ["wall_s", "guidance_step_ms.median", "guidance_step_ms.p95"]

# A reference named relative to the scenario's folder, as the shipped scenarios do.
RELATIVE = """
name = "relative"
methods = ["proposed"]
[reference]
file = "paper_reference.csv"
[campaign]
samples = 4
seed = 5
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }
"""


@pytest.fixture
def scenario_dir(tmp_path) -> Path:
    """A folder holding ``relative.toml`` and its reference CSV."""
    folder = tmp_path / "scn"
    folder.mkdir()
    for name in ("paper_reference.csv", "paper_reference.json"):
        shutil.copyfile(ROOT / "scenarios" / name, folder / name)
    (folder / "relative.toml").write_text(RELATIVE)
    return folder


def _stop(proc: subprocess.Popen) -> None:
    """End a process group we started: SIGTERM, then SIGKILL after 10 s."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_the_driver_ends_every_pool_process(scenario_dir, tmp_path):
    """Both workers held at the gate, the driver killed with SIGKILL: every process it started
    (the forkserver, the workers, the resource tracker) is gone within 10 s."""
    gate = Gate(tmp_path / "gate", [0, 1])
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{HOLD_ENV: str(gate.folder)})
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "campaign", "relative.toml", "--workers", "2",
         "--out", str(tmp_path / "c"), "--quiet"],
        cwd=scenario_dir, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    pool: set[int] = set()
    try:
        workers = {gate.wait_started(0, proc), gate.wait_started(1, proc)}
        pool = descendants(proc.pid)
        assert workers <= pool and proc.pid not in workers, (
            f"expected the held cases in worker processes of the driver, got {workers}, "
            f"descendants {pool}"
        )
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and any(alive(p) for p in pool):
            time.sleep(0.05)
        left = sorted(p for p in pool if alive(p))
        assert not left, f"expected no pool process 10 s after kill -9, still running: {left}"
    finally:
        gate.release()
        _stop(proc)
        for p in pool:  # never leave a pool behind, whatever the assertion said
            if alive(p):
                os.kill(p, signal.SIGKILL)


def _dask_cli() -> Path:
    dask = Path(sys.executable).with_name("dask")
    if not dask.is_file():
        pytest.skip("the dask command is not installed beside this Python")
    return dask


@contextlib.contextmanager
def _dask_cluster(folder: Path, n_workers: int, env: dict[str, str]):
    """A ``dask scheduler`` and `n_workers` single-thread ``dask worker`` processes (no nanny:
    each worker is the process started), all in `folder`; yields (address, worker processes).
    The scheduler listens on a free port (``--port 0``, its address read from its file)."""
    dask = _dask_cli()
    address_file = folder / "scheduler.json"
    common = dict(cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                  start_new_session=True)  # fmt: skip
    scheduler = subprocess.Popen(
        [str(dask), "scheduler", "--port", "0", "--dashboard-address", ":0",
         "--scheduler-file", str(address_file)], **common,
    )  # fmt: skip
    workers: list[subprocess.Popen] = []
    try:
        deadline = time.monotonic() + 60
        while not address_file.is_file() or not address_file.read_text().strip():
            assert scheduler.poll() is None, "the dask scheduler exited"
            assert time.monotonic() < deadline, "no dask scheduler address within 60 s"
            time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        for _ in range(n_workers):
            workers.append(subprocess.Popen(
                [str(dask), "worker", "--scheduler-file", str(address_file), "--nthreads", "1",
                 "--no-nanny", "--dashboard-address", ":0", "--preload", "harness.run.preload"],
                **common,
            ))  # fmt: skip
        yield address, workers
    finally:
        for p in [*workers, scheduler]:
            _stop(p)


def _results(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "results.csv", dtype=str).drop(columns=TIMING_COLUMNS)


def test_relative_scenario_paths_fly_on_dask_workers_started_in_another_folder(
    scenario_dir, tmp_path
):
    """A scenario given by a relative path, its reference relative to it, run from its folder
    on a real Dask scheduler whose worker runs in another folder (where no reference is):
    every case flies, with the numbers of the process executor."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = tmp_path / "dask"
    with _dask_cluster(elsewhere, 1, env) as (address, (worker,)):
        proc = subprocess.run(
            [sys.executable, "-m", "harness", "campaign", "relative.toml", "--executor", "dask",
             "--scheduler", address, "--out", str(out), "--quiet"],
            cwd=scenario_dir, env=env, capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stdout + proc.stderr
        table = pd.read_csv(out / "results.csv")
        assert (table.status == "ok").all(), table.reason.tolist()
        pids = {json.loads(x)["pid"] for x in (out / "manifest.jsonl").read_text().splitlines()}
        assert pids == {worker.pid}, f"expected every case on the dask worker, got {pids}"
    local = tmp_path / "local"
    run_campaign(load_scenario(scenario_dir / "relative.toml"), local, options=ExecutionOptions())
    pd.testing.assert_frame_equal(_results(out), _results(local), check_exact=True)


def test_a_dask_worker_killed_mid_case_loses_nothing(scenario_dir, tmp_path):
    """Two dask workers; the one flying case 1 (held at the gate) is killed with SIGKILL: the
    cluster runs its task again on the other, and the campaign ends complete, every case once,
    with the process executor's numbers."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    gate = Gate(tmp_path / "gate", [1])
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{HOLD_ENV: str(gate.folder)})
    out = tmp_path / "dask"
    try:
        with _dask_cluster(elsewhere, 2, env) as (address, workers):
            proc = subprocess.Popen(
                [sys.executable, "-m", "harness", "campaign", "relative.toml", "--executor",
                 "dask", "--scheduler", address, "--out", str(out), "--quiet"],
                cwd=scenario_dir, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                text=True,
            )  # fmt: skip
            try:
                victim = gate.wait_started(1, proc)
                by_pid = {w.pid: w for w in workers}
                assert victim in by_pid, f"expected case 1 on a dask worker, got pid {victim}"
                os.killpg(victim, signal.SIGKILL)
                by_pid[victim].wait()
                (gate.folder / "started_1").unlink()
                gate.release()  # the task runs again, on the worker left
                stdout, stderr = proc.communicate(timeout=600)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            assert proc.returncode == 0, stdout + stderr
    finally:
        gate.release()
    records = [json.loads(x) for x in (out / "manifest.jsonl").read_text().splitlines()]
    assert sorted(r["case_id"] for r in records) == [0, 1, 2, 3], "expected every case once"
    (again,) = [r["pid"] for r in records if r["case_id"] == 1]
    assert again != victim and again in by_pid, "expected case 1 run again on the other worker"
    local = tmp_path / "local"
    run_campaign(load_scenario(scenario_dir / "relative.toml"), local, options=ExecutionOptions())
    pd.testing.assert_frame_equal(_results(out), _results(local), check_exact=True)


# Sixteen cases in batches of two: eight tasks, two for each of four workers.
SIXTEEN = RELATIVE.replace("samples = 4", "samples = 16").replace(
    'name = "relative"', 'name = "sixteen"'
)


def _cache_stats(address: str) -> dict[str, dict]:
    """:func:`harness.run.preload.core_cache_stats` of every worker of the cluster at `address`."""
    from dask.distributed import Client

    from harness.run.preload import core_cache_stats

    with Client(address, timeout="30s") as client:
        return client.run(core_cache_stats)


def test_four_dask_workers_one_killed_by_pid_finish_as_the_process_executor(scenario_dir, tmp_path):
    """A ``dask scheduler`` and four ``dask worker`` processes; the campaign runs through
    ``--scheduler`` in batches of two; the worker flying case 5 (held at the gate, the second
    case of its batch) is killed by its PID. The cluster runs that batch again on a worker
    left, and the campaign ends complete, every case once, with results identical to the
    process executor's. The workers found the compiled core in the cache they share: at most
    one of them compiled it."""
    (scenario_dir / "sixteen.toml").write_text(SIXTEEN)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    gate = Gate(tmp_path / "gate", [5])
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{HOLD_ENV: str(gate.folder)})
    out = tmp_path / "dask"
    try:
        with _dask_cluster(elsewhere, 4, env) as (address, workers):
            proc = subprocess.Popen(
                [sys.executable, "-m", "harness", "campaign", "sixteen.toml", "--executor",
                 "dask", "--scheduler", address, "--batch", "2", "--out", str(out), "--quiet"],
                cwd=scenario_dir, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                text=True,
            )  # fmt: skip
            try:
                victim = gate.wait_started(5, proc)
                by_pid = {w.pid: w for w in workers}
                assert victim in by_pid, f"expected case 5 on a dask worker, got pid {victim}"
                os.kill(victim, signal.SIGKILL)
                by_pid[victim].wait()
                (gate.folder / "started_5").unlink()
                gate.release()  # the batch runs again, on a worker left
                stdout, stderr = proc.communicate(timeout=600)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            assert proc.returncode == 0, stdout + stderr
            stats = _cache_stats(address)
    finally:
        gate.release()
    records = [json.loads(x) for x in (out / "manifest.jsonl").read_text().splitlines()]
    assert sorted(r["case_id"] for r in records) == list(range(16)), "expected every case once"
    pids = {r["pid"] for r in records}
    assert victim not in pids and pids <= set(by_pid), (
        f"expected every recorded case on a live dask worker, not {victim}: got {pids}"
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["execution"]["batch"] == 2, summary["execution"]
    assert len(stats) == 3, f"expected the three workers left to answer, got {stats}"
    # A warm cache (the usual case: earlier tests filled it): no worker compiles anything. A
    # cold one: one worker compiles, the others wait at the compile lock and load (beyond the
    # one or two kernels their imports call).
    compilers = [w for w, s in stats.items() if s["compiled"] > 3]
    assert len(compilers) <= 1, f"expected at most one worker to compile the core, got {stats}"
    for worker, s in stats.items():
        assert s["loaded"] > 0 or worker in compilers, (
            f"expected {worker} to load the core from the shared cache, got {s}"
        )
    local = tmp_path / "local"
    run_campaign(
        load_scenario(scenario_dir / "sixteen.toml"),
        local,
        options=ExecutionOptions(executor="process", workers=2),
    )
    pd.testing.assert_frame_equal(_results(out), _results(local), check_exact=True)
