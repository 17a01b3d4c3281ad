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

ROOT = Path(__file__).resolve().parents[2]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie (exited, not yet reaped by its parent) counts as stopped.
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _children(pid: int) -> set[int]:
    """Every descendant of `pid` (via /proc), e.g. a process pool's workers."""
    out: set[int] = set()
    frontier = [pid]
    while frontier:
        parent = frontier.pop()
        for task in Path(f"/proc/{parent}/task").glob("*"):
            try:
                kids = (task / "children").read_text().split()
            except OSError:
                continue
            for kid in map(int, kids):
                if kid not in out:
                    out.add(kid)
                    frontier.append(kid)
    return out


def test_sigterm_stops_workers_keeps_cases_and_says_resume(tmp_path):
    shutil.copyfile(ROOT / "scenarios" / "paper_reference.csv", tmp_path / "paper_reference.csv")
    shutil.copyfile(ROOT / "scenarios" / "paper_reference.json", tmp_path / "paper_reference.json")
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'methods = ["proposed"]\n[campaign]\nsamples = 40\n[campaign.dispersions]\n'
        'deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }\n'
    )
    out = tmp_path / "c"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "campaign", str(scenario), "--workers", "2",
         "--out", str(out), "--quiet"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    manifest = out / "manifest.jsonl"
    deadline = time.monotonic() + 180
    workers: set[int] = set()
    while time.monotonic() < deadline and proc.poll() is None:
        workers |= _children(proc.pid)
        if manifest.is_file() and manifest.read_text().count("\n") >= 1:
            break
        time.sleep(0.05)
    assert proc.poll() is None, f"expected the campaign still running: {proc.communicate()}"
    workers |= _children(proc.pid)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, f"expected exit 143, got {proc.returncode}"
    done = manifest.read_text().count("\n")
    assert 1 <= done < 40, f"expected some cases kept, got {done}"
    line = err.strip().splitlines()[-1]
    assert line.startswith("error: terminated (SIGTERM); ") and "--resume" in line, err
    assert f"{done} finished case" in line, line
    case_pids = {json.loads(x)["pid"] for x in manifest.read_text().splitlines()}
    assert case_pids <= workers | {proc.pid}, "expected the cases to run in observed workers"
    time.sleep(1.0)
    left = sorted(p for p in workers if _alive(p))
    assert not left, f"expected every worker stopped after SIGTERM, still running: {left}"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["execution"]["interrupted"] is True and summary["n_cases_done"] == done
