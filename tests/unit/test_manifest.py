"""The manifest: append-only lines, torn and foreign lines dropped, settings differences named."""

from __future__ import annotations

import json
import logging
import math

from harness.run.manifest import append, failed_record, first_difference, read_record, scan


def _record(case_id: int, **extra) -> dict:
    return {"case_id": case_id, "seed": 100 + case_id, "rows": [{"method": "m", "x": 0.1}], **extra}


def test_appended_records_read_back_by_offset_in_any_order(tmp_path):
    path = tmp_path / "manifest.jsonl"
    with open(path, "a") as fh:
        for i in (2, 0, 1):
            append(fh, _record(i, value=float("nan") if i == 1 else 1.5 * i))
    index = scan(path)
    assert sorted(index) == [0, 1, 2], f"expected cases 0..2, got {sorted(index)}"
    lines = path.read_bytes().splitlines(keepends=True)
    assert index[2] == 0 and index[0] == len(lines[0]), f"expected line starts, got {index}"
    with open(path, "rb") as fh:
        assert read_record(fh, index[0])["value"] == 0.0
        assert read_record(fh, index[2])["seed"] == 102
        # a NaN is written as null (JSON has no NaN), as every writer of the harness does
        assert read_record(fh, index[1])["value"] is None


def test_a_torn_last_line_is_ignored_and_repair_truncates_it(tmp_path, caplog):
    path = tmp_path / "manifest.jsonl"
    with open(path, "a") as fh:
        append(fh, _record(0))
    whole = path.stat().st_size
    with open(path, "a") as fh:
        fh.write('{"case_id": 1, "seed": 1, "rows": [{"meth')
    with caplog.at_level(logging.WARNING):
        assert list(scan(path)) == [0]
    assert "torn last line" in caplog.text
    assert path.stat().st_size > whole, "expected scan without repair to leave the file alone"
    scan(path, repair=True)
    assert path.stat().st_size == whole, "expected repair to cut the file after its last line"
    with open(path, "a") as fh:  # appending after a repair starts on a fresh line
        append(fh, _record(1))
    assert sorted(scan(path)) == [0, 1]


def test_unreadable_and_out_of_table_lines_are_dropped_with_a_warning(tmp_path, caplog):
    path = tmp_path / "manifest.jsonl"
    path.write_text(
        json.dumps(_record(0)) + "\nnot json\n" + json.dumps(_record(7)) + "\n"
        + json.dumps(_record(-1)) + "\n" + json.dumps(_record(0, seed=5)) + "\n"
    )  # fmt: skip
    with caplog.at_level(logging.WARNING):
        index = scan(path, n_cases=3)
    assert list(index) == [0] and index[0] == 0, f"expected only case 0's first line: {index}"
    assert "unreadable line at byte" in caplog.text
    assert "line 3: dropping case_id 7" in caplog.text and "(0..2)" in caplog.text
    assert "line 4: dropping case_id -1" in caplog.text
    assert sorted(scan(path)) == [-1, 0, 7], "expected no range check without n_cases"


def test_a_failed_record_has_one_failed_row_per_method_with_the_reason():
    rec = failed_record({"case_id": 4, "seed": 9}, RuntimeError("worker died"), ["a", "b"])
    assert (rec["case_id"], rec["seed"], rec["pid"]) == (4, 9, None)
    assert [r["method"] for r in rec["rows"]] == ["a", "b"]
    for row in rec["rows"]:
        assert row["status"] == "failed" and row["reason"] == "RuntimeError: worker died"
        assert math.isnan(row["terminal"]["dh_m"]), "expected no terminal error of a failed run"


def test_first_difference_names_the_first_differing_dotted_key():
    a = {"campaign": {"seed": 1, "samples": 4}, "scenario": {"name": "x"}}
    assert first_difference(a, {**a, "campaign": {"seed": 2, "samples": 5}}) == "campaign.samples"
    assert first_difference(a, {**a, "path": "/p"}) == "path"
    assert first_difference([1], [2]) == "(the whole file)"
