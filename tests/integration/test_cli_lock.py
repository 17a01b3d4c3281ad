"""A results folder is locked by the process writing it; SIGTERM stops every command as Ctrl-C.

Issue 17 item 3: two campaigns writing one folder at once both exited 0 and left a folder that
said ``complete`` with cases missing. The lock is an OS file lock (``fcntl.flock`` on
``DIR/.harness.lock``), so the tests hold it from another process, race-free: the second writer
must exit 2 with one line and write nothing; once the holder is gone (even by ``kill -9``) the
next writer proceeds and leaves no lock file behind.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"

HOLDER = """
import fcntl, os, sys
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, str(os.getpid()).encode())  # as a harness writer does
print("held", flush=True)
sys.stdin.read()
"""


def _scenario(tmp_path: Path, methods: str = '["tmpsp_classic"]', extra: str = "") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(
        f'name = "s"\nseed = 2023\nmethods = {methods}\n[reference]\nfile = "{REFERENCE}"\n'
        + textwrap.dedent(extra)
    )
    return path


def _hold(lock: Path) -> subprocess.Popen:
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(lock)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == "held"
    return proc


CAMPAIGN = """
[campaign]
samples = 2
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }
"""


def test_a_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path, capsys):
    scen = _scenario(tmp_path, extra=CAMPAIGN)
    out = tmp_path / "camp"
    out.mkdir()
    holder = _hold(out / ".harness.lock")
    try:
        argv = ["campaign", str(scen), "--out", str(out), "--executor", "serial", "--quiet"]
        code = main(argv)
        err = capsys.readouterr().err.strip()
        assert code == 2 and "\n" not in err, f"expected exit 2 and one line, got {code}: {err}"
        assert "another harness process" in err and "is writing this folder" in err, err
        assert sorted(p.name for p in out.iterdir()) == [".harness.lock"], list(out.iterdir())
        # every writer of a folder takes the same lock: run and the studies too
        assert main(["run", str(scen), "--out", str(out), "--quiet"]) == 2
        assert "is writing this folder" in capsys.readouterr().err
    finally:
        holder.kill()  # kill -9: the OS releases the lock, the stale file stays
        holder.wait()
    assert main(argv) == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_cases_done"] == 2 and summary["kind"] == "campaign"
    assert not (out / ".harness.lock").exists(), "the lock file is removed by its writer"


def test_the_refusal_names_the_holder_and_leaves_its_lock(tmp_path, capsys):
    """A writer refused by the lock names the holder and touches nothing of the holder's."""
    scen = _scenario(tmp_path)
    out = tmp_path / "r"
    out.mkdir()
    holder = _hold(out / ".harness.lock")
    try:
        assert main(["run", str(scen), "--out", str(out), "--quiet"]) == 2
        assert f"(pid {holder.pid})" in capsys.readouterr().err, "names the holder's pid"
        assert [p.name for p in out.iterdir()] == [".harness.lock"], "the holder's file stays"
    finally:
        holder.kill()
        holder.wait()


def _harness(*args: str, cwd: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        [sys.executable, "-m", "harness", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


SELF_TERM = """
import os, signal, sys
from harness.cli import app

def add(subparsers):
    parser = subparsers.add_parser("selfterm")
    parser.set_defaults(func=lambda args: os.kill(os.getpid(), signal.SIGTERM) or 0)
    return parser

app.SUBCOMMANDS = (*app.SUBCOMMANDS, add)
sys.exit(app.main(["selfterm"]))
"""


def test_sigterm_stops_any_command_like_ctrl_c():
    """Race-free: the command sends itself SIGTERM; main turns it into one line and 143."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-c", SELF_TERM], env=env, capture_output=True, text=True
    )
    assert proc.returncode == 128 + signal.SIGTERM, (proc.returncode, proc.stderr)
    assert proc.stderr == "error: terminated (SIGTERM)\n", proc.stderr


def test_sigterm_stops_a_margin_study_and_keeps_its_runs(tmp_path):
    """`harness margin` (which had no SIGTERM handler) ends like a campaign does."""
    scen = _scenario(
        tmp_path,
        methods='["proposed"]',
        extra="[margin]\ndeviations.drho = { toward = 0.4, tolerance = 0.0005 }\n",
    )
    out = tmp_path / "m"
    proc = _harness(
        "margin", str(scen), "--seeds", "3", "--executor", "serial", "--out", str(out),
        cwd=tmp_path,
    )  # fmt: skip
    # The first finished run is in the manifest: the study is flying. SIGTERM now.
    manifest = out / "manifest.jsonl"
    deadline = time.monotonic() + 600
    while not (manifest.exists() and manifest.read_bytes().count(b"\n") >= 1):
        assert proc.poll() is None, proc.communicate()[1].decode()[-2000:]
        assert time.monotonic() < deadline, "the study never started"
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    last = err.decode().rsplit("\n", 2)[-2].rsplit("\r", 1)[-1]
    assert proc.returncode == 128 + signal.SIGTERM, (proc.returncode, err.decode()[-2000:])
    assert last.startswith("error: terminated (SIGTERM); ") and "--resume" in last, last
    assert not (out / ".harness.lock").exists()
