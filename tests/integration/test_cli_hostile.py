"""Every subcommand against the same hostile inputs: exit 2, one stderr line, nothing written.

The hostile set (issue 22 point 3, issue 17 items 10-11):

- a scenario named ``../../x`` (commands that name their folder after the scenario): the
  results go to ``results/x...`` under the working folder, never above it;
- ``--out`` (or the path argument of a command without ``--out``) that is an existing file,
  lies under ``/proc``, is a symlink loop, lies in a read-only folder (a read-only bind mount:
  the tests run as root, whom a mode bit does not stop), or is a folder holding another kind of
  result.

Each hostile invocation must exit 2 with exactly one stderr line, no traceback, and leave the
sandbox byte for byte as it was. Cells that do not apply are left out of the table and named
here: ``validate``, ``bench``, ``check`` and ``warmup`` write nothing (their path argument is
tested instead); ``ladder`` gets the ``--out`` cells only (a whole ladder of flights is too
long for the name cell; its default folder comes from the same function); a report or
comparison ``--out`` that is a folder is a valid place for it (the report goes inside), so "a
folder holding another kind" does not apply to ``report``, ``compare`` and ``case`` (whose
``--out`` is a file: a folder there is tested as "a folder").
"""

from __future__ import annotations

import os
import subprocess
import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"

SCENARIO = f"""
name = "../../x"
seed = 2023
methods = ["tmpsp_classic"]
[reference]
file = "{REFERENCE}"
[campaign]
samples = 2
[campaign.dispersions]
deviations.drho = {{ dist = "uniform", low = -0.05, high = 0.05 }}
deviations.dct = {{ dist = "uniform", low = -0.02, high = 0.02 }}
[margin]
deviations.drho = {{ toward = 0.4, tolerance = 0.2 }}
"""


def _snapshot(root: Path) -> dict[str, bytes | str]:
    """Every path under `root` with its content (files), target (links) or "dir"."""
    out: dict[str, bytes | str] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = "-> " + os.readlink(p)
            elif p.is_dir():
                out[rel] = "dir"
            else:
                out[rel] = p.read_bytes()
    return out


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory) -> dict[str, Path]:
    """A working folder two levels down, a scenario, a run, a campaign and a read-only folder.

    The run and the campaign are real (one cheap method), made once for the module.
    """
    top = tmp_path_factory.mktemp("hostile")
    work = top / "a" / "b"
    work.mkdir(parents=True)
    scen = work / "s.toml"
    scen.write_text(textwrap.dedent(SCENARIO))
    cwd = os.getcwd()
    os.chdir(work)
    try:
        assert main(["run", str(scen), "--out", str(work / "run1"), "--quiet"]) in (0, 1)
        argv = ["campaign", str(scen), "--executor", "serial", "--quiet"]
        assert main([*argv, "--out", str(work / "camp")]) in (0, 1)
    finally:
        os.chdir(cwd)
    (work / "afile").write_text("not a folder\n")
    (work / "loop").symlink_to(work / "loop")
    run_like = work / "holds_run"
    run_like.mkdir()
    (run_like / "summary.json").write_text('{"kind": "run", "harness_version": "t", "runs": []}')
    study_like = work / "holds_margin"
    study_like.mkdir()
    (study_like / "study.json").write_text('{"kind": "margin"}')
    (study_like / "manifest.jsonl").write_text("")
    ro = work / "ro"
    ro.mkdir()
    mounted = (
        subprocess.run(["mount", "--bind", str(ro), str(ro)], capture_output=True).returncode == 0
        and subprocess.run(
            ["mount", "-o", "remount,ro,bind", str(ro)], capture_output=True
        ).returncode
        == 0
    )
    paths = {"top": top, "work": work, "scenario": scen, "ro": ro, "ro_mounted": mounted}
    yield paths
    if mounted:
        subprocess.run(["umount", str(ro)], check=False)


