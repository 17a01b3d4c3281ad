"""A gate users can trust (issue 9): expectations, missing numbers, paths, hostile input.

Each test drives the CLI in-process (``harness.cli.app.main``) in a ``tmp_path`` sandbox. Runs fly
only ``open_loop`` (a fraction of a second) and campaigns use the serial executor with one or
two cases, so the whole file stays fast.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from harness.cli import app as cli

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"
SIDECAR = ROOT / "scenarios" / "paper_reference.json"
COMPARISON = ROOT / "scenarios" / "paper_comparison.toml"
BOUNDS = {
    "dh_m": 500.0,
    "dv_mps": 50.0,
    "dgamma_deg": 0.5,
    "q_max_kpa": 150.0,
    "alpha_min_deg": -3.0,
    "alpha_max_deg": 21.0,
    "throttle_min": 0.0,
    "throttle_max": 2.0,
    "alpha_rate_max_dps": 5.0,
}
CAMPAIGN = """
[campaign]
samples = 2
seed = 3
methods = ["open_loop"]
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.05, high = 0.05 }
"""


def _main(capsys, *args) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}: {err!r}"
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A scenario folder with a copy of the shipped reference and its sidecar."""
    d = tmp_path / "scen"
    d.mkdir()
    shutil.copyfile(REFERENCE, d / "paper_reference.csv")
    shutil.copyfile(SIDECAR, d / "paper_reference.json")
    return d


def _scenario(folder: Path, text: str = "", name: str = "s.toml") -> Path:
    path = folder / name
    path.write_text('methods = ["open_loop"]\n' + textwrap.dedent(text))
    return path


# --------------------------------------------------------------------------------------------
# 1. Expectations
# --------------------------------------------------------------------------------------------


def test_run_exit_follows_the_expectation(folder, tmp_path, capsys):
    """The open loop misses Table 1 on the Table 2 deviations: exit 0 when expected outside,
    1 with a line naming method, expectation and result when expected within."""
    deviations = "[deviations]\ndrho = 0.1\ndct = -0.05\ndcl = -0.1\ndcd = 0.1\n"
    outside = _scenario(folder, deviations + '[expect]\nopen_loop = "outside"\n', "out.toml")
    code, out, err = _main(capsys, "run", outside, "--out", tmp_path / "a", "--quiet")
    assert code == 0, f"expected exit 0 (open_loop outside, as expected), got {code}: {err}"
    row = next(line for line in out.splitlines() if line.startswith("open_loop"))
    assert "FAIL" in row and "outside" in row and row.endswith("met"), row
    entry = json.loads((tmp_path / "a" / "summary.json").read_text())["runs"][0]
    assert (entry["expect"], entry["meets_expectation"], entry["within_bounds"]) == (
        "outside",
        True,
        False,
    ), entry

    within = _scenario(folder, deviations, "in.toml")
    code, out, err = _main(capsys, "run", within, "--out", tmp_path / "b", "--quiet")
    assert code == 1, f"expected exit 1 (open_loop expected within), got {code}"
    line = _one_line(err)
    assert line.startswith("error: gate: open_loop: expected within, got 1 FAIL: run FAIL: "), err
    binding = json.loads((tmp_path / "b" / "summary.json").read_text())["runs"][0]["binding"]
    assert line.endswith(f": {binding}"), f"expected the binding requirement named: {line}"

    # check says it in the same words: one judge, one wording
    code, out, err = _main(capsys, "check", tmp_path / "b")
    assert code == 1 and _one_line(err) == line, err


