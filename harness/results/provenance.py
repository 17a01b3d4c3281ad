"""Provenance of a report: the harness's git commit and the versions of the packages it runs on."""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["PACKAGES", "environment", "harness_version"]

#: The packages whose versions a report records.
PACKAGES = ("numpy", "scipy", "pandas", "filterpy", "jsbsim", "matplotlib")


def _git_commit(root: Path) -> str | None:
    """The commit of the checkout at `root` (with ``+dirty`` for local changes), or None."""
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}+dirty" if dirty else head or None


def harness_version() -> str:
    """The installed version of the harness, or "unknown" when it runs from a bare checkout."""
    try:
        return metadata.version("tmpsp-harness")
    except metadata.PackageNotFoundError:
        return "unknown"


def environment() -> dict[str, str]:
    """What this process runs on: time, harness version and commit, Python and package versions.

    Returns
    -------
    dict of str to str
        ``built_utc``, ``harness_version``, ``git_commit`` ("unknown" outside a git checkout),
        ``python``, and one entry per package of :data:`PACKAGES` ("not installed" if absent).
    """
    out = {
        "built_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "harness_version": harness_version(),
        "git_commit": _git_commit(Path(__file__).resolve().parents[1]) or "unknown",
        "python": platform.python_version(),
    }
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out
