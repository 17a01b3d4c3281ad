"""Results storage: atomic writes, run summaries (``summary.json``) and time-history CSVs."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TextIO

import numpy as np


def _file_mode() -> int:
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


_FILE_MODE = _file_mode()


@contextlib.contextmanager
def atomic_writer(path: Path) -> Iterator[TextIO]:
    """Open a text file for streaming writes that appear at ``path`` only when complete.

    Writes go to a temp file in the same directory, which is fsync'd and renamed over
    ``path`` when the block ends; on an exception the temp file is removed and ``path`` is
    left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            yield fh
            fh.flush()
            os.fchmod(fh.fileno(), _FILE_MODE)  # mkstemp makes 0600; honour the umask instead
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temp file in the same directory and a rename."""
    with atomic_writer(path) as fh:
        fh.write(text)


def jsonable(obj: Any) -> Any:
    """`obj` ready for JSON: numpy numbers and arrays as Python ones, paths as strings.

    NaN and infinity become None (JSON has no such numbers); every JSON writer here stores this.
    """
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as indented JSON, atomically; NaN/inf become null."""
    atomic_write_text(path, json.dumps(jsonable(data), indent=2) + "\n")
