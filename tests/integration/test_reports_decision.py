"""Reports show what decides the verdict (issue 20): scales set by the laws under test, NEES
against the band of its own mean, margins in units, compile time apart, the campaign and study
verdicts, flags that say when, and a PDF whose pages are full, whose tables split cleanly and
which has an outline."""

from __future__ import annotations

import copy
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pypdf
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D

from reports import figures
from reports.content import build_document
from reports.document import Cell, Paragraph, Report, Section, Table
from reports.load import load_results
from reports.pdf import MIN_FILL, render_pdf, render_pdf_pages
from reports.stats import nees_band
from reports.style import figure_style
from reports.verification import margin_status, samples_for, study_report

ROOT = Path(__file__).resolve().parents[2]
DENSE = ROOT / "scenarios" / "paper_dense_air.toml"


@pytest.fixture(scope="module")
def dense_dir(tmp_path_factory) -> Path:
    """paper_dense_air with proposed (156 kPa), proposed_q (149 kPa) and mpsp (668 kPa)."""
    from harness.run.single import prepare, run_and_store

    scenario, model, ref = prepare(DENSE)
    out = tmp_path_factory.mktemp("dense") / "dense"
    run_and_store(scenario, model, ref, out, ("proposed", "proposed_q", "mpsp"))
    return out


def _doctored(src: Path, dst: Path, edit) -> Path:
    """A copy of the run directory `src` whose summary `edit(summary)` changed."""
    shutil.copytree(src, dst)
    summary = json.loads((dst / "summary.json").read_text())
    edit(summary)
    (dst / "summary.json").write_text(json.dumps(summary))
    return dst


def _texts(report: Report) -> str:
    out = []
    for s in report.sections:
        for b in s.blocks:
            if isinstance(b, Paragraph):
                out.append(b.text)
            elif isinstance(b, Table):
                out += [b.title, b.note, *(c.text for r in b.rows for c in r)]
    return "\n".join(out)


# --------------------------------------------------------------------------------------------
# 1. Scales for the laws under test
# --------------------------------------------------------------------------------------------


def test_dense_air_q_panel_shows_the_three_values_apart(dense_dir):
    res = load_results(dense_dir)
    q = {r["method"]: r["q_max_kpa"] for r in res.runs}
    assert q["proposed_q"] < 150 < q["proposed"] and q["mpsp"] > 400, q
    assert figures.laws_under_test([res]) == ["proposed_q"]  # [expect] within
    with figure_style():
        fig = figures.rate_and_q([res])
        FigureCanvasAgg(fig).draw()
    ax_q, ax_zoom = fig.axes[1], fig.axes[2]
    # the full q panel: mpsp is clipped at the frame, labelled with its extreme
    assert ax_q.get_ylim()[1] < q["mpsp"]
    labels = [t.get_text() for t in ax_q.texts]
    assert any(t.startswith("mpsp max 668") for t in labels), labels
    lo, hi = ax_q.get_ylim()
    assert lo < 150 < hi, "the limit line is inside the view"
    # the zoom panel: proposed_q's peak, the limit and proposed's peak, each 5 px apart or more
    px = [ax_zoom.transData.transform((0, v))[1] for v in (q["proposed_q"], 150.0, q["proposed"])]
    lo, hi = ax_zoom.get_ylim()
    assert lo < q["proposed_q"] and q["proposed"] < hi, (lo, hi, q)
    gaps = np.diff(px)
    assert (gaps >= 5).all(), f"expected the three q values >= 5 px apart, got {gaps} px"


def test_campaign_drivers_give_each_law_under_test_its_own_scale(campaign_dir):
    res = load_results(campaign_dir)
    with figure_style():
        fig = figures_campaign_drivers(res)
    titles = [a.get_title() for a in fig.axes if a.get_title()]
    assert "proposed" in titles and "comparison laws" in titles, titles
    # proposed's |dh| panel is scaled to proposed's own values, not to open_loop's kilometres
    dh = res.method_rows("proposed")["terminal.dh_m"].abs().max()
    ax = next(a for a in fig.axes if a.get_title() == "proposed")
    assert ax.get_ylim()[1] <= max(1.2 * dh, 1.15 * 500), ax.get_ylim()


