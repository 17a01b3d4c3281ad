"""Campaigns: case tables, executors, resume after kill -9, failure isolation, validation."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.cli import app as cli
from harness.config.dispersions import case_seed
from harness.config.scenario import load_scenario, scenario_from_dict
from harness.run.campaign import (
    HOLD_ENV,
    CampaignError,
    build_cases,
    case_scenario_dict,
    run_campaign,
)
from harness.run.options import ExecutionOptions
from harness.sim import closed_loop as runner
from tests.fixtures.hold import Gate

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
# Timing fields: the only ones allowed to differ between two runs of the same campaign.
TIMING_COLUMNS = ("wall_s", "guidance_step_ms.median", "guidance_step_ms.p95")
TIMING_KEYS = ("wall_s", "cases_per_s", "execution", "created_utc", "command")
SERIAL = ExecutionOptions(executor="serial")
RESUME = ExecutionOptions(executor="serial", resume=True)

SMALL = f"""
name = "small"
[reference]
file = "{REFERENCE}"
[campaign]
samples = 4
seed = 11
methods = ["proposed", "open_loop"]
[campaign.dispersions]
deviations.drho = {{ dist = "uniform", low = -0.1, high = 0.1 }}
deviations.dct = {{ dist = "uniform", low = -0.05, high = 0.05 }}
deviations.dcl = {{ dist = "uniform", low = -0.1, high = 0.1 }}
deviations.dcd = {{ dist = "uniform", low = -0.1, high = 0.1 }}
initial.dh_m = {{ dist = "normal", mean = 0, std = 20 }}
sensors.h_std_m = {{ dist = "truncnorm", mean = 5, std = 2, low = 2, high = 10 }}
[expect]
open_loop = "any"  # the unadapted baseline misses Table 1; the gate judges proposed
"""


def _cli(*args, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "harness", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        **kw,
    )


def _write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


def _table(out: Path) -> pd.DataFrame:
    """results.csv as exact text, without the timing columns."""
    df = pd.read_csv(out / "results.csv", dtype=str, keep_default_na=False)
    return df.drop(columns=[c for c in TIMING_COLUMNS if c in df.columns])


def _summary(out: Path) -> dict:
    s = json.loads((out / "summary.json").read_text())
    for key in TIMING_KEYS:
        s.pop(key)
    return s


def assert_same_campaign(a: Path, b: Path) -> None:
    pd.testing.assert_frame_equal(_table(a), _table(b), check_exact=True)
    sa, sb = _summary(a), _summary(b)
    assert sa == sb, "expected identical summaries apart from timing fields"
    assert (a / "cases.csv").read_text() == (b / "cases.csv").read_text()


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    return _write(tmp_path_factory.mktemp("scn") / "small.toml", SMALL)


@pytest.fixture(scope="module")
def serial_run(small, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    run_campaign(load_scenario(small), out, options=SERIAL)
    return out


# --------------------------------------------------------------------------------------------
# Case tables
# --------------------------------------------------------------------------------------------


def test_case_table_is_deterministic_and_seeds_do_not_depend_on_the_sample_count(small):
    scenario = load_scenario(small)
    a, b = build_cases(scenario), build_cases(scenario)
    assert a.to_csv() == b.to_csv(), "expected the same seed to give the same case table"
    bigger = build_cases(scenario, samples=9)
    np.testing.assert_array_equal(bigger.seeds[:4], a.seeds)
    assert a.seeds.tolist() == [case_seed(11, i) for i in range(4)]
    assert len(set(bigger.seeds.tolist())) == 9, "expected distinct per-case seeds"
    other = scenario_from_dict(
        {**scenario.to_dict(), "campaign": {**scenario.to_dict()["campaign"], "seed": 12}},
        small,
    )
    assert build_cases(other).to_csv() != a.to_csv(), "expected another seed to draw others"


def test_lhs_puts_one_case_in_each_stratum_of_every_range(small):
    cases = build_cases(load_scenario(small), samples=10)
    for j, (low, high) in enumerate([(-0.1, 0.1), (-0.05, 0.05), (-0.1, 0.1), (-0.1, 0.1)]):
        strata = np.floor((cases.values[:, j] - low) / (high - low) * 10).astype(int)
        assert sorted(strata.tolist()) == list(range(10)), (
            f"expected one of 10 LHS cases per tenth of {cases.keys[j]}, got strata {strata}"
        )
    h_std = cases.values[:, cases.keys.index("sensors.h_std_m")]
    assert np.all((h_std >= 2) & (h_std <= 10)), f"expected truncnorm inside [2, 10], got {h_std}"


@pytest.mark.parametrize("sampler", ["sobol", "random"])
def test_other_samplers_stay_in_range(small, sampler):
    data = load_scenario(small).to_dict()
    data["campaign"]["sampler"] = sampler
    cases = build_cases(scenario_from_dict(data, small), samples=16)
    assert cases.values.shape == (16, 6)
    drho = cases.values[:, 0]
    assert np.all(np.abs(drho) <= 0.1) and np.ptp(drho) > 0.05, f"{sampler}: got {drho}"


def test_corners_are_every_combination_of_range_ends_plus_the_centre(small):
    data = load_scenario(small).to_dict()
    data["campaign"]["sampler"] = "corners"
    cases = build_cases(scenario_from_dict(data, small), samples=3)  # samples is ignored
    assert len(cases) == 2**6 + 1
    corners = {tuple(row) for row in cases.values[:-1]}
    assert len(corners) == 64, "expected 64 distinct corners"
    ends = [(-0.1, 0.1), (-0.05, 0.05), (-0.1, 0.1), (-0.1, 0.1), (-60.0, 60.0), (2.0, 10.0)]
    for row in cases.values[:-1]:
        for x, (lo, hi) in zip(row, ends, strict=True):
            assert x in (lo, hi), f"expected a range end of [{lo}, {hi}], got {x}"
    np.testing.assert_allclose(cases.values[-1], [0, 0, 0, 0, 0, 6.0], atol=1e-15)


def test_a_case_scenario_is_the_base_with_the_draws_and_its_seed(small):
    scenario = load_scenario(small)
    cases = build_cases(scenario)
    s = scenario_from_dict(
        case_scenario_dict(scenario.to_dict(), cases.row(2), int(cases.seeds[2])), small
    )
    assert s.seed == cases.seeds[2]
    assert s.deviations.drho == cases.values[2, 0]
    assert s.initial.dh_m == cases.values[2, 4]
    assert s.sensors.h_std_m == cases.values[2, 5]
    assert s.guidance == scenario.guidance and s.bounds == scenario.bounds


# --------------------------------------------------------------------------------------------
# Validation of [campaign]
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("dispersions", "expected"),
    [
        (
            'deviations.drhoo = { dist = "uniform", low = 0, high = 0.1 }',
            "[campaign] dispersions: deviations.drhoo: not a numeric scenario key; "
            "did you mean 'deviations.drho'?",
        ),
        (
            'deviations.drho = { dist = "unifrom", low = 0, high = 0.1 }',
            "did you mean 'uniform'?",
        ),
        ('deviations.drho = { dist = "uniform", low = 0.1, high = 0 }', "low must be < high"),
        ('deviations.drho = { dist = "normal", mean = 0 }', "missing parameter 'std'"),
        ('deviations.drho = { dist = "normal", mean = 0, sd = 1 }', "did you mean 'std'?"),
        ('deviations.drho = { dist = "uniform", low = 0, high = 2 }', "outside the key's range"),
        ('sensors.enabled = { dist = "uniform", low = 0, high = 1 }', "cannot be dispersed"),
        ("deviations.drho = 0.1", "expected a distribution table"),
    ],
)
def test_bad_dispersions_are_one_line_errors(tmp_scenario, capsys, dispersions, expected):
    path = tmp_scenario(f"[campaign.dispersions]\n{dispersions}\n")
    assert cli.main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and expected in err[0], err


def test_a_normal_tail_outside_the_key_range_stops_the_campaign_before_it_starts(
    tmp_scenario, tmp_path, capsys
):
    path = tmp_scenario(
        """
        [campaign]
        samples = 50
        [campaign.dispersions]
        deviations.drho = { dist = "normal", mean = 0.8, std = 0.2 }
        """
    )
    assert cli.main(["campaign", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "[campaign] dispersions: deviations.drho" in err[0], err
    assert not (tmp_path / "o" / "manifest.jsonl").exists()


# --------------------------------------------------------------------------------------------
# Executors give identical results
# --------------------------------------------------------------------------------------------


def test_serial_campaign_writes_every_result(serial_run):
    cases = pd.read_csv(serial_run / "cases.csv")
    assert list(cases.columns[:3]) == ["case_id", "seed", "deviations.drho"]
    assert len(cases) == 4
    table = pd.read_csv(serial_run / "results.csv")
    assert list(zip(table.case_id, table.method, strict=True)) == [
        (i, m) for i in range(4) for m in ("proposed", "open_loop")
    ]
    assert {"terminal.dh_m", "violations.commanded.alpha_rate", "beta_error.dcd"} <= set(
        table.columns
    )
    assert (table.status == "ok").all(), table.reason.tolist()
    manifest = (serial_run / "manifest.jsonl").read_text().splitlines()
    assert len(manifest) == 4
    s = json.loads((serial_run / "summary.json").read_text())
    assert s["kind"] == "campaign" and s["complete"] and s["n_cases"] == 4
    prop = s["methods"]["proposed"]
    assert prop["n_cases"] == 4 and prop["n_ok"] == 4 and prop["n_failed"] == 0
    worst = table[table.method == "proposed"]["terminal.dh_m"].abs().max()
    assert prop["max_abs"]["dh_m"] == pytest.approx(worst, rel=1e-12)
    assert set(prop["percentiles"]) == {"p50", "p95", "p99"}
    assert s["wall_s"] > 0 and s["cases_per_s"] > 0


def test_a_task_the_executor_could_not_run_is_a_failed_row_for_each_of_its_cases(
    small, tmp_path, monkeypatch
):
    """The executor yields an exception for a task (a Dask worker lost three times, a broken
    pool): each case of the batch becomes one failed row per method, with its seed and the
    reason, and the campaign finishes."""
    from harness.run.executors import SerialExecutor

    class LosesEveryTask(SerialExecutor):
        name = "lossy"  # not "serial": the campaign batches its cases
        workers = 1

        def run(self, fn, tasks):
            for task in tasks:
                yield task, RuntimeError("worker lost")

    monkeypatch.setattr(ExecutionOptions, "make_executor", lambda self: LosesEveryTask())
    run_campaign(load_scenario(small), tmp_path, options=ExecutionOptions(batch=3))
    table = pd.read_csv(tmp_path / "results.csv")
    cases = pd.read_csv(tmp_path / "cases.csv")
    assert list(zip(table.case_id, table.method, strict=True)) == [
        (i, m) for i in range(4) for m in ("proposed", "open_loop")
    ]
    assert (table.status == "failed").all(), table.status.tolist()
    assert set(table.reason) == {"RuntimeError: worker lost"}, set(table.reason)
    records = [json.loads(x) for x in (tmp_path / "manifest.jsonl").read_text().splitlines()]
    assert [(r["case_id"], r["seed"]) for r in records] == list(
        zip(cases.case_id, cases.seed, strict=True)
    )


def test_process_pool_with_two_workers_matches_serial(small, serial_run, tmp_path):
    run_campaign(load_scenario(small), tmp_path, options=ExecutionOptions(workers=2))
    assert_same_campaign(serial_run, tmp_path)
    pids = {json.loads(line)["pid"] for line in (tmp_path / "manifest.jsonl").open()}
    assert os.getpid() not in pids, "expected the cases to run in worker processes"


def test_dask_local_cluster_matches_serial(small, serial_run, tmp_path):
    proc = _cli(
        "campaign", str(small), "--executor", "dask", "--workers", "2", "--out", str(tmp_path),
        "--quiet",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert_same_campaign(serial_run, tmp_path)
    assert json.loads((tmp_path / "summary.json").read_text())["execution"]["executor"] == "dask"


# --------------------------------------------------------------------------------------------
# Nothing lost: kill -9 and resume
# --------------------------------------------------------------------------------------------


def test_resume_after_kill_9_ends_identical_to_an_uninterrupted_run(small, serial_run, tmp_path):
    """kill -9 while case 2 flies (held at a gate): cases 0 and 1 are kept, no results are
    written, a torn last line is dropped, and --resume ends identical to an uninterrupted run."""
    out = tmp_path / "killed"
    gate = Gate(tmp_path / "gate", [2])
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{HOLD_ENV: str(gate.folder)})
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "campaign", str(small), "--executor", "serial",
         "--out", str(out), "--quiet"],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip
    try:
        gate.wait_started(2, proc)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        gate.release()
    manifest = out / "manifest.jsonl"
    kept = [json.loads(x)["case_id"] for x in manifest.read_text().splitlines()]
    assert kept == [0, 1], f"expected cases 0 and 1 recorded before case 2, got {kept}"
    assert not (out / "results.csv").exists(), "expected no results.csv from a killed campaign"
    with manifest.open("a") as fh:  # a write torn by the kill
        fh.write('{"case_id": 3, "seed": 1, "rows": [{"meth')

    proc2 = _cli(
        "campaign", str(small), "--resume", "--executor", "process", "--workers", "2",
        "--out", str(out), "--quiet",
    )  # fmt: skip
    assert proc2.returncode == 0, proc2.stderr
    lines = manifest.read_text().splitlines()
    assert len(lines) == 4 and all(json.loads(x) for x in lines), "expected 4 whole lines"
    assert json.loads((out / "summary.json").read_text())["execution"]["cases_run"] == 2
    assert_same_campaign(serial_run, out)


def test_an_existing_campaign_needs_resume_or_overwrite(small, serial_run, tmp_path, capsys):
    out = tmp_path / "c"
    out.mkdir()
    for name in ("manifest.jsonl", "campaign.json", "cases.csv"):
        (out / name).write_bytes((serial_run / name).read_bytes())
    with pytest.raises(CampaignError, match="pass --resume"):
        run_campaign(load_scenario(small), out, options=SERIAL)
    changed = _write(tmp_path / "small.toml", SMALL.replace("seed = 11", "seed = 12"))
    with pytest.raises(CampaignError, match=r"campaign\.json: campaign\.seed"):
        run_campaign(load_scenario(changed), out, options=RESUME)
    # Resuming a finished campaign runs nothing and rebuilds the same results.
    run_campaign(load_scenario(small), out, options=RESUME)
    assert_same_campaign(serial_run, out)
    assert json.loads((out / "summary.json").read_text())["execution"]["cases_run"] == 0


# --------------------------------------------------------------------------------------------
# Failure isolation
# --------------------------------------------------------------------------------------------


def test_a_crashing_case_is_recorded_and_the_others_complete(small, tmp_path, monkeypatch):
    scenario = load_scenario(small)
    victim = int(build_cases(scenario).seeds[1])
    real = runner.run_method

    def run_method(method, case, *args, **kwargs):
        if case.seed == victim and method == "proposed":
            raise RuntimeError("solver blew up")
        return real(method, case, *args, **kwargs)

    monkeypatch.setattr(runner, "run_method", run_method)
    summary = run_campaign(scenario, tmp_path, options=SERIAL, methods=("proposed",))
    table = pd.read_csv(tmp_path / "results.csv")
    assert table.status.tolist() == ["ok", "failed", "ok", "ok"]
    assert table.reason[1] == "RuntimeError: solver blew up"
    assert np.isnan(table["terminal.dh_m"][1])
    prop = summary["methods"]["proposed"]
    assert (prop["n_ok"], prop["n_failed"], prop["failed_case_ids"]) == (3, 1, [1])
    assert (prop["n_cases"], prop["n_finished"]) == (4, 3)
    # the statistics cover every case, the failed one as +inf (written as null)
    assert prop["max_abs"]["dh_m"] is None, "a failed case must make the maximum unbounded"
    assert prop["worst_case_id"]["dh_m"] == 1
    finished = sorted(table["terminal.dh_m"].abs().dropna())
    assert prop["percentiles"]["p50"]["dh_m"] == pytest.approx(
        0.5 * (finished[1] + finished[2]), rel=1e-12
    ), "median of three finite values and +inf: the mean of the 2nd and 3rd smallest"


def test_a_case_over_its_timeout_is_cut_and_recorded(small, tmp_path, monkeypatch):
    """A case that runs past ``timeout_s`` is cut there: the method in flight and the one that
    never started are failed rows with the CaseTimeout reason, and the case took about the
    timeout, not the run's length (a run that would take 30 s, so no race with the 1 ms)."""
    cut: list[float] = []

    def run_method(*args, **kwargs):  # a run far longer than the timeout, in Python bytecode
        tic = time.perf_counter()
        try:
            _sleep_through(30.0)
        finally:
            cut.append(time.perf_counter() - tic)
        return real(*args, **kwargs)

    real = runner.run_method
    monkeypatch.setattr(runner, "run_method", run_method)
    data = load_scenario(small).to_dict()
    data["campaign"]["timeout_s"] = 0.001
    run_campaign(scenario_from_dict(data, small), tmp_path, options=SERIAL, samples=2)
    table = pd.read_csv(tmp_path / "results.csv")
    assert table.method.tolist() == ["proposed", "open_loop"] * 2
    assert (table.status == "failed").all(), table[["method", "status", "reason"]]
    assert table.reason.str.startswith("CaseTimeout").all(), table.reason.tolist()
    # The deadline may even fire before the first run starts (1 ms); open_loop never starts.
    assert len(cut) <= 2, f"expected at most the first method of each case started, got {cut}"
    assert all(c < 5.0 for c in cut), f"expected each run cut near 1 ms, not run out (30 s): {cut}"
    walls = [json.loads(x)["case_wall_s"] for x in (tmp_path / "manifest.jsonl").open()]
    assert all(w < 5.0 for w in walls), f"expected the cases cut near 1 ms, got {walls}"


