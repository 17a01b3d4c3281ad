"""What the verification-study commands share: ``margin``, ``falsify`` and ``sensitivity``.

:func:`add_study_parser` gives each the same flags (from the parents of
:mod:`harness.cli.options`), and :func:`run_study` the same command path: the scenario loaded
from its absolute path (so ``--resume`` accepts the same scenario given as ``s.toml``, as
``/abs/s.toml`` or from another folder: the study's identity check compares that path), preflight,
the output folder (:func:`harness.cli.output.output_dir`, kind = the study), its lock, a
first compile announced, a progress bar, and Ctrl-C or SIGTERM ending with the finished runs
kept and ``--resume`` named.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.cli.options import (
    EXECUTION,
    METHODS,
    OVERWRITE,
    QUIET,
    REPORT,
    RESUME,
    SCENARIO,
    add_out,
    execution_options,
)
from harness.cli.output import locked, output_dir
from harness.errors import HarnessError

__all__ = ["add_study_parser", "requirement_ids", "run_study"]


def add_study_parser(
    subparsers: argparse._SubParsersAction, kind: str, **kwargs: Any
) -> argparse.ArgumentParser:
    """Register the study command `kind` with the flags every study shares."""
    parser = subparsers.add_parser(
        kind,
        parents=[SCENARIO, EXECUTION, METHODS, RESUME, OVERWRITE, QUIET, REPORT],
        **kwargs,
    )
    parser.add_argument(
        "--clip",
        action="store_true",
        help="cut a box or axis reaching values the scenario refuses to the values it accepts",
    )
    parser.add_argument(
        "--requirement",
        metavar="ID[,ID]",
        help="search against these requirements only (default: every fail-severity "
        "requirement of the scenario's set; see docs/guide/requirements.md)",
    )
    add_out(parser, f"results/<scenario name>_{kind}", "study directory")
    return parser


def requirement_ids(value: str | None) -> tuple[str, ...] | None:
    """``--requirement A,B`` as ids (None: every fail-severity requirement)."""
    if value is None:
        return None
    ids = tuple(x.strip() for x in value.split(",") if x.strip())
    if not ids:
        raise HarnessError("--requirement: expected one or more requirement ids, got none")
    return ids


def run_study(
    args: argparse.Namespace, kind: str, study: Callable[..., dict], methods: tuple[str, ...]
) -> tuple[Path, dict] | int:
    """Run a study through the one command path; ``(out, its document)``, or an exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The command's options (those of :func:`add_study_parser`).
    kind : str
        ``"margin"``, ``"falsify"`` or ``"sensitivity"``.
    study : callable
        ``study(scenario, out, options=, clip=, announce=, requirements=)``, the study's own
        options bound
        (``options`` an :class:`~harness.run.options.ExecutionOptions`).
    methods : tuple of str
        The methods it flies (for the first compile).

    Returns
    -------
    tuple or int
        The study folder and its document; or the exit code after Ctrl-C or SIGTERM.
    """

    def call(scenario, out: Path, options, announce: Callable[[str], None]) -> dict:
        return study(
            scenario,
            out,
            options=options,
            clip=args.clip,
            announce=announce,
            requirements=requirement_ids(args.requirement),
        )

    return fly_study(args, kind, call, methods)


def fly_study(
    args: argparse.Namespace, kind: str, call: Callable[..., dict], methods: tuple[str, ...]
) -> tuple[Path, dict] | int:
    """Fly a study (or the ladder) under one progress bar: the one command path they share.

    Reads and checks ``args.scenario``, makes and locks ``DIR`` (``--out``, default
    ``results/<scenario>_<kind>``), warms the core once for the workers, then calls
    ``call(scenario, out, options, announce)`` and prints the runs flown.

    Returns
    -------
    tuple or int
        The study folder and its document; or the exit code after Ctrl-C or SIGTERM.
    """
    from tqdm import tqdm

    from harness.cli.campaign import interrupted
    from harness.cli.warmup import compile_once_for_workers
    from harness.config.scenario import load_scenario
    from harness.run.preflight import preflight

    if args.resume and args.overwrite:
        raise HarnessError("--resume and --overwrite: give one (continue, or start again)")
    try:
        absolute = Path(args.scenario).resolve()
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise HarnessError(f"{args.scenario}: cannot resolve the path: {exc}") from None
    scenario = load_scenario(absolute)
    ref = preflight(scenario)
    out = output_dir(args.out, scenario.name, kind, overwrite=args.overwrite, suffix=f"_{kind}")
    with locked(out):
        compile_once_for_workers(scenario, ref, methods or scenario.methods, quiet=args.quiet)
        bar = tqdm(desc=f"{scenario.name} {kind}", unit="run", disable=args.quiet, leave=False)
        flown = [0]  # a disabled (--quiet) bar does not count

        def progress(n_run: int, n_failed: int) -> None:
            flown[0] = n_run
            bar.update(n_run - bar.n)
            bar.set_postfix_str(f"failed {n_failed}", refresh=False)

        tic = time.perf_counter()
        try:
            doc = call(
                scenario,
                out,
                execution_options(args, progress),
                lambda line: bar.write(line, file=sys.stderr),
            )
        except KeyboardInterrupt:
            return interrupted(out, "run", "study")
        finally:
            bar.close()
    print(f"{flown[0]} runs flown in {time.perf_counter() - tic:.1f} s ({args.executor})")
    return out, doc