def figures_campaign_drivers(res):
    from reports.campaign_figures import campaign_drivers

    return campaign_drivers([res], "deviations.drho")


# --------------------------------------------------------------------------------------------
# 2. Statistics with the right band; margins in units
# --------------------------------------------------------------------------------------------


def test_nees_band_of_a_mean_matches_monte_carlo():
    rng = np.random.default_rng(5)
    one = nees_band(4)
    np.testing.assert_allclose([one.low, one.high], [0.4844, 11.143], rtol=1e-3)  # χ²₄ tables
    for k, trials in ((10, 200_000), (250, 20_000)):
        draws = rng.chisquare(4, size=(trials, k)).mean(axis=1)
        band = nees_band(4, k)
        np.testing.assert_allclose(
            [band.low, band.high],
            np.quantile(draws, [0.025, 0.975]),
            rtol=0.006,
            err_msg=f"band of a mean over {k} steps",
        )
    b = nees_band(4, 250)
    assert b.judge(1.84) == "conservative" and b.judge(4.0) == "consistent"
    assert "/ 250" in b.formula and "χ²_1000" in b.formula


def test_run_report_judges_the_mean_nees_against_its_own_band(run_dir):
    res = load_results(run_dir)
    report = build_document([res])
    try:
        table = next(
            t for s in report.sections for t in s.tables if t.title.startswith("EKF consistency")
        )
        hist = res.histories["proposed"]
        k = int(hist["beta_nees"].notna().sum())
        band = nees_band(4, k)
        row = next(r for r in table.rows if r[0].text == "proposed")
        assert row[2].text == f"{k} steps" and row[3].text == f"[{band.low:.2f}, {band.high:.2f}]"
        nees = next(r for r in res.runs if r["method"] == "proposed")["beta_nees_mean"]
        assert row[4].text == band.judge(nees)
        assert "χ²" in table.note and f"/ {k}" in table.note
    finally:
        report.close()


def test_binding_margin_is_in_the_bounds_units(dense_dir):
    res = load_results(dense_dir)
    report = build_document([res])
    try:
        rows = report.sections[0].tables[0].rows
        row = next(r for r in rows if r[0].text == "proposed_q")
        run = next(r for r in res.runs if r["method"] == "proposed_q")
        assert row[4].text.startswith("q_max ≤ 150 kPa")
        # robustness 1 - q/150: the margin in kPa is 150 - q_max
        assert row[5].text == f"{150 - run['q_max_kpa']:+.4g} kPa", row[5].text
        assert row[6].text == f"{run['robustness']:+.4f}"
    finally:
        report.close()


# --------------------------------------------------------------------------------------------
# 3. Compile time; 6. flags and notes
# --------------------------------------------------------------------------------------------


def test_compile_time_is_said_once_and_kept_out_of_wall(run_dir, tmp_path):
    def edit(s):
        s["runs"][1]["compile_s"] = 58.3  # as the runner records it beside wall_s

    d = _doctored(run_dir, tmp_path / "compiled", edit)
    report = build_document([load_results(d)])
    try:
        text = _texts(report)
        assert text.count("numba compile happened") == 1
        assert "58.3 s" in text
    finally:
        report.close()

    def old(s):  # results without compile_s: a first run's 60 s wall for 0.1 ms steps
        for r in s["runs"]:
            r.pop("compile_s", None)
        s["runs"][1]["wall_s"] = 60.0

    d = _doctored(run_dir, tmp_path / "old", old)
    report = build_document([load_results(d)])
    try:
        table = report.sections[2].tables[0]
        cell = next(r for r in table.rows if r[0].text == "proposed")[-2]
        assert cell.text == "60.00*" and cell.status == "warn"
        assert "includes a numba compile" in _texts(report)
    finally:
        report.close()


