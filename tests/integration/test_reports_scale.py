"""Campaign figures at scale: a scatter of many cases stops growing with the cases (issue 21)."""

from __future__ import annotations

import os

import numpy as np

from harness.config.scenario import bounds_dict, scenario_from_dict
from harness.results.contract import RESULTS, flatten, write_results_csv, write_summary
from harness.sim.closed_loop import RunResult
from reports import campaign_figures
from reports.html import figure_svg
from reports.load import load_results

SCENARIO = scenario_from_dict({}, "defaults.toml", require_reference=False)
ZERO = {"alpha": 0, "throttle": 0, "alpha_rate": 0}


def _campaign(tmp_path, n: int):
    row = RunResult(
        method="proposed",
        status="ok",
        reason="",
        terminal={"dh_m": 1.0, "dv_mps": 0.1, "dgamma_deg": 0.01},
        q_max_pa=140e3,
        violations={"commanded": dict(ZERO), "applied": dict(ZERO)},
        step_ms=[1.0],
    ).summary(SCENARIO.bounds)
    flat = flatten(row)
    rng = np.random.default_rng(1)
    cells = []
    for i in range(n):
        f = dict(flat)
        dh, dv, dg = (float(x) for x in rng.normal(0, (100, 10, 0.1)))
        f["terminal.dh_m"], f["terminal.dv_mps"], f["terminal.dgamma_deg"] = dh, dv, dg
        cells.append([i, *f.values()])
    write_results_csv(tmp_path / RESULTS, ["case_id", *flat], cells)
    write_summary(
        tmp_path,
        {"kind": "campaign", "scenario": {}, "bounds": bounds_dict(SCENARIO.bounds),
         "methods": {"proposed": {"n_cases": n}}},
    )  # fmt: skip
    return load_results(tmp_path)


def _svg_bytes(res) -> int:
    from reports.document import Figure

    fig = campaign_figures.campaign_scatter([res], "proposed")
    return len(figure_svg(Figure("scatter", fig)))


def test_a_scatter_of_many_cases_does_not_grow_with_them(tmp_path):
    small = _svg_bytes(_campaign(tmp_path / "a", 2 * campaign_figures.RASTER_ABOVE + 1))
    large = _svg_bytes(_campaign(tmp_path / "b", 8 * campaign_figures.RASTER_ABOVE))
    assert large < 1.5 * small, f"expected a flat size, got {small} -> {large} bytes (x4 cases)"
    assert large < 2_000_000, f"expected under 2 MB, got {large} bytes"


def test_a_few_cases_stay_vector_marks():
    assert not campaign_figures.dense(campaign_figures.RASTER_ABOVE)
    assert campaign_figures.dense(campaign_figures.RASTER_ABOVE + 1)


def _failed_campaign(tmp_path, n: int, outside: list[int], broke: list[int] = ()):
    """A campaign of `n` cases, those in `outside` beyond the dh bound and those in `broke`
    inside it but failed by another requirement (their recorded verdict), with its worst ids."""
    res = _campaign(tmp_path, n)
    rows = res.results
    rows.loc[rows["case_id"].isin(outside), "terminal.dh_m"] = 900.0
    rows.loc[rows["case_id"].isin(broke), "verdict"] = "FAIL"
    worst = int(rows.loc[rows["terminal.dv_mps"].abs().idxmax(), "case_id"])
    res.summary["methods"]["proposed"]["worst_case_id"] = {"dh_m": outside[0], "dv_mps": worst}
    return res


def test_many_cases_are_a_density_with_each_failed_case_drawn_on_top(tmp_path):
    from matplotlib.collections import PathCollection, PolyCollection

    n = campaign_figures.DENSITY_ABOVE + 500
    outside, broke = [3, 77, 1234, n - 1], [5, 900]
    res = _failed_campaign(tmp_path, n, outside, broke)
    assert res.verdicts("proposed").count("FAIL") == len(outside) + len(broke)
    fig = campaign_figures.campaign_scatter([res], "proposed")
    projections = [ax for ax in fig.axes if ax.name != "3d"]
    assert len(projections) == 3
    for ax in projections:
        hexbins = [c for c in ax.collections if isinstance(c, PolyCollection)]
        assert len(hexbins) == 1 and hexbins[0].get_rasterized()
        assert hexbins[0].get_array().sum() == n  # every finished case counted once
        marks = [c for c in ax.collections if isinstance(c, PathCollection)]
        # the gate's FAIL cases (outside the box or not), one vector mark each, then the
        # two worst cases
        assert [len(c.get_offsets()) for c in marks] == [len(outside) + len(broke), 2]
        assert not marks[0].get_rasterized()


def test_a_few_thousand_cases_keep_their_markers(tmp_path):
    from matplotlib.collections import PolyCollection

    res = _campaign(tmp_path, campaign_figures.DENSITY_ABOVE)
    fig = campaign_figures.campaign_scatter([res], "proposed")
    for ax in fig.axes:
        assert not [c for c in ax.collections if isinstance(c, PolyCollection)]


def test_a_thinned_ecdf_keeps_its_ends_and_stays_within_a_step_of_the_exact_one():
    rng = np.random.default_rng(4)
    n = 100_000
    x = np.sort(rng.lognormal(size=n))
    y = np.arange(1, n + 1) / n
    xs, ys = campaign_figures.thin_ecdf(x, y)
    tail = campaign_figures.ECDF_TAIL
    assert len(xs) <= campaign_figures.ECDF_POINTS + 2 * tail
    assert np.array_equal(xs[:tail], x[:tail]) and np.array_equal(xs[-tail:], x[-tail:])
    # the drawn step curve (held from each kept vertex) against the exact one, at every case
    drawn = ys[np.searchsorted(xs, x, side="right") - 1]
    gap = (n - 2 * tail) / (campaign_figures.ECDF_POINTS - 1) / n
    assert np.max(y - drawn) <= gap + 1e-12
    assert np.all(drawn <= y)
    small = x[:1000]
    assert campaign_figures.thin_ecdf(small, y[:1000])[0] is small


def test_the_pdf_is_drawn_in_a_second_process_beside_the_html(tmp_path, monkeypatch):
    import reports.pdf
    from reports.build import write_report

    _campaign(tmp_path / "c", 12)
    real, pids = reports.pdf.render_pdf, tmp_path / "pdf_pid"

    def recorded(report):
        pids.write_text(str(os.getpid()))
        return real(report)

    monkeypatch.setattr(reports.pdf, "render_pdf", recorded)
    out = write_report([tmp_path / "c"], out=tmp_path / "r")
    assert out["pdf"].read_bytes().startswith(b"%PDF")
    assert out["html"].read_text().startswith("<!DOCTYPE html>")
    assert int(pids.read_text()) != os.getpid()


def test_an_error_while_drawing_the_pdf_reaches_the_caller(tmp_path, monkeypatch):
    import pytest

    import reports.pdf
    from harness.errors import ResultsError
    from reports.build import write_report

    _campaign(tmp_path / "c", 12)

    def broken(report):
        raise ResultsError("the pdf broke")

    monkeypatch.setattr(reports.pdf, "render_pdf", broken)
    with pytest.raises(ResultsError, match="the pdf broke"):
        write_report([tmp_path / "c"], out=tmp_path / "r")
    assert not (tmp_path / "r.pdf").exists()

    monkeypatch.setattr(reports.pdf, "render_pdf", lambda report: os._exit(3))
    with pytest.raises(ResultsError, match=r"r2\.pdf: the pdf renderer died \(exit 3\)"):
        write_report([tmp_path / "c"], out=tmp_path / "r2")