def _sleep_through(seconds: float):
    """Sleep in C (``time.sleep``) until the deadline has had time to fire."""
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        time.sleep(0.005)


@pytest.mark.parametrize(
    "arrival",
    ["swallowed", "system_error"],
    ids=["timeout swallowed inside the run", "timeout arriving as SystemError (numba return)"],
)
def test_a_timeout_in_any_form_is_recorded_as_the_timeout(small, tmp_path, monkeypatch, arrival):
    from harness.run.campaign import CaseTimeout

    def run_method(*args, **kwargs):
        try:
            _sleep_through(0.2)
        except CaseTimeout as exc:
            if arrival == "system_error":  # what numba's dispatcher makes of it
                raise SystemError("returned a result with an exception set") from exc
            _sleep_through(0.05)  # swallowed: the run goes on and returns
        return real(*args, **kwargs)

    real = runner.run_method
    monkeypatch.setattr(runner, "run_method", run_method)
    data = load_scenario(small).to_dict()
    data["campaign"]["timeout_s"] = 0.05
    run_campaign(scenario_from_dict(data, small), tmp_path, options=SERIAL, samples=1)
    table = pd.read_csv(tmp_path / "results.csv")
    assert (table.status == "failed").all(), table[["method", "status", "reason"]]
    assert table.reason.str.startswith("CaseTimeout").all(), table.reason.tolist()