def test_wind_is_explained_and_clip_flags_say_when(run_dir, tmp_path):
    def edit(s):
        s["scenario"]["settings"].setdefault("mismatch", {})["wind_east_mps"] = -30.0

    d = _doctored(run_dir, tmp_path / "wind", edit)
    res = load_results(d)
    report = build_document([res])
    try:
        notes = [b for b in report.sections[0].blocks if isinstance(b, Paragraph)]
        wind = [p for p in notes if "wind" in p.text]
        assert len(wind) == 1 and "Earth-relative" in wind[0].text and "airspeed" in wind[0].text
        assert wind[0].link == "fig-tracking-error"
    finally:
        report.close()
    # a clipped estimate: the flag gives the count and the first and last time, and links
    run = copy.deepcopy(next(r for r in res.runs if r["method"] == "proposed"))
    hist = res.histories["proposed"].copy()
    run["beta_limit"] = 0.5
    hist.loc[10:14, "dcd_est"] = 0.5
    res.histories["proposed"] = hist
    from reports.run_content import run_flags

    t = hist["t_s"].to_numpy()
    flags = dict(run_flags(res, run))
    text = next(k for k in flags if k.startswith("EKF dcd"))
    assert f"5 steps, first t = {t[10]:.1f} s, last t = {t[14]:.1f} s" in text, text
    assert flags[text] == "fig-ekf-estimates"


def test_requirements_table_and_worst_time_mark(dense_dir, tmp_path):
    t_worst = 123.4

    def edit(s):
        for r in s["runs"]:
            r["requirements"] = {
                "q_max_kpa": {
                    "robustness": 1 - r["q_max_kpa"] / 150,
                    "satisfied": r["q_max_kpa"] <= 150,
                    "severity": "fail",
                    "worst_t_s": t_worst,
                    "formula": "always (q_step_max_kpa <= 150)",
                    "doc": "q within the limit",
                }
            }
            r["verdict"] = "PASS" if r["q_max_kpa"] <= 150 else "FAIL"

    d = _doctored(dense_dir, tmp_path / "req", edit)
    res = load_results(d)
    report = build_document([res])
    try:
        table = next(t for s in report.sections for t in s.tables if t.title == "Requirements")
        rows = {(r[0].text, r[1].text): r for r in table.rows}
        assert ("proposed_q", "q_max_kpa") in rows and ("proposed", "q_max_kpa") in rows
        row = rows[("proposed_q", "q_max_kpa")]
        assert row[2].text == "always (q_step_max_kpa <= 150)" and row[5].text == "123.4"
        q_fig = next(f for f in report.figures if f.title.startswith("Angle-of-attack"))
        ax_q = q_fig.figure.axes[1]
        marks = [
            ln
            for ln in ax_q.lines
            if isinstance(ln, Line2D) and np.allclose(ln.get_xdata(), t_worst)
        ]
        assert marks, "the worst time of q_max_kpa is marked on the q panel"
    finally:
        report.close()


# --------------------------------------------------------------------------------------------
# 4. Campaign verdict
# --------------------------------------------------------------------------------------------


def test_campaign_verdict_counts_the_laws_under_test(campaign_dir):
    res = load_results(campaign_dir)
    report = build_document([res])
    try:
        verdict = report.sections[0]
        head = verdict.blocks[0].text
        n = len(res.method_rows("proposed"))
        ok = int(
            res.method_rows("proposed")["within_bounds"].astype(str).str.lower().eq("true").sum()
        )
        assert head.startswith(f"Laws under test (proposed): {ok} of {n} "), head
        rows = {r[0].text: r for r in verdict.tables[0].rows}
        assert rows["proposed"][1].text == "within" and rows["proposed"][2].text == "yes"
        assert rows["open_loop"][1].text == "outside (comparison law)"
        titles = [t.title for s in report.sections for t in s.tables]
        assert "Binding requirement over the cases" in titles
        assert "EKF health over the cases" in titles
        assert any(f.title == "Robustness" for f in report.figures)
    finally:
        report.close()


# --------------------------------------------------------------------------------------------
# 5. Study reports
# --------------------------------------------------------------------------------------------