def test_check_methods_and_json(folder, tmp_path, capsys):
    path = _scenario(folder, '[expect]\nopen_loop = "any"\n')
    assert _main(capsys, "run", path, "--out", tmp_path / "r", "--quiet")[0] == 0
    code, out, err = _main(capsys, "check", tmp_path / "r", "--json", "--methods", "open_loop")
    assert code == 0, err
    verdict = json.loads(out)
    assert verdict["passed"] is True and verdict["kind"] == "run"
    (m,) = verdict["methods"]
    assert (m["method"], m["expect"], m["meets_expectation"], m["cases"]) == (
        "open_loop",
        "any",
        True,
        1,
    ), m
    assert m["worst"]["dh_m"] == pytest.approx(
        abs(
            json.loads((tmp_path / "r" / "summary.json").read_text())["runs"][0]["terminal"]["dh_m"]
        )
    )
    code, _, err = _main(capsys, "check", tmp_path / "r", "--methods", "proposed")
    assert code == 2 and "--methods: proposed not in the result" in _one_line(err), err


def test_campaign_rows_carry_the_expectation(folder, tmp_path, capsys):
    path = _scenario(folder, '[expect]\nopen_loop = "any"\n' + CAMPAIGN)
    out = tmp_path / "c"
    code, _, err = _main(capsys, "campaign", path, "--executor", "serial", "--out", out, "--quiet")
    assert code == 0, err
    table = pd.read_csv(out / "results.csv")
    assert (table["expect"] == "any").all() and table["meets_expectation"].all(), table
    code, out_text, err = _main(capsys, "check", out, "--json")
    assert code == 0 and json.loads(out_text)["methods"][0]["expect"] == "any", err


# --------------------------------------------------------------------------------------------
# 2. The gate never passes missing numbers
# --------------------------------------------------------------------------------------------


def _run_entry(**terminal) -> dict:
    t = {"dh_m": 1.0, "dv_mps": 1.0, "dgamma_deg": 0.01}
    t.update(terminal)
    zero = {"alpha": 0, "throttle": 0, "alpha_rate": 0}
    return {
        "method": "proposed",
        "status": "ok",
        "reason": "",
        "terminal": t,
        "q_max_kpa": 120.0,
        "within_bounds": True,
        "violations": {"commanded": dict(zero), "applied": dict(zero)},
    }


def _write_run(d: Path, entry: dict) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    (d / "summary.json").write_text(json.dumps({"kind": "run", "bounds": BOUNDS, "runs": [entry]}))
    return d


@pytest.mark.parametrize(
    ("field", "value"),
    [("dh_m", None), ("dv_mps", ""), ("dgamma_deg", "abc"), ("dh_m", "NaN"), ("dh_m", math.nan)],
)
def test_run_summary_with_a_missing_number_fails(tmp_path, capsys, field, value):
    d = _write_run(tmp_path / "r", _run_entry(**{field: value}))
    code, out, err = _main(capsys, "check", d)
    assert code == 1, f"terminal.{field} = {value!r}: expected exit 1, got {code}\n{out}"
    assert f"proposed: run: terminal.{field}: not a finite number (got {value!r})" in err, err


def test_json_verdict_lists_the_unreadable_number(tmp_path, capsys):
    entry = _run_entry()
    entry["q_max_kpa"] = None
    code, out, _ = _main(capsys, "check", _write_run(tmp_path / "r", entry), "--json")
    verdict = json.loads(out)
    assert code == 1 and verdict["passed"] is False
    assert verdict["methods"][0]["unreadable"] == [
        {"case": "-", "field": "q_max_kpa", "value": None}
    ], verdict


@pytest.mark.parametrize("cell", ["", "nan", "text", "inf"])
@pytest.mark.parametrize("column", ["terminal.dh_m", "terminal.dgamma_deg", "q_max_kpa"])
def test_campaign_table_with_a_missing_number_fails(folder, tmp_path, capsys, column, cell):
    path = _scenario(folder, CAMPAIGN)
    out = tmp_path / "c"
    assert _main(capsys, "campaign", path, "--executor", "serial", "--out", out, "--quiet")[0] in (
        0,
        1,
    )
    table = pd.read_csv(out / "results.csv", dtype=str, keep_default_na=False)
    # The open loop with +-5 % density: make both rows "within" first, then break case 1.
    table["status"] = "ok"
    for c in ("terminal.dh_m", "terminal.dv_mps", "terminal.dgamma_deg"):
        table[c] = "0.0"
    table["q_max_kpa"] = "100.0"
    table.to_csv(out / "results.csv", index=False)
    code, _, err = _main(capsys, "check", out)
    assert code == 0, f"expected the repaired table to pass first, got {code}: {err}"
    table.loc[1, column] = cell
    table.to_csv(out / "results.csv", index=False)
    code, _, err = _main(capsys, "check", out)
    assert code == 1, f"{column} = {cell!r}: expected exit 1, got {code}"
    assert f"open_loop: case 1: {column}: not a finite number" in err, err


