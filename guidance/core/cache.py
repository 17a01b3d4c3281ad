"""Numba's on-disk cache, keyed on every source the kernels are compiled from.

Numba stamps a cached kernel with its own file only, so a kernel that calls into another file
(``plant.py`` into ``dynamics.py``, ``tables.py``, ``atmosphere.py``) or freezes constants of
another module (``guidance.ghame_constants``) would be loaded stale after that file changed:
old numerics, silently. :func:`install` adds the digest of all those sources to the stamp of
every kernel of this package, so editing any of them recompiles them all on the next call.

It wraps numba's own locators (the same cache folders) and must run before the first
``@njit(cache=True)`` of the package is decorated: ``guidance.core`` calls it on import.
"""

from __future__ import annotations

import hashlib
import logging
from functools import cache
from pathlib import Path

from numba.core import caching

_log = logging.getLogger(__name__)

CORE_DIR = Path(__file__).resolve().parent
# What the compiled code depends on: the kernels and the constants they freeze.
SOURCES = (*sorted(CORE_DIR.glob("*.py")), CORE_DIR.parent / "ghame_constants.py")


@cache
def sources_digest() -> str:
    """SHA-256 over the kernels' sources (read once per process)."""
    h = hashlib.sha256()
    for path in SOURCES:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _in_core(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().parent == CORE_DIR
    except OSError:
        return False


def _stamped(base: type) -> type:
    """``base`` for this package's files only, with the sources' digest in the stamp."""

    class Stamped(base):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not _in_core(py_file):
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return (super().get_source_stamp(), sources_digest())

    Stamped.__name__ = Stamped.__qualname__ = f"CoreStamped{base.__name__}"
    return Stamped


def install() -> None:
    """Put the stamped locators first in numba's list (once per process)."""
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)  # 0.6x
    classes = getattr(impl, "_locator_classes", None)
    if not isinstance(classes, list):
        _log.warning(
            "numba %s: no locator list to extend; cached kernels are stamped with their own "
            "file only (after editing guidance/core, clear its __pycache__)",
            getattr(caching, "__version__", "?"),
        )
        return
    if any(c.__name__.startswith("CoreStamped") for c in classes):
        return
    classes[:0] = [_stamped(c) for c in list(classes)]