def test_margin_colours_against_the_design_range():
    assert margin_status(2.0) == "pass" and margin_status(math.inf) == "pass"
    assert margin_status(1.2) == "warn" and margin_status(0.8) == "fail"
    assert margin_status(None) is None


def test_sobol_samples_needed_follow_one_over_root_n():
    # half-width 0.6 at 16 points: (0.6 / 0.05)^2 * 16 = 2304 -> the next power of two
    assert samples_for(16, 0.6) == 4096
    assert samples_for(64, 0.05) == 128  # already there: at least one doubling


def test_study_reports_open_with_a_verdict_and_end_with_provenance(tmp_path):
    from harness.cli.app import main
    from tests.integration.test_report_layout import STUDY_TOML

    scenario = tmp_path / "s.toml"
    scenario.write_text(STUDY_TOML.format(ref=ROOT / "scenarios" / "paper_reference.csv"))
    out = tmp_path / "margin"
    args = ["margin", str(scenario), "--seeds", "1", "--methods", "proposed"]
    assert main([*args, "--out", str(out), "--quiet", "--executor", "serial"]) == 0
    report = study_report([out])
    try:
        keys = [s.key for s in report.sections]
        assert keys[0] == "verdict" and keys[-1] == "provenance", keys
        sentence = report.sections[0].blocks[0].text
        doc = json.loads((out / "margin.json").read_text())
        axis = doc["axes"][0]
        ratio = (axis["first_fail"] - axis["from"]) / 0.1  # the dispersion's high end
        assert sentence.startswith(f"proposed holds Table 1 to Δρ = {axis['last_pass']:.3g}")
        assert f"{ratio:.1f}× the design range (0.1)" in sentence, sentence
        table = report.sections[2].tables[0]
        assert table.rows[0][0].text == "Δρ (density, fraction)"
        assert table.rows[0][6].status == margin_status(ratio)
        assert all(f.phone() is not None for f in report.figures)
    finally:
        report.close()


# --------------------------------------------------------------------------------------------
# 7. PDF
# --------------------------------------------------------------------------------------------


def _long_table_report(n_rows: int, lead_lines: int) -> Report:
    rows = [[Cell(f"row {i:02d}"), Cell(str(i), numeric=True)] for i in range(n_rows)]
    lead = [Paragraph(f"line {k} of the text before the table") for k in range(lead_lines)]
    return Report(
        "PDF layout",
        "a long table",
        [Section("a", "First section", [*lead, Table("Long table", ["col A", "col B"], rows)])],
    )


@pytest.mark.parametrize("lead_lines", range(40, 52))
def test_pdf_tables_split_with_three_rows_each_side_and_repeat_header(lead_lines):
    pdf = pypdf.PdfReader(__import__("io").BytesIO(render_pdf(_long_table_report(40, lead_lines))))
    counts = []
    for page in pdf.pages:
        text = page.extract_text()
        n = text.count("row ")
        if n:
            counts.append(n)
            assert "col A" in text, "every page of the table repeats its header"
    assert sum(counts) == 40
    assert min(counts) >= 3, f"rows per page {counts}"


def test_pdf_pages_are_full_and_have_an_outline(run_dir, tmp_path):
    report = build_document([load_results(run_dir)])
    try:
        data, fills = render_pdf_pages(report)
        short = [(n, f) for n, f, ends in fills if f < MIN_FILL and not ends]
        assert not short, f"text pages under a third full that end no section: {short}"
        path = tmp_path / "r.pdf"
        path.write_bytes(data)
        reader = pypdf.PdfReader(path)
        flat = []

        def walk(items, depth=0):
            for it in items:
                if isinstance(it, list):
                    walk(it, depth + 1)
                else:
                    flat.append((depth, it.title, reader.get_destination_page_number(it)))

        walk(reader.outline)
        assert [t for d, t, _ in flat if d == 0] == [s.title for s in report.sections]
        figs = [(t, p) for d, t, p in flat if d == 1]
        assert len(figs) == len(report.figures)
        for (title, page), f in zip(figs, report.figures, strict=True):
            assert title.endswith(f.title)
            assert f.title in reader.pages[page].extract_text()
    finally:
        report.close()