@pytest.mark.parametrize(
    ("summary", "expected"),
    [
        ([], "expected a JSON object, got list"),
        ({"kind": "run", "bounds": BOUNDS, "runs": "abc"}, "runs: expected a list"),
        ({"kind": "run", "bounds": BOUNDS, "runs": [1]}, "runs[0]: expected an object"),
        ({"kind": "run", "bounds": dict(BOUNDS, dh_m="x"), "runs": []}, "bounds: dh_m"),
        ({"kind": "run", "bounds": [1], "runs": []}, "bounds: expected an object"),
        ({"kind": 3, "bounds": BOUNDS}, "unknown kind 3"),
    ],
)
def test_malformed_summaries_are_one_line_exit_2(tmp_path, capsys, summary, expected):
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    code, _, err = _main(capsys, "check", tmp_path)
    assert code == 2 and expected in _one_line(err), err


# --------------------------------------------------------------------------------------------
# 3. Paths
# --------------------------------------------------------------------------------------------


def test_a_reference_outside_the_scenario_folder_is_refused(folder, tmp_path, capsys):
    victim = tmp_path / "victim"
    victim.mkdir()
    shutil.copyfile(REFERENCE, victim / "data.csv")
    path = _scenario(folder, '[reference]\nfile = "../victim/data.csv"\n')
    for command in ("validate", "reference", "run"):
        code, _, err = _main(capsys, command, path)
        assert code == 2 and "outside the scenario's folder" in _one_line(err), (command, err)
    assert (victim / "data.csv").read_bytes() == REFERENCE.read_bytes()


def test_an_absolute_reference_is_read_never_written(folder, tmp_path, capsys):
    victim = tmp_path / "victim"
    victim.mkdir()
    shutil.copyfile(REFERENCE, victim / "data.csv")
    shutil.copyfile(SIDECAR, victim / "data.json")
    path = _scenario(folder, f'[reference]\nfile = "{victim / "data.csv"}"\n')
    assert _main(capsys, "validate", path)[0] == 0
    code, _, err = _main(capsys, "reference", path, "--quiet")
    assert code == 2 and "is outside the scenario's folder" in _one_line(err), err
    assert (victim / "data.csv").read_bytes() == REFERENCE.read_bytes()


def test_reference_never_overwrites_a_file_it_did_not_write(folder, capsys):
    mine = folder / "notes.csv"
    mine.write_text("precious\n")
    path = _scenario(folder, '[reference]\nfile = "notes.csv"\n')
    code, _, err = _main(capsys, "reference", path, "--quiet")
    assert code == 2 and "was not written by harness reference" in _one_line(err), err
    assert mine.read_text() == "precious\n"


@pytest.mark.parametrize(
    ("name", "folder_name"),
    [("../../escape", "escape"), ("a/b", "a_b"), ("..", "scenario"), ("ok-name.1", "ok-name.1")],
)
def test_the_scenario_name_is_a_safe_folder(
    folder, tmp_path, capsys, monkeypatch, name, folder_name
):
    path = _scenario(folder, f'name = "{name}"\n')
    work = tmp_path / "w1" / "w2"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    assert _main(capsys, "run", path, "--quiet")[0] in (0, 1)
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("summary.json"))
    assert written == [f"w1/w2/results/{folder_name}/summary.json"], written


