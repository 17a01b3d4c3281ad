"""The manifest of a campaign or study directory: one fsync'd JSON line per finished case.

``manifest.jsonl`` is append-only. Each line is the record of one case (``case_id``,
``seed``, ``case_wall_s``, ``pid``, ``rows``: one run summary per method, and whatever the
writer adds, such as a study's ``key``), written, flushed and fsync'd as the case ends. It is
the record: killing the writer (even ``kill -9``) loses at most the cases in flight, and a
torn last line is dropped on resume. :mod:`harness.run.campaign` and :mod:`harness.studies.engine`
write and read it through this module only.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from harness.results.contract import failed_row
from harness.results.io import jsonable

__all__ = [
    "MANIFEST",
    "append",
    "append_many",
    "failed_record",
    "first_difference",
    "read_record",
    "scan",
]

log = logging.getLogger(__name__)

#: The manifest's file name in its directory.
MANIFEST = "manifest.jsonl"


def scan(path: Path, repair: bool = False, n_cases: int | None = None) -> dict[int, int]:
    """Map case_id -> byte offset of its line; a torn or unreadable last line is ignored.

    Parameters
    ----------
    path : pathlib.Path
        The manifest (absent: an empty map).
    repair : bool
        Truncate the file after its last complete line, so that appending starts on a fresh
        line.
    n_cases : int, optional
        Drop, with a warning naming the line, a line whose case_id is outside the case table
        (negative, or past its end).

    Returns
    -------
    dict
        The first line of each case_id.
    """
    index: dict[int, int] = {}
    if not path.is_file():
        return index
    good_end = 0
    with open(path, "rb") as fh:
        offset = 0
        for number, line in enumerate(fh, start=1):
            start, offset = offset, offset + len(line)
            if not line.endswith(b"\n"):
                log.warning("%s: dropping a torn last line (%d bytes)", path, len(line))
                break
            try:
                case_id = int(json.loads(line)["case_id"])
            except (ValueError, KeyError, TypeError):
                log.warning("%s: dropping an unreadable line at byte %d", path, start)
                continue
            if n_cases is not None and not 0 <= case_id < n_cases:
                log.warning(
                    "%s: line %d: dropping case_id %d, outside the case table (0..%d)",
                    path, number, case_id, n_cases - 1,
                )  # fmt: skip
                good_end = offset
                continue
            index.setdefault(case_id, start)
            good_end = offset
    if repair and path.stat().st_size != good_end:
        with open(path, "r+b") as fh:
            fh.truncate(good_end)
    return index


def read_record(fh: IO[bytes], offset: int) -> dict[str, Any]:
    """The record on the line at byte `offset` of the open manifest `fh` (from :func:`scan`)."""
    fh.seek(offset)
    return json.loads(fh.readline())


def failed_record(
    task: dict[str, Any], exc: BaseException, methods: Sequence[str], bounds: dict | None = None
) -> dict[str, Any]:
    """The record of a case whose task raised in the executor (one failed row each)."""
    reason = f"{type(exc).__name__}: {exc}"
    return {
        "case_id": task["case_id"],
        "seed": task["seed"],
        "case_wall_s": None,
        "pid": None,
        "rows": [failed_row(m, reason, bounds) for m in methods],
    }


def append(fh: IO[str], record: dict[str, Any]) -> None:
    """Write `record` as one line of the manifest open for appending, and fsync it."""
    fh.write(json.dumps(jsonable(record), separators=(",", ":")) + "\n")
    fh.flush()
    os.fsync(fh.fileno())


def append_many(fh: IO[str], records: Sequence[dict[str, Any]]) -> None:
    """Write `records` (the cases of one executor task) as lines, with one fsync for all.

    They arrive together, so a kill loses all of them or none of them either way; one fsync
    a task instead of one a case keeps the driver's share of a core small (an fsync costs
    about a millisecond, a point-mass case about fifteen).
    """
    fh.write("".join(json.dumps(jsonable(r), separators=(",", ":")) + "\n" for r in records))
    fh.flush()
    os.fsync(fh.fileno())


def first_difference(a: Any, b: Any, prefix: str = "") -> str:
    """The dotted path of the first key where the settings `a` and `b` differ (sorted keys).

    What a resume names when a directory's stored settings are not the ones given.
    """
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return first_difference(a.get(k), b.get(k), f"{prefix}{k}.")
    return prefix.rstrip(".") or "(the whole file)"
