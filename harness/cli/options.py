"""Helpers shared by the subcommand modules of the CLI (:mod:`harness.cli.app` and its siblings).

The one-line error, the exit codes, the output-path checks of ``run``, ``campaign`` and
``report``, the ``--methods`` option and the ``--report`` flag. :mod:`harness.cli.app` re-exports
them.
"""

from __future__ import annotations

import argparse
import logging
import re
import sys
from pathlib import Path

from harness.errors import HarnessError

# One logger name for the whole CLI, whichever of its modules logs (``-v`` shows harness.cli.app).
_LOG = logging.getLogger("harness.cli.app")

#: Exit code for a user error (bad scenario, missing file, bad arguments), as argparse uses.
EXIT_USAGE = 2
#: Exit code after Ctrl-C.
EXIT_INTERRUPTED = 130


def _error(message: str) -> None:
    """Print one user-facing error line on stderr (newlines inside it become spaces)."""
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# Output paths (run, campaign, report): write only where asked
# --------------------------------------------------------------------------------------------

#: Pseudo file systems no result is ever written to.
_FORBIDDEN_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))


def safe_folder_name(name: str) -> str:
    """A scenario name made safe as one folder name under ``results/``.

    Every character outside ``A-Z a-z 0-9 _ . -`` becomes ``_`` (so ``/`` makes no nested
    folder), and leading or trailing dots and underscores are stripped (so ``..`` climbs
    nowhere): ``"../../escape"`` -> ``"escape"``. An empty result is ``"scenario"``.
    """
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._")
    return safe[:100] or "scenario"


def _resolve_out(value: str | Path, flag: str = "--out") -> Path:
    """Resolve an output path; refuse a symlink loop and the pseudo file systems."""
    try:
        resolved = Path(value).expanduser().resolve()
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise HarnessError(f"{flag} {value}: cannot resolve the path: {exc}") from None
    for root in _FORBIDDEN_ROOTS:
        if resolved == root or resolved.is_relative_to(root):
            raise HarnessError(f"{flag} {value}: is under {root}, not a place for results")
    for parent in resolved.parents:
        if parent.exists() and not parent.is_dir():
            raise HarnessError(f"{flag} {value}: {parent} is a file, not a directory")
    return resolved


def _out_dir(value: str | None, scenario_name: str) -> Path:
    """The results directory of ``run``/``campaign``: ``--out`` checked, or the safe default."""
    if value is None:
        return Path("results") / safe_folder_name(scenario_name)
    resolved = _resolve_out(value)
    if resolved.exists() and not resolved.is_dir():
        raise HarnessError(f"--out {value}: is an existing file (--out names a directory)")
    return Path(value)


_CAMPAIGN_FILES = ("manifest.jsonl", "cases.csv", "campaign.json", "results.csv")


def _kind_in(out: Path) -> str | None:
    """The kind of result already in `out`: "run", "campaign", None (none) or "foreign".

    "foreign" is a summary.json the harness did not write.
    """
    import json

    if (out / "manifest.jsonl").is_file() or (out / "campaign.json").is_file():
        return "campaign"
    path = out / "summary.json"
    if not path.exists():
        return None
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return "foreign"
    if not isinstance(summary, dict) or "harness_version" not in summary:
        return "foreign"
    kind = summary.get("kind", "run")
    return kind if kind in ("run", "campaign") else "foreign"


def _one_kind(out: Path, kind: str, overwrite: bool) -> None:
    """Refuse to write a `kind` result over the other kind's, unless `overwrite`.

    With `overwrite` the other kind's files (all written by the harness) are removed, so the
    folder holds one kind.
    """
    other = _kind_in(out)
    if other == "foreign" and not overwrite:
        raise HarnessError(
            f"{out}/summary.json: exists and is not a harness summary; not overwriting it "
            "(use another --out, or --overwrite)"
        )
    if other in (None, "foreign", kind):
        return
    if not overwrite:
        raise HarnessError(
            f"{out}: holds a {other} result; a {kind} there would replace its summary.json; "
            "use another --out, or --overwrite"
        )
    _LOG.warning("%s: replacing a %s result (--overwrite)", out, other)
    if other == "campaign":
        for name in (*_CAMPAIGN_FILES, "summary.json"):
            (out / name).unlink(missing_ok=True)
    else:
        import json

        try:
            runs = json.loads((out / "summary.json").read_text()).get("runs") or []
        except (OSError, ValueError, AttributeError):
            runs = []
        for run in runs:
            method = run.get("method") if isinstance(run, dict) else None
            if isinstance(method, str) and safe_folder_name(method) == method:
                (out / f"{method}.csv").unlink(missing_ok=True)
        (out / "summary.json").unlink(missing_ok=True)


# --------------------------------------------------------------------------------------------
# --methods (run, bench, campaign, check, compare, the studies) and --report
# --------------------------------------------------------------------------------------------


def _methods_arg(value: str | None) -> tuple[str, ...] | None:
    if value is None:
        return None
    from harness.config.scenario import METHODS

    names = tuple(m.strip() for m in value.split(","))
    if not any(names):
        raise HarnessError(
            f"--methods: expected one or more of {', '.join(METHODS)}, got {value!r}"
        )
    if not all(names):
        raise HarnessError(f"--methods: an empty name in {value!r}")
    for name in names:
        if names.count(name) > 1:
            raise HarnessError(f"--methods: {name!r} is named twice")
        if name not in METHODS:
            import difflib

            close = difflib.get_close_matches(name, METHODS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; one of {', '.join(METHODS)}"
            raise HarnessError(f"--methods: unknown method {name!r}{hint}")
    return names


def _add_report_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--report",
        action="store_true",
        help="build DIR/report.html and DIR/report.pdf at the end (see `harness report`)",
    )


def _print_written(written: dict) -> None:
    for path in written.values():
        print(f"report: {path}")


def _report_if_asked(args: argparse.Namespace, out) -> None:
    if getattr(args, "report", False):
        from reports.build import write_report

        _print_written(write_report([out]))
