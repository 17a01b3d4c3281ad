"""``harness check RESULTS_DIR``: pass/fail of a run or campaign against its bounds (for CI).

The probabilistic requirement is named by what it bounds: ``--max-p-fail P --confidence C``
passes a method when the Clopper-Pearson upper bound on its failure probability, at
confidence C, is at most P, and the result is worded as that bound ("p_fail <= 0.99 % at 95 %
confidence: requirement p_fail <= 1 % met"). ``--probability`` (the fraction that must pass,
``1 - P``) is kept as a deprecated alias; a value below 0.5, which reads like a failure
probability, is refused with a hint.
"""

from __future__ import annotations

import argparse
import json
import logging

from harness.cli.options import EXIT_NOT_MET, EXIT_OK, METHODS, STRICT, print_error
from harness.cli.report import results_dirs
from harness.errors import HarnessError

__all__ = ["add_parser", "requirement", "run"]

_LOG = logging.getLogger("harness.cli.app")

#: The confidence of a probabilistic requirement when ``--confidence`` is not given.
DEFAULT_CONFIDENCE = 0.95


def _level(text: str) -> float:
    """An argparse type: a number in the open interval (0, 1)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in (0, 1), got {text!r}") from None
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in (0, 1), got {text}")
    return value


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness check RESULTS_DIR [--bounds FILE] [--methods A,B] [--json] ...``."""
    parser = subparsers.add_parser(
        "check",
        parents=[METHODS, STRICT],
        help="pass/fail of a run or campaign against its bounds (for CI)",
        description="Check every method (every case of a campaign) against the terminal "
        "tolerances, the q limit and the control bounds: the scenario's [bounds] stored in "
        "the result, or FILE's [bounds]. Exit code 0 when every method meets its expectation "
        "(the scenario's [expect]: within, outside or any), 1 when one does not or a judged "
        "number is missing, 2 on bad input. With --max-p-fail P (and --confidence C, default "
        "0.95) a method passes when the Clopper-Pearson upper bound on its failure "
        "probability at confidence C is at most P, instead of when every case passes.",
    )
    parser.add_argument("results", metavar="RESULTS_DIR", help="a run or campaign directory")
    parser.add_argument(
        "--bounds", metavar="FILE", help="TOML file whose [bounds] replace the stored ones"
    )
    parser.add_argument(
        "--json", action="store_true", help="print the verdict as JSON on stdout (no table)"
    )
    parser.add_argument(
        "--max-p-fail",
        type=_level,
        metavar="P",
        help="largest acceptable failure probability, in (0, 1) (e.g. 0.01)",
    )
    parser.add_argument(
        "--confidence",
        type=_level,
        metavar="C",
        help=f"confidence of the requirement, in (0, 1) (default {DEFAULT_CONFIDENCE:g})",
    )
    parser.add_argument(
        "--probability",
        type=_level,
        metavar="Q",
        help="deprecated: the fraction of cases that must pass, 1 - P (use --max-p-fail)",
    )
    parser.set_defaults(func=run)
    return parser


def requirement(args: argparse.Namespace) -> tuple[float | None, float | None]:
    """``(max_p_fail, confidence)`` from the options, or ``(None, None)`` without a requirement.

    Raises
    ------
    HarnessError
        ``--confidence`` alone, both ``--max-p-fail`` and ``--probability``, or a
        ``--probability`` below 0.5 (it reads like a failure probability).
    """
    max_p_fail, confidence = args.max_p_fail, args.confidence
    if args.probability is not None:
        if max_p_fail is not None:
            raise HarnessError("--probability and --max-p-fail: give one (--max-p-fail)")
        if args.probability < 0.5:
            raise HarnessError(
                f"--probability {args.probability:g}: the fraction of cases that must pass; "
                f"a value below 0.5 reads like a failure probability: for p_fail <= "
                f"{args.probability:g} write --max-p-fail {args.probability:g}"
            )
        _LOG.warning("--probability is deprecated; write --max-p-fail %g", 1.0 - args.probability)
        max_p_fail = 1.0 - args.probability
    if confidence is not None and max_p_fail is None:
        raise HarnessError("--confidence: needs --max-p-fail (the requirement it qualifies)")
    if max_p_fail is not None and confidence is None:
        confidence = DEFAULT_CONFIDENCE
    return max_p_fail, confidence


def run(args: argparse.Namespace) -> int:
    """Print the pass/fail table; 0 if everything passes, 1 otherwise."""
    from harness.cli.options import methods_arg
    from harness.config.scenario import load_bounds
    from harness.results.gate import check_results, format_check, gate_messages, verdict_json

    max_p_fail, confidence = requirement(args)
    (results,) = results_dirs([args.results])
    bounds, checks, summary = check_results(
        results,
        None if args.bounds is None else load_bounds(args.bounds),
        methods_arg(args.methods),
        max_p_fail=max_p_fail,
        confidence=confidence,
        strict=args.strict,
    )
    source = args.bounds or "summary.json"
    campaign = summary.get("kind") == "campaign"
    if args.json:
        print(json.dumps(verdict_json(bounds, checks, source, campaign), indent=2))
    else:
        print(format_check(bounds, checks, source, campaign))
        for line in gate_messages(checks, campaign):
            print_error(f"gate: {line}")
    return EXIT_OK if all(c.meets for c in checks) else EXIT_NOT_MET
