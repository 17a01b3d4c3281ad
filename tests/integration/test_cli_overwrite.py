"""``--overwrite`` replaces another kind's result, so a folder holds one kind (issue 22 point 3).

Without it, each of these is refused (the hostile table, ``test_cli_hostile.py``); with it,
the other kind's files, all written by the harness, are removed and nothing else is.
"""

from __future__ import annotations

import json
from pathlib import Path

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
SCENARIO = f"""name = "s"
seed = 2023
methods = ["tmpsp_classic"]
[reference]
file = "{REFERENCE}"
[margin]
deviations.drho = {{ toward = 0.4, tolerance = 0.2 }}
"""
MARGIN = ("manifest.jsonl", "study.json", "margin.json", "margin.txt")


def test_a_margin_study_replaces_a_run_and_back(tmp_path, capsys):
    scen = tmp_path / "s.toml"
    scen.write_text(SCENARIO)
    out = tmp_path / "out"
    assert main(["run", str(scen), "--out", str(out), "--quiet"]) == 0
    (out / "notes.txt").write_text("mine\n")
    margin = ["margin", str(scen), "--seeds", "1", "--executor", "serial", "--quiet"]
    assert main([*margin, "--out", str(out)]) == 2, "a run is there: refused"
    assert "holds a run result" in capsys.readouterr().err
    assert main([*margin, "--out", str(out), "--overwrite"]) == 0, capsys.readouterr().err
    names = {p.name for p in out.iterdir()}
    assert names == {*MARGIN, "notes.txt"}, names
    assert json.loads((out / "study.json").read_text())["kind"] == "margin"
    # and a second --overwrite of the same kind starts the study again (no --resume needed)
    assert main([*margin, "--out", str(out), "--overwrite"]) == 0, capsys.readouterr().err
    assert main(["run", str(scen), "--out", str(out), "--quiet", "--overwrite"]) == 0
    names = {p.name for p in out.iterdir()}
    assert names == {"summary.json", "tmpsp_classic.csv", "notes.txt"}, names
