"""``harness reliability SCENARIO``: P(fail) by subset simulation or importance sampling.

The study is :func:`harness.studies.reliability.run_reliability`, run through the one command
path of the studies (:func:`harness.cli.studies.run_study`: preflight, the locked study folder,
the first compile announced, Ctrl-C and SIGTERM keeping the finished runs). Exit codes: 0 the
study gave an estimate (and, with ``--max-p-fail P``, the upper bound of its confidence
interval is <= P); 1 it gave none (the budget ran out first) or the bound exceeds P; 2 bad
input.
"""

from __future__ import annotations

import argparse
import math
from functools import partial

from harness.cli.options import int_at_least, methods_arg
from harness.cli.report import report_if_asked
from harness.cli.studies import add_study_parser, run_study
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness reliability SCENARIO [--method subset|is] [--budget N] ...``."""
    parser = add_study_parser(
        subparsers,
        "reliability",
        help="P(fail) over the [campaign.dispersions] distribution: subset simulation or IS",
        description="Estimate the probability that the law under test fails its requirement "
        "set when the [campaign.dispersions] are random inputs of those distributions, by "
        "subset simulation or adaptive importance sampling (OpenTURNS), each evaluation a "
        "run of the study engine. Write DIR/reliability.json (estimate, CoV, confidence "
        "interval, levels or proposal) and the failing cases as runnable scenarios in "
        "DIR/failing/. Exit 0: an estimate (within --max-p-fail by its upper bound, if "
        "given); 1: none, or above --max-p-fail; 2: bad input.",
    )
    parser.add_argument(
        "--method", choices=("subset", "is"), default="subset", help="estimator (default subset)"
    )
    parser.add_argument(
        "--budget", type=int_at_least(1), default=1000, help="most runs (default 1000)"
    )
    parser.add_argument(
        "--samples-per-level",
        type=int_at_least(1),
        metavar="N",
        help="points per level (subset) or iteration (is); default budget/6 (subset), /5 (is)",
    )
    parser.add_argument(
        "--conditional-probability",
        type=float,
        default=0.1,
        metavar="P0",
        help="subset simulation's level probability p0 (default 0.1; 1/p0 an integer)",
    )
    parser.add_argument(
        "--seed", type=int_at_least(0), help="estimator and noise seed ([campaign] seed)"
    )
    parser.add_argument(
        "--from-falsify",
        metavar="DIR",
        help="start importance sampling from the failing points of a falsify study",
    )
    parser.add_argument(
        "--max-p-fail",
        type=float,
        metavar="P",
        help="exit 1 unless the upper confidence bound of P(fail) is <= P",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a reliability study; print the estimate. Exit codes in the module docstring."""
    from harness.studies.reliability import (
        RELIABILITY_FILE,
        check_arguments,
        exit_code,
        format_reliability,
        run_reliability,
    )

    p = args.max_p_fail
    if p is not None and not (math.isfinite(p) and 0.0 < p < 1.0):
        raise HarnessError(f"--max-p-fail: expected a probability in (0, 1), got {p}")
    methods = methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: reliability tests one method, got {len(methods)}")
    check_arguments(  # before the scenario, the folder and the progress bar
        method=args.method,
        budget=args.budget,
        samples_per_level=args.samples_per_level,
        conditional_probability=args.conditional_probability,
        from_falsify=args.from_falsify,
        clip=args.clip,
    )
    study = partial(
        run_reliability,
        method=args.method,
        budget=args.budget,
        law=methods[0] if methods else None,
        seed=args.seed,
        samples_per_level=args.samples_per_level,
        conditional_probability=args.conditional_probability,
        from_falsify=args.from_falsify,
    )
    done = run_study(args, "reliability", study, methods or ())
    if isinstance(done, int):
        return done
    out, doc = done
    print(format_reliability(doc, p))
    print(f"\nresults: {out}/{RELIABILITY_FILE}" + (f", {out}/worst.toml" if doc["worst"] else ""))
    report_if_asked(args, out)
    return exit_code(doc, p)
