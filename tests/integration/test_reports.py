"""Reports built from real small results: HTML structure and escaping, PDF pages and text,
comparisons, campaigns, and the CLI's exit codes and one-line errors."""

from __future__ import annotations

import base64
import json
import math
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pypdf
import pytest

from harness.cli.app import main
from reports.build import write_report
from reports.content import fmt
from reports.load import load_results
from reports.style import METHOD_COLOURS, METHOD_LINESTYLES, method_colour, method_linestyle

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_comparison.toml"
HOSTILE_NAME = "<script>alert(1)</script>"  # as the hostile_dir fixture names its scenario
RUN_TABLE = "Terminal accuracy and constraints (the paper's Table 2 analogue)"
CAMPAIGN_TABLE = "Per-method summary over the cases"


class _Page(HTMLParser):
    """The parts of a report page the tests look at."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.sections: list[str] = []
        self.images: list[str] = []
        self.figures = 0
        self.tags: set[str] = set()
        self.tables: dict[str, list[list[tuple[str, str]]]] = {}
        self._h3: str | None = None
        self._text: list[str] | None = None
        self._current: list[list[tuple[str, str]]] | None = None
        self._cell_class = ""
        self._in_body = False
        self.title = ""
        self._in_title = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == "section":
            self.sections.append(a.get("id", ""))
        elif tag == "figure":
            self.figures += 1
        elif tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "h3":
            self._text = []
        elif tag == "title":
            self._in_title = True
        elif tag == "tbody":
            self._current = self.tables.setdefault(self._h3 or "", [])
            self._in_body = True
        elif tag == "tr" and self._in_body:
            self._current.append([])
        elif tag == "td" and self._in_body:
            self._cell_class = a.get("class", "")
            self._text = []

    def handle_endtag(self, tag):
        if tag == "h3":
            self._h3, self._text = "".join(self._text), None
        elif tag == "title":
            self._in_title = False
        elif tag == "tbody":
            self._in_body = False
        elif tag == "td" and self._in_body:
            self._current[-1].append(("".join(self._text), self._cell_class))
            self._text = None

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)
        if self._in_title:
            self.title += data


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    page.close()
    return page


def _pdf_pages(path: Path) -> list[str]:
    reader = pypdf.PdfReader(path)
    return [p.extract_text() or "" for p in reader.pages]


def _figure_pages(pages: list[str]) -> list[int]:
    """Indices of the figure pages: each carries its caption "Figure k (page n): ..."."""
    return [i for i, t in enumerate(pages) if re.search(rf"Figure \d+ \(page {i + 1}\):", t)]


@pytest.fixture(scope="module")
def campaign_report(campaign_dir: Path, tmp_path_factory) -> dict[str, Path]:
    # The phone figures are drawn (and checked) in test_reports_verdict.py.
    return write_report([campaign_dir], tmp_path_factory.mktemp("rep") / "campaign", phone=False)


@pytest.fixture(scope="module")
def compare_report(run_dir: Path, run_dir_b: Path, tmp_path_factory) -> dict[str, Path]:
    return write_report(
        [run_dir, run_dir_b],
        tmp_path_factory.mktemp("rep") / "cmp",
        labels=["drho 10%", "5%"],
        phone=False,
    )


def _summary(d: Path) -> dict:
    return json.loads((d / "summary.json").read_text())


def _expected_run_figures(summary: dict, histories: dict) -> int:
    """Trajectory, tracking error, controls, rate and q; plus the EKF figure (with its NEES
    panel on the point-mass plant) when a law has one."""
    ekf = any("drho_est" in h for h in histories.values())
    return 4 + int(ekf)


# --------------------------------------------------------------------------------------------
# Run report
# --------------------------------------------------------------------------------------------


def test_run_html_has_every_section_figure_and_row(run_dir, run_report):
    page = _parse(run_report["html"])
    loaded = load_results(run_dir)
    summary = _summary(run_dir)
    assert page.sections == ["verdict", "header", "run", "figures", "provenance"], page.sections
    n_fig = _expected_run_figures(summary, loaded.histories)
    assert page.figures == n_fig, f"expected {n_fig} figures, got {page.figures}"
    assert len(page.images) == n_fig
    for src in page.images:  # embedded, parseable SVG; nothing fetched
        assert src.startswith("data:image/svg+xml;base64,"), src[:40]
        ET.fromstring(base64.b64decode(src.split(",", 1)[1]))
    rows = page.tables[RUN_TABLE]
    assert [r[0][0] for r in rows] == [r["method"] for r in summary["runs"]]
    assert "script" not in page.tags
    assert "http://" not in run_report["html"].read_text().replace("http://www.w3.org", "")


def test_run_html_cells_are_judged_against_the_bounds(run_dir, run_report):
    summary = _summary(run_dir)
    b = summary["bounds"]
    rows = {r[0][0]: r for r in _parse(run_report["html"]).tables[RUN_TABLE]}
    for run in summary["runs"]:
        cells = rows[run["method"]]
        verdict = cells[1]  # judged columns first: the verdict, then what it judges
        assert verdict[0] == ("PASS" if run["within_bounds"] else "FAIL")
        for k, key, digits in ((2, "dh_m", 3), (3, "dv_mps", 3), (4, "dgamma_deg", 4)):
            value = run["terminal"][key]
            text, cls = cells[k]
            if value is None or not math.isfinite(value):
                assert text == "n/a", f"{run['method']} {key}: expected n/a, got {text!r}"
                continue
            assert text == fmt(value, digits), f"{run['method']} {key}: {text!r} vs {value}"
            expected = "pass" if abs(value) <= b[key] else "fail"
            assert expected in cls.split(), f"{run['method']} {key}: expected {expected}, {cls}"
    failed = [r for r in summary["runs"] if r["status"] != "ok"]
    assert failed, "the fixture's mpsp run was expected to fail (leaving the atmosphere)"
    html = run_report["html"].read_text()
    for r in failed:
        assert f"{r['method']} failed: " in html


def test_run_pdf_pages_and_table_text(run_dir, run_report):
    pages = _pdf_pages(run_report["pdf"])
    loaded = load_results(run_dir)
    summary = _summary(run_dir)
    n_fig = _expected_run_figures(summary, loaded.histories)
    figure_pages = _figure_pages(pages)
    assert len(figure_pages) == n_fig, f"expected {n_fig} figure pages, got {figure_pages}"
    text_pages = [t for i, t in enumerate(pages) if i not in figure_pages]
    assert 1 <= len(text_pages) <= 4 and len(pages) == len(text_pages) + n_fig
    # The figures follow the text; the provenance page closes the report.
    assert figure_pages == list(range(len(text_pages) - 1, len(pages) - 1)), figure_pages
    assert "Provenance" in pages[-1]
    text = "\n".join(text_pages)
    assert summary["scenario"]["name"] in text
    for run in summary["runs"]:
        assert run["method"] in text
        for key, digits in (("dh_m", 3), ("dv_mps", 3), ("dgamma_deg", 4)):
            v = run["terminal"][key]
            if v is not None and math.isfinite(v):
                assert fmt(v, digits) in text, f"{run['method']} {key} {fmt(v, digits)} missing"
        assert fmt(run["q_max_kpa"], 3) in text
    assert "32.95" in text and "-444.49" in text, "the paper's Table 2 is shown"


def test_figures_share_one_style(run_dir):
    from reports import figures
    from reports.style import REFERENCE_STYLE, figure_style

    res = load_results(run_dir)
    with figure_style():
        fig = figures.trajectory([res])
    lines = fig.axes[0].get_lines()
    ref = [ln for ln in lines if ln.get_color() == REFERENCE_STYLE["color"]]
    assert len(ref) == 1 and ref[0].get_linestyle() in ("--", "-."), "one dashed reference"
    colours = {ln.get_color() for ln in lines} - {REFERENCE_STYLE["color"]}
    assert colours == {method_colour(m) for m in res.histories}
    assert len({str(v) for v in METHOD_LINESTYLES.values()}) == len(METHOD_LINESTYLES)
    for a, b in (("proposed", "proposed_paper_penalty"), ("proposed", "tmpsp_classic")):
        assert method_colour(a) != method_colour(b) and method_linestyle(a) != method_linestyle(b)
    assert len(set(METHOD_COLOURS.values())) == len(METHOD_COLOURS), "distinct known colours"
    assert method_colour("someone_elses_law") == method_colour("someone_elses_law")
    for ax in fig.axes:
        assert ax.get_ylabel() and "(" in ax.get_ylabel(), "labelled axes with units"
    assert "(s)" in fig.axes[-1].get_xlabel()


def test_hostile_scenario_strings_are_escaped(hostile_dir, tmp_path):
    written = write_report([hostile_dir], tmp_path / "r", phone=False)
    html = written["html"].read_text()
    page = _parse(written["html"])
    assert "script" not in page.tags and "b" not in page.tags, page.tags
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert HOSTILE_NAME in page.title, "the name renders as text"
    assert html.count("<b>") == 0 and "&lt;b&gt;bold&lt;/b&gt;" in html
    # The PDF renders the same strings literally (a $ is not mathtext there).
    text = "\n".join(_pdf_pages(written["pdf"]))
    assert HOSTILE_NAME in text
    assert "costs $5" in text


# --------------------------------------------------------------------------------------------
# Compare
# --------------------------------------------------------------------------------------------


def test_compare_two_runs(run_dir, run_dir_b, compare_report):
    page = _parse(compare_report["html"])
    a, b = _summary(run_dir), _summary(run_dir_b)
    rows = page.tables[RUN_TABLE]
    assert len(rows) == len(a["runs"]) + len(b["runs"])
    pairs = [(r[0][0], r[1][0]) for r in rows]
    for s, label in ((a, "drho 10%"), (b, "5%")):
        for run in s["runs"]:
            assert (run["method"], label) in pairs
    header = page.tables["What differs between the results (shaded)"]
    by_key = {r[0][0]: r[1:] for r in header}
    drho = by_key["[deviations] drho (fraction)"]
    assert [c[0] for c in drho] == ["0.1", "0.05"] and all("differs" in c[1] for c in drho)
    assert "[deviations] dct (fraction)" not in by_key, "only what differs"
    assert [r[0][0] for r in header].count("plant") == 1, "the plant once"
    loaded = [load_results(run_dir), load_results(run_dir_b)]
    n_fig = max(_expected_run_figures(x.summary, x.histories) for x in loaded) + 1  # B - A
    assert page.figures == n_fig
    text = "\n".join(_pdf_pages(compare_report["pdf"]))
    assert "drho 10%" in text and "5%" in text
    for run in b["runs"]:
        assert fmt(run["terminal"]["dh_m"], 3) in text


def test_compare_refuses_a_run_and_a_campaign(run_dir, campaign_dir, tmp_path, capsys):
    code = main(["compare", str(run_dir), str(campaign_dir), "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "cannot be compared" in err[0] and str(campaign_dir) in err[0]
    assert not list(tmp_path.iterdir()), "nothing written"


# --------------------------------------------------------------------------------------------
# Campaign report
# --------------------------------------------------------------------------------------------


def test_campaign_report_sections_tables_figures(campaign_dir, campaign_report):
    summary = _summary(campaign_dir)
    page = _parse(campaign_report["html"])
    assert page.sections == ["verdict", "header", "campaign", "campaign-figures", "provenance"]
    methods = list(summary["methods"])
    keys = list(summary["campaign"]["dispersions"])
    assert page.figures == len(methods) + 2 + len(keys), (
        "scatters, distributions, robustness, drivers"
    )
    rows = page.tables[CAMPAIGN_TABLE]
    assert [r[0][0] for r in rows] == methods
    b = summary["bounds"]
    for row, method in zip(rows, methods, strict=True):
        s = summary["methods"][method]
        assert [c[0] for c in row[1:3]] == [
            f"{s['n_ok']} of {s['n_cases']}",
            f"{s['n_within_bounds']} of {s['n_cases']}",
        ]
        worst = s["max_abs"]["dh_m"]
        assert row[3][0] == fmt(worst, 3)
        assert ("pass" if worst <= b["dh_m"] else "fail") in row[3][1]
    pct = page.tables["Percentiles over all cases"]
    assert len(pct) == 4 * len(methods)
    worst_rows = page.tables["Worst cases, with their drawn parameters"]
    for method in methods:
        ids = {str(v) for v in summary["methods"][method]["worst_case_id"].values()}
        listed = {r[2][0] for r in worst_rows if r[0][0] == method}
        assert listed == ids, f"{method}: worst cases {listed} vs summary {ids}"
    drawn = load_results(campaign_dir).cases.set_index("case_id")["deviations.drho"]
    for r in worst_rows:  # columns: method, worst in, case, deviations.drho, ...
        assert r[3][0] == fmt(float(drawn[int(r[2][0])]), 4), r
    html = campaign_report["html"].read_text()
    assert "No case failed." in html or "failed (case, method) runs" in html
    assert "cases per second" in html


def test_campaign_pdf_text_has_the_summary_values(campaign_dir, campaign_report):
    summary = _summary(campaign_dir)
    pages = _pdf_pages(campaign_report["pdf"])
    n_fig = len(summary["methods"]) + 2 + len(summary["campaign"]["dispersions"])
    figure_pages = _figure_pages(pages)
    assert len(figure_pages) == n_fig
    text = "\n".join(pages)
    for s in summary["methods"].values():
        assert fmt(s["max_abs"]["dh_m"], 3) in text
        assert fmt(s["q_max_kpa"], 3) in text
        assert fmt(s["percentiles"]["p95"]["dv_mps"], 3) in text


def test_campaign_scatter_draws_every_finished_case(campaign_dir):
    from reports import campaign_figures
    from reports.style import figure_style

    res = load_results(campaign_dir)
    with figure_style():
        fig = campaign_figures.campaign_scatter([res], "proposed")
    n_ok = int(((res.results["method"] == "proposed") & (res.results["status"] == "ok")).sum())
    projections = [ax for ax in fig.axes if ax.name != "3d"]
    assert len(projections) == 3
    for ax in projections:
        offsets = ax.collections[0].get_offsets()
        assert len(offsets) == n_ok
        assert len(ax.patches) == 1, "the tolerance box"
    dh = res.method_rows("proposed")["terminal.dh_m"].to_numpy()
    np.testing.assert_allclose(
        np.sort(projections[0].collections[0].get_offsets()[:, 0]), np.sort(dh), rtol=1e-12
    )


# --------------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------------


def test_cli_report_writes_the_chosen_format(run_dir, tmp_path, capsys):
    code = main(["report", str(run_dir), "--format", "pdf", "--out", str(tmp_path / "a.html")])
    out = capsys.readouterr().out
    assert code == 0 and f"report: {tmp_path / 'a.pdf'}" in out, out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pdf"], "atomic, no temp left"


@pytest.mark.parametrize(
    ("args", "expect"),
    [
        (["report", "{missing}"], "not a directory"),
        (["report", "{empty}"], "summary.json"),
        (["report", "{run}", "--format", "docx"], "--format: unknown format 'docx'"),
        (["compare", "{run}", "{run}", "--labels", "a"], "--labels: expected 2"),
        (["compare", "{run}", "{run}", "--labels", "a,a"], "distinct"),
    ],
)
def test_cli_errors_are_one_line(args, expect, run_dir, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    subst = {"missing": tmp_path / "nope", "empty": tmp_path / "empty", "run": run_dir}
    argv = [a.format(**subst) for a in args] + ["--out", str(tmp_path / "out")]
    code = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, f"expected one line and exit 2, got {code}: {err}"
    assert expect in lines[0] and "Traceback" not in err


def test_cli_report_names_a_malformed_csv(run_dir, tmp_path, capsys):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "summary.json").write_text((run_dir / "summary.json").read_text())
    for csv in run_dir.glob("*.csv"):
        (broken / csv.name).write_text(csv.read_text())
    (broken / "proposed.csv").write_bytes(b't_s,h_m\n1,2\n\xff\xfe,"x\n')
    code = main(["report", str(broken), "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and str(broken / "proposed.csv") in err, err


def test_run_with_report_flag(tmp_path, capsys):
    out = tmp_path / "res"
    code = main(
        ["run", str(SCENARIO), "--out", str(out), "--methods", "open_loop", "--quiet", "--report"]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert (out / "report.html").is_file() and (out / "report.pdf").is_file()
    assert f"report: {out / 'report.html'}" in printed
    assert "open_loop" in _parse(out / "report.html").tables[RUN_TABLE][0][0][0]


def test_a_large_figure_is_embedded_once(monkeypatch):
    """Issue 17 item 21: a figure whose size grows with the cases is not embedded twice."""
    from reports import html as html_mod
    from reports.document import Figure

    calls = []

    def fake_svg(block, narrow=False):
        calls.append(narrow)
        return b"<svg>" + b"x" * (html_mod.ONCE_ABOVE_BYTES + 1) + b"</svg>"

    monkeypatch.setattr(html_mod, "figure_svg", fake_svg)
    import matplotlib.pyplot as plt

    wide, narrow = plt.figure(), plt.figure()
    fig = Figure("t", wide, "c", narrow=narrow)
    out = html_mod._figure(fig, phone=True)
    plt.close(wide)
    plt.close(narrow)
    assert out.count("data:image/svg+xml;base64,") == 1, "expected one embedded copy"
    assert calls == [False], f"expected the wide figure drawn once, got {calls}"