# --------------------------------------------------------------------------------------------
# Batched tasks: one task carries several cases; the record stays per case
# --------------------------------------------------------------------------------------------


def test_batched_tasks_give_the_results_of_one_case_per_task(small, tmp_path):
    """A fixed --batch of 5 on two workers, and the automatic size, give the serial run's
    table (one case a task) value for value, one manifest line per case."""
    scenario = load_scenario(small)
    one = tmp_path / "one"
    run_campaign(scenario, one, options=SERIAL, samples=24, methods=["open_loop"])
    for name, batch in (("fixed", 5), ("auto", None)):
        out = tmp_path / name
        summary = run_campaign(
            scenario, out, options=ExecutionOptions(workers=2, batch=batch), samples=24,
            methods=["open_loop"],
        )  # fmt: skip
        pd.testing.assert_frame_equal(_table(one), _table(out), check_exact=True)
        ids = [json.loads(x)["case_id"] for x in (out / "manifest.jsonl").open()]
        assert sorted(ids) == list(range(24)), f"expected each case once, got {ids}"
        if batch is not None:
            assert summary["execution"]["batch"] == batch
        else:  # an open-loop case is milliseconds: the first tasks measure it, then batches
            assert summary["execution"]["batch"] > 1, summary["execution"]


def test_a_case_that_raises_fails_alone_inside_its_batch(small, tmp_path, monkeypatch):
    from harness.run import campaign

    real = campaign.run_case

    def run_case(task):
        if task["case_id"] == 1:
            raise RuntimeError("worker bug")
        return real(task)

    monkeypatch.setattr(campaign, "run_case", run_case)
    run_campaign(
        load_scenario(small), tmp_path, options=ExecutionOptions(executor="serial", batch=3),
        methods=["open_loop"],
    )  # fmt: skip
    table = pd.read_csv(tmp_path / "results.csv")
    assert table.status.tolist() == ["ok", "failed", "ok", "ok"], table.reason.tolist()
    assert table.reason[1] == "RuntimeError: worker bug"
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["execution"]["batch"] == 3


