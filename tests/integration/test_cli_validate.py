"""Tests of ``python -m harness validate`` run as a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness.cli.app import main


def run_harness(repo_root: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(repo_root) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, "-m", "harness", *args],
        cwd=repo_root,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_validate_good_file(repo_root, tmp_scenario):
    path = tmp_scenario("[guidance]\nhorizon = 9\n", name="good.toml")
    proc = run_harness(repo_root, "validate", str(path))
    assert proc.returncode == 0, f"expected exit 0, got {proc.returncode}: {proc.stderr}"
    assert proc.stdout.strip() == f"ok: {path}"
    assert proc.stderr == ""


def test_validate_bad_file(repo_root, tmp_scenario):
    path = tmp_scenario('[guidance]\nhorizon = "seven"\n', name="bad.toml")
    proc = run_harness(repo_root, "validate", str(path))
    assert proc.returncode == 2, f"expected exit 2, got {proc.returncode}"
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {proc.stderr!r}"
    assert "Traceback" not in proc.stderr
    assert str(path) in lines[0] and "[guidance] horizon" in lines[0], lines[0]
    expected = f'error: {path}: [guidance] horizon: expected an integer in [2, 100], got "seven"'
    assert lines[0] == expected, f"expected {expected!r}, got {lines[0]!r}"


def test_validate_several_files_reports_each(repo_root, tmp_scenario):
    good = tmp_scenario("", name="a.toml")
    bad = tmp_scenario("sed = 1\n", name="b.toml")
    proc = run_harness(repo_root, "validate", str(good), str(bad))
    assert proc.returncode == 2
    assert proc.stdout.strip() == f"ok: {good}"
    assert proc.stderr.splitlines() == [f"error: {bad}: sed: unknown key; did you mean 'seed'?"]


def test_validate_allow_missing_reference(tmp_scenario, capsys):
    path = tmp_scenario("", reference=None)
    assert main(["validate", str(path)]) == 2
    assert "[reference] file: file not found" in capsys.readouterr().err
    assert main(["validate", "--allow-missing-reference", str(path)]) == 0
    assert capsys.readouterr().out.strip() == f"ok: {path}"


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("harness ")


def test_usage_error_exit_code(capsys):
    assert main([]) == 2
    assert main(["no-such-command"]) == 2


def test_harness_error_is_one_line(monkeypatch, capsys):
    from harness.cli import app as cli
    from harness.errors import PlantError

    def boom(args):
        raise PlantError("aircraft/ghame: missing deck")

    def add_boom_parser(subparsers):
        parser = subparsers.add_parser("boom")
        parser.set_defaults(func=boom)
        return parser

    monkeypatch.setattr(cli, "SUBCOMMANDS", (*cli.SUBCOMMANDS, add_boom_parser))
    assert main(["boom"]) == 2
    assert capsys.readouterr().err == "error: aircraft/ghame: missing deck\n"


def test_keyboard_interrupt_exit_130(monkeypatch, capsys):
    from harness.cli import app as cli

    def interrupted(args):
        raise KeyboardInterrupt

    def add_parser(subparsers):
        parser = subparsers.add_parser("slow")
        parser.set_defaults(func=interrupted)
        return parser

    monkeypatch.setattr(cli, "SUBCOMMANDS", (*cli.SUBCOMMANDS, add_parser))
    assert main(["slow"]) == 130


def test_other_exceptions_propagate(monkeypatch):
    from harness.cli import app as cli

    def bug(args):
        raise ZeroDivisionError

    def add_parser(subparsers):
        parser = subparsers.add_parser("bug")
        parser.set_defaults(func=bug)
        return parser

    monkeypatch.setattr(cli, "SUBCOMMANDS", (*cli.SUBCOMMANDS, add_parser))
    with pytest.raises(ZeroDivisionError):
        main(["bug"])
