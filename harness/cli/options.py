"""The flags the subcommands share, declared once, as argparse parent parsers (the dvc pattern).

A subcommand module builds its parser from these parents::

    parser = subparsers.add_parser("margin", parents=[SCENARIO, EXECUTION, OUTPUT, ...])

so ``--executor``, ``--workers``, ``--scheduler``, ``--resume``, ``--quiet``, ``--overwrite``,
``--report`` and ``--methods`` mean the same, and are checked the same way, in every command.
Integer flags are checked by argparse itself (:func:`int_at_least`), so ``--workers 0`` is a
one-line usage error before anything starts.

The parser class is :class:`OneLineParser`: a usage error is one line on stderr, ``error:
harness <command>: <message>``, and exit code 2, as for every other bad input.
"""

from __future__ import annotations

import argparse
import difflib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from harness.errors import HarnessError

__all__ = [
    "EXECUTION",
    "EXIT_INTERRUPTED",
    "EXIT_NOT_MET",
    "EXIT_OK",
    "EXIT_USAGE",
    "METHODS",
    "OVERWRITE",
    "QUIET",
    "REPORT",
    "RESUME",
    "SCENARIO",
    "OneLineParser",
    "add_out",
    "close_bars",
    "int_at_least",
    "methods_arg",
    "print_error",
    "samples_arg",
]

#: Exit code when every expectation is met.
EXIT_OK = 0
#: Exit code when an expectation is not met (a method outside its bounds, a failed case).
EXIT_NOT_MET = 1
#: Exit code for a user error (bad scenario, missing file, bad arguments), as argparse uses.
EXIT_USAGE = 2
#: Exit code after Ctrl-C (SIGTERM gives 128 + 15).
EXIT_INTERRUPTED = 130


def close_bars() -> None:
    """Close every open tqdm progress bar, so that the next line starts on a clean line."""
    tqdm_module = sys.modules.get("tqdm")
    if tqdm_module is None:
        return
    for bar in list(getattr(tqdm_module.tqdm, "_instances", ())):
        bar.close()


def print_error(message: str) -> None:
    """Print one user-facing error line on stderr, after closing any open progress bar.

    Newlines inside `message` become spaces: an error is always one line.
    """
    close_bars()
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr)


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are one line (no usage block) and exit 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``error: <prog>: <message>`` and exit with :data:`EXIT_USAGE`."""
        message = message.removeprefix("argument ")  # "--workers: expected ...", as ours read
        print_error(f"{self.prog}: {message} (see {self.prog} --help)")
        raise SystemExit(EXIT_USAGE)


# --------------------------------------------------------------------------------------------
# Argument types (argparse turns their ArgumentTypeError into the one-line usage error)
# --------------------------------------------------------------------------------------------


def int_at_least(least: int) -> Callable[[str], int]:
    """An argparse type: an integer >= `least` (``1e4`` is read as 10000)."""

    def parse(text: str) -> int:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not value.is_integer():
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
        if value < least:
            raise argparse.ArgumentTypeError(f"expected an integer >= {least}, got {text}")
        return int(value)

    parse.__name__ = f"integer >= {least}"
    return parse


def samples_arg(text: str) -> int:
    """``--samples``: an integer, also written as ``1e4`` (its range is checked by the command)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    return int(value)


