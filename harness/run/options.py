"""How a campaign or study is executed: one frozen dataclass, passed through unchanged.

:class:`ExecutionOptions` gathers what decides *where and how* cases run, as opposed to *what*
they fly (the scenario): the executor and its workers, a Dask scheduler, resume, the progress
callback, an override of the case timeout and the batch size of a task. The CLI builds one from
its flags; :func:`harness.run.campaign.run_campaign` and :class:`harness.studies.engine.Evaluator`
take it as ``options``.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from harness.errors import HarnessError
from harness.run.executors import EXECUTORS, make_executor

__all__ = ["ExecutionOptions", "Progress", "process_started_s"]

#: Progress callback. A campaign calls ``progress(done, failed, total)`` after the start and
#: after each case; a study calls ``progress(evaluations_run, evaluations_failed)`` after each
#: evaluation that ran.
Progress = Callable[..., None]


@dataclass(frozen=True, kw_only=True)
class ExecutionOptions:
    """Where and how the cases of a campaign or study run.

    Attributes
    ----------
    executor : str
        ``"serial"``, ``"process"`` (default) or ``"dask"``
        (:data:`harness.run.executors.EXECUTORS`).
    workers : int, optional
        Worker processes (default: one per core); ignored with a `scheduler`.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); only with ``dask``.
    resume : bool
        Continue the campaign or study already in the output folder.
    progress : callable, optional
        See :data:`Progress`.
    timeout_s : float, optional
        Overrides the scenario's ``[campaign] timeout_s`` (the wall-time limit of one case); a
        campaign records the value it used, so a resume must give the same.
    batch : int, optional
        Cases per executor task of a campaign (default: sized from the measured case time,
        about a second of flying per task; the serial executor runs one). Results, the
        manifest and resume stay per case. A study sends its evaluations one a task (a
        search waits on each batch it asks for).
    started_s : float, optional
        ``time.perf_counter()`` at the start of the command that runs the campaign (the CLI
        gives :func:`process_started_s`): the campaign's wall and its overhead then count the
        interpreter's start, the imports, the scenario and the preflight too (``execution.
        startup_s``). Default: the call of ``run_campaign``.

    Raises
    ------
    HarnessError
        On construction, for an unknown executor, ``workers < 1``, a scheduler without
        ``dask``, ``timeout_s <= 0`` or ``batch < 1`` (one line naming the flag).
    """

    executor: str = "process"
    workers: int | None = None
    scheduler: str | None = None
    resume: bool = False
    progress: Progress | None = None
    timeout_s: float | None = None
    batch: int | None = None
    started_s: float | None = None

    def __post_init__(self) -> None:
        if self.executor not in EXECUTORS:
            raise HarnessError(
                f"--executor: expected one of {', '.join(EXECUTORS)}, got {self.executor!r}"
            )
        if self.scheduler and self.executor != "dask":
            raise HarnessError(f"--scheduler: only with --executor dask, not {self.executor!r}")
        _check_int("--workers", self.workers)
        _check_int("--batch", self.batch)
        if self.timeout_s is not None and not (
            isinstance(self.timeout_s, int | float) and self.timeout_s > 0
        ):
            raise HarnessError(f"--timeout: expected a number of seconds > 0, got {self.timeout_s}")

    def make_executor(self) -> Any:
        """The executor these options name (see :func:`harness.run.executors.make_executor`)."""
        return make_executor(self.executor, self.workers, self.scheduler)


def _check_int(flag: str, value: object) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise HarnessError(f"{flag}: expected an integer >= 1, got {value}")


def process_started_s() -> float | None:
    """When this process started, on the ``time.perf_counter()`` clock (None if unknown).

    Read from ``/proc/self/stat`` (Linux; to the kernel's clock tick, 10 ms): what a user
    waiting for a command waits from, the interpreter's own start-up included.
    """
    if not sys.platform.startswith("linux"):
        return None
    try:
        with open("/proc/self/stat", "rb") as fh:
            stat = fh.read().decode()
        # the fields after the command name (which may hold spaces) in parentheses
        start_ticks = int(stat[stat.rindex(")") + 2 :].split()[19])
        age_s = time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    if not 0.0 <= age_s < 86400.0:
        return None
    return time.perf_counter() - age_s
