"""Evaluations of the verification studies (margin, falsify, sensitivity) on the campaign engine.

A study is a search that asks for batches of *evaluations*: one method flown on the base
scenario with some dotted keys set (file units) and a given noise seed. Each evaluation is a
case of the campaign engine (:func:`harness.run.campaign.run_case`), run by any executor, and
recorded as one fsync'd line of ``DIR/manifest.jsonl`` as it ends, with its identity (``key``)
beside the engine's record. A study directory also holds ``study.json``, the settings the study
started with; ``--resume`` must match them (the scenario by its content and its resolved file,
as a campaign compares it: the same file named by another path resumes).

Every evaluation is checked by :class:`harness.studies.domain.Domain` before it is queued (the
whole substituted scenario, as ``harness validate`` checks a file), and a run whose reason is an
input error stops the study with that error (exit 2): an input error is never recorded as a
failure of the law. Every study states its evaluation count before it starts, and refuses more
than :data:`~harness.config.dispersions.MAX_CASES` (:func:`check_size`), as a campaign does.

Searches are generators (:data:`Search`): they yield a list of :class:`Evaluation` and receive
the list of :class:`Outcome`, in the same order, until they return their result.
:meth:`Evaluator.drive` runs several searches side by side and pools their requests, so one
study keeps every worker busy. An evaluation already in the manifest is not run again; since a
search is deterministic given its outcomes, and an evaluation's seed is part of its identity,
a study resumed after ``kill -9`` replays the same requests and ends with the same results.

The executor's pool lives for the whole study: the task stream handed to it yields ``None``
while every queued evaluation is in flight and the searches wait for them (the executors'
``fill`` stops on it and asks again after the next result).
"""

from __future__ import annotations

import json
import logging
from collections import deque
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.config.dispersions import MAX_CASES, WARN_CASES
from harness.config.scenario import Scenario
from harness.errors import HarnessError
from harness.results.contract import TERMINAL, robustness
from harness.results.io import jsonable, write_json
from harness.results.verdict import (
    check_requirement_ids,
    requirement_robustness,
    requirement_set,
)
from harness.run.campaign import case_scenario_dict, run_case
from harness.run.case import absolute_paths
from harness.run.executors import SerialExecutor
from harness.run.manifest import (
    MANIFEST,
    append,
    failed_record,
    first_difference,
    read_record,
    scan,
)
from harness.run.options import ExecutionOptions
from harness.studies.domain import Domain, input_error
from harness.studies.numbers import near_bound

__all__ = [
    "open_study",
    "OUTPUTS",
    "Evaluation",
    "Evaluator",
    "Outcome",
    "Search",
    "StudyError",
    "box_ends",
    "check_size",
    "law_under_test",
    "output_values",
    "runnable_scenario",
    "study_exit_code",
]

log = logging.getLogger(__name__)

SETTINGS = "study.json"

#: The outputs a study reads from a run (the summary's names; terminal errors as |x|).
OUTPUTS: tuple[str, ...] = ("dh_m", "dv_mps", "dgamma_deg", "q_max_kpa", "robustness")


class StudyError(HarnessError):
    """A study that cannot start: bad arguments, a study already in DIR, changed settings."""


@dataclass(frozen=True)
class Evaluation:
    """One method flown on the base scenario with `values` set and noise seed `seed`.

    Attributes
    ----------
    values : tuple of (str, float or str)
        Dotted scenario keys and their values (file units), sorted by key.
    seed : int
        The run's top-level ``seed`` (sensor noise, turbulence).
    method : str
        The guidance method.
    """

    values: tuple[tuple[str, float | str], ...]
    seed: int
    method: str

    @classmethod
    def of(cls, values: Mapping[str, float | str], seed: int, method: str) -> Evaluation:
        """Build one from a dict of values (numbers, or strings for choice keys)."""
        vals = ((k, v if isinstance(v, str) else float(v)) for k, v in values.items())
        return cls(tuple(sorted(vals)), int(seed), method)

    @property
    def key(self) -> str:
        """The identity of the evaluation (floats written to round-trip exactly)."""
        vals = ",".join(f"{k}={v if isinstance(v, str) else float(v)!r}" for k, v in self.values)
        return f"{self.method}|{self.seed}|{vals}"


