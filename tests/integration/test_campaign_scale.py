"""Campaigns at scale: statistics in bounded memory, every second of the wall in the execution
figures, and one compile of the core for a cluster that shares its cache."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from harness.config.scenario import load_scenario
from harness.results.contract import MethodStats, percentile
from harness.run.campaign import run_campaign
from harness.run.options import ExecutionOptions, process_started_s

ROOT = Path(__file__).resolve().parents[2]
BOUNDS = {"dh_m": 500.0, "dv_mps": 50.0, "dgamma_deg": 0.5, "q_max_kpa": 150.0}


def _row(rng: np.random.Generator) -> dict:
    dh, dv, dg = rng.normal(0.0, [3.0, 0.1, 0.01])
    return {
        "method": "proposed",
        "status": "ok",
        "terminal": {"dh_m": dh, "dv_mps": dv, "dgamma_deg": dg},
        "q_max_kpa": 130.0 + rng.random(),
    }


def test_statistics_of_100000_cases_are_exact_in_under_8_mb():
    """10^5 rows into MethodStats: its percentiles and maxima are numpy's on the same values,
    and what it held while counting grew by less than 8 MB (a list of Python floats per
    column, as before, took about 20 MB)."""
    n = 100_000
    rng = np.random.default_rng(7)
    rows = [_row(rng) for _ in range(n)]
    expected_dh = np.abs([r["terminal"]["dh_m"] for r in rows])
    expected_q = np.array([r["q_max_kpa"] for r in rows])
    stats = MethodStats()
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        for i, row in enumerate(rows):
            stats.add(i, row, BOUNDS)
        grown = tracemalloc.get_traced_memory()[0] - base
    finally:
        tracemalloc.stop()
    assert grown < 8 * 2**20, f"expected < 8 MB held for {n} cases, got {grown / 2**20:.1f} MB"
    s = stats.summary()
    np.testing.assert_allclose(
        s["percentiles"]["p95"]["dh_m"], np.percentile(expected_dh, 95), rtol=0, atol=0,
        err_msg="p95 |dh| differs from numpy's",
    )  # fmt: skip
    np.testing.assert_allclose(s["percentiles"]["p50"]["q_max_kpa"], np.median(expected_q))
    assert s["max_abs"]["dh_m"] == expected_dh.max()
    assert s["worst_case_id"]["dh_m"] == int(np.argmax(expected_dh))
    # Hanson & Beard at 99 % / 95 % over 10^5 cases: the m-th largest, m from the binomial
    order = s["confidence"]["order_statistics"]["dh_m"]
    assert order["bound"] == float(np.sort(expected_dh)[n - order["m"]])
    assert 900 < order["m"] < 1000, order  # ~ n (1 - p) - 1.645 sqrt(n p (1 - p)) = 948
    assert percentile(expected_dh, 99) == s["percentiles"]["p99"]["dh_m"]


def test_process_start_is_before_the_interpreter_ran_its_first_line():
    """A child that sleeps 0.5 s in its first line: its process start is at least 0.5 s
    before the call (and not absurdly far)."""
    code = (
        "import time; time.sleep(0.5)\n"
        "from harness.run.options import process_started_s\n"
        "print(time.perf_counter() - process_started_s())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=str(ROOT)),
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    age = float(out.stdout)
    assert 0.5 <= age < 60.0, f"expected the process at least 0.5 s old, got {age}"
    assert process_started_s() <= time.perf_counter()


def test_execution_figures_add_up_to_the_wall(tmp_path):
    """A campaign told its command started 1.5 s earlier: startup_s counts those 1.5 s, the
    phases add up to wall_s, flying_s is the manifest's case walls over the workers, and the
    overhead is the rest of the wall."""
    scenario = load_scenario(ROOT / "scenarios" / "paper_montecarlo.toml")
    started = time.perf_counter() - 1.5
    out = tmp_path / "c"
    s = run_campaign(
        scenario, out, samples=3, methods=["open_loop"],
        options=ExecutionOptions(executor="serial", started_s=started),
    )  # fmt: skip
    ex = s["execution"]
    assert 1.5 <= ex["startup_s"] < 2.0, ex
    phases = ex["startup_s"] + ex["setup_s"] + ex["run_s"] + ex["finish_s"]
    np.testing.assert_allclose(phases, ex["wall_s"], atol=0.05, err_msg=f"phases vs wall {ex}")
    assert ex["wall_s"] == s["wall_s"]
    records = [json.loads(x) for x in (out / "manifest.jsonl").read_text().splitlines()]
    flying = sum(r["case_wall_s"] for r in records) / ex["workers"]
    np.testing.assert_allclose(ex["flying_s"], flying, rtol=1e-12)
    np.testing.assert_allclose(ex["overhead_s"], ex["wall_s"] - flying, rtol=1e-12)
    np.testing.assert_allclose(ex["overhead_fraction"], 1.0 - flying / ex["wall_s"], rtol=1e-9)
    assert ex["first_result_s"] <= ex["run_s"]


@pytest.mark.slow
def test_a_cluster_on_an_empty_cache_compiles_the_core_once(tmp_path):
    """Four ``dask worker`` processes sharing an empty ``NUMBA_CACHE_DIR``: one of them
    compiles the core (holding the compile lock), the three others load what it wrote (beyond
    the one or two kernels their imports call, which each compiles before any case)."""
    from tests.integration.test_campaign_processes import (
        RELATIVE,
        _cache_stats,
        _dask_cluster,
    )

    folder = tmp_path / "scn"
    folder.mkdir()
    for name in ("paper_reference.csv", "paper_reference.json"):
        (folder / name).write_bytes((ROOT / "scenarios" / name).read_bytes())
    (folder / "relative.toml").write_text(RELATIVE)
    cache = tmp_path / "numba-cache"
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(cache))
    with _dask_cluster(tmp_path, 4, env) as (address, _workers):
        proc = subprocess.run(
            [sys.executable, "-m", "harness", "campaign", "relative.toml", "--executor", "dask",
             "--scheduler", address, "--batch", "1", "--out", str(tmp_path / "out"), "--quiet"],
            cwd=folder, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
            text=True, timeout=1800,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stdout + proc.stderr
        stats = _cache_stats(address)
    compiled = sorted(s["compiled"] for s in stats.values())
    assert all(str(cache) in s["cache_path"] for s in stats.values()), stats
    # measured: [1, 2, 2, 50] (the others' 1-2: kernels their imports call, before any case)
    assert compiled[-1] > 10 and all(c <= 3 for c in compiled[:-1]), (
        f"expected one worker to compile the core and the others to load it, got {stats}"
    )
