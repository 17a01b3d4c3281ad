"""What a campaign worker needs, loaded once by the process executor's forkserver.

The forkserver imports this module before it forks the first worker (see
:class:`harness.run.executors.ProcessExecutor`), so each worker starts with the runner, the
point-mass plant, the reference reader and the guidance laws imported, and numba's compiler
context (its typing and lowering registries, which numba loads on the first call of any
kernel) ready. Otherwise every worker spends its first case on them, about 1.5 s apiece,
all workers at once on cores they share. What is left per worker is loading each kernel's
compiled code from the on-disk cache on its first call (a few tenths of a second).

Importing it elsewhere only loads what a case would.
"""

from __future__ import annotations

import os
import sys

import guidance.dynamics  # noqa: F401 - imported by the point-mass plant on first use
import harness.config.reference_io  # noqa: F401
import harness.config.vehicle_data  # noqa: F401
import harness.run.campaign  # noqa: F401 - the task function
import harness.sim.closed_loop  # noqa: F401
import harness.sim.plants.point_mass  # noqa: F401 - make_plant imports it on first use


def _load_numba_context() -> None:
    """Load numba's typing and target registries (what the first kernel call would do)."""
    try:
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()
        cpu_target.typing_context.refresh()
    except Exception:  # noqa: BLE001 - only a head start: the first kernel call does it anyway
        pass


_load_numba_context()


def _no_dask_profiler() -> None:
    """In a Dask worker, turn off Dask's statistical profiler before the worker starts it.

    It samples the task thread's stack every 10 ms from the worker's event loop, which takes
    the GIL from the running case each time: 58 against 62 cases/s on 2 workers here
    (benchmarks/campaign_throughput.py, 4000 cases), a 7 % loss on a campaign of CPU-bound
    tasks. A worker imports its preload modules before it reads this setting, so this takes
    effect for ``LocalCluster`` and ``dask worker --preload harness.run.preload`` alike, unless
    the user set it (:func:`harness.run.executors.unset_by_user`: e.g.
    ``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED``, for the dashboard's profile page).
    """
    if "distributed" not in sys.modules:
        return  # not a Dask worker (the process pool's forkserver)
    import dask

    from harness.run.executors import unset_by_user

    dask.config.set(unset_by_user({"distributed.worker.profile.enabled": False}))


_no_dask_profiler()


def core_dispatchers() -> list:
    """Every numba dispatcher of the compiled core (``guidance.core``), imported now."""
    import importlib
    import pkgutil

    import guidance.core as core

    found = []
    for info in pkgutil.iter_modules(core.__path__):
        module = importlib.import_module(f"guidance.core.{info.name}")
        for obj in vars(module).values():
            if hasattr(obj, "stats") and hasattr(obj, "_cache") and obj not in found:
                found.append(obj)
    return found


def core_cache_stats() -> dict:
    """What this process did with the compiled core so far: kernels loaded, or compiled.

    A kernel is loaded from the on-disk cache, or compiled (a cache miss) and written to it.

    Returns
    -------
    dict
        ``cache_path`` (where the core's cache is, e.g. under ``NUMBA_CACHE_DIR``), ``loaded``
        (signatures loaded from the cache) and ``compiled`` (signatures compiled here, cache
        misses), summed over the core's kernels; ``pid``.
    """
    loaded = compiled = 0
    path = None
    for d in core_dispatchers():
        stats = d.stats
        path = path or stats.cache_path
        loaded += sum(stats.cache_hits.values())
        compiled += sum(stats.cache_misses.values())
    return {"cache_path": path, "loaded": loaded, "compiled": compiled, "pid": os.getpid()}
