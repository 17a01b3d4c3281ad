"""Every message is one line, never glued to a progress bar (issue 17 item 14).

Argparse's own usage errors printed 2-7 lines (the usage block); and an error raised while a
progress bar was open was printed on the bar's line (``harness margin m.toml --workers 0`` gave
``...0run [00:00, ?run/s]error: --workers...``). A line is read as a terminal shows it: the
text after its last carriage return.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"


def _shown(stderr: str) -> list[str]:
    """The lines a terminal shows: after each line's last carriage return, blank ones dropped."""
    lines = (line.rsplit("\r", 1)[-1].rstrip() for line in stderr.split("\n"))
    return [line for line in lines if line]


@pytest.fixture
def scen(tmp_path) -> Path:
    path = tmp_path / "m.toml"
    path.write_text(f'name = "m"\nmethods = ["open_loop"]\n[reference]\nfile = "{REFERENCE}"\n')
    return path


def _harness(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run the CLI; stderr decoded as bytes go (text=True would turn each "\r" into "\n")."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, env=env, cwd=cwd
    )
    proc.stderr = proc.stderr.decode()
    return proc


def test_workers_zero_is_one_line_before_any_bar(scen, tmp_path):
    proc = _harness("margin", str(scen), "--workers", "0", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert _shown(proc.stderr) == [
        "error: harness margin: --workers: expected an integer >= 1, got 0 "
        "(see harness margin --help)"
    ], proc.stderr
    assert "run/s" not in proc.stderr


def test_an_error_inside_an_open_bar_starts_its_own_line(scen, tmp_path):
    """No [margin] table: refused by the study after the progress bar opened."""
    proc = _harness("margin", str(scen), "--executor", "serial", cwd=tmp_path)
    shown = _shown(proc.stderr)
    assert proc.returncode == 2, proc.stderr
    assert len(shown) == 1 and shown[0].startswith("error: "), repr(proc.stderr)
    assert "no [margin] table" in shown[0]


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["run"], "the following arguments are required: SCENARIO"),
        (["bench", "{s}", "--repeat", "x"], "--repeat: expected an integer, got 'x'"),
        (["campaign", "{s}", "--samples", "1.5"], "--samples: expected an integer, got '1.5'"),
        (["campaign", "{s}", "--executor", "cloud"], "--executor: invalid choice: 'cloud'"),
        (["case", "{d}", "abc"], "CASE_ID: expected an integer, got 'abc'"),
        (["case", "{d}", "-1"], "CASE_ID: expected an integer >= 0, got -1"),
        (["check", "{d}", "--confidence", "2"], "--confidence: expected a number in (0, 1)"),
        (["falsify", "{s}", "--budget", "1"], "--budget: expected an integer >= 2, got 1"),
        (["margin", "{s}", "--seeds", "0"], "--seeds: expected an integer >= 1, got 0"),
        (["nosuchcommand"], "invalid choice: 'nosuchcommand'"),
    ],
)
def test_usage_errors_are_one_line(scen, tmp_path, capsys, argv, says):
    argv = [a.format(s=scen, d=tmp_path) for a in argv]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error: harness"), err
    assert says in err, err
