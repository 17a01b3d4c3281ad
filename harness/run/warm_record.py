"""A record, beside numba's cache, of the warm-ups that filled it.

A command whose cases fly in worker processes (a campaign, a study, the ladder) first warms
the numerical core in its own process, so that a cold cache compiles once there and the
workers load what it wrote (:func:`harness.cli.warmup.compile_first`). On a warm cache that
warm-up only loads the kernels, and that costs the driver about 0.9 s of imports and loading
before its first case: most of a small campaign's fixed cost (issue 21). This module lets the
driver skip it without importing numba: after a warm-up succeeds, :func:`record_warm` leaves
an empty file named by a :func:`stamp` of everything numba's cache depends on, in the cache's
own folder; :func:`is_warm` looks for it.

The stamp covers what makes numba recompile: the numba and Python versions, the CPU, the
cache folder, and each core source file's size, modification time and contents (numba keys
its index on the first two, ``guidance.core.cache`` on the last), with the plant type and
methods the warm-up flew (they decide which kernels and signatures compiled). Deleting the
cache folder deletes the records with it. A record can be wrong only when the cache is made
unusable behind its back with the files left in place; the workers then compile what they
miss, each for itself, and the campaign's numbers are the same.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import platform
import sys
from collections.abc import Iterable
from functools import lru_cache
from importlib import metadata
from pathlib import Path

__all__ = ["cache_folder", "core_folder", "is_warm", "record_warm", "stamp"]


def core_folder() -> Path:
    """The folder of :mod:`guidance.core`'s sources, found without importing it (numba)."""
    spec = importlib.util.find_spec("guidance.core")
    assert spec is not None and spec.submodule_search_locations
    return Path(next(iter(spec.submodule_search_locations)))


def cache_folder() -> Path:
    """Where numba caches the core: ``NUMBA_CACHE_DIR`` if set, else beside the sources."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    return Path(env) if env else core_folder() / "__pycache__"


@lru_cache(maxsize=1)
def _cpu() -> str:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or platform.machine()
    keep = [ln for ln in text.splitlines() if ln.startswith(("model name", "flags"))][:2]
    return "\n".join(keep) or platform.machine()


def stamp(plant: str, methods: Iterable[str], sources: Path | None = None) -> str:
    """A digest of what numba's cache of the core depends on, for one warm-up.

    Parameters
    ----------
    plant : str
        The plant type the warm-up flew (``point_mass``, ``jsbsim``).
    methods : iterable of str
        The methods it flew (order does not matter).
    sources : pathlib.Path, optional
        The core's source folder (default :func:`core_folder`).

    Returns
    -------
    str
        32 hex digits.
    """
    h = hashlib.sha256()
    try:
        numba_version = metadata.version("numba")
    except metadata.PackageNotFoundError:
        numba_version = "none"
    for part in (numba_version, sys.version, _cpu(), str(cache_folder()), plant):
        h.update(part.encode() + b"\0")
    h.update(",".join(sorted(set(methods))).encode() + b"\0")
    for path in sorted((sources or core_folder()).glob("*.py")):
        st = path.stat()
        h.update(f"{path.name}:{st.st_size}:{st.st_mtime_ns}:".encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()[:32]


def _record(plant: str, methods: Iterable[str]) -> Path:
    return cache_folder() / f".harness-warm-{stamp(plant, methods)}"


def is_warm(plant: str, methods: Iterable[str]) -> bool:
    """Whether a warm-up of `methods` on `plant` filled this cache, as it is now."""
    return _record(plant, methods).is_file()


def record_warm(plant: str, methods: Iterable[str]) -> None:
    """Record that a warm-up of `methods` on `plant` succeeded (best effort: never raises)."""
    try:
        path = _record(plant, methods)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    except OSError:  # a read-only cache: the next driver warms up again, as before
        pass