HOSTILE_OUT: dict[str, Callable[[dict], str]] = {
    "a file": lambda s: str(s["work"] / "afile"),
    "/proc/x": lambda s: "/proc/x",
    "a symlink loop": lambda s: str(s["work"] / "loop"),
    "a read-only folder": lambda s: str(s["ro"] / "out"),
    "a folder holding another kind": lambda s: "",  # per command, below
}

FOLDER_COMMANDS: dict[str, Callable[[dict], list[str]]] = {
    "run": lambda s: ["run", str(s["scenario"]), "--quiet"],
    "campaign": lambda s: ["campaign", str(s["scenario"]), "--executor", "serial", "--quiet"],
    "margin": lambda s: ["margin", str(s["scenario"]), "--seeds", "1", "--executor", "serial"],
    "falsify": lambda s: ["falsify", str(s["scenario"]), "--budget", "4", "--executor", "serial"],
    "sensitivity": lambda s: [
        "sensitivity",
        str(s["scenario"]),
        "--samples",
        "2",
        "--executor",
        "serial",
    ],
}
# The ladder flies a whole ladder of plants: its hostile --out cells only (refused before any
# run); its default folder is the studies' (results/<safe name>_ladder, same function).
OUT_ONLY: dict[str, Callable[[dict], list[str]]] = {
    "ladder": lambda s: ["ladder", str(s["scenario"]), "--executor", "serial"],
    "reliability": lambda s: ["reliability", str(s["scenario"]), "--executor", "serial"],
}
FILE_COMMANDS: dict[str, Callable[[dict], list[str]]] = {
    "report": lambda s: ["report", str(s["work"] / "run1")],
    "compare": lambda s: ["compare", str(s["work"] / "run1"), str(s["work"] / "camp")],
    "case": lambda s: ["case", str(s["work"] / "camp"), "0"],
}
# The path argument of the commands that write nothing (or write beside the scenario).
PATH_ARGS: dict[str, Callable[[dict, str], list[str]]] = {
    "validate": lambda s, p: ["validate", p],
    "bench": lambda s, p: ["bench", p, "--repeat", "1"],
    "check": lambda s, p: ["check", p],
    "warmup": lambda s, p: ["warmup", p],
    "report": lambda s, p: ["report", p],
    "case": lambda s, p: ["case", p, "0"],
    "compare": lambda s, p: ["compare", str(s["work"] / "run1"), p],
}


def _other_kind(s: dict, command: str) -> str:
    return str(s["work"] / ("holds_margin" if command == "run" else "holds_run"))


def _one_line_exit_2(argv: list[str], s: dict, capsys) -> str:
    before = _snapshot(s["top"])
    cwd = os.getcwd()
    os.chdir(s["work"])
    try:
        code = main(argv)
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err
    lines = [line.rsplit("\r", 1)[-1] for line in err.strip().split("\n")]
    assert code == 2, f"{argv}: expected exit 2, got {code}; stderr {err!r}"
    assert len(lines) == 1 and lines[0].startswith("error: "), f"{argv}: one line, got {err!r}"
    assert "Traceback" not in err
    after = _snapshot(s["top"])
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    assert not changed, f"{argv}: wrote {changed}"
    return lines[0]


def _need_ro(s: dict, what: str) -> None:
    if what == "a read-only folder" and not s["ro_mounted"]:
        pytest.skip("a read-only bind mount needs CAP_SYS_ADMIN (mount failed)")


@pytest.mark.parametrize("what", list(HOSTILE_OUT))
@pytest.mark.parametrize("command", [*FOLDER_COMMANDS, *OUT_ONLY])
def test_folder_commands_refuse_a_hostile_out(sandbox, capsys, command, what):
    _need_ro(sandbox, what)
    out = HOSTILE_OUT[what](sandbox) or _other_kind(sandbox, command)
    argv = {**FOLDER_COMMANDS, **OUT_ONLY}[command](sandbox)
    line = _one_line_exit_2([*argv, "--out", out], sandbox, capsys)
    assert out in line or "--out" in line, line


