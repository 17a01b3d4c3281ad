"""Monte Carlo campaigns: a case table drawn from ``[campaign]``, run on any executor, kept safe.

A campaign directory holds:

``campaign.json``
    The base scenario (file units) and the campaign settings the cases were drawn from; a
    resumed campaign must match it.
``cases.csv``
    The case table, written before any case runs: ``case_id``, ``seed`` and one column per
    dispersed key, named by its dotted scenario path (``deviations.drho``), in file units.
``manifest.jsonl``
    Append-only, one JSON line per finished case with its per-method rows, flushed and
    fsync'd as each case ends. It is the record: killing the campaign (even ``kill -9``) loses
    at most the cases in flight, and a torn last line is dropped on resume
    (:mod:`harness.run.manifest` writes and reads it).
``results.csv``
    One row per (case_id, method), sorted, with the case's drawn values and every field of a
    run summary flattened (``terminal.dh_m``, ``violations.commanded.alpha_rate``).
``summary.json``
    ``kind = "campaign"``: the scenario, bounds and campaign settings, and per method
    ``n_cases``, ``n_ok``, ``n_failed``, ``n_within_bounds``, ``max_abs``, ``q_max_kpa``,
    ``percentiles`` and the worst cases; ``wall_s``, ``cases_per_s``, ``execution``.
``histories/`` (``--save-histories``)
    ``case_000017_proposed.csv``: the time history of one case and method.

``results.csv`` and ``summary.json`` are rebuilt from the manifest at the end (streaming: the
driver holds the case table and a few numbers per case, never the histories), so a resumed
campaign ends identical to one never interrupted, apart from the timing fields (``wall_s``
and ``guidance_step_ms`` of each row; ``wall_s``, ``cases_per_s``, ``execution``,
``created_utc`` and ``command`` of the summary).

Each case is the base scenario with the drawn values substituted and the top-level ``seed``
replaced by the case's seed (:func:`harness.config.dispersions.case_seed`), validated like any
scenario; every method of a case flies the same noise sequence, as in ``harness run``. Workers
get only plain data (the case's scenario dict) and build the model, the reference and the
plant themselves, caching the model and reference per process.
"""

from __future__ import annotations

import copy
import csv
import ctypes
import io
import json
import logging
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from harness.config.dispersions import MAX_CASES, WARN_CASES, case_seed, draw
from harness.config.scenario import Scenario, bounds_dict, scenario_from_dict
from harness.errors import HarnessError, ScenarioError
from harness.results.contract import (
    SUMMARY,
    MethodStats,
    confidence_text,
    failed_row,
    flatten,
    judged_row,
    record_expectation,
    write_results_csv,
    write_summary,
)
from harness.results.io import _jsonable, atomic_write_text, write_json
from harness.run.executors import make_executor
from harness.run.header import summary_header
from harness.run.manifest import (
    MANIFEST,
    append,
    failed_record,
    first_difference,
    read_record,
    scan,
)

__all__ = [
    "CampaignError",
    "CaseTable",
    "Progress",
    "build_cases",
    "case_scenario_dict",
    "flatten",
    "rebuild",
    "run_campaign",
    "run_case",
]

log = logging.getLogger(__name__)

CASES = "cases.csv"
RESULTS = "results.csv"
SETTINGS = "campaign.json"
HISTORIES = "histories"

#: Progress callback: ``progress(done, failed, total)``, after the start and after each case.
Progress = Callable[[int, int, int], None]


class CampaignError(HarnessError):
    """A campaign directory that cannot be used (existing campaign, changed settings)."""


