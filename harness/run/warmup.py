"""The numerical core's first compile: detect a cold numba cache, compile ahead, time it.

Every kernel of :mod:`guidance.core` is ``@njit(cache=True)``: the first process to call it
compiles it (about a minute for the whole core on two cores) and writes the machine code to the
on-disk cache; every later process loads it in a few tenths of a second. A run that paid the
compile inside its timed loop would report a minute of ``wall_s`` for a law that takes 0.2 s.

So a run warms the core first (:func:`warm_up`: a few guidance steps of each method on the
scenario's own plant and types, which compiles exactly the kernels and signatures the run will
call), times that, and records it as ``compile_s``, apart from ``wall_s``. Whether anything
compiled is numba's own word: its ``numba:compile`` event, which it emits only after the disk
cache missed (the moment to announce the compile), and its per-kernel cache-miss counts.
:func:`core_state` reads numba's cache index of every kernel (a kernel without a valid entry,
stale or missing, compiles on its first call): the "about N s" of the announcement, and what
``harness warmup`` reports.
"""

from __future__ import annotations

import dataclasses
import importlib
import logging
import pkgutil
import time
from collections.abc import Callable, Iterable

import numpy as np

from guidance.reference import Reference
from guidance.vehicle import GhameModel
from harness.config.scenario import Scenario

__all__ = [
    "COMPILE_S_PER_KERNEL",
    "WARM_STEPS",
    "CoreState",
    "core_state",
    "compile_announcement",
    "warm_up",
]

_LOG = logging.getLogger(__name__)

#: Guidance steps flown per method to compile its kernels (each law's first steps call every
#: kernel it calls later; the types, not the sizes, decide what numba compiles).
WARM_STEPS = 3
#: Seconds of compile per kernel, measured on the project's 2-core machine (the 44 kernels of
#: ``paper_comparison``'s methods in 60-90 s, under load); only for the "about N s" of the
#: announcement.
COMPILE_S_PER_KERNEL = 1.5


@dataclasses.dataclass(frozen=True)
class CoreState:
    """What the on-disk cache holds of the compiled core.

    Attributes
    ----------
    n_kernels : int
        Cached kernels of :mod:`guidance.core`.
    cold : tuple of str
        ``module.function`` of each kernel with no valid cache entry (missing, or stamped
        with other sources): it compiles on its first call.
    """

    n_kernels: int
    cold: tuple[str, ...]

    @property
    def estimate_s(self) -> float:
        """About how long the cold kernels take to compile [s]."""
        return len(self.cold) * COMPILE_S_PER_KERNEL


def _dispatchers() -> list:
    """Every ``@njit(cache=True)`` dispatcher defined in a module of :mod:`guidance.core`."""
    from numba.core.registry import CPUDispatcher

    import guidance.core as core

    found = []
    for info in pkgutil.iter_modules(core.__path__):
        module = importlib.import_module(f"guidance.core.{info.name}")
        for obj in vars(module).values():
            if (
                isinstance(obj, CPUDispatcher)
                and obj.__module__ == module.__name__
                and obj._cache is not None
            ):
                found.append(obj)
    return found


def core_state() -> CoreState:
    """Read numba's cache index of every kernel of the core (a few ms; nothing compiles).

    Returns
    -------
    CoreState
    """
    kernels = _dispatchers()
    cold = []
    for d in kernels:
        try:
            # numba's own check on load: index present, same numba, same source stamp
            # (the stamp guidance.core.cache extends with every core source's digest).
            index = d._cache._cache_file._load_index()
        except Exception:  # noqa: BLE001 - an unreadable index is one that recompiles
            index = {}
        if not index:
            cold.append(f"{d.__module__.rsplit('.', 1)[-1]}.{d.__name__}")
    return CoreState(len(kernels), tuple(cold))


def compile_announcement(state: CoreState) -> str:
    """The one line a user sees before a cold compile."""
    return (
        f"compiling the numerical core, first run only, about {max(5, round(state.estimate_s))}"
        f" s ({len(state.cold)} of {state.n_kernels} kernels not in numba's cache)"
    )


def _cache_misses() -> int:
    """Compiles so far in this process, summed over the core's kernels."""
    return sum(sum(d.stats.cache_misses.values()) for d in _dispatchers())


class _FirstCompile:
    """A numba event listener that calls `callback` once, when the first real compile starts.

    numba emits ``numba:compile`` only after the disk cache missed, so a warm cache never
    calls it.
    """

    def __init__(self, callback: Callable[[], None] | None) -> None:
        from numba.core import event

        class Listener(event.Listener):
            def on_start(inner, ev) -> None:  # noqa: N805 - numba's listener interface
                if not self.fired:
                    self.fired = True
                    if callback is not None:
                        callback()

            def on_end(inner, ev) -> None:  # noqa: N805
                pass

        self.fired = False
        self.listener = Listener()


def warm_up(
    scenario: Scenario,
    model: GhameModel,
    ref: Reference,
    methods: Iterable[str],
    on_method: Callable[[str], None] | None = None,
    on_first_compile: Callable[[], None] | None = None,
) -> dict[str, float]:
    """Fly :data:`WARM_STEPS` guidance steps of each method, so every kernel it calls is ready.

    Parameters
    ----------
    scenario, model, ref
        What the run will fly (its plant and types decide which kernels compile).
    methods : iterable of str
        The methods the run will fly.
    on_method : callable, optional
        Called with each method's name before its warm-up (a progress indication).
    on_first_compile : callable, optional
        Called once, when numba starts the first compile (not at all when every kernel
        loads from the cache): the moment to announce it.

    Returns
    -------
    dict
        ``{method: compile_s}``: the seconds the warm-up of each method took when it compiled
        at least one kernel (numba's own count of cache misses), else 0.0. A warm-up that only
        loaded cached code counts 0: that load is a run's ordinary start.
    """
    from harness.sim.closed_loop import run_method

    period = scenario.guidance.period_s
    short = dataclasses.replace(ref, t_final_s=min(ref.t_final_s, WARM_STEPS * period))
    from numba.core import event

    compile_s: dict[str, float] = {}
    first = _FirstCompile(on_first_compile)
    with event.install_listener("numba:compile", first.listener):
        for method in methods:
            if on_method is not None:
                on_method(method)
            misses = _cache_misses()
            tic = time.perf_counter()
            rng = np.random.default_rng(scenario.seed)
            try:
                run_method(method, scenario, model, short, rng, warn_clip=False)
            except Exception as exc:  # noqa: BLE001 - a head start only: the run itself
                # flies the same steps and reports what went wrong where it belongs (a failed
                # case, a bad input); the warm-up must not fail in its place.
                _LOG.debug("%s: warm-up flight raised %s: %s", method, type(exc).__name__, exc)
            took = time.perf_counter() - tic
            compiled = _cache_misses() - misses
            compile_s[method] = took if compiled else 0.0
            _LOG.info("%s: warm-up %.2f s, %d kernel compiles", method, took, compiled)
    return compile_s
