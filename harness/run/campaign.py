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
get only plain data (the case's scenario dict, its file paths made absolute on the driver, so
that a worker in another folder or on another machine with the same files finds them) and
build the model, the reference and the plant themselves, caching the model and reference per
process.

An executor task is a batch of consecutive cases (:func:`run_batch`), sized from the measured
case time so that a task flies about a second (the first tasks carry one case each; ``--batch``
fixes the size; the serial executor runs one case a task). Each case is still its own manifest
line, its own failure and its own unit of resume. How the cases run is one
:class:`~harness.run.options.ExecutionOptions`.
"""

from __future__ import annotations

import copy
import csv
import ctypes
import io
import json
import logging
import os
import pickle
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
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
from harness.results.io import atomic_write_text, jsonable, write_json
from harness.run.header import summary_header
from harness.run.manifest import (
    MANIFEST,
    append_many,
    failed_record,
    first_difference,
    read_record,
    scan,
)
from harness.run.options import ExecutionOptions

__all__ = [
    "CampaignError",
    "CaseTable",
    "Progress",
    "absolute_paths",
    "build_cases",
    "case_scenario_dict",
    "batch_tasks",
    "case_task",
    "flatten",
    "rebuild",
    "run_batch",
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


#: The scenario keys that name files, relative to the scenario file's folder.
_PATH_KEYS = (("reference", "file"), ("plant", "aircraft"))


def absolute_paths(data: dict[str, Any], base_dir: Path) -> dict[str, Any]:
    """Make the file paths of a scenario dict absolute against `base_dir`, in place.

    A scenario flown away from its base scenario's folder (a case file, ``worst.toml``, a
    task on a Dask worker started elsewhere) then names the same reference and aircraft.
    """
    for table, key in _PATH_KEYS:
        value = data.get(table, {}).get(key)
        if isinstance(value, str) and value and not Path(value).is_absolute():
            data[table][key] = str((Path(base_dir) / value).resolve())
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


#: Test hook (environment variable): a folder. A case whose ``hold_<case_id>`` file exists
#: there writes ``started_<case_id>`` (its pid) and then waits for a shared lock on
#: ``hold_<case_id>``, which a test holds exclusively until it lets the case go: tests that
#: interrupt a campaign hold its workers at a known point instead of racing them.
HOLD_ENV = "HARNESS_TEST_HOLD"


def _hold(case_id: int) -> None:
    """Wait at the test gate of :data:`HOLD_ENV`, if one is set for this case."""
    folder = os.environ.get(HOLD_ENV)
    if not folder:
        return
    gate = Path(folder) / f"hold_{case_id}"
    if not gate.is_file():
        return
    import fcntl

    with open(gate, "rb") as fh:
        atomic_write_text(Path(folder) / f"started_{case_id}", f"{os.getpid()}\n")
        fcntl.flock(fh, fcntl.LOCK_SH)


#: Whether this process has flown a case (the first one may have to compile the core).
_FLOWN = False

#: The lock file, in the compiled core's cache folder, that the first case of a process holds
#: while the cache is empty: one process of a cluster compiles, the others then load.
COMPILE_LOCK = ".harness-compile.lock"


def _core_cache_is_empty() -> Path | None:
    """The core's cache folder if it holds no compiled kernel yet (else, or unknown: None)."""
    try:
        from guidance.core import plant

        folder = Path(plant.advance.stats.cache_path)
    except Exception:  # noqa: BLE001 - no numba cache to share (NUMBA_DISABLE_JIT): no lock
        return None
    # the truth plant's step, which every case calls (not a kernel called on import)
    if any(folder.glob("plant.advance-*.nbi")):
        return None
    return folder


class _CompileOnce:
    """Around the first case of a process: one process compiles an empty cache.

    While the core's cache is empty, one process compiles (holding :data:`COMPILE_LOCK` in
    the cache folder) and the others wait, then load what it wrote. Workers that share the
    cache folder (one checkout, or one ``NUMBA_CACHE_DIR`` on a shared file system) so
    compile once, not once each.
    """

    def __enter__(self) -> _CompileOnce:
        global _FLOWN
        self._fh = None
        if _FLOWN:
            return self
        _FLOWN = True
        folder = _core_cache_is_empty()
        if folder is None:
            return self
        import fcntl

        try:
            folder.mkdir(parents=True, exist_ok=True)
            self._fh = open(folder / COMPILE_LOCK, "ab")  # noqa: SIM115 - held to __exit__
            fcntl.flock(self._fh, fcntl.LOCK_EX)
        except OSError:  # a read-only cache: numba falls back to its own; no lock then
            self._fh = None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fh is not None:
            self._fh.close()  # releases the lock