def methods_arg(value: str | None) -> tuple[str, ...] | None:
    """Parse ``--methods a,b``: known method names, none twice (None when not given).

    Raises
    ------
    HarnessError
        An empty, unknown or repeated name (with a "did you mean" hint).
    """
    if value is None:
        return None
    from harness.config.scenario import METHODS as KNOWN

    names = tuple(m.strip() for m in value.split(","))
    if not any(names):
        raise HarnessError(f"--methods: expected one or more of {', '.join(KNOWN)}, got {value!r}")
    if not all(names):
        raise HarnessError(f"--methods: an empty name in {value!r}")
    for name in names:
        if names.count(name) > 1:
            raise HarnessError(f"--methods: {name!r} is named twice")
        if name not in KNOWN:
            close = difflib.get_close_matches(name, KNOWN, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; one of {', '.join(KNOWN)}"
            raise HarnessError(f"--methods: unknown method {name!r}{hint}")
    return names


# --------------------------------------------------------------------------------------------
# Parent parsers: each shared flag declared here, once
# --------------------------------------------------------------------------------------------


def _parent() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


#: ``SCENARIO``: the scenario TOML file.
SCENARIO = _parent()
SCENARIO.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")

#: ``--quiet``: no progress bar.
QUIET = _parent()
QUIET.add_argument("--quiet", action="store_true", help="no progress bar")

#: ``--overwrite``: replace what the output folder holds (another kind's result included).
OVERWRITE = _parent()
OVERWRITE.add_argument(
    "--overwrite",
    action="store_true",
    help="replace the result already in DIR (of this kind or another)",
)

#: ``--resume``: continue the campaign or study in DIR.
RESUME = _parent()
RESUME.add_argument(
    "--resume", action="store_true", help="continue in DIR (the finished runs are kept)"
)

#: ``--report``: build the report at the end.
REPORT = _parent()
REPORT.add_argument(
    "--report",
    action="store_true",
    help="build DIR/report.html and DIR/report.pdf at the end (see `harness report`)",
)

#: ``--strict``: a WARN verdict misses ``within`` too (run, campaign, check alike).
STRICT = _parent()
STRICT.add_argument(
    "--strict",
    action="store_true",
    help="a WARN verdict misses `within` too (default: within is met by PASS or WARN)",
)


def gate_exit(results: Path, *, strict: bool = False) -> int:
    """The gate of ``run``, ``campaign`` and ``check``: one judge, one wording, one exit code.

    Every method of the results folder is judged by :func:`harness.results.gate.check_results`
    (its verdicts against its ``[expect]``); each miss is one stderr line ``gate: ...``.

    Returns
    -------
    int
        :data:`EXIT_OK` when every method meets its expectation, else :data:`EXIT_NOT_MET`.
    """
    from harness.results.gate import check_results, gate_messages

    _, checks, summary = check_results(results, strict=strict)
    for line in gate_messages(checks, summary.get("kind") == "campaign"):
        print_error(f"gate: {line}")
    return EXIT_OK if all(c.meets for c in checks) else EXIT_NOT_MET


def execution_options(args: argparse.Namespace, progress: Any = None, **extra: Any) -> Any:
    """The execution options of a command's ``EXECUTION`` and ``RESUME`` flags.

    One :class:`~harness.run.options.ExecutionOptions` for every command that flies many runs;
    ``extra`` carries the campaign's own (``batch``, ``started_s``).
    """
    from harness.run.options import ExecutionOptions

    return ExecutionOptions(
        executor=args.executor,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=progress,
        **extra,
    )


#: ``--methods A,B``: a subset of the scenario's methods.
METHODS = _parent()
METHODS.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")

#: ``--executor``, ``--workers``, ``--scheduler``: where the runs of a campaign or study go.
EXECUTION = _parent()
EXECUTION.add_argument(
    "--executor",
    choices=("serial", "process", "dask"),
    default="process",
    help="where runs go (default: process, one worker per core)",
)
EXECUTION.add_argument(
    "--workers", type=int_at_least(1), help="worker processes (default: one per core)"
)
EXECUTION.add_argument(
    "--scheduler", metavar="ADDRESS", help="dask scheduler, e.g. tcp://10.0.0.5:8786"
)


def add_out(parser: argparse.ArgumentParser, default: str, what: str = "results directory") -> None:
    """Add ``--out DIR`` (the one output option; its checks: :mod:`harness.cli.output`)."""
    parser.add_argument("--out", metavar="DIR", help=f"{what} (default: {default})")
