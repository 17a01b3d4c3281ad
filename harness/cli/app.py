"""Command-line interface: ``harness <subcommand> ...`` (also ``python -m harness``).

One module per subcommand in :mod:`harness.cli` (the dvc pattern), each with two public
functions::

    def add_parser(subparsers) -> argparse.ArgumentParser:
        parser = subparsers.add_parser("<name>", parents=[...], help="...")
        parser.set_defaults(func=run)
        return parser

    def run(args: argparse.Namespace) -> int:
        ...  # import heavy modules here, not at the top of the module
        return 0

Registering one is a line of :data:`SUBCOMMANDS`. The flags they share are declared once, as
parent parsers, in :mod:`harness.cli.options`; the one command path (output folder, lock,
signals) is :mod:`harness.cli.output`; the logic is below the CLI (``harness.run``,
``harness.studies``, ``harness.results``, ``reports``).

A :class:`~harness.errors.HarnessError` raised by a subcommand is printed as one line,
``error: <message>``, on stderr with exit code 2 and no traceback (after closing any progress
bar); so is a usage error. Ctrl-C exits with 130, SIGTERM with 143, the same way in every
command. Any other exception is a bug and propagates with its traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence

from harness.cli import (
    bench,
    campaign,
    case,
    check,
    compare,
    falsify,
    ladder,
    margin,
    reference,
    report,
    run,
    sensitivity,
    validate,
    warmup,
)
from harness.cli.options import EXIT_USAGE, OneLineParser, print_error
from harness.cli.output import stopping_on_signals
from harness.errors import HarnessError
from harness.results.provenance import harness_version

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

_LOG = logging.getLogger(__name__)

#: The subcommands, in ``--help`` order. Each entry adds its parser and sets ``func``.
SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], argparse.ArgumentParser], ...] = (
    validate.add_parser,
    run.add_parser,
    reference.add_parser,
    bench.add_parser,
    campaign.add_parser,
    case.add_parser,
    check.add_parser,
    report.add_parser,
    compare.add_parser,
    margin.add_parser,
    falsify.add_parser,
    sensitivity.add_parser,
    ladder.add_parser,
    __import__("harness.cli.reliability", fromlist=["_"]).add_parser,
    warmup.add_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every registered subcommand."""
    parser = OneLineParser(
        prog="harness",
        description="Verification harness for the adaptive EKF + improved T-MPSP ascent "
        "guidance of Ou et al. 2023 on the GHAME vehicle.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {harness_version()}")
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="log more (-v: info, -vv: debug)",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add_parser in SUBCOMMANDS:
        sub = add_parser(subparsers)
        # -v after the subcommand too (`harness run x.toml -vv`); SUPPRESS keeps a -v given
        # before it.
        sub.add_argument(
            "-v", "--verbose", action="count", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return parser


class _BarSafeHandler(logging.StreamHandler):
    """A stderr log handler that clears open progress bars around each line (tqdm's write)."""

    def emit(self, record: logging.LogRecord) -> None:
        tqdm_module = sys.modules.get("tqdm")
        if tqdm_module is None or not getattr(tqdm_module.tqdm, "_instances", None):
            super().emit(record)
            return
        with tqdm_module.tqdm.external_write_mode(file=self.stream):
            super().emit(record)


def _configure_logging(verbosity: int) -> None:
    level = logging.WARNING if verbosity <= 0 else logging.INFO if verbosity == 1 else logging.DEBUG
    handler = _BarSafeHandler(sys.stderr)
    handler.setFormatter(
        logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s", datefmt="%H:%M:%S")
    )
    # force: an import that configured the root logger first must not swallow -v / -vv.
    logging.basicConfig(level=level, handlers=[handler], force=True)
    logging.captureWarnings(True)  # Python warnings too go through the bar-safe handler
    if verbosity >= 2:  # -vv is about the harness; third-party debug chatter stays out
        for name in ("numba", "matplotlib", "fontTools", "distributed", "asyncio", "PIL"):
            logging.getLogger(name).setLevel(logging.INFO)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the harness CLI.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 success, 1 an expectation not met, 2 user error (one line on stderr),
        130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (printed, one line)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    _configure_logging(args.verbose)
    _LOG.debug("harness %s: %s", harness_version(), " ".join(map(str, argv or sys.argv[1:])))
    with stopping_on_signals() as stop:
        try:
            return int(args.func(args))
        except HarnessError as exc:
            print_error(str(exc))
            return EXIT_USAGE
        except KeyboardInterrupt:
            print_error(stop.what())
            return stop.exit_code()
