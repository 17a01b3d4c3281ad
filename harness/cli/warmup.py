"""``harness warmup [SCENARIO ...]``: compile the numerical core ahead (CI images, clusters).

Also :func:`compile_first`, which every command that flies calls before its first run: on a
cold numba cache (a fresh install, or after an edit of ``guidance/core``) it compiles by flying a
few guidance steps of each method (:func:`harness.run.warmup.warm_up`), so that the compile
stays out of every run's ``wall_s``, and, when numba does compile, prints one line,
``compiling the numerical core, first run only, about N s``, and a progress bar.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from harness.cli.options import QUIET

__all__ = ["add_parser", "compile_first", "compile_once_for_workers", "run"]


def compile_first(
    scenario, model, ref, methods: Sequence[str], *, quiet: bool = False
) -> dict[str, float]:
    """Compile (or load) the kernels `methods` need on `scenario`'s plant before any timing.

    Flies a few guidance steps of each method (:func:`harness.run.warmup.warm_up`). When numba
    starts a real compile (its cache missed), prints one line on stderr, ``compiling the
    numerical core, first run only, about N s``, and shows a progress bar over the methods;
    a warm cache prints nothing.

    Parameters
    ----------
    scenario, model, ref
        What the command will fly.
    methods : sequence of str
        The methods it will fly.
    quiet : bool
        No progress bar (the one-line announcement is still printed).

    Returns
    -------
    dict
        ``{method: compile_s}`` (see :func:`harness.run.warmup.warm_up`).
    """
    from harness.run.warm_record import record_warm
    from harness.run.warmup import compile_announcement, core_state, warm_up

    state = core_state()
    bars: list = []
    started: list[str] = []

    def announce() -> None:
        from tqdm import tqdm

        print(compile_announcement(state), file=sys.stderr, flush=True)
        bar = tqdm(
            total=len(methods),
            initial=max(0, len(started) - 1),
            desc="compiling",
            unit="method",
            disable=quiet,
            leave=False,
        )
        bar.set_postfix_str(started[-1] if started else "")
        bars.append(bar)

    def step(method: str) -> None:
        if bars and started:
            bars[0].update(1)
            bars[0].set_postfix_str(method)
        started.append(method)

    try:
        compile_s = warm_up(
            scenario, model, ref, methods, on_method=step, on_first_compile=announce
        )
    finally:
        for bar in bars:
            bar.close()
    record_warm(scenario.plant.type, methods)
    return compile_s


def compile_once_for_workers(scenario, ref, methods: Sequence[str], *, quiet: bool = False) -> None:
    """:func:`compile_first` in a driver whose cases fly in workers, unless the cache is warm.

    A cold cache then compiles once, here, and the workers load it; a cache a warm-up of the
    same plant and methods already filled (:func:`harness.run.warm_record.is_warm`) is left
    to the workers, which load it on their first case: the driver does not import numba.
    """
    from harness.run.warm_record import is_warm

    if is_warm(scenario.plant.type, methods):
        return
    from harness.config.vehicle_data import load_ghame3

    compile_first(scenario, load_ghame3(), ref, methods, quiet=quiet)


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness warmup [SCENARIO ...]``."""
    parser = subparsers.add_parser(
        "warmup",
        parents=[QUIET],
        help="compile the numerical core ahead (for CI images and clusters)",
        description="Compile every kernel the given scenarios' methods call (default: the "
        "shipped point-mass and JSBSim scenarios) into numba's on-disk cache, so that the "
        "first run of a new install, image or cluster worker does not compile. Prints what "
        "was compiled and how long it took.",
    )
    parser.add_argument(
        "scenarios", nargs="*", metavar="SCENARIO", help="scenario TOML files to warm for"
    )
    parser.set_defaults(func=run)
    return parser


def _default_scenarios() -> list[str]:
    from pathlib import Path

    from harness.errors import HarnessError

    here = Path(__file__).resolve().parents[2] / "scenarios"
    paths = [here / "paper_comparison.toml", here / "jsbsim_nominal.toml"]
    if not all(p.is_file() for p in paths):
        raise HarnessError(
            f"{here}: the shipped scenarios are not there; name a SCENARIO to warm up for"
        )
    return [str(p) for p in paths]


def run(args: argparse.Namespace) -> int:
    """Warm the cache for each scenario's methods; print the compile time."""
    from harness.config.scenario import METHODS
    from harness.run.single import prepare
    from harness.run.warmup import core_state

    before = core_state()
    tic = time.perf_counter()
    for path in args.scenarios or _default_scenarios():
        scenario, model, ref = prepare(path)
        # a named scenario: its methods; the shipped ones: every method but nmpc (no kernels)
        methods = scenario.methods if args.scenarios else [m for m in METHODS if m != "nmpc"]
        compile_first(scenario, model, ref, methods, quiet=args.quiet)
    after = core_state()
    print(
        f"warm: {after.n_kernels - len(after.cold)} of {after.n_kernels} kernels cached "
        f"({len(before.cold) - len(after.cold)} compiled now, {time.perf_counter() - tic:.1f} s)"
    )
    return 0
