"""``harness compare DIR [DIR ...]``: one report putting several runs or campaigns side by side."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli.options import methods_arg
from harness.cli.report import (
    add_format_out,
    format_arg,
    print_written,
    report_target,
    results_dirs,
    write_checked,
)

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness compare DIR [DIR ...] [--labels a,b] [--format F] [--out PATH]``."""
    parser = subparsers.add_parser(
        "compare",
        help="one report putting several runs (or several campaigns) side by side",
        description="Compare results of one kind: point-mass against JSBSim, two guidance "
        "settings, before and after a change. Tables get one row per result, figures one line "
        "style per result; settings that differ between the results are marked.",
    )
    parser.add_argument("results", nargs="+", metavar="DIR", help="run or campaign directories")
    parser.add_argument("--labels", metavar="A,B", help="one label per DIR (default: dir names)")
    parser.add_argument(
        "--methods", metavar="A,B", help="compare only these methods (default: every method)"
    )
    add_format_out(parser, "./comparison")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Write the comparison report files; print their paths."""
    from reports.build import default_output, parse_formats, parse_labels, write_report

    dirs = results_dirs(args.results)
    labels = parse_labels(args.labels, len(dirs))
    formats = parse_formats(format_arg(args.format))
    methods = methods_arg(args.methods)
    out = report_target(args.out, default_output([Path(d) for d in dirs]))
    written = write_checked(
        lambda: write_report(dirs, out, formats, labels, methods), out or "./comparison"
    )
    print_written(written)
    return 0
