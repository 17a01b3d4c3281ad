"""SIGTERM to a campaign behaves like Ctrl-C: workers stop, finished cases kept, --resume named."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from harness.run.campaign import HOLD_ENV
from tests.fixtures.hold import Gate, alive, descendants

ROOT = Path(__file__).resolve().parents[2]


def test_sigterm_stops_workers_keeps_cases_and_says_resume(tmp_path):
    """SIGTERM while case 2 is held at a gate (the campaign cannot finish): exit 143, the
    finished cases kept and counted in a one-line message naming --resume, every worker
    stopped, and the summary marked interrupted."""
    shutil.copyfile(ROOT / "scenarios" / "paper_reference.csv", tmp_path / "paper_reference.csv")
    shutil.copyfile(ROOT / "scenarios" / "paper_reference.json", tmp_path / "paper_reference.json")
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'methods = ["proposed"]\n[campaign]\nsamples = 8\n[campaign.dispersions]\n'
        'deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }\n'
    )
    out = tmp_path / "c"
    gate = Gate(tmp_path / "gate", [2])
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{HOLD_ENV: str(gate.folder)})
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "campaign", str(scenario), "--workers", "2",
         "--out", str(out), "--quiet"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    manifest = out / "manifest.jsonl"
    try:
        held_by = gate.wait_started(2, proc)
        deadline = time.monotonic() + 180
        while not (manifest.is_file() and manifest.read_text().count("\n") >= 1):
            assert proc.poll() is None and time.monotonic() < deadline, "no case finished"
            time.sleep(0.05)
        workers = descendants(proc.pid)
        assert held_by in workers, f"expected case 2 in a worker, got pid {held_by}"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        gate.release()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, f"expected exit 143, got {proc.returncode}"
    kept = [json.loads(x) for x in manifest.read_text().splitlines()]
    done = len(kept)
    assert 1 <= done <= 7 and 2 not in {r["case_id"] for r in kept}, (
        f"expected the finished cases kept and held case 2 not among them, got {done}"
    )
    line = err.strip().splitlines()[-1]
    assert line.startswith("error: terminated (SIGTERM); ") and "--resume" in line, err
    assert f"{done} finished case" in line, line
    assert {r["pid"] for r in kept} <= workers, "expected the cases to run in observed workers"
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.05)
    left = sorted(p for p in workers if alive(p))
    assert not left, f"expected every worker stopped after SIGTERM, still running: {left}"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["execution"]["interrupted"] is True and summary["n_cases_done"] == done