def run_batch(batch: dict[str, Any]) -> list[dict[str, Any]]:
    """Run the cases of one executor task, one after another; their records, in order.

    Parameters
    ----------
    batch : dict
        ``portable`` (what every case shares, the base scenario once: see :func:`case_task`)
        and ``cases``: ``(case_id, seed, values)`` of each case (:func:`batch_tasks`).

    Returns
    -------
    list of dict
        One :func:`run_case` record per case. A case whose run raised (a bug outside the
        per-method isolation) is its own failed record; the batch's other cases still run.
    """
    records = []
    for task in batch_tasks(batch):
        try:
            records.append(run_case(task))
        except Exception as exc:  # noqa: BLE001 - one case's bug is that case's failure
            log.warning("case %s raised", task["case_id"], exc_info=True)
            records.append(failed_record(task, exc, task["methods"], task.get("bounds")))
    return records


class _Batcher:
    """How many cases the next executor task carries.

    A fixed size if one was given (``--batch``); otherwise sized from the measured case time
    so that a task flies about :attr:`TARGET_S` seconds (one case until a time is known), and
    never so large that the last tasks leave workers idle (at most the cases left over twice
    the workers).
    """

    TARGET_S = 1.0
    MAX = 1000

    def __init__(self, fixed: int | None) -> None:
        self.fixed = fixed
        self._times: list[float] = []
        self.largest = 0

    def observe(self, case_wall_s: float | None) -> None:
        """Record the wall time of one finished case (None: a case the executor lost)."""
        if case_wall_s is not None and case_wall_s > 0:
            self._times.append(float(case_wall_s))
            del self._times[:-64]

    def size(self, remaining: int, workers: int) -> int:
        """The size of the next task, with `remaining` cases not yet sent to `workers`."""
        if self.fixed is not None:
            n = self.fixed
        elif not self._times:
            n = 1
        else:
            n = int(self.TARGET_S / float(np.median(self._times)))
            n = min(n, self.MAX, -(-remaining // (2 * max(1, workers))))
        n = max(1, min(n, remaining))
        self.largest = max(self.largest, n)
        return n


def run_case(task: dict[str, Any]) -> dict[str, Any]:
    """Run every method of one case; never raises for a failure of the case itself.

    Parameters
    ----------
    task : dict
        Plain data (:func:`case_task`): ``case_id``, ``seed``, ``path`` (the base scenario
        file, absolute), ``scenario`` (the case's scenario dict, file units, its file paths
        absolute), ``methods``, ``timeout_s``, ``histories`` (an absolute directory or None)
        and ``bounds``. Nothing in it depends on the worker's working folder.

    Returns
    -------
    dict
        ``case_id``, ``seed``, ``case_wall_s``, ``pid`` and ``rows``: one run-summary dict per
        method, in method order. A method that raised, or that the timeout cut short or never
        started, is a row with ``status = "failed"`` and the reason.
    """
    _hold(int(task["case_id"]))
    with _CompileOnce():
        return _run_case(task)


def _run_case(task: dict[str, Any]) -> dict[str, Any]:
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

    # Pass 1 reads, judges and flattens each case once, counts it into the statistics and
    # spools its flattened rows (pickled, exact) to an unnamed file beside the manifest; pass 2
    # writes the table from the spool, once every column is known.
    spool = tempfile.TemporaryFile(dir=out_dir)  # noqa: SIM115 - closed below
    try:
        for case_id, rows in records() if order else ():
            flats = []
            for row in rows:
                stats.setdefault(row["method"], MethodStats()).add(case_id, row, bounds)
                flat = flatten(row)
                columns.update(dict.fromkeys(k for k in flat if k != "method"))
                flats.append((row["method"], flat))
            pickle.dump((case_id, flats), spool, protocol=pickle.HIGHEST_PROTOCOL)
        head = ["case_id", "seed", *cases.keys, "method", *columns]
        spool.seek(0)

        def table() -> Iterator[list[Any]]:  # pass 2: the table, one case at a time
            for _ in order:
                case_id, flats = pickle.load(spool)
                drawn = [repr(float(v)) for v in cases.values[case_id]]
                for method, flat in flats:
                    yield [case_id, int(cases.seeds[case_id]), *drawn, method] + [
                        flat.get(k) for k in columns
                    ]

        write_results_csv(out_dir / RESULTS, head, table())
    finally:
        spool.close()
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


def _campaign_settings(
    scenario: Scenario, cases: CaseTable, methods: Sequence[str], timeout_s: float
) -> dict:
    c = scenario.campaign
    return {
        "sampler": c.sampler,
        "samples": len(cases),
        "seed": c.seed,
        "methods": list(methods),
        "timeout_s": timeout_s,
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
        mine = json.loads(json.dumps(jsonable(settings)))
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
    options: ExecutionOptions | None = None,
    samples: int | None = None,
    methods: Sequence[str] | None = None,
    overwrite: bool = False,
    save_histories: bool = False,
) -> dict[str, Any]:
    """Run a campaign and write its directory (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        The base scenario with its ``[campaign]`` table.
    out_dir : str or pathlib.Path
        The campaign directory.
    options : ExecutionOptions, optional
        Executor, workers, scheduler, resume, progress (``progress(done, failed, total)``,
        after the start and after each case), timeout and batch size; default
        ``ExecutionOptions()``: a process pool of one worker per core.
    samples : int, optional
        Overrides ``[campaign] samples``.
    methods : sequence of str, optional
        Overrides ``[campaign] methods`` (which default to the scenario's ``methods``).
    overwrite : bool
        Discard an existing campaign in `out_dir` and start again.
    save_histories : bool
        Write each case's time histories under ``histories/``.

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Raises
    ------
    HarnessError
        An existing campaign without resume/`overwrite`, changed settings on resume, a
        drawn value outside its key's range, or an executor that cannot start.
    """
    run = _set_up(
        scenario,
        Path(out_dir),
        options or ExecutionOptions(),
        samples=samples,
        methods=methods,
        overwrite=overwrite,
        save_histories=save_histories,
    )
    try:
        _loop(run)
        run.complete = True
    finally:
        summary = _finish(run)
    return summary


@dataclass
class _Run:
    """The state of one campaign's driver, from its set-up to its finish."""

    scenario: Scenario
    out: Path
    options: ExecutionOptions
    pool: Any
    cases: CaseTable
    methods: tuple[str, ...]
    settings: dict[str, Any]
    header: dict[str, Any]
    n_resumed: int  # the cases already in the manifest when the campaign started
    todo: np.ndarray  # the case ids to run, ascending (int64: 8 bytes a case)
    portable: dict[str, Any]  # what every task carries: paths resolved on this machine
    batcher: _Batcher
    t_start: float
    t_command: float  # the command's start (ExecutionOptions.started_s), <= t_start
    t_setup: float = 0.0
    t_run: float = 0.0
    case_wall_s: float = 0.0  # the summed wall time of the cases flown here
    n_done: int = 0
    n_failed: int = 0
    dispatch_s: float = 0.0
    manifest_s: float = 0.0
    first_result_s: float | None = None  # the pool's start-up: workers and their first case
    complete: bool = False

    @property
    def manifest(self) -> Path:
        return self.out / MANIFEST


def _set_up(
    scenario: Scenario,
    out: Path,
    options: ExecutionOptions,
    *,
    samples: int | None,
    methods: Sequence[str] | None,
    overwrite: bool,
    save_histories: bool,
) -> _Run:
    """Draw the cases, prepare the directory, read the manifest, start the pool."""
    t_start = time.perf_counter()
    pool = options.make_executor()
    pool.start()  # a process pool's forkserver warms up while the cases are drawn
    try:
        return _set_up_run(
            scenario, out, options, pool, t_start, samples, methods, overwrite, save_histories
        )
    except BaseException:
        close = getattr(pool, "close", None)  # a Dask connection the run will never take
        if close is not None:
            close()
        raise


def _set_up_run(
    scenario: Scenario,
    out: Path,
    options: ExecutionOptions,
    pool: Any,
    t_start: float,
    samples: int | None,
    methods: Sequence[str] | None,
    overwrite: bool,
    save_histories: bool,
) -> _Run:
    t_command = options.started_s if options.started_s is not None else t_start
    methods = tuple(methods or scenario.campaign.methods or scenario.methods)
    # The header's provenance (git, package versions) takes a few tenths of a second of
    # subprocesses and metadata look-ups: in a thread, while the cases are drawn.
    header_pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="campaign-header")
    header_future = header_pool.submit(summary_header, scenario)
    header_pool.shutdown(wait=False)
    if samples is not None and scenario.campaign.sampler == "corners":
        log.warning("%s: the corners sampler ignores --samples", scenario.path)
    cases = build_cases(scenario, samples)
    timeout_s = options.timeout_s or scenario.campaign.timeout_s
    settings = {
        "scenario": scenario.to_dict(),
        # The file itself, however it was named (relative, absolute, from another directory).
        "path": str(Path(scenario.path).resolve()),
        "campaign": _campaign_settings(scenario, cases, methods, timeout_s),
    }
    _prepare_dir(out, settings, cases.to_csv(), options.resume, overwrite, len(cases))
    done = scan(out / MANIFEST, repair=True, n_cases=len(cases))
    todo = np.array([i for i in cases.case_ids.tolist() if i not in done], dtype=np.int64)
    _cap_workers(pool, options, len(todo))
    hist = None
    if save_histories:
        hist = out / HISTORIES
        hist.mkdir(exist_ok=True)
    header = header_future.result()
    header.pop("runs", None)
    header["kind"] = "campaign"
    header["bounds"] = bounds_dict(scenario.bounds)
    header["campaign"] = settings["campaign"]
    run = _Run(
        scenario=scenario,
        out=out,
        options=options,
        pool=pool,
        cases=cases,
        methods=methods,
        settings=settings,
        header=header,
        n_resumed=len(done),
        todo=todo,
        portable=_portable(scenario, settings["path"], methods, timeout_s, hist, header),
        t_start=t_start,
        t_command=min(t_command, t_start),
        n_done=len(done),
        n_failed=_failed_in_manifest(out / MANIFEST, done),
        batcher=_Batcher(
            # the serial executor gains nothing from batches: a case a task unless asked
            options.batch if options.batch or pool.name != "serial" else 1
        ),
    )
    run.t_setup = time.perf_counter() - t_start
    log.info("%s: %d cases, %d to run on %s", scenario.name, len(cases), len(todo), pool.name)
    return run


def _cap_workers(pool: Any, options: ExecutionOptions, n_todo: int) -> None:
    """Warn about more workers than cores; start no more workers than cases to run."""
    cores = os.cpu_count() or 1
    if options.workers is not None and options.workers > cores and not options.scheduler:
        log.warning(
            "--workers %d is more than the %d cores of this machine", options.workers, cores
        )
    if n_todo and pool.workers > n_todo and not options.scheduler:
        log.info("%d workers capped at the %d cases to run", pool.workers, n_todo)
        pool.workers = n_todo


def _failed_in_manifest(manifest: Path, done: dict[int, int]) -> int:
    """How many of the recorded cases `done` have a row that is not ok."""
    n_failed = 0
    if done:
        with open(manifest, "rb") as fh:
            for i in done:
                n_failed += any(r["status"] != "ok" for r in read_record(fh, done[i])["rows"])
    return n_failed


def _portable(
    scenario: Scenario,
    path: str,
    methods: Sequence[str],
    timeout_s: float,
    hist: Path | None,
    header: dict[str, Any],
) -> dict[str, Any]:
    """What every task of the campaign carries, with each path resolved on this machine.

    A worker may run in another folder (a Dask worker started elsewhere): it must not resolve
    the scenario's relative paths, or the histories folder, against its own.
    """
    return {
        "path": path,
        "base": absolute_paths(scenario.to_dict(), scenario.directory),
        "methods": list(methods),
        "timeout_s": timeout_s,
        "histories": str(hist.resolve()) if hist is not None else None,
        "bounds": header["bounds"],
    }


def case_task(
    portable: dict[str, Any], case_id: int, seed: int, values: dict[str, float]
) -> dict[str, Any]:
    """The plain-data task of one case for :func:`run_case`.

    Parameters
    ----------
    portable : dict
        ``path`` (absolute), ``base`` (the base scenario, file units, absolute file paths),
        ``methods``, ``timeout_s``, ``histories`` (absolute or None) and ``bounds``.
    case_id, seed : int
        The case and its seed.
    values : dict
        The case's drawn values by dotted key.

    Returns
    -------
    dict
        The task (see :func:`run_case`).
    """
    task = {k: v for k, v in portable.items() if k != "base"}
    task["case_id"] = int(case_id)
    task["seed"] = int(seed)
    task["scenario"] = case_scenario_dict(portable["base"], values, seed)
    return task


def batch_tasks(batch: dict[str, Any]) -> Iterator[dict[str, Any]]:
    """The :func:`run_case` tasks of an executor task, each case's scenario built here.

    A batch carries the base scenario once and each case's drawn values, not a scenario a
    case: Dask keeps the last thousand messages of each connection, so a task of 39 full
    scenarios (about 10 kB each) grew a 10^5-case campaign's client by 11 kB a case.
    """
    portable = batch["portable"]
    for case_id, seed, values in batch["cases"]:
        yield case_task(portable, case_id, seed, values)


def _batches(run: _Run) -> Iterator[dict[str, Any]]:
    """The executor's tasks: batches of consecutive cases, each sized when it is sent."""
    todo = run.todo
    i = 0
    while i < len(todo):
        tic = time.perf_counter()
        size = run.batcher.size(len(todo) - i, run.pool.workers)
        cases = [(int(c), int(run.cases.seeds[c]), run.cases.row(c)) for c in todo[i : i + size]]
        i += size
        run.dispatch_s += time.perf_counter() - tic
        yield {"case_id": cases[0][0], "portable": run.portable, "cases": cases}


def _loop(run: _Run) -> None:
    """Send the cases to the pool; append each finished case to the manifest as it arrives."""
    if run.options.progress is not None:
        run.options.progress(run.n_done, run.n_failed, len(run.cases))
    run.t_run = time.perf_counter()
    bounds = run.header["bounds"]
    with open(run.manifest, "a") as fh:
        for task, result in run.pool.run(run_batch, _batches(run)):
            tic = time.perf_counter()
            if run.first_result_s is None:
                run.first_result_s = tic - run.t_run
            if isinstance(result, BaseException):
                # a record needs the case's id and seed, not its scenario rebuilt
                result = [
                    failed_record({"case_id": c, "seed": seed}, result, run.methods, bounds)
                    for c, seed, _ in task["cases"]
                ]
            append_many(fh, result)
            for record in result:
                run.batcher.observe(record.get("case_wall_s"))
                run.case_wall_s += float(record.get("case_wall_s") or 0.0)
                run.n_done += 1
                run.n_failed += any(r["status"] != "ok" for r in record["rows"])
                if run.options.progress is not None:
                    run.options.progress(run.n_done, run.n_failed, len(run.cases))
            run.manifest_s += time.perf_counter() - tic


def _finish(run: _Run) -> dict[str, Any]:
    """Record the execution figures; rebuild ``results.csv`` and ``summary.json``.

    Every second of the wall is in the figures: ``startup_s`` (before ``run_campaign``: the
    interpreter, imports, scenario and preflight, when the command gave its start),
    ``setup_s``, ``run_s`` (of which ``first_result_s`` is the pool's start-up: workers and
    their first task) and ``finish_s`` (rebuilding the table and the summary) add up to
    ``wall_s``. ``flying_s`` is the cases' summed wall time over the workers, the wall a pool
    that did nothing but fly would need; ``overhead_s = wall_s - flying_s`` and
    ``overhead_fraction = overhead_s / wall_s``.
    """
    header = run.header
    t_end = time.perf_counter()
    n_run = run.n_done - run.n_resumed
    header["execution"] = {
        "executor": run.pool.name,
        "workers": run.pool.workers,
        "scheduler": run.options.scheduler,
        "cases_run": n_run,
        "cases_resumed": run.n_resumed,
        "interrupted": not run.complete,
        "batch": run.batcher.largest,
        "startup_s": run.t_start - run.t_command,
        "setup_s": run.t_setup,
        "first_result_s": run.first_result_s,
        "run_s": t_end - run.t_run if run.t_run else 0.0,
        "dispatch_s": run.dispatch_s,
        "manifest_s": run.manifest_s,
    }
    tic = time.perf_counter()
    summary = rebuild(
        run.out,
        run.cases,
        run.methods,
        header,
        probability=run.scenario.campaign.probability,
        confidence=run.scenario.campaign.confidence,
    )
    finish_s = time.perf_counter() - tic
    ex = header["execution"]
    wall = time.perf_counter() - run.t_command
    flying = run.case_wall_s / max(1, run.pool.workers)
    header["wall_s"] = wall
    header["cases_per_s"] = n_run / wall if wall > 0 else None
    ex["finish_s"] = finish_s
    ex["rebuild_s"] = finish_s
    ex["wall_s"] = wall
    ex["flying_s"] = flying
    ex["overhead_s"] = wall - flying
    ex["overhead_fraction"] = (wall - flying) / wall if wall > 0 else 0.0
    summary.update(header)
    write_summary(run.out, summary)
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
