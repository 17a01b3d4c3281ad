"""Executors of a campaign: run a module-level function on plain-data tasks, in parallel.

Three executors share one method, ``run(fn, tasks)``, which yields ``(task, result)`` in
completion order; ``result`` is the exception instead when the executor could not run the task
(a Dask worker that died, a task that could not be pickled). Tasks are submitted lazily with a
bounded number in flight, so the driver holds a few tasks, never the whole campaign.

- :class:`SerialExecutor`: in this process, one task after another.
- :class:`ProcessExecutor`: ``concurrent.futures.ProcessPoolExecutor`` on the ``forkserver``
  start method (``spawn`` where there is none); one worker process per core by default. The
  forkserver imports the worker's modules once (``preload``), and workers forked from it start
  warm; :meth:`ProcessExecutor.start` launches it early, so that this overlaps the driver's
  setup.
- :class:`DaskExecutor`: ``dask.distributed``; connects to a running scheduler
  (``tcp://host:8786``) or starts a ``LocalCluster`` of single-threaded worker processes,
  each preloaded with :data:`PRELOAD`.

The function and its tasks must be picklable plain data (a case dict), never plant or model
objects: workers build those themselves.

On a cluster: start ``dask scheduler`` on one machine and, on each worker machine (the
package installed, the scenario's reference and aircraft files at the same absolute paths as
on the client, e.g. a shared file system; ``NUMBA_CACHE_DIR`` on a shared folder, so that the
cluster compiles the core once)::

    dask worker tcp://HOST:8786 --nthreads 1 --preload harness.run.preload

then ``harness campaign SCENARIO --executor dask --scheduler tcp://HOST:8786`` anywhere. The
client resolves every path of a case before it sends it, so the workers' working folders do
not matter. The ``LocalCluster`` a campaign starts polls less often than Dask's defaults
(:data:`LOCAL_CLUSTER_SETTINGS`); docs/guide/cluster.md gives the same settings for a cluster
of your own, as environment variables.

A process pool's workers die with the driver, even when it is killed with ``kill -9`` (which
runs no clean-up): each worker starts :func:`die_with`, a watchdog on the driver's pid. Without
it the pool outlives the driver: the workers wait on their task queue, whose write end they
hold themselves, and hold the forkserver's and the resource tracker's pipes open, so neither of
those ever sees its end either.
"""

from __future__ import annotations

