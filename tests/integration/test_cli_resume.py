"""A study's ``--resume`` takes the same scenario however it is named (issue 17 item 15).

The study's identity check (``harness/studies/engine.py``) compares the stored settings with
the new ones, the scenario's path among them; the CLI now loads the scenario from its absolute
path, so ``s.toml``, ``/abs/s.toml`` and ``../d/s.toml`` from another folder are the same
study, while another scenario is still refused.
"""

from __future__ import annotations

import os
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


def _margin(cwd: Path, capsys, *args: str) -> tuple[int, str, str]:
    old = os.getcwd()
    os.chdir(cwd)
    try:
        code = main(["margin", *args, "--seeds", "1", "--executor", "serial", "--quiet"])
    finally:
        os.chdir(old)
    out, err = capsys.readouterr()
    return code, out, err


def test_resume_accepts_the_same_scenario_by_any_path(tmp_path, capsys):
    d, other = tmp_path / "d", tmp_path / "other"
    d.mkdir()
    other.mkdir()
    (d / "s.toml").write_text(SCENARIO)
    code, out, err = _margin(d, capsys, "s.toml", "--out", "m")
    assert code == 0, err
    flown = int(out.split(" runs flown")[0].rsplit("\n", 1)[-1])
    assert flown > 0, out
    for cwd, scen, out_dir in (
        (d, str(d / "s.toml"), str(d / "m")),  # absolute
        (other, "../d/s.toml", "../d/m"),  # from another folder
    ):
        code, out, err = _margin(cwd, capsys, scen, "--out", out_dir, "--resume")
        assert code == 0, f"{scen} from {cwd}: {err}"
        assert out.startswith("0 runs flown"), f"expected every run kept, got {out!r}"
    (d / "s2.toml").write_text(SCENARIO.replace("seed = 2023", "seed = 7"))
    code, _, err = _margin(d, capsys, "s2.toml", "--out", "m", "--resume")
    assert code == 2 and "differ from the ones this study started with" in err, err
