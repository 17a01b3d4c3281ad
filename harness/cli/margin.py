"""``harness margin SCENARIO``: how far each ``[margin]`` axis can go before a method fails."""

from __future__ import annotations

import argparse
from functools import partial

from harness.cli.options import EXIT_OK, int_at_least, methods_arg
from harness.cli.report import report_if_asked
from harness.cli.studies import add_study_parser, run_study

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness margin SCENARIO [--methods a,b] [--seeds N] ...``."""
    parser = add_study_parser(
        subparsers,
        "margin",
        help="how far each [margin] axis can go before a method fails Table 1",
        description="For each axis of the scenario's [margin] table and each method, find by "
        "bracketing and bisection the first value at which the method fails Table 1 in at "
        "least one of N noise seeds; write DIR/margin.json and DIR/margin.txt.",
    )
    parser.add_argument(
        "--seeds", type=int_at_least(1), default=3, help="noise seeds per value (default 3)"
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a margin study; print the margin table."""
    from harness.studies.margin import format_margin, run_margin

    methods = methods_arg(args.methods)
    done = run_study(
        args, "margin", partial(run_margin, methods=methods, seeds=args.seeds), methods or ()
    )
    if isinstance(done, int):
        return done
    out, doc = done
    print(format_margin(doc))
    print(f"\nresults: {out}/margin.json")
    report_if_asked(args, out)
    return EXIT_OK
