"""``harness validate`` runs every check any command would run on the file (issue 17 item 13).

It passed scenarios that ``run`` refuses (a JSBSim aircraft the plant cannot use) and
``[margin]`` tables that ``margin`` refuses. Each case here is first shown refused by the
command that reads it, then by ``validate``, with the same one line.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
HEAD = f'name = "v"\nseed = 2023\nmethods = ["open_loop"]\n[reference]\nfile = "{REFERENCE}"\n'


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    return err.strip()


@pytest.mark.parametrize(
    ("body", "says"),
    [
        ("[margin]\ndeviations.drho = { toward = 0.0 }\n", "is the value the search starts from"),
        ("[margin]\nbox_scale = { toward = 2.0 }\n", "needs a [campaign.dispersions] box"),
        (
            "[campaign.dispersions]\n"
            'deviations.drho = { dist = "uniform", low = -0.1, high = 0.1 }\n'
            "[margin]\nbox_scale = { toward = 1000.0 }\n",
            "which the scenario refuses",
        ),
    ],
)
def test_validate_refuses_the_margin_tables_margin_refuses(tmp_path, capsys, body, says):
    scen = tmp_path / "m.toml"
    scen.write_text(HEAD + body)
    out = tmp_path / "out"
    assert main(["margin", str(scen), "--executor", "serial", "--out", str(out), "--quiet"]) == 2
    from_margin = _one_line(capsys)
    assert says in from_margin, from_margin
    assert main(["validate", str(scen)]) == 2
    assert _one_line(capsys) == from_margin


def test_validate_builds_the_jsbsim_plant_as_run_does(tmp_path, capsys):
    """An aircraft without its autopilot system: valid XML, but the plant needs its properties."""
    shutil.copytree(ROOT / "aircraft" / "ghame", tmp_path / "ghame")
    xml = tmp_path / "ghame" / "ghame.xml"
    text = xml.read_text()
    assert '<system file="systems/autopilot"/>' in text
    xml.write_text(text.replace('<system file="systems/autopilot"/>', ""))
    scen = tmp_path / "j.toml"
    scen.write_text(HEAD + f'[plant]\ntype = "jsbsim"\naircraft = "{xml}"\n')
    assert main(["run", str(scen), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    from_run = _one_line(capsys)
    assert "JSBSim property ghame/ap/" in from_run and "not found" in from_run, from_run
    assert main(["validate", str(scen)]) == 2
    assert _one_line(capsys) == from_run


def test_validate_still_passes_a_good_jsbsim_scenario(capsys):
    assert main(["validate", str(ROOT / "scenarios" / "jsbsim_nominal.toml")]) == 0
    assert capsys.readouterr().out.startswith("ok: ")
