"""End to end: without CasADi, `harness run --methods nmpc` is one line naming its extra, exit 2."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_run_nmpc_without_casadi_exits_2_naming_the_extra(tmp_path):
    shim = tmp_path / "shim"
    shim.mkdir()
    (shim / "casadi.py").write_text("raise ImportError(\"No module named 'casadi'\")\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(shim), str(ROOT)])}
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "run", str(ROOT / "scenarios" / "paper_comparison.toml"),
         "--methods", "nmpc", "--out", str(tmp_path / "out"), "--quiet"],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, f"expected exit 2, got {proc.returncode}: {proc.stderr}"
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, f"expected one line, got {lines}"
    assert "[nmpc]" in lines[0] and "CasADi" in lines[0], lines[0]