@pytest.mark.parametrize("what", [w for w in HOSTILE_OUT if w != "a folder holding another kind"])
@pytest.mark.parametrize("command", list(FILE_COMMANDS))
def test_file_commands_refuse_a_hostile_out(sandbox, capsys, command, what):
    _need_ro(sandbox, what)
    out = HOSTILE_OUT[what](sandbox)
    if command != "case" and what == "a file":
        pytest.skip("an existing .html/.pdf is a report's own; 'afile' (no suffix) is below")
    _one_line_exit_2([*FILE_COMMANDS[command](sandbox), "--out", out], sandbox, capsys)


@pytest.mark.parametrize("command", ["report", "compare"])
def test_a_report_never_replaces_a_file_that_is_not_a_report(sandbox, capsys, command):
    out = str(sandbox["work"] / "afile")
    line = _one_line_exit_2([*FILE_COMMANDS[command](sandbox), "--out", out], sandbox, capsys)
    assert "not a report" in line, line


def test_case_out_a_folder_is_refused(sandbox, capsys):
    out = str(sandbox["work"] / "holds_run")
    line = _one_line_exit_2([*FILE_COMMANDS["case"](sandbox), "--out", out], sandbox, capsys)
    assert "is a directory" in line, line


PATHS = {
    "a file": lambda s: str(s["work"] / "afile"),
    "/proc/x": lambda s: "/proc/x",
    "a symlink loop": lambda s: str(s["work"] / "loop"),
}


@pytest.mark.parametrize("what", list(PATHS))
@pytest.mark.parametrize("command", list(PATH_ARGS))
def test_hostile_path_arguments(sandbox, capsys, command, what):
    if what == "a file" and command in ("validate", "bench", "warmup"):
        pytest.skip("a scenario argument is a file: 'afile' is a bad scenario (below)")
    _one_line_exit_2(PATH_ARGS[command](sandbox, PATHS[what](sandbox)), sandbox, capsys)


@pytest.mark.parametrize("command", ["validate", "bench", "warmup"])
def test_a_file_that_is_not_a_scenario(sandbox, capsys, command):
    _one_line_exit_2(PATH_ARGS[command](sandbox, str(sandbox["work"] / "afile")), sandbox, capsys)


def test_reference_in_a_read_only_folder(sandbox, capsys, tmp_path):
    if not sandbox["ro_mounted"]:
        pytest.skip("a read-only bind mount needs CAP_SYS_ADMIN (mount failed)")
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "s.toml").write_text('name = "r"\n[reference]\nfile = "gen.csv"\n')
    assert subprocess.run(["mount", "--bind", str(ro), str(ro)]).returncode == 0
    try:
        subprocess.run(["mount", "-o", "remount,ro,bind", str(ro)], check=True)
        line = _one_line_exit_2(["reference", str(ro / "s.toml"), "--quiet"], sandbox, capsys)
        assert "not writable" in line, line
    finally:
        subprocess.run(["umount", str(ro)], check=False)


@pytest.mark.parametrize("command", list(FOLDER_COMMANDS))
def test_a_scenario_named_dot_dot_writes_under_results(tmp_path, capsys, command):
    """``name = "../../x"``: the default folder is ``results/x...`` in the working folder."""
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    scen = work / "s.toml"
    scen.write_text(textwrap.dedent(SCENARIO))
    before = _snapshot(tmp_path)
    cwd = os.getcwd()
    os.chdir(work)
    try:
        code = main([*FOLDER_COMMANDS[command]({"scenario": scen}), "--quiet"])
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err
    assert code in (0, 1), f"{command}: expected a result, got exit {code}: {err}"
    after = _snapshot(tmp_path)
    new = sorted(k for k in set(after) - set(before))
    outside = [k for k in new if not k.startswith("a/b/results")]
    assert not outside, f"{command}: wrote outside a/b/results: {outside}"
    folder = "x" if command in ("run", "campaign") else f"x_{command}"
    assert (work / "results" / folder).is_dir(), f"expected a/b/results/{folder}, got {new}"
    assert not any(p.name.startswith("x") for p in tmp_path.iterdir()), list(tmp_path.iterdir())
