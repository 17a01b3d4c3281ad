"""The one command path: where a command writes, the lock on it, and how it stops.

Every command that writes resolves its output here, through :func:`output_dir` (a results
folder: run, campaign, margin, falsify, sensitivity, ladder) or :func:`output_file` (case,
report, compare, reference); both resolve the path with :func:`resolve_out`:

- the default folder is ``results/<safe name>`` (:func:`safe_folder_name`: a scenario named
  ``../../x`` writes ``results/x``, never above the working folder);
- ``--out`` is refused (one line, exit 2) when it is an existing file, lies under ``/proc``,
  ``/sys`` or ``/dev``, is a symlink loop, has a file as a parent, or lies on a read-only file
  system or in a folder the user may not write;
- a folder holds one kind of result (:data:`KINDS`): another kind there is refused, or removed
  with ``--overwrite`` (only the files the harness writes for that kind).

:func:`locked` then takes the folder: an OS file lock (``fcntl.flock`` on ``DIR/.harness.lock``),
held for the command's life and released by the OS when the process ends, however it ends. A
second writer gets one line and exit 2 instead of interleaving its cases with the first's.

:class:`StopSignals` makes SIGTERM behave as Ctrl-C (a ``KeyboardInterrupt`` in the main
thread) for every command; :func:`harness.cli.app.main` installs it around each command.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import logging
import os
import re
import signal
from collections.abc import Iterator
from pathlib import Path

from harness.cli.options import EXIT_INTERRUPTED
from harness.errors import HarnessError

__all__ = [
    "KINDS",
    "LOCK_NAME",
    "StopSignals",
    "current_stop",
    "kind_in",
    "locked",
    "one_kind",
    "output_dir",
    "output_file",
    "check_writable",
    "resolve_out",
    "safe_folder_name",
    "stopping_on_signals",
]

_LOG = logging.getLogger("harness.cli.app")

#: The kinds of result a folder can hold (one at a time).
KINDS = ("run", "campaign", "margin", "falsify", "sensitivity", "ladder", "reliability")
#: The lock file of a results folder (removed when its writer ends).
LOCK_NAME = ".harness.lock"
#: Pseudo file systems no result is ever written to.
FORBIDDEN_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))

# The files the harness writes for each kind (what --overwrite removes of another kind).
_CAMPAIGN_FILES = ("manifest.jsonl", "cases.csv", "campaign.json", "results.csv", "summary.json")
_STUDY_FILES = {
    "margin": ("manifest.jsonl", "study.json", "margin.json", "margin.txt"),
    "falsify": ("manifest.jsonl", "study.json", "falsify.json", "worst.toml"),
    "sensitivity": ("manifest.jsonl", "study.json", "sensitivity.json"),
    "ladder": ("manifest.jsonl", "study.json", "ladder.json"),
    "reliability": ("manifest.jsonl", "study.json", "reliability.json", "worst.toml"),
}


def safe_folder_name(name: str) -> str:
    """A scenario name made safe as one folder name under ``results/``.

    Every character outside ``A-Z a-z 0-9 _ . -`` becomes ``_`` (so ``/`` makes no nested
    folder), and leading or trailing dots and underscores are stripped (so ``..`` climbs
    nowhere): ``"../../escape"`` -> ``"escape"``. An empty result is ``"scenario"``.
    """
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._")
    return safe[:100] or "scenario"


def resolve_out(value: str | Path, flag: str = "--out") -> Path:
    """Resolve an output path; refuse a symlink loop, a file as a parent, the pseudo file systems.

    Raises
    ------
    HarnessError
        One line naming `flag` and `value`.
    """
    try:
        resolved = Path(value).expanduser().resolve(strict=False)
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise HarnessError(f"{flag} {value}: cannot resolve the path: {exc}") from None
    for root in FORBIDDEN_ROOTS:
        if resolved == root or resolved.is_relative_to(root):
            raise HarnessError(f"{flag} {value}: is under {root}, not a place for results")
    for parent in resolved.parents:
        if parent.exists() and not parent.is_dir():
            raise HarnessError(f"{flag} {value}: {parent} is a file, not a directory")
    try:
        os.stat(resolved)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise HarnessError(f"{flag} {value}: a symlink loop") from None
    return resolved


def check_writable(resolved: Path, flag: str, value: str | Path) -> None:
    """Refuse a path whose nearest existing folder cannot be written (read-only mount, mode)."""
    probe = resolved
    while not probe.exists():
        probe = probe.parent
    if probe.is_dir() and not os.access(probe, os.W_OK | os.X_OK):
        # os.access sees a read-only file system (EROFS) even for root, and the mode otherwise.
        raise HarnessError(f"{flag} {value}: {probe} is not writable (read-only or no permission)")


def output_dir(
    value: str | None, name: str, kind: str, *, overwrite: bool = False, suffix: str = ""
) -> Path:
    """The results folder of a command: ``--out`` checked, or ``results/<safe name><suffix>``.

    Parameters
    ----------
    value : str or None
        ``--out`` as given.
    name : str
        The scenario's name (made safe by :func:`safe_folder_name` for the default).
    kind : str
        One of :data:`KINDS`: what the command writes.
    overwrite : bool
        ``--overwrite``: remove another kind's result instead of refusing.
    suffix : str
        Appended to the default folder name (``"_margin"``).

    Returns
    -------
    pathlib.Path
        The folder (as given, or relative to the working folder), not yet created.

    Raises
    ------
    HarnessError
        A bad ``--out`` (see the module docstring), or another kind's result there.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown result kind {kind!r}")
    flag = "--out"
    if value is None:
        out = Path("results") / safe_folder_name(f"{name}{suffix}")
        value = str(out)
    else:
        out = Path(value)
    resolved = resolve_out(value, flag)
    if resolved.exists() and not resolved.is_dir():
        raise HarnessError(f"{flag} {value}: is an existing file (--out names a directory)")
    check_writable(resolved, flag, value)
    one_kind(out, kind, overwrite)
    return out


