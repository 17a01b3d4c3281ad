"""``harness ladder SCENARIO``: the fidelity ladder (:mod:`harness.studies.ladder`).

Through the one command path of the studies (:mod:`harness.cli.output`): the scenario from
its absolute path, preflight, the study folder (kind ``ladder``) checked and locked, the first
compile announced, Ctrl-C and SIGTERM ending with the finished runs kept.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from harness.cli.options import (
    EXECUTION,
    METHODS,
    OVERWRITE,
    QUIET,
    RESUME,
    SCENARIO,
    add_out,
    execution_options,
    int_at_least,
    methods_arg,
)
from harness.cli.output import locked, output_dir
from harness.cli.report import print_written, write_checked
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness ladder SCENARIO [--methods a,b] [--seeds N] [--out DIR] ...``."""
    parser = subparsers.add_parser(
        "ladder",
        parents=[SCENARIO, EXECUTION, METHODS, RESUME, OVERWRITE, QUIET],
        help="fidelity ladder: what each step from the paper's plant to the scenario costs",
        description="Fly the same laws, reference and noise seeds on a ladder of plants, from "
        "the point mass with the four deviations to the scenario as written, each step adding "
        "one group of the scenario's [plant], [mismatch] and [sensors] settings; and the "
        "full scenario with each group taken out. Write DIR/ladder.json (the error budget: "
        "the increments from step to step) and print the table.",
    )
    parser.add_argument(
        "--seeds",
        type=int_at_least(1),
        default=1,
        help="noise seeds per step (default 1: the scenario's)",
    )
    add_out(parser, "results/<scenario name>_ladder", "study directory")
    parser.add_argument(
        "--no-remove-one",
        dest="remove_one",
        action="store_false",
        help="skip the remove-one view (the full scenario with one group taken out)",
    )
    parser.add_argument(
        "--report",
        nargs="?",
        const="html,pdf",
        metavar="F,G",
        help="build DIR/report.<format> at the end: html, pdf or html,pdf (default both)",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the ladder; print its table. 0 when it finished (a study reports, it does not gate)."""
    from tqdm import tqdm

    from harness.cli.campaign import interrupted
    from harness.cli.warmup import compile_once_for_workers
    from harness.config.scenario import load_scenario
    from harness.run.preflight import preflight
    from harness.studies.ladder import LADDER_FILE, format_ladder, run_ladder

    if args.resume and args.overwrite:
        raise HarnessError("--resume and --overwrite: give one (continue, or start again)")
    formats = None
    if args.report is not None:
        from reports.build import parse_formats

        formats = parse_formats(args.report or None)
    methods = methods_arg(args.methods)
    try:
        absolute = Path(args.scenario).resolve()
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise HarnessError(f"{args.scenario}: cannot resolve the path: {exc}") from None
    scenario = load_scenario(absolute)
    ref = preflight(scenario)
    out = output_dir(args.out, scenario.name, "ladder", overwrite=args.overwrite, suffix="_ladder")
    with locked(out):
        compile_once_for_workers(scenario, ref, methods or scenario.methods, quiet=args.quiet)
        bar = tqdm(desc=f"{scenario.name} ladder", unit="run", disable=args.quiet, leave=False)
        flown = [0]

        def progress(n_run: int, n_failed: int) -> None:
            flown[0] = n_run
            bar.update(n_run - bar.n)
            bar.set_postfix_str(f"failed {n_failed}", refresh=False)

        tic = time.perf_counter()
        try:
            doc = run_ladder(
                scenario,
                out,
                methods=methods,
                seeds=args.seeds,
                remove_one=args.remove_one,
                options=execution_options(args, progress),
            )
        except KeyboardInterrupt:
            return interrupted(out, "run", "study")
        finally:
            bar.close()
    print(f"{flown[0]} runs flown in {time.perf_counter() - tic:.1f} s ({args.executor})")
    print(format_ladder(doc))
    print(f"\nresults: {out}/{LADDER_FILE}")
    if formats is not None:
        from reports.build import write_report

        print_written(write_checked(lambda: write_report([out], formats=formats), out))
    return 0
