"""The shipped reliability scenarios fly: their nominal point (every distribution at its mean)
meets Table 1 with proposed, the law whose P(fail) they estimate (docs/results/reliability.md)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["paper_reliability", "paper_reliability_3sigma"])
def test_the_nominal_point_passes(tmp_path, name):
    out = tmp_path / name
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "run", str(ROOT / "scenarios" / f"{name}.toml"),
         "--out", str(out), "--quiet"],
        capture_output=True, text=True, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    runs = json.loads((out / "summary.json").read_text())["runs"]
    proposed = next(r for r in runs if r["method"] == "proposed")
    assert proposed["verdict"] in ("PASS", "WARN"), proposed["verdict"]
    assert proposed["robustness"] > 0, f"expected inside Table 1 at the mean, got {proposed}"