def test_one_kind_per_results_folder(folder, tmp_path, capsys):
    run_path = _scenario(folder, "", "r.toml")
    camp_path = _scenario(folder, CAMPAIGN, "c.toml")
    run_dir, camp_dir = tmp_path / "run", tmp_path / "camp"
    assert _main(capsys, "run", run_path, "--out", run_dir, "--quiet")[0] in (0, 1)
    serial = ("--executor", "serial", "--quiet")
    assert _main(capsys, "campaign", camp_path, "--out", camp_dir, *serial)[0] in (0, 1)

    code, _, err = _main(capsys, "campaign", camp_path, "--out", run_dir, *serial)
    assert code == 2 and "holds a run result" in _one_line(err), err
    assert json.loads((run_dir / "summary.json").read_text())["kind"] == "run"
    code, _, err = _main(capsys, "run", run_path, "--out", camp_dir, "--quiet")
    assert code == 2 and "holds a campaign result" in _one_line(err), err
    assert json.loads((camp_dir / "summary.json").read_text())["kind"] == "campaign"

    assert _main(capsys, "run", run_path, "--out", camp_dir, "--quiet", "--overwrite")[0] in (0, 1)
    assert json.loads((camp_dir / "summary.json").read_text())["kind"] == "run"
    assert not (camp_dir / "manifest.jsonl").exists(), "expected one kind in the folder"


@pytest.mark.parametrize("content", ["my notes", '{"kind": "run"}', "[1]"])
def test_a_summary_json_the_harness_did_not_write_is_kept(folder, tmp_path, capsys, content):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.json").write_text(content)
    code, _, err = _main(capsys, "run", _scenario(folder), "--out", out, "--quiet")
    assert code == 2 and "is not a harness summary; not overwriting" in _one_line(err), err
    assert (out / "summary.json").read_text() == content


@pytest.mark.parametrize(("expect", "code"), [("any", 0), ("within", 1)])
def test_a_failed_case_of_an_any_method_does_not_fail_the_campaign(
    folder, tmp_path, capsys, monkeypatch, expect, code
):
    from harness.sim import closed_loop as runner

    def boom(method, *args, **kwargs):
        raise RuntimeError("plant: ground impact at t = 12 s")

    monkeypatch.setattr(runner, "run_method", boom)
    path = _scenario(folder, f'[expect]\nopen_loop = "{expect}"\n' + CAMPAIGN)
    got, _, err = _main(
        capsys, "campaign", path, "--executor", "serial", "--out", tmp_path / "c", "--quiet"
    )
    assert got == code, f"expect = {expect}: expected exit {code}, got {got}: {err}"
    if code:
        assert (
            "error: gate: open_loop: expected within, got 2 cases: 2 FAIL: case 0 FAIL: "
            "RuntimeError: plant: ground impact at t = 12 s" in err
        ), err
    verdict = _main(capsys, "check", tmp_path / "c", "--json")
    assert verdict[0] == code and json.loads(verdict[1])["methods"][0]["failed"] == 2, verdict


def _loop(tmp_path: Path) -> Path:
    a, b = tmp_path / "loop_a", tmp_path / "loop_b"
    a.symlink_to(b)
    b.symlink_to(a)
    return a / "out"


@pytest.mark.parametrize(
    "bad",
    [
        pytest.param(lambda t: (t / "file.txt").write_text("x") and t / "file.txt", id="file"),
        pytest.param(lambda t: (t / "f").write_text("x") and t / "f" / "sub", id="under-file"),
        pytest.param(lambda t: Path("/proc/harness_out"), id="proc"),
        pytest.param(lambda t: Path("/sys/harness_out"), id="sys"),
        pytest.param(_loop, id="symlink-loop"),
    ],
)
@pytest.mark.parametrize("command", ["run", "campaign", "report"])
def test_bad_out_is_one_line_exit_2(folder, tmp_path, capsys, bad, command):
    out = bad(tmp_path)
    if command == "report":
        path = _scenario(folder)
        assert _main(capsys, "run", path, "--out", tmp_path / "r", "--quiet")[0] in (0, 1)
        args = ("report", tmp_path / "r", "--format", "html", "--out", out)
    else:
        path = _scenario(folder, CAMPAIGN)
        args = (command, path, "--out", out, "--quiet")
        if command == "campaign":
            args += ("--executor", "serial")
    code, _, err = _main(capsys, *args)
    assert code == 2, f"{command} --out {out}: expected exit 2, got {code}: {err}"
    _one_line(err)


