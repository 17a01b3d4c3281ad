"""``harness ladder SCENARIO``: the fidelity ladder (:mod:`harness.studies.ladder`).

Through the one command path of the studies (:mod:`harness.cli.output`): the scenario from
its absolute path, preflight, the study folder (kind ``ladder``) checked and locked, the first
compile announced, Ctrl-C and SIGTERM ending with the finished runs kept.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli.options import (
    EXECUTION,
    METHODS,
    OVERWRITE,
    QUIET,
    RESUME,
    SCENARIO,
    add_out,
    int_at_least,
    methods_arg,
)
from harness.cli.report import print_written, write_checked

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
    from harness.cli.studies import fly_study
    from harness.studies.ladder import LADDER_FILE, format_ladder, run_ladder

    formats = None
    if args.report is not None:
        from reports.build import parse_formats

        formats = parse_formats(args.report or None)
    methods = methods_arg(args.methods)

    def call(scenario, out: Path, options, announce) -> dict:
        return run_ladder(
            scenario,
            out,
            methods=methods,
            seeds=args.seeds,
            remove_one=args.remove_one,
            options=options,
        )

    done = fly_study(args, "ladder", call, methods or ())
    if isinstance(done, int):
        return done
    out, doc = done
    print(format_ladder(doc))
    print(f"\nresults: {out}/{LADDER_FILE}")
    if formats is not None:
        from reports.build import write_report

        print_written(write_checked(lambda: write_report([out], formats=formats), out))
    return 0
