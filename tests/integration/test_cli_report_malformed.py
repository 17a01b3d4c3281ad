"""``report`` and ``compare`` on malformed study files and read-only places (issue 17 item 11).

A study document written by the harness has every key and no NaN (NaN is written as null);
one that lacks a key, holds a NaN, or a string where a number belongs is refused in one line
naming the file, instead of a traceback from deep in the report.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from harness.cli.app import main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
SCENARIO = f"""
name = "s"
seed = 2023
methods = ["tmpsp_classic"]
[reference]
file = "{REFERENCE}"
[campaign.dispersions]
deviations.drho = {{ dist = "uniform", low = -0.05, high = 0.05 }}
deviations.dct = {{ dist = "uniform", low = -0.02, high = 0.02 }}
"""


@pytest.fixture(scope="module")
def studies(tmp_path_factory) -> dict[str, Path]:
    """A real falsify and sensitivity study (a few cheap runs each)."""
    top = tmp_path_factory.mktemp("studies")
    scen = top / "s.toml"
    scen.write_text(textwrap.dedent(SCENARIO))
    common = ["--executor", "serial", "--quiet"]
    f, s = top / "f", top / "s"
    assert main(["falsify", str(scen), "--budget", "4", "--out", str(f), *common]) == 0
    assert main(["sensitivity", str(scen), "--samples", "2", "--out", str(s), *common]) == 0
    return {"falsify": f, "sensitivity": s}


def _tamper(src: Path, dst: Path, name: str, edit) -> Path:
    dst.mkdir()
    doc = json.loads((src / name).read_text())
    text = edit(doc)
    (dst / name).write_text(text if isinstance(text, str) else json.dumps(doc))
    return dst


def _drop_worst(doc):
    del doc["worst"]


def _nan_robustness(doc):
    doc["worst"]["robustness"] = float("nan")
    return json.dumps(doc)  # NaN, as json writes it: not what the harness writes (null)


def _string_index(doc):
    output = next(iter(doc["outputs"].values()))
    key = next(iter(output))
    first = next(iter(output[key]))
    output[key][first] = "large"


CASES = [
    ("falsify", "falsify.json", _drop_worst, "missing key 'worst'"),
    ("falsify", "falsify.json", _nan_robustness, "NaN where a number belongs"),
    ("sensitivity", "sensitivity.json", _string_index, "not a sensitivity study document"),
]


@pytest.mark.parametrize(("kind", "name", "edit", "says"), CASES)
def test_a_malformed_study_document_is_one_line(studies, tmp_path, capsys, kind, name, edit, says):
    bad = _tamper(studies[kind], tmp_path / "bad", name, edit)
    assert main(["report", str(bad), "--format", "html"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert str(bad / name) in err and says in err, err
    assert not list(bad.glob("report*")), "no report was written"


def test_the_real_documents_still_report(studies, capsys):
    for d in studies.values():
        assert main(["report", str(d), "--format", "html"]) == 0, capsys.readouterr().err
        assert (d / "report.html").stat().st_size > 1000