def test_report_out_that_is_a_non_report_file_is_refused(folder, tmp_path, capsys):
    path = _scenario(folder)
    assert _main(capsys, "run", path, "--out", tmp_path / "r", "--quiet")[0] in (0, 1)
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    code, _, err = _main(capsys, "report", tmp_path / "r", "--format", "html", "--out", notes)
    assert code == 2 and "not a report" in _one_line(err), err
    assert notes.read_text() == "mine"


def test_resume_accepts_the_same_file_by_another_path(folder, tmp_path, capsys, monkeypatch):
    path = _scenario(folder, CAMPAIGN.replace("samples = 2", "samples = 1"))
    out = tmp_path / "c"
    monkeypatch.chdir(folder)
    serial = ("--executor", "serial", "--quiet", "--out", out)
    assert _main(capsys, "campaign", "s.toml", *serial)[0] in (0, 1)
    monkeypatch.chdir(tmp_path)
    for name in (path, Path("scen") / "s.toml", Path("scen") / ".." / "scen" / "s.toml"):
        code, _, err = _main(capsys, "campaign", name, "--resume", *serial)
        assert code in (0, 1), f"--resume via {name}: expected it accepted, got {code}: {err}"
    copy = tmp_path / "s.toml"
    shutil.copyfile(path, copy)
    shutil.copyfile(REFERENCE, tmp_path / "paper_reference.csv")
    shutil.copyfile(SIDECAR, tmp_path / "paper_reference.json")
    code, _, err = _main(capsys, "campaign", copy, "--resume", *serial)
    assert code == 2 and "path: the scenario or campaign differs" in _one_line(err), err


def test_manifest_lines_outside_the_case_table_are_dropped(folder, tmp_path, capsys):
    path = _scenario(folder, CAMPAIGN)
    out = tmp_path / "c"
    serial = ("--executor", "serial", "--quiet", "--out", out)
    assert _main(capsys, "campaign", path, *serial)[0] in (0, 1)
    manifest = out / "manifest.jsonl"
    good = manifest.read_text().splitlines()
    record = json.loads(good[0])
    extra = [dict(record, case_id=-1), dict(record, case_id=2), dict(record, case_id=10**6)]
    manifest.write_text("\n".join([good[0], *map(json.dumps, extra)]) + "\n")
    code, _, err = _main(capsys, "campaign", path, "--resume", *serial)
    assert code in (0, 1), err
    for line, case_id in ((2, -1), (3, 2), (4, 10**6)):
        assert f"line {line}: dropping case_id {case_id}, outside the case table (0..1)" in err, err
    table = pd.read_csv(out / "results.csv")
    assert sorted(table.case_id) == [0, 1], table.case_id.tolist()
    assert json.loads((out / "summary.json").read_text())["n_cases_done"] == 2


# --------------------------------------------------------------------------------------------
# 4. Every bad input is one line and exit 2
# --------------------------------------------------------------------------------------------


