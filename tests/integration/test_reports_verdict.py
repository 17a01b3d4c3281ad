"""Reports that lead with the verdict (issue 12), built from real small results.

A run of paper_comparison (open_loop misses, mpsp fails by leaving the atmosphere model) and a
3-case campaign of open_loop and mpsp with saved histories, in which mpsp fails once or twice:
the verdict block comes first and provenance once at the end; failed cases count in every
statistic; the worst and failed cases' histories are drawn; every PDF page is A4; and
``harness case`` writes a case that ``harness run`` reproduces to the last bit.
"""

from __future__ import annotations

import copy
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pypdf
import pytest

from harness.cli.app import main
from reports.build import write_report
from reports.content import clean_reason
from reports.load import load_results

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper_comparison.toml"
A4_PT = (595.44, 841.68)


class _Page(HTMLParser):
    """Section ids, table cells by table title, figure titles and the visible text."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.sections: list[str] = []
        self.tables: dict[str, list[list[tuple[str, str]]]] = {}
        self.figcaptions: list[str] = []
        self.text: list[str] = []
        self._h3 = ""
        self._buf: list[str] | None = None
        self._where = ""
        self._cls = ""
        self._style = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append(a.get("id", ""))
        elif tag in ("h3", "td", "figcaption"):
            self._buf, self._where, self._cls = [], tag, a.get("class", "")
        elif tag == "tbody":
            self.tables[self._h3] = []
        elif tag == "tr" and self._h3 in self.tables:
            self.tables[self._h3].append([])
        elif tag == "style":
            self._style = True

    def handle_endtag(self, tag):
        if tag == "style":
            self._style = False
        if tag != self._where or self._buf is None:
            return
        text = "".join(self._buf).strip()
        if tag == "h3":
            self._h3 = text
        elif tag == "td":
            self.tables[self._h3][-1].append((text, self._cls))
        else:
            self.figcaptions.append(text)
        self._buf = None

    def handle_data(self, data):
        if not self._style:
            self.text.append(data)
        if self._buf is not None:
            self._buf.append(data)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _scenario_data() -> dict:
    from harness.run.single import prepare

    scenario, _, _ = prepare(SCENARIO)
    return copy.deepcopy(scenario.to_dict())


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory) -> Path:
    """The corners of dcd in [-0.1, 0.1] (3 cases) of open_loop and mpsp, histories saved:
    mpsp finishes at dcd = -0.1 and leaves the atmosphere model at dcd = +0.1."""
    from harness.config.scenario import scenario_from_dict
    from harness.run.campaign import run_campaign
    from harness.run.options import ExecutionOptions

    data = _scenario_data()
    data["guidance"]["mpsp_trust_fraction"] = 0.0  # Padhi's full step: a real failure
    data["campaign"] = {
        "seed": 3,
        "sampler": "corners",
        "methods": ["open_loop", "mpsp"],
        "dispersions": {"deviations.dcd": {"dist": "uniform", "low": -0.1, "high": 0.1}},
    }
    out = tmp_path_factory.mktemp("verdict") / "mc"
    run_campaign(
        scenario_from_dict(data, SCENARIO),
        out,
        options=ExecutionOptions(executor="serial"),
        save_histories=True,
    )
    return out


@pytest.fixture(scope="module")
def campaign_report(campaign_dir, tmp_path_factory) -> dict[str, Path]:
    # phone figures are checked in the run report and on the campaign figures directly
    return write_report([campaign_dir], tmp_path_factory.mktemp("rep") / "mc", phone=False)


def _failed(results: pd.DataFrame, method: str) -> list[int]:
    rows = results[(results["method"] == method) & (results["status"] != "ok")]
    return sorted(int(i) for i in rows["case_id"])


def test_run_report_opens_with_the_verdict_and_ends_with_provenance(run_dir, run_report):
    page = _parse(run_report["html"])
    assert page.sections[0] == "verdict" and page.sections[-1] == "provenance", page.sections
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = page.tables["Per method"]
    # the laws under test ([expect] within) first, then the comparison laws, in run order
    runs = sorted(summary["runs"], key=lambda r: r.get("expect") != "within")
    assert [r[0][0] for r in rows] == [r["method"] for r in runs]
    for row, run in zip(rows, runs, strict=True):  # a comparison law is named in "expected"
        comparison = run.get("expect") != "within"
        assert row[2][0].endswith(" (comparison law)") == comparison, row[2][0]
    for row, run in zip(rows, runs, strict=True):
        expected = "PASS" if run["within_bounds"] else "FAIL"
        assert row[1][0] == expected, f"{run['method']}: expected {expected}, got {row[1][0]}"
    mpsp = next(r for r in rows if r[0][0] == "mpsp")
    assert mpsp[1][0] == "FAIL" and "failed: " in mpsp[-1][0], "a failed run is flagged"
    # The Table 2 analogue puts the verdict before the numbers it judges.
    table2 = page.tables["Terminal accuracy and constraints (the paper's Table 2 analogue)"]
    assert table2[0][1][0] in ("PASS", "FAIL")
    # Provenance once: one table, not "recorded" and "built with" twice.
    text = " ".join(page.text)
    assert text.count("harness version") == 1, "provenance is shown once"
    assert "Recorded with the results, and this report's build" in page.tables
    # PDF: the verdict is on the first page, before the scenario.
    first = pypdf.PdfReader(run_report["pdf"]).pages[0].extract_text()
    assert first.index("Verdict") < first.index("Scenario and bounds"), first[:400]


def test_failure_reasons_are_rounded():
    text = "AtmosphereRangeError: geometric altitude 86820.84846447305 m is outside [-500, 86000] m"
    assert clean_reason(text) == (
        "AtmosphereRangeError: geometric altitude 86820.8 m is outside [-500, 86000] m"
    )


def test_failed_cases_count_in_the_statistics(campaign_dir, campaign_report):
    res = load_results(campaign_dir)
    failed = _failed(res.results, "mpsp")
    assert failed, "the fixture's mpsp was expected to fail in at least one case"
    n = len(res.cases)
    page = _parse(campaign_report["html"])
    assert page.sections[0] == "verdict", page.sections
    verdict = {r[0][0]: r for r in page.tables["Verdict over the cases"]}
    # columns: method, expected, as expected, PASS / WARN / FAIL, finished, P(fail) bound
    assert verdict["mpsp"][4][0] == f"{n - len(failed)} of {n}", verdict["mpsp"]
    assert "fail" in verdict["mpsp"][4][1]
    n_fail = int(verdict["mpsp"][3][0].split(" / ")[2])
    assert n_fail >= len(failed), "a failed case counts as a FAIL"
    summary = {r[0][0]: r for r in page.tables["Per-method summary over the cases"]}
    row = summary["mpsp"]
    assert row[1][0] == f"{n - len(failed)} of {n}" and "fail" in row[1][1]
    for text, cls in row[3:]:  # every maximum fails: a failed case is a failure
        assert "fail" in cls.split(), f"mpsp maximum {text!r} should fail, class {cls!r}"
    # Grouped reasons: one row per reason, its count and case ids from results.csv.
    groups = [r for r in page.tables["Failed cases, grouped by reason"] if r[0][0] == "mpsp"]
    assert sum(int(g[1][0]) for g in groups) == len(failed)
    listed = sorted(int(i) for g in groups for i in g[2][0].split(", "))
    assert listed == failed
    assert not re.search(r"\d+\.\d{7,}", " ".join(g[3][0] for g in groups)), "rounded"


def test_ecdf_counts_failed_cases_as_never_within(campaign_dir):
    from reports import campaign_figures
    from reports.style import figure_style, method_colour

    res = load_results(campaign_dir)
    n_ok = len(res.cases) - len(_failed(res.results, "mpsp"))
    assert 0 < n_ok < len(res.cases), "the fixture's mpsp was expected to fail in some cases"
    with figure_style():
        fig = campaign_figures.campaign_distributions([res])
    for ax in fig.axes:
        lines = [ln for ln in ax.get_lines() if ln.get_color() == method_colour("mpsp")]
        assert len(lines) == 1, f"{ax.get_xlabel()}: one mpsp ECDF"
        np.testing.assert_allclose(
            max(lines[0].get_ydata()),
            n_ok / len(res.cases),
            err_msg=f"{ax.get_xlabel()}: mpsp's ECDF should end at its finished share",
        )


def test_worst_and_failed_case_histories_are_drawn(campaign_dir, campaign_report):
    from reports import campaign_figures
    from reports.campaign_content import _history_cases
    from reports.style import figure_style

    res = load_results(campaign_dir)
    page = _parse(campaign_report["html"])
    captions = " ".join(page.figcaptions)
    assert "Case histories: mpsp." in captions and "Case histories: open_loop." in captions
    cases, _ = _history_cases(res, "mpsp")
    assert [c for c, why in cases if why == "failed"] == _failed(res.results, "mpsp")
    with figure_style():
        fig = campaign_figures.case_histories(res, "mpsp", cases)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [f"case {c} ({why})" for c, why in cases], labels
    # The drawn Δh of a failed case is its saved history's, point for point.
    cid = _failed(res.results, "mpsp")[0]
    hist = res.case_history(cid, "mpsp")
    k = [c for c, _ in cases].index(cid)
    np.testing.assert_allclose(
        fig.axes[0].get_lines()[k].get_ydata(), hist["h_m"] - hist["h_ref_m"], rtol=0, atol=0
    )


def test_every_pdf_page_is_a4(run_report, campaign_report):
    for rep in (run_report, campaign_report):
        sizes = {
            (round(float(p.mediabox.width), 2), round(float(p.mediabox.height), 2))
            for p in pypdf.PdfReader(rep["pdf"]).pages
        }
        assert sizes == {A4_PT}, f"{rep['pdf'].name}: expected every page A4, got {sizes}"


def _svg_width_pt(b64: str) -> float:
    import base64

    head = base64.b64decode(b64)[:2000].decode("utf-8", "replace")
    return float(re.search(r'<svg[^>]*\swidth="([0-9.]+)pt"', head).group(1))


def test_every_figure_has_a_narrower_phone_version(run_report, campaign_dir):
    from reports import campaign_figures
    from reports.campaign_content import _history_cases
    from reports.style import figure_style

    res = load_results(campaign_dir)
    cases, _ = _history_cases(res, "mpsp")
    key = next(iter(res.summary["campaign"]["dispersions"]))
    for make, args in (
        (campaign_figures.campaign_scatter, ([res], "mpsp")),
        (campaign_figures.campaign_distributions, ([res],)),
        (campaign_figures.campaign_drivers, ([res], key)),
        (campaign_figures.case_histories, (res, "mpsp", cases)),
    ):
        with figure_style():
            wide, small = make(*args), make(*args, narrow=True)
        ww, ws = wide.get_size_inches()[0], small.get_size_inches()[0]
        assert ws < ww, f"{make.__name__}: phone width {ws} in not below {ww} in"
    for rep in (run_report,):
        html = rep["html"].read_text(encoding="utf-8")
        n = html.count("<figure ")
        pairs = re.findall(
            r'<source media="\(max-width: 640px\)" srcset="data:image/svg\+xml;base64,([^"]+)">'
            r'<img src="data:image/svg\+xml;base64,([^"]+)"',
            html,
        )
        assert n > 0 and len(pairs) == n, f"{rep['html'].name}: {len(pairs)} phone versions of {n}"
        for small, wide in pairs:
            ws, ww = _svg_width_pt(small), _svg_width_pt(wide)
            assert ws < ww, f"{rep['html'].name}: phone figure {ws} pt not narrower than {ww} pt"


def test_harness_case_reproduces_the_case_exactly(campaign_dir, tmp_path, capsys):
    res = load_results(campaign_dir)
    cid = _failed(res.results, "mpsp")[0]
    scenario = tmp_path / "case.toml"
    assert main(["case", str(campaign_dir), str(cid), "--out", str(scenario)]) == 0
    assert f"scenario: {scenario}" in capsys.readouterr().out
    out = tmp_path / "run"
    main(["run", str(scenario), "--out", str(out), "--quiet"])
    runs = {r["method"]: r for r in json.loads((out / "summary.json").read_text())["runs"]}
    rows = res.results[res.results["case_id"] == cid].set_index("method")
    for method, row in rows.iterrows():
        run = runs[method]
        assert run["status"] == row["status"], (
            f"{method}: status {run['status']} vs {row['status']}"
        )
        for key in ("dh_m", "dv_mps", "dgamma_deg"):
            got, want = run["terminal"][key], row[f"terminal.{key}"]
            if pd.isna(want):
                assert got is None or not np.isfinite(got), f"{method} {key}: {got} vs n/a"
            else:
                assert got == want, f"{method} {key}: expected {want!r} exactly, got {got!r}"
        assert run["q_max_kpa"] == row["q_max_kpa"], f"{method} q_max: {run['q_max_kpa']}"
        for kind in ("alpha", "throttle", "alpha_rate"):
            assert run["violations"]["commanded"][kind] == row[f"violations.commanded.{kind}"]
        if row["status"] != "ok":
            assert run["reason"] == row["reason"]


def test_harness_case_errors_are_one_line(campaign_dir, tmp_path, capsys):
    assert main(["case", str(campaign_dir), "999", "--out", str(tmp_path / "c.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no case 999" in err[0], err


def test_compare_methods_and_differences(run_dir, run_dir_b, tmp_path):
    other = run_dir_b  # the same scenario with drho 0.05: open_loop and proposed
    code = main(
        [
            "compare",
            str(run_dir),
            str(other),
            "--methods",
            "open_loop",
            "--format",
            "html",
            "--labels",
            "a,b",
            "--out",
            str(tmp_path / "cmp"),
        ]
    )
    assert code == 0
    page = _parse(tmp_path / "cmp.html")
    table2 = page.tables["Terminal accuracy and constraints (the paper's Table 2 analogue)"]
    assert [(r[0][0], r[1][0]) for r in table2] == [("open_loop", "a"), ("open_loop", "b")]
    assert any(c.startswith("Differences between the results") for c in page.figcaptions)
    header = {r[0][0]: r for r in page.tables["What differs between the results (shaded)"]}
    assert "[deviations] drho (fraction)" in header
    assert "[deviations] dct (fraction)" not in header, "settings only where they differ"