# --------------------------------------------------------------------------------------------
# The case table
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CaseTable:
    """The cases of a campaign.

    Attributes
    ----------
    keys : tuple of str
        Dotted scenario paths of the dispersed keys (the value columns).
    case_ids : numpy.ndarray
        Shape (n,), 0..n-1.
    seeds : numpy.ndarray
        Shape (n,), the per-case seeds.
    values : numpy.ndarray
        Shape (n, d), file units.
    """

    keys: tuple[str, ...]
    case_ids: np.ndarray
    seeds: np.ndarray
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.case_ids)

    def to_csv(self) -> str:
        """The table as CSV text (floats written to round-trip exactly)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(["case_id", "seed", *self.keys])
        for i, seed, row in zip(self.case_ids, self.seeds, self.values, strict=True):
            writer.writerow([int(i), int(seed), *(repr(float(v)) for v in row)])
        return buf.getvalue()

    def row(self, i: int) -> dict[str, float]:
        """The drawn values of case `i`, by key."""
        return dict(zip(self.keys, (float(v) for v in self.values[i]), strict=True))


def build_cases(scenario: Scenario, samples: int | None = None) -> CaseTable:
    """Draw the case table of a scenario's ``[campaign]``.

    Parameters
    ----------
    scenario : Scenario
        With its ``[campaign]`` table.
    samples : int, optional
        Overrides ``[campaign] samples`` (``corners`` ignores both).

    Returns
    -------
    CaseTable

    Raises
    ------
    ScenarioError
        If a drawn value is outside its key's accepted range (a ``normal`` tail).
    """
    c = scenario.campaign
    n = samples if samples is not None else c.samples
    size = 2 ** len(c.dispersions) + 1 if c.sampler == "corners" else n
    if size > MAX_CASES:
        raise ScenarioError(
            scenario.path,
            "samples" if c.sampler != "corners" else "sampler",
            f"{size} cases is more than the {MAX_CASES} a campaign accepts",
            table="campaign",
        )
    if size > WARN_CASES:
        log.warning(
            "%s: %d cases (more than %d): this will take long", scenario.path, size, WARN_CASES
        )
    rng = np.random.default_rng(np.random.SeedSequence([c.seed]))
    values = draw(c.dispersions, c.sampler, n, rng)
    ids = np.arange(len(values))
    seeds = np.array([case_seed(c.seed, int(i)) for i in ids], dtype=np.int64)
    table = CaseTable(tuple(d.key for d in c.dispersions), ids, seeds, values)
    _check_ranges(scenario, table)
    return table


def _set_path(data: dict[str, Any], dotted: str, value: float) -> None:
    *tables, key = dotted.split(".")
    for t in tables:
        data = data.setdefault(t, {})
    data[key] = value


def case_scenario_dict(base: dict[str, Any], values: dict[str, float], seed: int) -> dict:
    """The scenario of one case: `base` (file units) with `values` substituted and `seed` set."""
    data = copy.deepcopy(base)
    for key, value in values.items():
        _set_path(data, key, value)
    data["seed"] = int(seed)
    return data


def _check_ranges(scenario: Scenario, table: CaseTable) -> None:
    """Validate the extreme drawn value of each column against its key (cheap: 2 per key)."""
    if not len(table):
        return
    base = scenario.to_dict()
    for j, key in enumerate(table.keys):
        for value in (table.values[:, j].min(), table.values[:, j].max()):
            try:
                scenario_from_dict(case_scenario_dict(base, {key: float(value)}, 0), scenario.path)
            except ScenarioError as exc:
                raise ScenarioError(
                    scenario.path,
                    "dispersions",
                    f"{key}: a drawn value is not accepted ({exc.message}); "
                    "narrow the distribution or use truncnorm",
                    table="campaign",
                ) from None


# --------------------------------------------------------------------------------------------
# The worker: one case, every method, in whatever process runs it
# --------------------------------------------------------------------------------------------


class CaseTimeout(BaseException):  # noqa: N818 - like KeyboardInterrupt: not caught as Exception
    """Raised inside a case that overran ``[campaign] timeout_s``."""


class _Deadline:
    """Raise :class:`CaseTimeout` in this thread after `seconds` (any thread, any executor).

    A timer thread sets an asynchronous exception on the running thread
    (``PyThreadState_SetAsyncExc``), delivered at the next Python bytecode boundary; a long C
    call finishes first. Leaving the block disarms it and clears an undelivered exception.

    The exception does not always arrive as itself: delivered while a compiled (numba) kernel
    returns, it becomes ``SystemError: ... returned a result with an exception set``, and code
    that catches broadly can swallow it. :attr:`fired` says whether the deadline passed, so the
    caller can tell a timeout from a failure whatever form it took.
    """

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds
        self._lock = threading.Lock()
        self._armed = False
        self._fired = False

    def _fire(self) -> None:
        with self._lock:
            if self._armed:
                self._fired = True
                ctypes.pythonapi.PyThreadState_SetAsyncExc(
                    ctypes.c_ulong(self._tid), ctypes.py_object(CaseTimeout)
                )

    @property
    def fired(self) -> bool:
        """Whether the deadline passed while the block was armed."""
        return self._fired

    def __enter__(self) -> _Deadline:
        self._tid = threading.get_ident()
        self._armed = True
        self._timer = threading.Timer(self.seconds, self._fire)
        self._timer.daemon = True
        self._timer.start()
        return self

    def __exit__(self, *exc: object) -> None:
        with self._lock:
            self._armed = False
            if self._fired:  # clear it if not delivered yet (no-op if it was)
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(self._tid), None)
        self._timer.cancel()


@lru_cache(maxsize=8)
def _reference(path: str):
    from harness.config.reference_io import read_reference

    return read_reference(Path(path))


def run_case(task: dict[str, Any]) -> dict[str, Any]:
    """Run every method of one case; never raises for a failure of the case itself.

    Parameters
    ----------
    task : dict
        Plain data: ``case_id``, ``seed``, ``path`` (the base scenario file, anchoring relative
        paths), ``scenario`` (the case's scenario dict, file units), ``methods``,
        ``timeout_s`` and ``histories`` (a directory or None).

    Returns
    -------
    dict
        ``case_id``, ``seed``, ``case_wall_s``, ``pid`` and ``rows``: one run-summary dict per
        method, in method order. A method that raised, or that the timeout cut short or never
        started, is a row with ``status = "failed"`` and the reason.
    """
    from harness.config.vehicle_data import load_ghame3
    from harness.sim.closed_loop import run_method

    start = time.perf_counter()
    methods = list(task["methods"])
    timeout = float(task["timeout_s"])
    bounds = task.get("bounds")
    rows: dict[str, dict[str, Any]] = {}
    try:
        scenario = scenario_from_dict(task["scenario"], task["path"])
        model = load_ghame3()
        ref = _reference(str(scenario.reference.file))
    except HarnessError as exc:
        reason = f"{type(exc).__name__}: {exc}"
        rows = {m: failed_row(m, reason, bounds) for m in methods}
        scenario = None
    if scenario is not None:
        try:
            with _Deadline(timeout) as deadline:
                for method in methods:
                    tic = time.perf_counter()
                    try:
                        rng = np.random.default_rng(scenario.seed)
                        result = run_method(method, scenario, model, ref, rng, warn_clip=False)
                        if deadline.fired:  # the timeout was swallowed on the way: still one
                            raise CaseTimeout
                        rows[method] = record_expectation(
                            result.summary(scenario.bounds), scenario.expect.of(method)
                        )
                        if task.get("histories"):
                            name = f"case_{task['case_id']:06d}_{method}.csv"
                            atomic_write_text(
                                Path(task["histories"]) / name,
                                result.to_pandas().to_csv(index=False, float_format="%.9g"),
                            )
                    except Exception as exc:  # noqa: BLE001 - any bug of one case is its failure
                        if deadline.fired:  # the timeout, arrived as another exception
                            raise CaseTimeout from exc
                        log.warning("case %s %s raised", task["case_id"], method, exc_info=True)
                        reason = f"{type(exc).__name__}: {exc}"
                        rows[method] = failed_row(method, reason, bounds, time.perf_counter() - tic)
        except CaseTimeout:
            log.warning("case %s: timeout after %g s", task["case_id"], timeout)
        for method in methods:
            if method not in rows:
                rows[method] = failed_row(
                    method,
                    f"CaseTimeout: the case exceeded [campaign] timeout_s = {timeout:g} s",
                    bounds,
                )
    return {
        "case_id": int(task["case_id"]),
        "seed": int(task["seed"]),
        "case_wall_s": time.perf_counter() - start,
        "pid": os.getpid(),
        "rows": [rows[m] for m in methods],
    }


# --------------------------------------------------------------------------------------------
# Rebuilding results.csv and summary.json from the manifest
# --------------------------------------------------------------------------------------------


def rebuild(
    out_dir: Path,
    cases: CaseTable,
    methods: Sequence[str],
    header: dict[str, Any],
    *,
    probability: float = 0.99,
    confidence: float = 0.95,
) -> dict[str, Any]:
    """Write ``results.csv`` and ``summary.json`` from the manifest, streaming.

    Parameters
    ----------
    out_dir : pathlib.Path
        The campaign directory.
    cases : CaseTable
        The campaign's case table (its drawn values join each row).
    methods : sequence of str
        Method order within a case.
    header : dict
        The case-independent part of the summary (scenario, bounds, campaign, execution).
    probability, confidence : float
        The levels of the confidence statistics (``[campaign] probability``, ``confidence``).

    Returns
    -------
    dict
        The summary written.
    """
    manifest = out_dir / MANIFEST
    index = scan(manifest, n_cases=len(cases))
    order = sorted(index)
    bounds = header["bounds"]
    stats = {m: MethodStats() for m in methods}
    columns: dict[str, None] = {}
    rank = {m: i for i, m in enumerate(methods)}
    expect = (header.get("scenario", {}).get("settings") or {}).get("expect") or {}

    def records() -> Iterator[tuple[int, list[dict[str, Any]]]]:
        with open(manifest, "rb") as fh:
            for case_id in order:
                rec = read_record(fh, index[case_id])
                rows = sorted(rec["rows"], key=lambda r: rank.get(r["method"], len(rank)))
                # judged again here: one verdict, whatever code wrote the manifest line
                yield (
                    case_id,
                    [
                        record_expectation(
                            judged_row(r, bounds),
                            r.get("expect") or expect.get(r["method"], "within"),
                        )
                        for r in rows
                    ],
                )

    if order:
        for case_id, rows in records():  # pass 1: columns and statistics
            for row in rows:
                stats.setdefault(row["method"], MethodStats()).add(case_id, row, bounds)
                columns.update(dict.fromkeys(k for k in flatten(row) if k != "method"))
    head = ["case_id", "seed", *cases.keys, "method", *columns]

    def table() -> Iterator[list[Any]]:  # pass 2: the table, one case at a time
        for case_id, rows in records():
            drawn = [repr(float(v)) for v in cases.values[case_id]]
            for row in rows:
                flat = flatten(row)
                yield [case_id, int(cases.seeds[case_id]), *drawn, row["method"]] + [
                    flat.get(k) for k in columns
                ]

    write_results_csv(out_dir / RESULTS, head, table() if order else ())
    summary = dict(header)
    summary["n_cases"] = len(cases)
    summary["n_cases_done"] = len(order)
    summary["complete"] = len(order) == len(cases)
    summary["methods"] = {m: s.summary(probability, confidence) for m, s in stats.items()}
    write_summary(out_dir, summary)
    return summary


# --------------------------------------------------------------------------------------------
# The driver
# --------------------------------------------------------------------------------------------


def _campaign_settings(scenario: Scenario, cases: CaseTable, methods: Sequence[str]) -> dict:
    c = scenario.campaign
    return {
        "sampler": c.sampler,
        "samples": len(cases),
        "seed": c.seed,
        "methods": list(methods),
        "timeout_s": c.timeout_s,
        "dispersions": {d.key: d.to_file() for d in c.dispersions},
        "case_seed": "numpy SeedSequence([seed, case_id]).generate_state(1)[0]",
    }


def _prepare_dir(
    out: Path, settings: dict, cases_csv: str, resume: bool, overwrite: bool, n: int
) -> None:
    if out.exists() and not out.is_dir():
        raise CampaignError(f"{out}: not a directory (--out names the campaign directory)")
    manifest = out / MANIFEST
    started = manifest.is_file() and manifest.stat().st_size > 0
    if started and not (resume or overwrite):
        raise CampaignError(
            f"{manifest}: a campaign is already there "
            f"({len(scan(manifest, n_cases=n))} cases "
            "done); pass --resume to continue it or --overwrite to start again"
        )
    if overwrite:
        for name in (MANIFEST, RESULTS, SUMMARY, CASES, SETTINGS):
            (out / name).unlink(missing_ok=True)
        hist = out / HISTORIES
        if hist.is_dir():
            for f in hist.glob("case_*.csv"):
                f.unlink()
    elif resume and (out / SETTINGS).is_file():
        try:
            stored = json.loads((out / SETTINGS).read_text())
        except ValueError as exc:
            raise CampaignError(f"{out / SETTINGS}: not valid JSON: {exc}") from None
        mine = json.loads(json.dumps(_jsonable(settings)))
        if stored != mine:
            key = first_difference(stored, mine)
            raise CampaignError(
                f"{out / SETTINGS}: {key}: the scenario or campaign differs from the one this "
                "campaign started with; use another --out, or --overwrite"
            )
        if (out / CASES).is_file() and (out / CASES).read_text() != cases_csv:
            raise CampaignError(f"{out / CASES}: the case table differs; use another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CampaignError(f"{out}: cannot create the campaign directory: {exc}") from None
    write_json(out / SETTINGS, settings)
    atomic_write_text(out / CASES, cases_csv)


def run_campaign(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    samples: int | None = None,
    methods: Sequence[str] | None = None,
    executor: str = "process",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    overwrite: bool = False,
    save_histories: bool = False,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Run a campaign and write its directory (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        The base scenario with its ``[campaign]`` table.
    out_dir : str or pathlib.Path
        The campaign directory.
    samples : int, optional
        Overrides ``[campaign] samples``.
    methods : sequence of str, optional
        Overrides ``[campaign] methods`` (which default to the scenario's ``methods``).
    executor : str
        ``"serial"``, ``"process"`` (default) or ``"dask"``.
    workers : int, optional
        Worker processes (default: one per core).
    scheduler : str, optional
        Dask scheduler address; without it ``dask`` starts a ``LocalCluster``.
    resume : bool
        Run only the cases missing from the manifest of an existing campaign.
    overwrite : bool
        Discard an existing campaign in `out_dir` and start again.
    save_histories : bool
        Write each case's time histories under ``histories/``.
    progress : callable, optional
        ``progress(done, failed, total)``, after the start and after each case.

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Raises
    ------
    HarnessError
        An existing campaign without `resume`/`overwrite`, changed settings on resume, a
        drawn value outside its key's range, or an executor that cannot start.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    methods = tuple(methods or scenario.campaign.methods or scenario.methods)
    pool = make_executor(executor, workers, scheduler)
    pool.start()  # a process pool's forkserver warms up while the cases are drawn
    if samples is not None and scenario.campaign.sampler == "corners":
        log.warning("%s: the corners sampler ignores --samples", scenario.path)
    cases = build_cases(scenario, samples)
    base = scenario.to_dict()
    settings = {
        "scenario": base,
        # The file itself, however it was named (relative, absolute, from another directory).
        "path": str(Path(scenario.path).resolve()),
        "campaign": _campaign_settings(scenario, cases, methods),
    }
    cases_csv = cases.to_csv()
    _prepare_dir(out, settings, cases_csv, resume, overwrite, len(cases))
    manifest = out / MANIFEST
    done = scan(manifest, repair=True, n_cases=len(cases))
    todo = [i for i in cases.case_ids.tolist() if i not in done]
    cores = os.cpu_count() or 1
    if workers is not None and workers > cores and not scheduler:
        log.warning("--workers %d is more than the %d cores of this machine", workers, cores)
    if todo and pool.workers > len(todo) and not scheduler:
        log.info("%d workers capped at the %d cases to run", pool.workers, len(todo))
        pool.workers = len(todo)
    n_failed = 0
    if done:
        with open(manifest, "rb") as fh:
            for i in done:
                n_failed += any(r["status"] != "ok" for r in read_record(fh, done[i])["rows"])
    hist = out / HISTORIES if save_histories else None
    if hist is not None:
        hist.mkdir(exist_ok=True)
    t_setup = time.perf_counter() - t_start
    log.info("%s: %d cases, %d to run on %s", scenario.name, len(cases), len(todo), pool.name)

    dispatch_s = 0.0

    def tasks() -> Iterator[dict[str, Any]]:
        nonlocal dispatch_s
        for i in todo:
            tic = time.perf_counter()
            seed = int(cases.seeds[i])
            task = {
                "case_id": i,
                "seed": seed,
                "path": str(scenario.path),
                "scenario": case_scenario_dict(base, cases.row(i), seed),
                "methods": list(methods),
                "timeout_s": scenario.campaign.timeout_s,
                "histories": str(hist) if hist is not None else None,
                "bounds": header["bounds"],
            }
            dispatch_s += time.perf_counter() - tic
            yield task

    n_done = len(done)
    if progress is not None:
        progress(n_done, n_failed, len(cases))
    manifest_s = 0.0
    first_result_s = None  # the pool's start-up: worker processes and their first case
    t_run = time.perf_counter()
    header = summary_header(scenario)
    header.pop("runs", None)
    header["kind"] = "campaign"
    header["bounds"] = bounds_dict(scenario.bounds)
    header["campaign"] = settings["campaign"]
    complete = False
    try:
        with open(manifest, "a") as fh:
            for task, result in pool.run(run_case, tasks()):
                tic = time.perf_counter()
                if first_result_s is None:
                    first_result_s = tic - t_run
                if isinstance(result, BaseException):
                    result = failed_record(task, result, methods, header["bounds"])
                append(fh, result)
                manifest_s += time.perf_counter() - tic
                n_done += 1
                n_failed += any(r["status"] != "ok" for r in result["rows"])
                if progress is not None:
                    progress(n_done, n_failed, len(cases))
        complete = True
    finally:
        t_end = time.perf_counter()
        run_s = t_end - t_run
        wall = t_end - t_start
        n_run = n_done - len(done)
        header["wall_s"] = wall
        header["cases_per_s"] = n_run / wall if wall > 0 else None
        header["execution"] = {
            "executor": pool.name,
            "workers": pool.workers,
            "scheduler": scheduler,
            "cases_run": n_run,
            "cases_resumed": len(done),
            "interrupted": not complete,
            "setup_s": t_setup,
            "run_s": run_s,
            "dispatch_s": dispatch_s,
            "manifest_s": manifest_s,
            "first_result_s": first_result_s,
        }
        tic = time.perf_counter()
        summary = rebuild(
            out,
            cases,
            methods,
            header,
            probability=scenario.campaign.probability,
            confidence=scenario.campaign.confidence,
        )
        rebuild_s = time.perf_counter() - tic
        overhead = t_setup + dispatch_s + manifest_s + rebuild_s
        header["wall_s"] = wall + rebuild_s
        header["cases_per_s"] = n_run / header["wall_s"] if header["wall_s"] > 0 else None
        header["execution"]["rebuild_s"] = rebuild_s
        header["execution"]["overhead_s"] = overhead
        header["execution"]["overhead_fraction"] = overhead / header["wall_s"]
        summary.update(header)
        write_summary(out, summary)
    return summary


def discard_empty(out: Path) -> None:
    """Remove a campaign directory in which no case finished (the caller created it)."""
    for name in (MANIFEST, RESULTS, SUMMARY, CASES, SETTINGS):
        (out / name).unlink(missing_ok=True)
    for sub in (out / HISTORIES, out):
        try:
            sub.rmdir()
        except OSError:
            pass  # not empty, or absent: keep what is not ours


def format_campaign(summary: dict[str, Any]) -> str:
    """A per-method table of a campaign summary: counts, worst cases and 95th percentiles."""
    b = summary["bounds"]
    lines = [
        f"{summary['scenario']['name']}: {summary['n_cases_done']}/{summary['n_cases']} cases, "
        f"{summary['campaign']['sampler']} sampler, seed {summary['campaign']['seed']}",
        f"bounds: |dh| <= {b['dh_m']:g} m, |dv| <= {b['dv_mps']:g} m/s, "
        f"|dgamma| <= {b['dgamma_deg']:g} deg, q <= {b['q_max_kpa']:g} kPa",
    ]
    head = (
        f"{'method':24s} {'ok':>6s} {'failed':>6s} {'within':>6s} {'max|dh|':>9s} "
        f"{'max|dv|':>9s} {'max|dg|':>9s} {'q_max':>9s} {'p95|dh|':>9s} {'p95|dv|':>9s} "
        f"{'p95|dg|':>9s}  expect"
    )
    lines += [head, "-" * len(head)]
    expect = (summary.get("scenario", {}).get("settings") or {}).get("expect") or {}

    def f(x: Any, digits: int = 2) -> str:
        return f"{x:9.{digits}f}" if isinstance(x, int | float) else f"{'n/a':>9s}"

    for method, s in summary["methods"].items():
        m, p = s["max_abs"], s["percentiles"]["p95"]
        lines.append(
            f"{method:24s} {s['n_ok']:6d} {s['n_failed']:6d} {s['n_within_bounds']:6d} "
            f"{f(m['dh_m'])} {f(m['dv_mps'])} {f(m['dgamma_deg'], 4)} {f(s['q_max_kpa'])} "
            f"{f(p['dh_m'])} {f(p['dv_mps'])} {f(p['dgamma_deg'], 4)}  "
            f"{expect.get(method, 'within')}"
        )
    lines.append("")
    lines += [confidence_text(method, s) for method, s in summary["methods"].items()]
    ex = summary["execution"]
    lines.append(
        f"\nwall {summary['wall_s']:.1f} s on {ex['executor']} x{ex['workers']}: "
        f"{ex['cases_run']} cases run ({summary['cases_per_s'] or 0:.2f}/s), "
        f"overhead {100 * ex['overhead_fraction']:.1f} %"
    )
    return "\n".join(lines)