def _edit_reference(folder: Path, edit) -> None:
    frame = pd.read_csv(REFERENCE)
    edited = edit(frame)  # a new frame, or None when `edit` changed `frame` in place
    (frame if edited is None else edited).to_csv(folder / "paper_reference.csv", index=False)


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda f: f.iloc[:0], "0 data rows"),
        (lambda f: f.__setitem__("h_m", f["h_m"].astype(object).where(f.index != 5, "high")),
         "column h_m: row 7 is not a finite number ('high')"),
        (lambda f: f.__setitem__("h_m", f["h_m"].where(f.index != 3, math.nan)),
         "column h_m: row 5 is not a finite number"),
        (lambda f: f.__setitem__("v_mps", f["v_mps"].where(f.index != 0, math.nan)),
         "column v_mps: row 2 is not a finite number"),
        (lambda f: f.__setitem__("h_m", f["h_m"] + 70000.0), "leave the atmosphere model"),
        (lambda f: f.__setitem__("h_m", f["h_m"] - 30000.0), "leave the atmosphere model"),
    ],
    ids=["header-only", "text", "nan-h", "nan-v", "above-86km", "below-0"],
)  # fmt: skip
@pytest.mark.parametrize("command", ["validate", "run", "campaign"])
def test_bad_reference_csv_is_one_line_exit_2(folder, tmp_path, capsys, edit, expected, command):
    _edit_reference(folder, edit)
    path = _scenario(folder, CAMPAIGN)
    extra = {
        "validate": (),
        "run": ("--quiet", "--out", tmp_path / "r"),
        "campaign": ("--quiet", "--executor", "serial", "--out", tmp_path / "c"),
    }[command]
    code, _, err = _main(capsys, command, path, *extra)
    assert code == 2, f"{command}: expected exit 2, got {code}: {err}"
    line = _one_line(err)
    assert "paper_reference.csv: [reference] file:" in line and expected in line, line


@pytest.mark.parametrize(
    ("sidecar", "expected"),
    [(None, "cannot read the sidecar"), ("[1, 2]", "must be a JSON object"),
     ('{"t_final_s": "long"}', "t_final_s: expected a number"),
     ("{oops", "cannot read the sidecar")],
)  # fmt: skip
def test_bad_reference_sidecar_is_refused_by_validate(folder, capsys, sidecar, expected):
    side = folder / "paper_reference.json"
    if sidecar is None:
        side.unlink()
    else:
        side.write_text(sidecar)
    code, _, err = _main(capsys, "validate", _scenario(folder))
    assert code == 2 and expected in _one_line(err), err


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[initial]\ndh_m = 1e6\n", "[initial] dh_m: expected a number in [-10000, 10000]"),
        ("[initial]\ndm_kg = -2e5\n", "[initial] dm_kg: expected a number in [-30000, 30000]"),
        ("[guidance]\nperiod_s = 300\n", "[guidance] period_s: expected a number in (0, 60]"),
        (
            "[guidance]\nperiod_s = 40\n[reference.generator]\nduration_s = 30\n",
            "[guidance] period_s: must be shorter than the flight",
        ),
        ("[guidance]\nhorizon = 1000000\n", "[guidance] horizon: expected an integer in [2, 100]"),
        ("[guidance]\nmpsp_nodes = 100000\n", "[guidance] mpsp_nodes: expected an integer in"),
        (
            '[plant]\ntype = "jsbsim"\n[mismatch]\nwind_east_mps = 5000\n',
            "[mismatch] wind_east_mps: expected a number in [-300, 300]",
        ),
        ("[campaign]\nsamples = 1000000000\n", "[campaign] samples: expected an integer in"),
    ],
)
def test_out_of_range_keys_are_one_line_exit_2(folder, capsys, text, expected):
    code, _, err = _main(capsys, "validate", _scenario(folder, text))
    assert code == 2 and expected in _one_line(err), err


def test_period_longer_than_the_reference_flight_is_refused(folder, capsys):
    """A 250 s reference flight: a 60 s period is in the key's range, yet longer flights
    than the reference are checked against the reference file itself."""
    frame = pd.read_csv(REFERENCE)
    frame[frame.t_s <= 50.0].to_csv(folder / "paper_reference.csv", index=False)
    meta = json.loads(SIDECAR.read_text())
    meta["t_final_s"] = 50.0
    (folder / "paper_reference.json").write_text(json.dumps(meta))
    path = _scenario(folder, "[guidance]\nperiod_s = 60\n[reference.generator]\nduration_s = 500\n")
    code, _, err = _main(capsys, "validate", path)
    assert code == 2 and "shorter than the reference flight (50 s)" in _one_line(err), err


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (bytes(range(256)) * 4, "a binary file, not a JSBSim aircraft XML"),
        (b"<fdm_config><oops></fdm_config>", "not valid XML"),
        (b"<html></html>", "not a JSBSim aircraft (root element <html>"),
    ],
)
@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_bad_aircraft_file_is_one_line_exit_2(folder, capsys, content, expected, command):
    (folder / "plane.xml").write_bytes(content)
    path = _scenario(folder, '[plant]\ntype = "jsbsim"\naircraft = "plane.xml"\n')
    code, _, err = _main(capsys, command, path, *(("--quiet",) if command == "run" else ()))
    line = _one_line(err)
    assert code == 2 and "[plant] aircraft:" in line and expected in line, line