# --------------------------------------------------------------------------------------------
# Paths: a task means the same files in any working folder
# --------------------------------------------------------------------------------------------


@pytest.fixture
def relative_scenario(tmp_path, monkeypatch) -> tuple[Path, Path]:
    """(scenario folder, another folder); the working folder is the scenario's, the scenario
    names its reference relative to itself, and the other folder has no reference."""
    folder, elsewhere = tmp_path / "scn", tmp_path / "elsewhere"
    folder.mkdir()
    elsewhere.mkdir()
    for name in ("paper_reference.csv", "paper_reference.json"):
        (folder / name).write_bytes((ROOT / "scenarios" / name).read_bytes())
    (folder / "relative.toml").write_text(
        'methods = ["open_loop"]\n[reference]\nfile = "paper_reference.csv"\n'
        "[campaign]\nsamples = 2\n[campaign.dispersions]\n"
        'deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }\n'
    )
    monkeypatch.chdir(folder)
    return folder, elsewhere


def _in(folder: Path, fn):
    """`fn` run with `folder` as the working folder (a worker started there)."""

    def run(task):
        here = os.getcwd()
        os.chdir(folder)
        try:
            return fn(task)
        finally:
            os.chdir(here)

    return run


def test_a_campaign_case_flies_from_a_worker_in_another_folder(relative_scenario, monkeypatch):
    """Scenario, reference and --out all relative to the driver's folder; the case runs in
    another folder: it finds the reference and writes its history into the driver's --out."""
    from harness.run import campaign

    folder, elsewhere = relative_scenario
    monkeypatch.setattr(campaign, "run_case", _in(elsewhere, campaign.run_case))
    run_campaign(load_scenario("relative.toml"), "out", options=SERIAL, save_histories=True)
    table = pd.read_csv(folder / "out" / "results.csv")
    assert (table.status == "ok").all(), table.reason.tolist()
    written = sorted(p.name for p in (folder / "out" / "histories").iterdir())
    assert written == ["case_000000_open_loop.csv", "case_000001_open_loop.csv"], written
    assert not list(elsewhere.iterdir()), "expected nothing written in the worker's folder"


def test_a_study_evaluation_flies_from_a_worker_in_another_folder(relative_scenario, monkeypatch):
    from harness.studies import engine

    folder, elsewhere = relative_scenario
    monkeypatch.setattr(engine, "run_case", _in(elsewhere, engine.run_case))
    ev = engine.Evaluator(load_scenario("relative.toml"), "study", {"kind": "t"}, options=SERIAL)
    (outcome,) = ev.evaluate([engine.Evaluation.of({"deviations.drho": 0.01}, 1, "open_loop")])
    assert outcome.row["status"] == "ok", outcome.row.get("reason")
