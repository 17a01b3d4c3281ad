"""The numba disk cache follows every source a kernel is compiled from (guidance/core/cache.py)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# plant.dynamic_pressure is in plant.py; the density it returns comes from atmosphere.py.
PROBE = (
    "from guidance.core.plant import dynamic_pressure; "
    "print(repr(dynamic_pressure(20000.0, 1000.0, 0.0)[1]))"
)


def _probe(tree: Path, cache_dir: Path | None = None) -> float:
    """q from a new process on ``tree``: its in-tree cache (what users have), or ``cache_dir``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("NUMBA_DISABLE_JIT", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    proc = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, cwd=tree, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return float(proc.stdout.strip())


def test_editing_a_callee_file_recompiles_its_cached_callers(tmp_path):
    tree = tmp_path / "tree"
    shutil.copytree(ROOT / "guidance", tree / "guidance", ignore=shutil.ignore_patterns("*.nb*"))
    before = _probe(tree)  # compiles and caches plant.dynamic_pressure with the density inlined
    cached = list((tree / "guidance" / "core" / "__pycache__").glob("plant.dynamic_pressure*.nbi"))
    assert cached, "expected the kernel in the copy's on-disk cache"
    assert _probe(tree) == before  # loaded from the cache, same number
    # Change the gas constant in atmosphere.py only (plant.py is untouched).
    atmosphere = tree / "guidance" / "core" / "atmosphere.py"
    text = atmosphere.read_text()
    line = "R_AIR = 8314.32 / 28.9644"
    if line not in text:
        pytest.fail(f"expected the line {line!r} in guidance/core/atmosphere.py")
    atmosphere.write_text(text.replace(line, "R_AIR = 2 * 8314.32 / 28.9644"))
    after = _probe(tree)
    fresh = _probe(tree, tmp_path / "empty_cache")  # compiled from the edited sources
    assert fresh != before, "expected the edit to change q"
    assert after == fresh, (
        f"expected q of the edited atmosphere.py ({fresh!r} Pa), got {after!r} Pa: the cached "
        f"plant kernel was loaded stale (before the edit: {before!r} Pa)"
    )
