"""Command-line interface: ``harness <subcommand> ...`` (also ``python -m harness``).

Each subcommand is a pair of module-level functions::

    def add_<name>_parser(subparsers) -> argparse.ArgumentParser:
        parser = subparsers.add_parser("<name>", help="...")
        parser.add_argument(...)
        parser.set_defaults(func=cmd_<name>)
        return parser

    def cmd_<name>(args: argparse.Namespace) -> int:
        ...  # import heavy modules here, not at the top of this file
        return 0

and registering it is one line: append ``add_<name>_parser`` to :data:`SUBCOMMANDS`.

A :class:`~harness.errors.HarnessError` raised by a subcommand is printed as one line,
``error: <message>``, on stderr with exit code 2 and no traceback; the message itself starts
with the offending file (see ``STYLE.md``). Ctrl-C exits with 130. Any other exception is a
bug and propagates with its traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence
from importlib import metadata

from harness.errors import HarnessError, ScenarioError

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

_LOG = logging.getLogger(__name__)
_DISTRIBUTION = "tmpsp-harness"

#: Exit code for a user error (bad scenario, missing file, bad arguments), as argparse uses.
EXIT_USAGE = 2
#: Exit code after Ctrl-C.
EXIT_INTERRUPTED = 130


def _version() -> str:
    try:
        return metadata.version(_DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return "unknown"


def _error(message: str) -> None:
    """Print one user-facing error line on stderr."""
    print(f"error: {message}", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# validate
# --------------------------------------------------------------------------------------------


def add_validate_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness validate SCENARIO [SCENARIO ...]``."""
    parser = subparsers.add_parser(
        "validate",
        help="check scenario files",
        description="Load and validate scenario files; print 'ok: <path>' for each good one "
        "and one error line for each bad one (exit code 2 if any is bad).",
    )
    parser.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--allow-missing-reference",
        action="store_true",
        help="do not require the [reference] file to exist (it is generated later)",
    )
    parser.set_defaults(func=cmd_validate)
    return parser


def cmd_validate(args: argparse.Namespace) -> int:
    """Validate each scenario file; return 0 if all are valid, else 2."""
    from harness.scenario import load_scenario

    status = 0
    for path in args.scenarios:
        try:
            load_scenario(path, require_reference=not args.allow_missing_reference)
        except ScenarioError as exc:
            _error(str(exc))
            status = EXIT_USAGE
        else:
            print(f"ok: {path}")
    return status


# --------------------------------------------------------------------------------------------
# Registry and entry point
# --------------------------------------------------------------------------------------------

#: The subcommands, in ``--help`` order. Each entry adds its parser and sets ``func``.
SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], argparse.ArgumentParser], ...] = (
    add_validate_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="harness",
        description="Verification harness for the adaptive EKF + improved T-MPSP ascent "
        "guidance of Ou et al. 2023 on the GHAME vehicle.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="log more (-v: info, -vv: debug)",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add_parser in SUBCOMMANDS:
        add_parser(subparsers)
    return parser


def _configure_logging(verbosity: int) -> None:
    level = logging.WARNING if verbosity <= 0 else logging.INFO if verbosity == 1 else logging.DEBUG
    logging.basicConfig(
        level=level,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        datefmt="%H:%M:%S",
        stream=sys.stderr,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the harness CLI.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 success, 2 user error (one line on stderr), 130 interrupted.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (argparse printed it)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    _configure_logging(args.verbose)
    try:
        return int(args.func(args))
    except HarnessError as exc:
        _error(str(exc))
        return EXIT_USAGE
    except KeyboardInterrupt:
        _error("interrupted")
        return EXIT_INTERRUPTED