def output_file(value: str | Path, flag: str = "--out", *, suffixes: tuple[str, ...] = ()) -> Path:
    """Check an output file path (a case scenario, a report prefix, a reference).

    Parameters
    ----------
    value : str or pathlib.Path
        The path as given.
    flag : str
        The option that gave it (for the message).
    suffixes : tuple of str
        Suffixes an existing file may have (a report's ``.html``/``.pdf``); empty: any file
        may be replaced by its writer's own check.

    Raises
    ------
    HarnessError
        A folder, a path under the pseudo file systems, a symlink loop, a file as a parent, a
        read-only place, or an existing file of another suffix.
    """
    resolved = resolve_out(value, flag)
    if resolved.is_dir():
        raise HarnessError(f"{flag} {value}: is a directory (expected a file name)")
    if suffixes and resolved.is_file() and resolved.suffix.lower() not in suffixes:
        raise HarnessError(f"{flag} {value}: is an existing file that is not a report")
    check_writable(resolved.parent if not resolved.exists() else resolved, flag, value)
    if resolved.exists() and not os.access(resolved, os.W_OK):
        raise HarnessError(f"{flag} {value}: is not writable")
    return Path(value)


# --------------------------------------------------------------------------------------------
# One kind per folder
# --------------------------------------------------------------------------------------------


def kind_in(out: Path) -> str | None:
    """The kind of result already in `out`: one of :data:`KINDS`, None (none) or "foreign".

    "foreign" is a ``summary.json`` or ``study.json`` the harness did not write.
    """
    study = out / "study.json"
    if study.exists():
        try:
            kind = json.loads(study.read_text()).get("kind")
        except (OSError, ValueError, UnicodeDecodeError, AttributeError):
            return "foreign"
        return kind if kind in _STUDY_FILES else "foreign"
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


def _remove(out: Path, kind: str) -> None:
    """Remove the files the harness wrote for a `kind` result in `out`."""
    if kind == "campaign":
        names: tuple[str, ...] = _CAMPAIGN_FILES
    elif kind in _STUDY_FILES:
        names = _STUDY_FILES[kind]
    else:
        try:
            runs = json.loads((out / "summary.json").read_text()).get("runs") or []
        except (OSError, ValueError, AttributeError):
            runs = []
        methods = [r.get("method") for r in runs if isinstance(r, dict)]
        names = (
            *(f"{m}.csv" for m in methods if isinstance(m, str) and safe_folder_name(m) == m),
            "summary.json",
        )
    for name in names:
        try:
            (out / name).unlink(missing_ok=True)
        except OSError as exc:
            raise HarnessError(f"{out / name}: cannot remove (--overwrite): {exc}") from None