@dataclass(frozen=True)
class Outcome:
    """What a study reads from one evaluation.

    Attributes
    ----------
    evaluation : Evaluation
    row : dict
        The run summary of the method (the engine's row).
    robustness : float
        :func:`harness.results.contract.robustness` of the row against the case's bounds.
    binding : str
        The term that sets it (``"failed"`` for a failed run).
    bounds : dict, optional
        The bounds it was judged against (file units), for the reason's numbers.
    """

    evaluation: Evaluation
    row: dict[str, Any] = field(repr=False)
    robustness: float
    binding: str
    bounds: dict[str, float] | None = field(default=None, repr=False)

    @property
    def passed(self) -> bool:
        """Within Table 1: an ok run of robustness >= 0."""
        return self.row.get("status") == "ok" and self.robustness >= 0.0

    @property
    def reason(self) -> str:
        """Why it fails: the run's reason, else the binding term and its value."""
        if self.row.get("status") != "ok":
            return str(self.row.get("reason") or "failed")
        if self.passed:
            return ""
        b = self.binding
        if b not in TERMINAL and b != "q_max_kpa" and not b.startswith("commanded."):
            entry = (self.row.get("requirements") or {}).get(b, {})
            r = entry.get("robustness", self.robustness)
            return f"requirement {b}: robustness {r:.4g} < 0 (seed {self.evaluation.seed})"
        if b.startswith("commanded."):
            n = self.row["violations"]["commanded"][b.split(".", 1)[1]]
            return f"{n} commanded {b.split('.', 1)[1]} violation(s)"
        x = self.row["q_max_kpa"] if b == "q_max_kpa" else self.row["terminal"][b]
        bound = (self.bounds or {}).get(b)
        if isinstance(x, int | float) and isinstance(bound, int | float):
            name, v = (b, float(x)) if b == "q_max_kpa" else (f"|{b}|", abs(float(x)))
            return f"{name} = {near_bound(v, bound)} > {bound:g} (seed {self.evaluation.seed})"
        return f"{b} = {x:.6g} outside its bound (seed {self.evaluation.seed})"


#: A search: yields batches of evaluations, receives their outcomes, returns its result.
Search = Generator[list[Evaluation], list[Outcome], Any]


def output_values(outcome: Outcome) -> dict[str, float]:
    """The :data:`OUTPUTS` of one outcome (NaN for a failed run, except robustness)."""
    row = outcome.row
    ok = row.get("status") == "ok"
    nan = float("nan")
    out = {
        k: abs(float(row["terminal"][k])) if ok else nan for k in ("dh_m", "dv_mps", "dgamma_deg")
    }
    out["q_max_kpa"] = float(row["q_max_kpa"]) if ok else nan
    out["robustness"] = outcome.robustness
    return out


def law_under_test(scenario: Scenario, method: str | None = None) -> str:
    """The one method a study flies.

    `method` if given, else ``proposed`` if the scenario runs it, else its first method.
    """
    return method or ("proposed" if "proposed" in scenario.methods else scenario.methods[0])


def check_size(scenario: Scenario, what: str, n: int, how: str) -> str:
    """Refuse a study of more than ``MAX_CASES`` evaluations; warn above ``WARN_CASES``.

    Called with the count computed from the arguments, before anything is drawn or allocated.

    Parameters
    ----------
    scenario : Scenario
        For the file name in the message.
    what : str
        The study (``"margin"``).
    n : int
        Its evaluations (an upper bound where the search can stop early).
    how : str
        How `n` is made up, for the message (``"2 axes x 1 method x 3 seeds x <= 12 values"``).

    Returns
    -------
    str
        The one-line statement of the count, to show before the study starts.

    Raises
    ------
    StudyError
        More than ``MAX_CASES`` evaluations.
    """
    text = f"{what}: {how} = {n} evaluations"
    if n > MAX_CASES:
        raise StudyError(
            f"{scenario.path}: {text}, more than the {MAX_CASES} a study accepts (as a campaign); "
            "fewer seeds, samples, budget or axes, or a coarser tolerance"
        )
    if n > WARN_CASES:
        log.warning("%s: %s (more than %d): this will take long", scenario.path, text, WARN_CASES)
    return text


