"""``harness case DIR CASE_ID``: one case of a campaign as a scenario ``harness run`` reproduces."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli.options import int_at_least
from harness.cli.output import output_file, resolve_out
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness case DIR CASE_ID [--out FILE]``."""
    parser = subparsers.add_parser(
        "case",
        help="write one case of a campaign as a scenario that `harness run` reproduces",
        description="Write case CASE_ID of the campaign in DIR as a scenario TOML file: the "
        "stored base scenario with the case's drawn values and seed, and the campaign's "
        "methods. `harness run FILE` flies it exactly as the campaign did.",
    )
    parser.add_argument("campaign", metavar="DIR", help="a campaign directory")
    parser.add_argument(
        "case_id", metavar="CASE_ID", type=int_at_least(0), help="the case (cases.csv)"
    )
    parser.add_argument("--out", metavar="FILE", help="output file (default: DIR/case_<id>.toml)")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Write the case's scenario; print its path."""
    from harness.run.case import write_case

    directory = resolve_out(args.campaign, "DIR")
    if not directory.is_dir():
        raise HarnessError(f"{args.campaign}: not a campaign directory")
    target = args.out if args.out is not None else Path(args.campaign) / f"case_{args.case_id}.toml"
    output_file(target)
    try:
        written = write_case(args.campaign, args.case_id, target)
    except OSError as exc:
        raise HarnessError(f"{target}: cannot write the case: {exc.strerror or exc}") from None
    print(f"scenario: {written}")
    return 0