@pytest.mark.parametrize("samples", ["1e9", "1000000000", "0", "2.5"])
def test_samples_out_of_range_is_exit_2(folder, capsys, samples):
    path = _scenario(folder, CAMPAIGN)
    code, _, err = _main(capsys, "campaign", path, "--samples", samples, "--executor", "serial")
    assert code == 2, f"--samples {samples}: expected exit 2, got {code}"
    assert "--samples" in err and "Traceback" not in err, err


CORNER_KEYS = (
    [f"deviations.{k}" for k in ("drho", "dct", "dcl", "dcd")]
    + [f"initial.{k}" for k in ("dh_m", "dv_mps", "dgamma_deg", "dm_kg")]
    + [f"sensors.{k}" for k in ("h_std_m", "v_std_mps", "gamma_std_deg", "m_std_kg",
                                "ax_std_mps2", "az_std_mps2", "q_std_kpa")]
    + [f"ekf.{k}" for k in ("p0_h_m", "p0_v_mps", "p0_gamma_deg", "p0_m_kg", "p0_beta",
                            "process_std_h_m", "process_std_v_mps", "process_std_gamma_deg",
                            "process_std_m_kg", "process_std_beta")]
    + [f"guidance.{k}" for k in ("period_s", "window_step_s", "tolerance", "active_set_sigma")]
    + ["bounds.dh_m", "bounds.dv_mps"]
)  # fmt: skip


@pytest.mark.parametrize("command", ["validate", "campaign"])
def test_corners_over_31_keys_is_refused(folder, capsys, command):
    assert len(CORNER_KEYS) == 31
    lines = "\n".join(f'{k} = {{ dist = "uniform", low = 0.1, high = 0.2 }}' for k in CORNER_KEYS)
    path = _scenario(folder, f'[campaign]\nsampler = "corners"\n[campaign.dispersions]\n{lines}\n')
    code, _, err = _main(capsys, command, path)
    line = _one_line(err)
    assert code == 2 and "2^31 + 1 cases, more than the 100000" in line, line


def test_more_than_10000_cases_warns(folder, caplog):
    from harness.config.scenario import load_scenario
    from harness.run.campaign import build_cases

    scenario = load_scenario(_scenario(folder, CAMPAIGN))
    with caplog.at_level("WARNING", logger="harness.run.campaign"):
        assert len(build_cases(scenario, 10_001)) == 10_001
    assert "10001 cases (more than 10000)" in caplog.text, caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="harness.run.campaign"):
        build_cases(scenario, 10_000)
    assert "cases (more than" not in caplog.text


def test_workers_above_the_cores_warn_and_are_capped(folder, tmp_path, capsys):
    path = _scenario(folder, CAMPAIGN.replace("samples = 2", "samples = 1"))
    many = (os.cpu_count() or 1) + 7
    out = tmp_path / "c"
    code, _, err = _main(capsys, "campaign", path, "--workers", many, "--out", out, "--quiet")
    assert code in (0, 1), err
    assert f"--workers {many} is more than the {os.cpu_count()} cores" in err, err
    execution = json.loads((out / "summary.json").read_text())["execution"]
    assert execution["workers"] == 1, f"expected the pool capped at 1 case, got {execution}"


def test_validate_rejects_drawn_values_outside_a_keys_range(folder, capsys):
    path = _scenario(
        folder, '[campaign.dispersions]\ndeviations.drho = { dist = "normal", mean = 0, std = 1 }\n'
    )
    code, _, err = _main(capsys, "validate", path)
    assert code == 2 and "deviations.drho: a drawn value is not accepted" in _one_line(err), err