def study_exit_code(doc: Mapping[str, Any]) -> int:
    """The exit code of a finished study: 0 every expectation met, 1 not met.

    A falsification fails (1) when it found a case outside Table 1 for a law expected
    within it (``expectation_met`` false); margins and sensitivities measure, and exit 0.
    """
    return 0 if doc.get("expectation_met", True) else 1


def box_ends(scenario: Scenario) -> dict[str, tuple[float, float]]:
    """The ``[campaign.dispersions]`` box: per key its range ends (a normal: mean -/+ 3 std)."""
    return {d.key: tuple(float(x) for x in d.ends()) for d in scenario.campaign.dispersions}


def _bounds_of(base_bounds: Mapping[str, float], values: Mapping[str, float]) -> dict:
    bounds = dict(base_bounds)
    for key, value in values.items():
        if key.startswith("bounds."):
            bounds[key.split(".", 1)[1]] = value
    return bounds


def open_study(
    scenario: Scenario,
    out_dir: str | Path,
    settings: dict[str, Any],
    *,
    domain: Any,
    options: Any,
    count: str,
    notices: Sequence[str] = (),
    last_digit: bool,
    requirements: Sequence[str] | None,
    announce: Callable[[str], None] | None,
    logger: logging.Logger,
) -> Evaluator:
    """The one start of every study: its evaluator, then what it will fly and its notices.

    `settings` gains ``last_digit`` and ``requirements`` (stored in ``study.json``, compared on
    a resume). The evaluation count is said after the preflight and the directory (an error
    stays the only line), then each notice (a clipped box or axis); both go to `announce`, or
    to the study's `logger` (info, warning).
    """
    settings = {
        **settings,
        "last_digit": last_digit,
        "requirements": list(requirements) if requirements else None,
    }
    ev = Evaluator(scenario, out_dir, settings, options=options, domain=domain)
    (announce or logger.info)(count)
    for line in notices:
        (announce or logger.warning)(line)
    return ev


