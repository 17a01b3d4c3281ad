"""``harness report RESULTS_DIR``: the HTML and PDF report of a run, campaign or study.

Also the ``--report`` flag of the commands that write results (:func:`report_if_asked`) and
the ``--format``/``--out`` options ``report`` and ``compare`` share (:func:`add_format_out`,
:func:`report_target`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

from harness.cli.output import check_writable, output_file, resolve_out
from harness.errors import HarnessError

__all__ = [
    "add_format_out",
    "add_parser",
    "format_arg",
    "print_written",
    "report_if_asked",
    "report_target",
    "results_dirs",
    "run",
    "write_checked",
]


def add_format_out(parser: argparse.ArgumentParser, default_out: str) -> None:
    """Add ``--format F,G`` and ``--out PATH`` (a file prefix or a folder)."""
    parser.add_argument(
        "--format", metavar="F,G", help="comma-separated: html, pdf (default: both)"
    )
    parser.add_argument(
        "--out",
        metavar="PATH",
        help=f"output path; .html/.pdf is added per format (default: {default_out})",
    )


def format_arg(value: str | None) -> str | None:
    """Check ``--format`` has no empty name (the formats themselves: reports.build)."""
    if value is not None and not all(v.strip() for v in value.split(",")):
        raise HarnessError(f"--format: expected html, pdf or html,pdf, got {value!r}")
    return value


def report_target(value: str | None, default: Path) -> str | None:
    """Check a report's ``--out`` (a file prefix or an existing folder), or the default place.

    Returns `value` unchanged (None: the writer's default).

    Raises
    ------
    HarnessError
        As :func:`harness.cli.output.output_file` (an existing folder is accepted: the report
        goes inside it).
    """
    if value is None:
        resolved = resolve_out(default, "--out")
        check_writable(resolved, "--out", default)
        return None
    resolved = resolve_out(value, "--out")
    if resolved.is_dir():
        check_writable(resolved, "--out", value)
    else:
        output_file(value, suffixes=(".html", ".pdf"))
    return value


def print_written(written: dict) -> None:
    """One ``report: <path>`` line per file written."""
    for path in written.values():
        print(f"report: {path}")


def write_checked(write: Callable[[], dict], where: object) -> dict:
    """Call a report writer; an OS error while writing is one line naming `where`."""
    try:
        return write()
    except OSError as exc:
        raise HarnessError(f"{where}: cannot write the report: {exc.strerror or exc}") from None


def report_if_asked(args: argparse.Namespace, out: Path) -> None:
    """Build ``out/report.html`` and ``.pdf`` when the command was given ``--report``."""
    if getattr(args, "report", False):
        from reports.build import write_report

        print_written(write_checked(lambda: write_report([out]), out))


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness report RESULTS_DIR [--format html,pdf] [--out PATH]``."""
    parser = subparsers.add_parser(
        "report",
        help="self-contained HTML and PDF report of a run or campaign",
        description="Build the report of a run, campaign or study directory: scenario, bounds "
        "and provenance, the Table 2 analogue (runs) or the per-method campaign summary, and "
        "the figures. The HTML is one self-contained file; the PDF has the same content, "
        "paginated.",
    )
    parser.add_argument("results", metavar="RESULTS_DIR", help="a results directory")
    add_format_out(parser, "RESULTS_DIR/report")
    parser.set_defaults(func=run)
    return parser


def results_dirs(values: Sequence[str]) -> list[str]:
    """Check each results directory argument is a folder (one line otherwise)."""
    for value in values:
        resolved = resolve_out(value, "RESULTS_DIR")
        if resolved.exists() and not resolved.is_dir():
            raise HarnessError(f"{value}: a file, not a results directory")
    return list(values)


def run(args: argparse.Namespace) -> int:
    """Write the report files; print their paths."""
    from reports.build import parse_formats, write_report

    (results,) = results_dirs([args.results])
    formats = parse_formats(format_arg(args.format))
    out = report_target(args.out, Path(results) / "report")
    print_written(write_checked(lambda: write_report([results], out, formats), out or results))
    return 0