def one_kind(out: Path, kind: str, overwrite: bool) -> None:
    """Refuse to write a `kind` result over another kind's, unless `overwrite`.

    With `overwrite` the other kind's files (all written by the harness) are removed, so the
    folder holds one kind; a study's own earlier files are removed too (a campaign's and a
    run's writers replace theirs themselves).
    """
    if not out.is_dir():
        return
    other = kind_in(out)
    if other == "foreign" and not overwrite:
        name = "study.json" if (out / "study.json").exists() else "summary.json"
        raise HarnessError(
            f"{out}/{name}: exists and is not a harness summary; not overwriting it "
            "(use another --out, or --overwrite)"
        )
    if other is None or other == "foreign":
        return
    if other == kind:
        if overwrite and kind in _STUDY_FILES:
            _LOG.warning("%s: replacing the %s study there (--overwrite)", out, kind)
            _remove(out, kind)
        return
    if not overwrite:
        raise HarnessError(
            f"{out}: holds a {other} result; a {kind} there would mix two kinds in one folder; "
            "use another --out, or --overwrite"
        )
    _LOG.warning("%s: replacing a %s result (--overwrite)", out, other)
    _remove(out, other)


# --------------------------------------------------------------------------------------------
# The lock
# --------------------------------------------------------------------------------------------


def _holder(path: Path) -> str:
    try:
        pid = path.read_text().strip()
    except OSError:
        return ""
    return f" (pid {pid})" if pid.isdigit() else ""


@contextlib.contextmanager
def locked(out: Path) -> Iterator[Path]:
    """Create `out` if needed and hold its lock while the block runs.

    The lock is ``fcntl.flock`` on ``out/.harness.lock``, which holds the writer's pid; the
    file is removed on exit, and the folder too when this call created it and nothing else
    was written. A process killed outright (``kill -9``) leaves the file, but the OS has
    released its lock, so the next writer takes it.

    Raises
    ------
    HarnessError
        The folder cannot be created or written, or another process holds its lock.
    """
    out = Path(out)
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HarnessError(
            f"{out}: cannot create the results folder: {exc.strerror or exc}"
        ) from None
    path = out / LOCK_NAME
    try:
        fd = _acquire(path)
    except BaseException:
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()
        raise
    try:
        yield out
    finally:
        with contextlib.suppress(OSError):
            path.unlink()  # still ours (checked on acquire); a waiting writer re-checks
        os.close(fd)  # releases the lock
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()  # only if empty: a command that failed before writing


def _acquire(path: Path) -> int:
    """Open and lock `path`; the file descriptor. Retries when the file was replaced meanwhile."""
    for _ in range(10):
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise HarnessError(
                f"{path.parent}: cannot write there: {exc.strerror or exc}"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise HarnessError(
                f"{path.parent}: another harness process{_holder(path)} is writing this folder "
                "(its lock is held); wait for it to finish, or use another --out"
            ) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:  # the file we locked is the one in the folder (not one its writer removed)
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return fd
        os.close(fd)
    raise HarnessError(f"{path.parent}: its lock file keeps changing; another writer is there")


# --------------------------------------------------------------------------------------------
# Ctrl-C and SIGTERM
# --------------------------------------------------------------------------------------------


class StopSignals:
    """While active, SIGTERM raises KeyboardInterrupt in the main thread, like Ctrl-C.

    So ``kill PID`` stops any command as Ctrl-C does: a campaign's or a study's workers are
    terminated and its finished cases kept (the executors terminate their workers on
    KeyboardInterrupt), and the exit code is 128 + 15.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old = None
        try:
            self._old = signal.signal(signal.SIGTERM, self._handle)
        except ValueError:  # not the main thread (an embedding application): leave it alone
            self._old = None

    def _handle(self, signum: int, frame: object) -> None:
        self.signum = signum
        raise KeyboardInterrupt

    def what(self) -> str:
        """``"terminated (SIGTERM)"`` or ``"interrupted"``."""
        return "terminated (SIGTERM)" if self.signum == signal.SIGTERM else "interrupted"

    def exit_code(self) -> int:
        """128 + the signal number, or :data:`~harness.cli.options.EXIT_INTERRUPTED`."""
        return 128 + self.signum if self.signum else EXIT_INTERRUPTED

    def restore(self) -> None:
        """Put the previous SIGTERM handler back."""
        if self._old is not None:
            signal.signal(signal.SIGTERM, self._old)
            self._old = None


_CURRENT: list[StopSignals] = []


@contextlib.contextmanager
def stopping_on_signals() -> Iterator[StopSignals]:
    """Install :class:`StopSignals` for the block (what :func:`harness.cli.app.main` does)."""
    stop = StopSignals()
    _CURRENT.append(stop)
    try:
        yield stop
    finally:
        _CURRENT.remove(stop)
        stop.restore()


def current_stop() -> StopSignals | None:
    """The :class:`StopSignals` of the running command, if any (for its interrupt message)."""
    return _CURRENT[-1] if _CURRENT else None