class Evaluator:
    """Run the evaluations of one study in directory `out`, through the campaign engine.

    Parameters
    ----------
    scenario : Scenario
        The base scenario.
    out : str or pathlib.Path
        The study directory.
    settings : dict
        The study's own settings (kind, methods, budget, ...), stored in ``study.json``
        beside the base scenario; a resumed study must have the same.
    options : ExecutionOptions, optional
        Executor, workers and scheduler as for ``harness campaign``; ``resume`` continues
        the study in `out` (its finished evaluations are not run again); ``progress`` is
        called as ``progress(evaluations_run, evaluations_failed)`` after each evaluation
        that ran; ``timeout_s`` overrides ``[campaign] timeout_s``. Default
        ``ExecutionOptions()``.
    domain : harness.studies.domain.Domain, optional
        The check every evaluation passes before it is queued (default: built from
        `scenario`).

    Raises
    ------
    StudyError
        A study already in `out` without `resume`, or other settings on resume.
    ScenarioError
        The base scenario fails a run's preflight (its reference, its aircraft).
    """

    def __init__(
        self,
        scenario: Scenario,
        out: str | Path,
        settings: dict[str, Any],
        *,
        options: ExecutionOptions | None = None,
        domain: Domain | None = None,
    ) -> None:
        options = options or ExecutionOptions()
        self.scenario = scenario
        self.domain = domain if domain is not None else Domain(scenario)
        self.out = Path(out)
        self.base = scenario.to_dict()
        self.bounds = self.base["bounds"]
        self.pool = options.make_executor()
        self.progress = options.progress
        self.timeout_s = options.timeout_s or scenario.campaign.timeout_s
        self.n_run = 0
        self.n_failed = 0
        self.n_cached = 0
        # The file itself, however it was named (relative, absolute, from another folder): a
        # resume compares content and file, as a campaign does, never the path string.
        self.path = str(Path(scenario.path).resolve())
        self.requirement_set = requirement_set(
            self.bounds, scenario.plant.type, scenario.requirements
        )
        try:
            self.requirement_ids = check_requirement_ids(
                settings.get("requirements") or (), self.requirement_set
            )
        except ValueError as exc:
            raise StudyError(f"--requirement: {exc}") from None
        # what a value must hold, named in the study's JSON
        used = self.requirement_ids or tuple(
            r.id for r in self.requirement_set if r.enabled and r.severity == "fail"
        )
        self.settings = {
            "requirement_set": list(used),
            "scenario": self.base,
            "path": self.path,
            "timeout_s": self.timeout_s,
            **settings,
        }
        self._prepare(options.resume)
        self.pool.start()  # a process pool's forkserver warms up while the manifest is read
        # what a task carries, resolved here: a worker may run in another folder
        self._path = str(Path(scenario.path).resolve())
        self._portable = absolute_paths(scenario.to_dict(), scenario.directory)
        self._cache: dict[str, dict[str, Any]] = {}
        self._next_id = 0
        manifest = self.out / MANIFEST
        index = scan(manifest, repair=True)
        if index:
            with open(manifest, "rb") as fh:
                for case_id in sorted(index):
                    rec = read_record(fh, index[case_id])
                    self._cache[rec["key"]] = rec["rows"][0]
            self._next_id = max(index) + 1

    def _prepare(self, resume: bool) -> None:
        out = self.out
        if out.exists() and not out.is_dir():
            raise StudyError(f"{out}: not a directory (--out names the study directory)")
        manifest = out / MANIFEST
        if manifest.is_file() and manifest.stat().st_size > 0 and not resume:
            raise StudyError(
                f"{manifest}: a study is already there; pass --resume to continue it, or "
                "use another --out"
            )
        mine = json.loads(json.dumps(jsonable(self.settings)))
        if resume and (out / SETTINGS).is_file():
            try:
                stored = json.loads((out / SETTINGS).read_text())
            except ValueError as exc:
                raise StudyError(f"{out / SETTINGS}: not valid JSON: {exc}") from None
            if stored != mine:
                raise StudyError(
                    f"{out / SETTINGS}: {first_difference(stored, mine)}: the scenario or the "
                    "study settings differ from the ones this study started with; use another "
                    "--out"
                )
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StudyError(f"{out}: cannot create the study directory: {exc}") from None
        write_json(out / SETTINGS, mine)

    # ----------------------------------------------------------------------------------------

    @property
    def n_evaluations(self) -> int:
        """Distinct evaluations recorded in the study (run now or before a resume)."""
        return len(self._cache)

    def _key(self, ev: Evaluation) -> str:
        """The record key: `ev` without the values equal to the base scenario's.

        So the scenario's own point is one evaluation, whichever axis asks for it.
        """
        kept = tuple((k, v) for k, v in ev.values if self._base_value(k) != v)
        return Evaluation(kept, ev.seed, ev.method).key

    def _base_value(self, dotted: str) -> Any:
        data: Any = self.base
        for part in dotted.split("."):
            if not isinstance(data, dict) or part not in data:
                return None
            data = data[part]
        return data

    def _outcome(self, ev: Evaluation, row: dict[str, Any]) -> Outcome:
        bounds = _bounds_of(self.bounds, dict(ev.values))
        if self.requirement_ids:  # --requirement: the limit state of those requirements alone
            r, binding = requirement_robustness(row, self.requirement_ids)
        elif "requirements" in row and row.get("status") == "ok":
            # the run's own judgement: every fail-severity requirement of its set (on the
            # default set, robustness(row, bounds) to the bit)
            r, binding = float(row["robustness"]), str(row["binding"])
        else:
            r, binding = robustness(row, bounds)
        return Outcome(ev, row, r, binding, bounds)

    def _task(self, ev: Evaluation, case_id: int) -> dict[str, Any]:
        return {
            "case_id": case_id,
            "seed": ev.seed,
            "path": self.path,
            "scenario": case_scenario_dict(self._portable, dict(ev.values), ev.seed),
            "methods": [ev.method],
            "timeout_s": self.timeout_s,
            "histories": None,
            "key": self._key(ev),
        }

    def evaluate(self, batch: Sequence[Evaluation]) -> list[Outcome]:
        """Outcomes of one batch, in order (a single search's convenience)."""

        def one() -> Search:
            return (yield list(batch))

        return self.drive([one()])[0]

    def _record(self, fh: Any, task: dict[str, Any], result: Any) -> None:
        """Record one finished evaluation; an input error raises instead (never recorded)."""
        if isinstance(result, BaseException):
            result = failed_record(task, result, task["methods"][:1])
        row = result["rows"][0]
        if row.get("status") != "ok" and input_error(row.get("reason")):
            raise StudyError(
                f"{self.scenario.path}: evaluation {task['key']}: the run could not be "
                f"built: {row.get('reason')}; an input error, not a failure of the law"
            )
        result["key"] = task["key"]
        append(fh, result)
        self._cache[task["key"]] = json.loads(json.dumps(jsonable(row)))
        self.n_run += 1
        self.n_failed += row.get("status") != "ok"
        if self.progress is not None:
            self.progress(self.n_run, self.n_failed)

    def drive(self, searches: Sequence[Search]) -> list[Any]:
        """Run searches side by side until each returns; their results, in order.

        Every request of every search waiting for outcomes goes into one task stream, so the
        executor's workers stay busy across searches.
        """
        n = len(searches)
        results: list[Any] = [None] * n
        waiting: dict[int, list[Evaluation]] = {}
        queue: deque[Evaluation] = deque()
        queued: set[str] = set()

        def advance(i: int, send: list[Outcome] | None) -> None:
            """Step search i until it asks for something not yet evaluated, or returns."""
            while True:
                try:
                    request = searches[i].send(send)
                except StopIteration as stop:
                    results[i] = stop.value
                    waiting.pop(i, None)
                    return
                request = list(request)
                if all(self._key(ev) in self._cache for ev in request):
                    self.n_cached += len(request)
                    send = [self._outcome(ev, self._cache[self._key(ev)]) for ev in request]
                    continue
                waiting[i] = request
                for ev in request:
                    k = self._key(ev)
                    if k not in self._cache and k not in queued:
                        self.domain.require(dict(ev.values))  # before it flies
                        queued.add(k)
                        queue.append(ev)
                return

        def wake() -> None:
            for i in sorted(waiting):
                request = waiting[i]
                if all(self._key(ev) in self._cache for ev in request):
                    del waiting[i]
                    advance(i, [self._outcome(ev, self._cache[self._key(ev)]) for ev in request])

        for i in range(n):
            advance(i, None)
        if not waiting:
            return results

        serial = isinstance(self.pool, SerialExecutor)

        def tasks() -> Iterator[dict[str, Any] | None]:
            while True:
                if queue:
                    ev = queue.popleft()
                    task = self._task(ev, self._next_id)
                    self._next_id += 1
                    yield task
                elif waiting and not serial:
                    yield None  # everything queued is in flight: ask again after a result
                else:
                    return

        stream = self.pool.run(run_case, tasks())
        try:
            with open(self.out / MANIFEST, "a") as fh:
                for task, result in stream:
                    self._record(fh, task, result)
                    queued.discard(task["key"])
                    wake()  # may raise: a value refused before it flies
        finally:
            stream.close()  # the pool stops (an error above), or has stopped already
        if waiting:  # cannot happen unless an executor dropped a task
            raise StudyError(f"{self.out}: {len(waiting)} searches left waiting; run --resume")
        return results


def runnable_scenario(scenario: Scenario, values: Mapping[str, float], seed: int, methods) -> dict:
    """A scenario dict (file units) of one evaluation that ``harness run`` can fly anywhere.

    The base scenario with `values` set, the top-level `seed`, `methods`, no ``[margin]`` or
    ``[campaign]`` table (as ``harness case`` writes a case), and every file path made absolute
    (the scenario is written away from the base scenario's directory).
    """
    data = case_scenario_dict(scenario.to_dict(), dict(values), seed)
    data["methods"] = list(methods)
    data["name"] = f"{scenario.name}_worst"
    data.pop("margin", None)
    data.pop("campaign", None)  # one case: no box to draw (``harness validate`` would draw it)
    return absolute_paths(data, scenario.directory)
