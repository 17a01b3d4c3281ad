"""``harness sensitivity SCENARIO``: Morris or Sobol' indices of the outputs to each key."""

from __future__ import annotations

import argparse
from functools import partial

from harness.cli.options import EXIT_OK, int_at_least, methods_arg
from harness.cli.report import report_if_asked
from harness.cli.studies import add_study_parser, run_study
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness sensitivity SCENARIO [--method morris|sobol] [--samples N] ...``."""
    parser = add_study_parser(
        subparsers,
        "sensitivity",
        help="global sensitivity of the terminal errors, q_max and robustness to each key",
        description="Morris or Sobol' indices (SALib) of |dh|, |dv|, |dgamma|, q_max and "
        "robustness to each key of the [campaign.dispersions] box; write "
        "DIR/sensitivity.json.",
    )
    parser.add_argument(
        "--method", choices=("morris", "sobol"), default="morris", help="default morris"
    )
    parser.add_argument(
        "--samples",
        type=int_at_least(2),
        help="Morris trajectories (10) or Saltelli base points (64)",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a sensitivity study; print the ranked keys per output."""
    from harness.studies.sensitivity import format_sensitivity, run_sensitivity

    methods = methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: sensitivity flies one method, got {len(methods)}")
    study = partial(
        run_sensitivity,
        method=args.method,
        samples=args.samples,
        guidance_method=methods[0] if methods else None,
    )
    done = run_study(args, "sensitivity", study, methods or ())
    if isinstance(done, int):
        return done
    out, doc = done
    print(format_sensitivity(doc))
    print(f"\nresults: {out}/sensitivity.json")
    report_if_asked(args, out)
    return EXIT_OK