def test_toml_errors_are_one_line(folder, capsys):
    path = folder / "bad.toml"
    path.write_text('name = """a\nb\n[x\n')
    code, _, err = _main(capsys, "validate", path)
    assert code == 2 and "invalid TOML" in _one_line(err), err


def test_a_utf8_bom_is_read(folder, capsys):
    path = folder / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + b'name = "bom"\n[guidance]\nhorizon = 9\n')
    code, out, err = _main(capsys, "validate", path)
    assert code == 0 and out.strip() == f"ok: {path}", err


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda d: d / "nope.toml", "bounds file (--bounds) not found"),
        (lambda d: (d / "b.toml").write_text("[guidance]\nhorizon = 9\n") and d / "b.toml",
         "no [bounds] table"),
        (lambda d: (d / "e.toml").write_text("") or d / "e.toml", "no [bounds] table"),
    ],
)  # fmt: skip
def test_bad_bounds_files(tmp_path, capsys, make, expected):
    d = _write_run(tmp_path / "r", _run_entry())
    code, _, err = _main(capsys, "check", d, "--bounds", make(tmp_path))
    line = _one_line(err)
    assert code == 2 and expected in line and "scenario file" not in line, line


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (("--resume", "--overwrite"), "--resume and --overwrite"),
        (("--methods", ""), "--methods: expected one or more"),
        (("--methods", "open_loop,open_loop"), "'open_loop' is named twice"),
        (("--methods", "open_loop,,proposed"), "an empty name"),
    ],
)
def test_bad_campaign_arguments(folder, capsys, args, expected):
    code, _, err = _main(capsys, "campaign", _scenario(folder, CAMPAIGN), *args)
    assert code == 2 and expected in _one_line(err), err


@pytest.mark.parametrize("methods", ["", " , ", "open_loop,open_loop"])
def test_bad_run_methods(folder, capsys, methods):
    code, _, err = _main(capsys, "run", _scenario(folder), "--methods", methods, "--quiet")
    assert code == 2 and "--methods" in _one_line(err), err


@pytest.mark.parametrize("fmt", ["", ",", "html,"])
def test_bad_report_format(tmp_path, capsys, fmt):
    d = _write_run(tmp_path / "r", _run_entry())
    code, _, err = _main(capsys, "report", d, "--format", fmt)
    assert code == 2 and "--format" in _one_line(err), err


@pytest.mark.parametrize("where", ["before", "after"])
def test_vv_logs_debug(folder, capsys, where):
    path = _scenario(folder)
    args = ["-vv", "validate", path] if where == "before" else ["validate", path, "-vv"]
    code, _, err = _main(capsys, *args)
    assert code == 0
    assert " DEBUG harness.cli.app: harness " in err and " INFO harness.cli.app: " in err, err


# --------------------------------------------------------------------------------------------
# 5. Interrupts and executors (in-process; SIGTERM in test_gate_signals.py)
# --------------------------------------------------------------------------------------------


def test_ctrl_c_before_any_case_names_no_manifest(folder, tmp_path, capsys, monkeypatch):
    import harness.run.campaign

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(harness.run.campaign, "build_cases", interrupted)
    out = tmp_path / "c"
    code, _, err = _main(capsys, "campaign", _scenario(folder, CAMPAIGN), "--out", out)
    line = _one_line(err)
    assert code == 130 and "no case had finished" in line and "manifest" not in line, line
    assert not out.exists()


def test_a_failed_scheduler_leaves_no_folder(folder, tmp_path, capsys):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "c"
    code, _, err = _main(
        capsys, "campaign", _scenario(folder, CAMPAIGN), "--executor", "dask",
        "--scheduler", "tcp://127.0.0.1:9", "--out", out, "--quiet",
    )  # fmt: skip
    assert code == 2 and "--scheduler tcp://127.0.0.1:9: cannot connect" in err, err
    assert not out.exists(), f"expected no campaign folder, found {list(out.rglob('*'))}"
