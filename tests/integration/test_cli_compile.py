"""The first compile is announced and kept out of the figures (issue 22 point 5).

Each test runs the CLI in a subprocess on its own empty numba cache (``NUMBA_CACHE_DIR``), so
the compile is real: ``open_loop`` only, the cheapest method (the plant and dynamics kernels,
about 20 s of CPU). A warm run of ``open_loop`` takes about 0.02 s.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
ANNOUNCEMENT = "compiling the numerical core, first run only, about "


def _scenario(tmp_path: Path) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(
        f'name = "c"\nseed = 2023\nmethods = ["open_loop"]\n[reference]\nfile = "{REFERENCE}"\n'
        '[expect]\nopen_loop = "any"\n'
    )
    return path


def _harness(cache: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(cache))
    env.pop("NUMBA_DISABLE_JIT", None)
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, env=env
    )


def _row(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())["runs"][0]


def test_a_first_run_announces_the_compile_and_keeps_it_out_of_wall_s(tmp_path):
    scen, cache = _scenario(tmp_path), tmp_path / "cache"
    first = _harness(cache, "run", str(scen), "--out", str(tmp_path / "r1"))
    assert first.returncode == 0, first.stderr[-2000:]
    announced = [line for line in first.stderr.splitlines() if ANNOUNCEMENT in line]
    assert len(announced) == 1 and announced[0].startswith(ANNOUNCEMENT), first.stderr
    assert "compiling:" in first.stderr, "expected a progress bar while compiling"
    row = _row(tmp_path / "r1")
    assert row["compile_s"] > 2.0, f"expected the compile (seconds) in compile_s, got {row}"
    # wall_s is the flight alone: a warm open_loop run takes ~0.02 s, the compile >= 10 s.
    assert row["wall_s"] < 2.0 and row["wall_s"] < 0.1 * row["compile_s"], row
    assert "compile_s" in first.stdout.splitlines()[1], "the table shows compile_s when paid"

    second = _harness(cache, "run", str(scen), "--out", str(tmp_path / "r2"))
    assert second.returncode == 0, second.stderr[-2000:]
    assert ANNOUNCEMENT not in second.stderr, second.stderr
    row2 = _row(tmp_path / "r2")
    assert row2["compile_s"] == 0.0, row2
    assert "compile_s" not in second.stdout, "a run without a compile shows no compile_s"
    assert row2["terminal"] == row["terminal"], "the compile changes no number"


def test_warmup_compiles_ahead(tmp_path):
    scen, cache = _scenario(tmp_path), tmp_path / "cache"
    warm = _harness(cache, "warmup", str(scen), "--quiet")
    assert warm.returncode == 0, warm.stderr[-2000:]
    assert ANNOUNCEMENT in warm.stderr and warm.stdout.startswith("warm: "), warm.stdout
    run = _harness(cache, "run", str(scen), "--out", str(tmp_path / "r"))
    assert run.returncode == 0, run.stderr[-2000:]
    assert ANNOUNCEMENT not in run.stderr, run.stderr
    assert _row(tmp_path / "r")["compile_s"] == 0.0
