"""``harness falsify SCENARIO``: search the dispersion box for the case of lowest robustness."""

from __future__ import annotations

import argparse
from functools import partial

from harness.cli.options import int_at_least, methods_arg
from harness.cli.report import report_if_asked
from harness.cli.studies import add_study_parser, run_study
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness falsify SCENARIO [--methods m] [--budget N] [--optimizer cma|de] ...``."""
    parser = add_study_parser(
        subparsers,
        "falsify",
        help="search the [campaign.dispersions] box for the case of lowest robustness",
        description="Minimise a method's Table 1 robustness over the dispersion box with "
        "CMA-ES or differential evolution within a budget of runs; write DIR/falsify.json and "
        "DIR/worst.toml (a scenario `harness run` flies to the same robustness).",
    )
    parser.add_argument("--budget", type=int_at_least(2), default=200, help="runs (default 200)")
    parser.add_argument(
        "--optimizer", choices=("cma", "de"), default="cma", help="CMA-ES (default) or DE"
    )
    parser.add_argument(
        "--seed", type=int_at_least(0), help="optimiser and noise seed ([campaign] seed)"
    )
    parser.add_argument(
        "--lhs-baseline",
        action="store_true",
        help="also fly the LHS campaign of BUDGET cases and compare its worst case",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a falsification; print the worst case found."""
    from harness.studies.engine import study_exit_code
    from harness.studies.falsify import format_falsify, run_falsify

    methods = methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: falsify takes one method, got {len(methods)}")
    study = partial(
        run_falsify,
        method=methods[0] if methods else None,
        budget=args.budget,
        optimizer=args.optimizer,
        seed=args.seed,
        lhs_baseline=args.lhs_baseline,
    )
    done = run_study(args, "falsify", study, methods or ())
    if isinstance(done, int):
        return done
    out, doc = done
    print(format_falsify(doc))
    print(f"\nresults: {out}/falsify.json, {out}/worst.toml")
    report_if_asked(args, out)
    return study_exit_code(doc)  # 1 when the search found a violation