import ctypes
import logging
import multiprocessing
import os
import select
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures import (
    FIRST_COMPLETED,
    Future,
    ProcessPoolExecutor,
    ThreadPoolExecutor,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from harness.errors import HarnessError

__all__ = [
    "EXECUTORS",
    "DaskExecutor",
    "ExecutorError",
    "ProcessExecutor",
    "SerialExecutor",
    "die_with",
    "make_executor",
    "warm_up",
]

log = logging.getLogger(__name__)

#: The module a worker imports before its first case (see :mod:`harness.run.preload`); a Dask
#: cluster's workers take it as ``dask worker --preload harness.run.preload``.
PRELOAD = "harness.run.preload"

#: Executor names, as the CLI's ``--executor`` takes them.
EXECUTORS: tuple[str, ...] = ("serial", "process", "dask")

Task = dict[str, Any]


class ExecutorError(HarnessError):
    """The executor itself failed (a worker process died, no scheduler at the address)."""


class Executor(Protocol):
    name: str
    workers: int

    def start(self) -> None:
        """Begin what the executor can prepare before the tasks (optional work, never fails)."""
        ...

    def run(self, fn: Callable[[Task], Any], tasks: Iterable[Task]) -> Iterator[tuple[Task, Any]]:
        """Yield ``(task, fn(task))`` (or ``(task, exception)``) as tasks finish."""
        ...


class SerialExecutor:
    """Run tasks one after another in this process (debugging, profiling, tests)."""

    name = "serial"

    def __init__(self) -> None:
        self.workers = 1

    def start(self) -> None:
        """Nothing to prepare."""

    def run(self, fn: Callable[[Task], Any], tasks: Iterable[Task]) -> Iterator[tuple[Task, Any]]:
        """Yield ``(task, fn(task))`` in task order; an exception of ``fn`` propagates."""
        for task in tasks:
            yield task, fn(task)


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with(driver_pid: int) -> None:
    """Make this process exit when the process `driver_pid` exits, however it ends.

    A process pool's worker initializer. Two mechanisms, because a forkserver's worker is the
    forkserver's child, not the driver's:

    - on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills this process when its
      parent exits (the driver itself under ``spawn``);
    - everywhere, a daemon thread that waits for `driver_pid` to exit (``pidfd_open`` and
      ``select`` on Linux, which cannot mistake a reused pid; else a poll of the pid every
      0.5 s) and then ends this process with ``os._exit``.

    Parameters
    ----------
    driver_pid : int
        The driver's pid (``os.getpid()`` where the pool is created).
    """
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no libc prctl: the watchdog alone
            pass
    threading.Thread(target=_watch, args=(driver_pid,), name="die-with-driver", daemon=True).start()


def _watch(pid: int) -> None:
    """Return only when process `pid` has exited, then end this process."""
    try:
        fd = os.pidfd_open(pid)
    except (AttributeError, OSError):  # not Linux >= 5.3, or `pid` is already gone
        fd = None
    if fd is not None:
        select.select([fd], [], [])  # a pidfd turns readable when its process exits
    else:
        while _exists(pid):
            time.sleep(0.5)
    os._exit(70)  # EX_SOFTWARE: no clean-up, the driver that wanted the results is gone


def _exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a process of another user now has the pid: ours is gone
        return False
    return True


def _start_method() -> str:
    methods = multiprocessing.get_all_start_methods()
    return "forkserver" if "forkserver" in methods else "spawn"


class ProcessExecutor:
    """A pool of worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Worker processes (default ``os.cpu_count()``).
    preload : sequence of str, optional
        Modules the forkserver imports once, so that each worker starts warm (a worker costs
        a fork instead of its own imports; a forkserver already running keeps its modules).
    """

    name = "process"

    def __init__(self, workers: int | None = None, preload: Iterable[str] = ()) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.preload = list(preload)

    def _context(self) -> multiprocessing.context.BaseContext:
        ctx = multiprocessing.get_context(_start_method())
        if ctx.get_start_method() == "forkserver" and self.preload:
            ctx.set_forkserver_preload(self.preload)
        return ctx

    def start(self) -> None:
        """Launch the forkserver now (it preloads while the driver prepares the campaign).

        Without it the forkserver starts with the first task. Starting it twice, or with
        ``spawn``, does nothing.
        """
        if self._context().get_start_method() == "forkserver":
            from multiprocessing import forkserver

            forkserver.ensure_running()

    def run(self, fn: Callable[[Task], Any], tasks: Iterable[Task]) -> Iterator[tuple[Task, Any]]:
        """Yield ``(task, fn(task))`` (or ``(task, exception)``) as the pool finishes tasks.

        At most ``2 * workers`` tasks are in flight. A dead worker process raises
        :class:`ExecutorError`; stopping the iteration (or Ctrl-C) terminates the workers.
        """
        pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=self._context(),
            initializer=die_with,
            initargs=(os.getpid(),),
        )
        limit = 2 * self.workers
        todo = iter(tasks)
        pending: dict[Any, Task] = {}

        def fill() -> None:
            while len(pending) < limit:
                task = next(todo, None)
                if task is None:
                    return
                pending[pool.submit(fn, task)] = task

        try:
            fill()
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    task = pending.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool as exc:
                        raise ExecutorError(
                            f"a worker process died ({exc}); the finished cases are kept, "
                            "run again with --resume"
                        ) from None
                    except Exception as exc:  # noqa: BLE001 - reported as the case's failure
                        result = exc
                    yield task, result
                fill()
        except BaseException:  # Ctrl-C, or the consumer stopped: do not wait for the cases
            _terminate(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now (Python 3.14 has ``terminate_workers``; before, by hand)."""
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        proc.terminate()


#: Dask settings of the ``LocalCluster`` a campaign starts, where the user has not set them.
#: Dask's defaults poll for a dashboard and for interactive work: every process of the
#: cluster checks its event loop every 20 ms, samples CPU, memory and disk every 0.5 s, and
#: each nanny (in the driver's process) reads its worker's memory every 0.1 s. On the cores
#: that fly the cases that costs: the driver's event loop used 6 % of a core against 2 % with
#: these, and 2 workers flew 0.84-0.96 of 2 x serial with Dask's defaults against 0.92-0.98
#: with these (2 cores, runs of 3000 cases, docs/results/campaign_scale.md). A case's memory
#: is bounded, so a 1 s memory watch loses nothing a campaign needs.
LOCAL_CLUSTER_SETTINGS = {
    "distributed.admin.tick.interval": "200ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def unset_by_user(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The entries of `settings` (Dask's dotted keys) whose setting the user left alone.

    Set means in Dask's YAML files or ``DASK_*`` environment variables (even to Dask's own
    default), or in this process (``dask.config.set``) to a value other than the default.
    The harness's own Dask settings (:data:`LOCAL_CLUSTER_SETTINGS`, the preload's profiler)
    apply only where this leaves them.
    """
    import dask
    import distributed  # noqa: F401 - loads the defaults this compares with

    shipped = dask.config.merge(*dask.config.defaults)
    files_and_environment = dask.config.collect()
    unset = object()
    return {
        key: value
        for key, value in settings.items()
        if dask.config.get(key, default=unset, config=files_and_environment) is unset
        and dask.config.get(key, default=unset) == dask.config.get(key, config=shipped)
    }


class DaskExecutor:
    """Run tasks on a ``dask.distributed`` cluster.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the ``LocalCluster`` started when `scheduler` is None (default
        ``os.cpu_count()``); ignored with a scheduler (the cluster has its own workers).
    scheduler : str, optional
        Address of a running scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
    """

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.scheduler = scheduler
        self._connecting: Future | None = None

    def start(self) -> None:
        """Connect (or start the ``LocalCluster`` and its preloaded workers) in a thread now.

        The workers' imports then overlap the driver's set-up; :meth:`run` takes the
        connection, and raises what connecting raised.
        """
        if self._connecting is None:
            starter = ThreadPoolExecutor(max_workers=1, thread_name_prefix="dask-connect")
            self._connecting = starter.submit(self._connect)
            starter.shutdown(wait=False)

    def close(self) -> None:
        """Close what :meth:`start` opened if :meth:`run` never took it (a failed set-up)."""
        connecting, self._connecting = self._connecting, None
        if connecting is None:
            return
        try:
            client, cluster = connecting.result()
        except Exception:  # noqa: BLE001 - nothing was opened
            return
        client.close()
        if cluster is not None:
            cluster.close()

    def _connect(self) -> tuple[Any, Any]:
        from dask.distributed import Client, LocalCluster

        # distributed sets its loggers to INFO on import; its start-up chatter is not news.
        logging.getLogger("distributed").setLevel(logging.WARNING)
        if self.scheduler:
            try:
                return Client(self.scheduler, timeout="15s"), None
            except (OSError, TimeoutError, ValueError) as exc:
                raise ExecutorError(
                    f"--scheduler {self.scheduler}: cannot connect: {exc}"
                ) from None
        import dask

        # The scheduler, the nannies and (through them) the workers read these as they start.
        with dask.config.set(unset_by_user(LOCAL_CLUSTER_SETTINGS)):
            cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: campaigns may run side by side
                silence_logs=logging.ERROR,
                preload=[PRELOAD],  # each worker imports what a case needs before its first task
            )
        return Client(cluster), cluster

    def run(self, fn: Callable[[Task], Any], tasks: Iterable[Task]) -> Iterator[tuple[Task, Any]]:
        """Yield ``(task, fn(task))`` (or ``(task, exception)``) as the cluster finishes tasks.

        At most ``max(2 * threads, 4)`` tasks are in flight; a task whose worker died
        (``KilledWorker``) yields the exception. The client, and a cluster started here, are
        closed at the end. A failed connection to `scheduler` raises :class:`ExecutorError`.
        """
        from dask.distributed import as_completed

        connecting, self._connecting = self._connecting, None
        client, cluster = connecting.result() if connecting is not None else self._connect()
        try:
            threads = sum(client.nthreads().values())
            if self.scheduler:
                self.workers = threads
            limit = max(2 * threads, 4)
            todo = iter(tasks)
            pending: dict[str, Task] = {}
            queue = as_completed()

            def fill() -> None:
                while len(pending) < limit:
                    task = next(todo, None)
                    if task is None:
                        return
                    fut = client.submit(fn, task, pure=False)
                    pending[fut.key] = task
                    queue.add(fut)

            fill()
            for fut in queue:
                task = pending.pop(fut.key)
                try:
                    result = fut.result()
                except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: the case's failure
                    result = exc
                fut.release()
                yield task, result
                fill()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def warm_up(name: str) -> None:
    """Start what the executor `name` can prepare before the campaign is even read.

    For ``process``, the forkserver and its preload (:data:`PRELOAD`: imports and numba's
    context, a second or more) start now, in their own process, while the caller reads and
    checks the scenario; the pool the campaign then makes finds them running. Other names, and
    a platform without ``forkserver``, do nothing. Never raises.
    """
    if name == "process":
        try:
            ProcessExecutor(preload=[PRELOAD]).start()
        except Exception:  # noqa: BLE001 - only a head start: the pool starts it anyway
            log.debug("forkserver warm-up failed", exc_info=True)


def make_executor(
    name: str, workers: int | None = None, scheduler: str | None = None
) -> SerialExecutor | ProcessExecutor | DaskExecutor:
    """The executor named `name` (one of :data:`EXECUTORS`)."""
    if scheduler and name != "dask":
        raise HarnessError(f"--scheduler: only with --executor dask, not {name!r}")
    if workers is not None and workers < 1:
        raise HarnessError(f"--workers: expected an integer >= 1, got {workers}")
    if name == "serial":
        return SerialExecutor()
    if name == "process":
        return ProcessExecutor(workers, preload=[PRELOAD])
    if name == "dask":
        return DaskExecutor(workers, scheduler)
    raise HarnessError(f"--executor: expected one of {', '.join(EXECUTORS)}, got {name!r}")
