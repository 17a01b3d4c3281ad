"""What a campaign report says: its verdict, statistics, failures, worst cases and figures.

The verdict carries the summary's confidence statistics; then come the statistics over all
cases, the failures grouped by reason, the worst cases, and the figures.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import pandas as pd

from harness.errors import ResultsError
from harness.results.contract import confidence_text
from reports import campaign_figures
from reports.cells import (
    BOUND_ROWS,
    TERMINAL_DIGITS,
    WORST_NAMES,
    clean_reason,
    dispersed_specs,
    fmt,
    judged_cell,
    num,
    plain,
    report_figure,
)
from reports.document import Cell, Facts, Paragraph, Section, Table
from reports.load import CampaignResults
from reports.scales import under_test
from reports.stats import nees_band
from reports.style import figure_style

__all__ = ["campaign_sections", "verdict_campaign"]


def _pfail_text(stats: dict) -> str | None:
    """The summary's Clopper-Pearson bound on a method's failure probability, if recorded."""
    c = stats.get("confidence")
    if not isinstance(c, dict) or not isinstance(c.get("p_fail_upper"), int | float):
        return None
    conf = c.get("confidence")
    tail = f" at {100 * conf:g} % confidence" if isinstance(conf, int | float) else ""
    return (
        f"P(fail) ≤ {100 * c['p_fail_upper']:.3g} %{tail} "
        f"({c.get('failures', '?')} of {stats.get('n_cases', '?')} outside)"
    )


def _finished(stats: dict) -> tuple[int, int]:
    """(finished, total) cases of a campaign method."""
    n = int(stats.get("n_cases", 0) or 0)
    done = stats.get("n_finished", stats.get("n_ok", 0))
    return int(done or 0), n


def method_expectation(res: CampaignResults, method: str) -> tuple[str | None, bool | None]:
    """A campaign method's ``[expect]`` and whether every case met it, from ``results.csv``.

    The summary's per-method statistics do not carry the expectation; the rows do.
    """
    stats = res.summary.get("methods", {}).get(method, {})
    expect = stats.get("expect") if isinstance(stats, dict) else None
    met = stats.get("meets_expectation") if isinstance(stats, dict) else None
    rows = res.method_rows(method)
    if expect is None and "expect" in rows and rows["expect"].notna().any():
        expect = str(rows["expect"].dropna().iloc[0])
    if not isinstance(met, bool) and "meets_expectation" in rows and len(rows):
        vals = [str(v).lower() in ("true", "1") for v in rows["meets_expectation"]]
        met = all(vals)
    return expect, (met if isinstance(met, bool) else None)


def verdict_campaign(results: Sequence[CampaignResults]) -> Section:
    """The verdict section of a campaign report (or of a comparison of campaigns).

    Parameters
    ----------
    results : sequence of CampaignResults
        The loaded campaigns; more than one adds a ``result`` column.

    Returns
    -------
    Section
        A headline over the laws under test only (``[expect]`` within), each method's
        confidence statement, and one row per method and campaign: the expectation and whether
        every case met it, the PASS/WARN/FAIL counts, cases finished and the failure
        probability bound.
    """
    compare = len(results) > 1
    focus = set(under_test(results))
    rows = []
    n_focus = n_focus_pass = 0
    ordered = sorted(
        dict.fromkeys(m for r in results for m in r.methods), key=lambda m: m not in focus
    )
    for method in ordered:
        for res in results:
            if method not in res.methods:
                continue
            s = _stats(res, method)
            done, n = _finished(s)
            verdicts = res.verdicts(method)
            counts = {v: verdicts.count(v) for v in ("PASS", "WARN", "FAIL")}
            if not verdicts:
                within = int(s.get("n_within_bounds", 0) or 0)
                counts = {"PASS": within, "WARN": 0, "FAIL": n - within}
            expect, met = method_expectation(res, method)
            if method in focus:
                n_focus += n
                n_focus_pass += counts["PASS"] + counts["WARN"]
            status = "fail" if counts["FAIL"] else ("warn" if counts["WARN"] else "pass")
            rows.append(
                [Cell(method)]
                + ([Cell(res.label)] if compare else [])
                + [
                    Cell((expect or "—") + ("" if method in focus else " (comparison law)")),
                    Cell("—")
                    if met is None
                    else Cell("yes" if met else "NO", "pass" if met else "fail"),
                    Cell(
                        f"{counts['PASS']} / {counts['WARN']} / {counts['FAIL']}",
                        status,
                        numeric=True,
                    ),
                    Cell(f"{done} of {n}", "pass" if done == n else "fail", numeric=True),
                    Cell(_pfail_text(s) or "not computed"),
                ]
            )
    names = [m for m in dict.fromkeys(m for r in results for m in r.methods) if m in focus]
    head = (
        f"Laws under test ({', '.join(names)}): {n_focus_pass} of {n_focus} (case, method) runs "
        "within the bounds."
        if names
        else "No law is expected within the bounds in this campaign."
    )
    met_all = [method_expectation(r, m)[1] for r in results for m in r.methods]
    if any(isinstance(v, bool) for v in met_all):
        k, n_met = sum(v is True for v in met_all), sum(isinstance(v, bool) for v in met_all)
        head += f" {k} of {n_met} methods meet their expectation in every case."
    lines = [Paragraph(head, "verdict")]
    lines += [
        Paragraph(
            (f"{res.label}: " if compare else "") + confidence_text(method, _stats(res, method))
        )
        for method in dict.fromkeys(m for r in results for m in r.methods)
        for res in results
        if method in res.methods
        and method in focus
        and isinstance(_stats(res, method).get("confidence"), dict)
    ]
    return Section(
        "verdict",
        "Verdict",
        [
            *lines,
            Table(
                "Verdict over the cases",
                [
                    "method",
                    *(["result"] if compare else []),
                    "expected",
                    "as expected",
                    "PASS / WARN / FAIL",
                    "finished",
                    "failure probability bound",
                ],
                rows,
                "Counts of (case, method) runs by verdict. A failed case counts as outside the "
                "bounds in every statistic of this report; a comparison law is one not expected "
                "within, left out of the headline.",
            ),
        ],
    )


def _binding_table(results: Sequence[CampaignResults]) -> Table | None:
    """How often each requirement binds (has the least robustness), per method."""
    compare = len(results) > 1
    rows = []
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            t = res.method_rows(method)
            if method not in res.methods or "binding" not in t or not len(t):
                continue
            counts = t["binding"].fillna("none").astype(str).value_counts()
            rob = pd.to_numeric(t.get("robustness"), errors="coerce")
            for name, n in counts.items():
                sel = rob[t["binding"].astype(str) == name]
                worst = float(sel.min()) if sel.notna().any() else math.nan
                rows.append(
                    [Cell(method)]
                    + ([Cell(res.label)] if compare else [])
                    + [
                        Cell(str(name)),
                        Cell(f"{int(n)} of {len(t)}", numeric=True),
                        Cell(fmt(worst, 4), "pass" if worst >= 0 else "fail", numeric=True)
                        if math.isfinite(worst)
                        else Cell("n/a"),
                    ]
                )
    if not rows:
        return None
    return Table(
        "Binding requirement over the cases",
        ["method", *(["result"] if compare else []), "binding", "cases", "least robustness"],
        rows,
        "The requirement of least robustness in each case (the one that decides its verdict), "
        "counted per method, with the least robustness among those cases.",
    )


def _nees_steps(res: CampaignResults, method: str) -> int:
    """Guidance steps K of one flight, from a saved history (0 when none was saved)."""
    if not res.has_histories:
        return 0
    for cid in res.method_rows(method)["case_id"][:3]:
        h = res.case_history(int(cid), method)
        if h is not None and "beta_nees" in h:
            return int(h["beta_nees"].notna().sum())
    return 0


def _ekf_health_table(results: Sequence[CampaignResults]) -> Table | None:
    """EKF health over the cases: clip counts, final estimate errors, the mean NEES."""
    compare = len(results) > 1
    rows = []
    formula = ""
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            t = res.method_rows(method)
            if method not in res.methods or not len(t) or "beta_nees_mean" not in t:
                continue
            clip_cols = [c for c in t.columns if c.startswith("beta_clipped_steps.")]
            clip = (
                t[clip_cols].apply(pd.to_numeric, errors="coerce").fillna(0) if clip_cols else None
            )
            n_clip = int((clip.sum(axis=1) > 0).sum()) if clip is not None else 0
            worst_clip = (
                ", ".join(
                    f"{c.split('.', 1)[1]} {int(clip[c].sum())}" for c in clip_cols if clip[c].sum()
                )
                if clip is not None
                else ""
            )
            errs = []
            for k in ("drho", "dct", "dcl", "dcd"):
                col = f"beta_error.{k}"
                if col in t:
                    e = pd.to_numeric(t[col], errors="coerce").abs().dropna()
                    if len(e):
                        errs.append(f"{k} {e.median():.3g} / {e.max():.3g}")
            nees = pd.to_numeric(t["beta_nees_mean"], errors="coerce").dropna()
            k_steps = _nees_steps(res, method)
            if len(nees) and k_steps:
                band = nees_band(4, k_steps * len(nees), over="steps")
                formula = band.formula
                mean = float(nees.mean())
                nees_cell = Cell(
                    f"{mean:.2f} against [{band.low:.2f}, {band.high:.2f}]: {band.judge(mean)}",
                    "pass" if band.contains(mean) else "warn",
                )
            elif len(nees):
                nees_cell = Cell(f"{float(nees.mean()):.2f} (steps per flight unknown: not judged)")
            else:
                nees_cell = Cell("no EKF (or no truth)")
            rows.append(
                [Cell(method)]
                + ([Cell(res.label)] if compare else [])
                + [
                    Cell(
                        f"{n_clip} of {len(t)}" + (f" ({worst_clip} steps)" if worst_clip else ""),
                        "warn" if n_clip else "pass",
                    ),
                    Cell("; ".join(errs) or "—"),
                    nees_cell,
                ]
            )
    if not rows:
        return None
    return Table(
        "EKF health over the cases",
        [
            "method",
            *(["result"] if compare else []),
            "cases with an estimate at its clip",
            "final |estimate error|: median / max",
            "mean NEES over the cases and steps",
        ],
        rows,
        "The clip column counts cases in which an estimate sat at the EKF's clip (steps summed "
        "per deviation). The mean NEES is over every guidance step of every case, judged "
        "against the band of a mean over those K·R samples"
        + (f": {formula}" if formula else "")
        + "; steps of one flight are correlated, so it is a yardstick, not an exact test.",
    )


def _stats(res: CampaignResults, method: str) -> dict:
    s = res.summary.get("methods", {}).get(method)
    if not isinstance(s, dict):
        raise ResultsError(f"{res.path / 'summary.json'}: methods: no entry for {method!r}")
    return s


def _stat_cell(value: Any, limit: float, digits: int, n_failed: int) -> Cell:
    """A campaign statistic as the summary recorded it, over all cases.

    Null where failed cases (+inf) reach into it, which is a failure.
    """
    if value is None and n_failed > 0:
        return Cell("failed case", "fail", numeric=True)
    return judged_cell(value, limit, digits)


def _order_table(results: Sequence[CampaignResults]) -> Table | None:
    """The summary's order-statistic bounds (Hanson & Beard) per method and quantity."""
    compare = len(results) > 1
    rows, head = [], ""
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            if method not in res.methods:
                continue
            c = _stats(res, method).get("confidence")
            if not isinstance(c, dict) or not isinstance(c.get("order_statistics"), dict):
                continue
            b = res.summary["bounds"]
            head = f"{100 * c['probability']:g} % of cases, {100 * c['confidence']:g} % confidence"
            stats = c["order_statistics"]
            if stats and all(isinstance(o, dict) and o.get("too_small") for o in stats.values()):
                o = next(iter(stats.values()))
                rows.append(
                    [Cell(method)]
                    + ([Cell(res.label)] if compare else [])
                    + [
                        Cell("every quantity"),
                        Cell(f"too few cases: {o.get('n')} of {o.get('n_needed')} needed"),
                        Cell("—"),
                        Cell("—"),
                        Cell("—"),
                    ]
                )
                continue
            for key, label, unit, _ in BOUND_ROWS[:4]:
                o = stats.get(key)
                if not isinstance(o, dict):
                    continue
                cells = [Cell(method)] + ([Cell(res.label)] if compare else [])
                cells.append(Cell(f"{label} ({unit})"))
                if o.get("too_small"):
                    cells += [
                        Cell(f"too few cases: {o.get('n')} of {o.get('n_needed')} needed"),
                        Cell("—"),
                        Cell("—"),
                    ]
                else:
                    bound = o.get("bound")
                    cells += [
                        Cell("failed case", "fail", numeric=True)
                        if bound is None
                        else judged_cell(bound, b[key], TERMINAL_DIGITS[key]),
                        Cell(f"{o.get('m')}-th largest of {o.get('n')}"),
                        plain(num(o.get("achieved_confidence")), 3),
                    ]
                cells.append(Cell(f"{b[key]:g}", numeric=True))
                rows.append(cells)
    if not rows:
        return None
    return Table(
        f"Order-statistic bounds ({head})",
        [
            "method",
            *(["result"] if compare else []),
            "quantity",
            "bound",
            "from",
            "achieved confidence",
            "limit",
        ],
        rows,
        "The value below which the stated share of all cases lies, with the stated confidence "
        "(Hanson & Beard, as the campaign summary computed it); a failed case counts as +inf.",
    )


def _campaign_tables(results: Sequence[CampaignResults]) -> list:
    compare = len(results) > 1
    lead = ["method", *(["result"] if compare else [])]
    summary_rows, pct_rows = [], []
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            if method not in res.methods:
                continue
            s, b = _stats(res, method), res.summary["bounds"]
            m = s.get("max_abs", {}) or {}
            head = [Cell(method)] + ([Cell(res.label)] if compare else [])
            done, n = _finished(s)
            n_failed = n - done
            within = sum(v != "FAIL" for v in res.verdicts(method))
            finished = Cell(f"{done} of {n}", "pass" if done == n else "fail", numeric=True)
            summary_rows.append(
                head
                + [
                    finished,
                    Cell(f"{within} of {n}", "pass" if within == n else "fail", numeric=True),
                    _stat_cell(m.get("dh_m"), b["dh_m"], 3, n_failed),
                    _stat_cell(m.get("dv_mps"), b["dv_mps"], 3, n_failed),
                    _stat_cell(m.get("dgamma_deg"), b["dgamma_deg"], 4, n_failed),
                    _stat_cell(s.get("q_max_kpa"), b["q_max_kpa"], 3, n_failed),
                ]
            )
            pct = s.get("percentiles", {}) or {}
            for key, label, unit, _ in BOUND_ROWS[:4]:
                cells = [
                    _stat_cell((pct.get(p) or {}).get(key), b[key], TERMINAL_DIGITS[key], n_failed)
                    for p in ("p50", "p95", "p99")
                ]
                worst = m.get(key) if key != "q_max_kpa" else s.get("q_max_kpa")
                pct_rows.append(
                    head
                    + [
                        Cell(f"{label} ({unit})"),
                        Cell(f"{done} of {n}", "pass" if done == n else "fail", numeric=True),
                        *cells,
                        _stat_cell(worst, b[key], TERMINAL_DIGITS[key], n_failed),
                        Cell(f"{b[key]:g}", numeric=True),
                    ]
                )
    summary = Table(
        "Per-method summary over the cases",
        lead
        + [
            "finished",
            "within bounds",
            "max |Δh| (m)",
            "max |ΔV| (m/s)",
            "max |Δγ| (deg)",
            "max q_max (kPa)",
        ],
        summary_rows,
        "The summary's statistics over all cases: a failed case counts as +inf, so a maximum "
        "is 'failed case' (a failure) whenever a case failed. 'within bounds' counts cases "
        "whose terminal deviations, q_max and commands are all within.",
    )
    of = next(
        (
            str(r.summary["methods"][m].get("percentiles_of"))
            for r in results
            for m in r.methods
            if isinstance(r.summary.get("methods", {}).get(m), dict)
            and r.summary["methods"][m].get("percentiles_of")
        ),
        "",
    )
    pct = Table(
        "Percentiles over all cases",
        lead + ["quantity", "finished", "p50", "p95", "p99", "max", "bound"],
        pct_rows,
        "A percentile that reaches the failed cases (+inf) is 'failed case' (a failure). "
        + (f"Values as the campaign recorded them: {of}." if of else ""),
    )
    order = _order_table(results)
    return [summary, pct, *([order] if order is not None else [])]


def _drawn_columns(res: CampaignResults) -> list[str]:
    keys = [c for c in res.cases.columns if c not in ("case_id", "seed")]
    return keys or [
        c
        for c in res.results.columns
        if "." in c and c.split(".")[0] in ("deviations", "initial", "sensors", "mismatch", "plant")
    ]


def _worst_table(results: Sequence[CampaignResults]) -> Table | None:
    """The worst case of each terminal quantity and of q_max, per method, with its draw."""
    compare = len(results) > 1
    drawn = list(dict.fromkeys(k for r in results for k in _drawn_columns(r)))
    rows = []
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            if method not in res.methods:
                continue
            ids = _stats(res, method).get("worst_case_id", {}) or {}
            b = res.summary["bounds"]
            table = res.method_rows(method)
            for quantity, case_id in ids.items():
                if case_id is None:
                    continue
                row = table[table["case_id"] == case_id]
                if not len(row):
                    continue
                r = row.iloc[0]
                cells = [Cell(method)] + ([Cell(res.label)] if compare else [])
                failed = str(r.get("status", "ok")) != "ok"
                cells += [
                    Cell(WORST_NAMES.get(quantity, quantity)),
                    Cell(f"{int(case_id)} (failed)", "fail", numeric=True)
                    if failed
                    else plain(int(case_id)),
                ]
                cells += [plain(num(r.get(k)), 4) for k in drawn]
                cells += [
                    judged_cell(r.get("terminal.dh_m"), b["dh_m"], 3),
                    judged_cell(r.get("terminal.dv_mps"), b["dv_mps"], 3),
                    judged_cell(r.get("terminal.dgamma_deg"), b["dgamma_deg"], 4),
                    judged_cell(r.get("q_max_kpa"), b["q_max_kpa"], 3),
                ]
                rows.append(cells)
    if not rows:
        return None
    columns = [
        "method",
        *(["result"] if compare else []),
        "worst in",
        "case",
        *drawn,
        "Δh (m)",
        "ΔV (m/s)",
        "Δγ (deg)",
        "q_max (kPa)",
    ]
    return Table("Worst cases, with their drawn parameters", columns, rows)


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _id_list(ids: Sequence[int], limit: int = 20) -> str:
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (f", … ({len(ids) - limit} more)" if len(ids) > limit else "")


def _failure_table(results: Sequence[CampaignResults]) -> Table:
    """Failed (case, method) runs grouped by reason.

    One row per method and reason (numbers aside), with the count and the case ids.
    """
    compare = len(results) > 1
    groups: dict[tuple, dict] = {}
    total = 0
    for res in results:
        t = res.results
        if not len(t) or "status" not in t:
            continue
        failed = t[t["status"] != "ok"]
        total += len(failed)
        for _, r in failed.iterrows():
            reason = clean_reason(r.get("reason"))
            key = (res.label, str(r["method"]), _NUMBER.sub("#", reason))
            g = groups.setdefault(key, {"reasons": [], "ids": []})
            g["reasons"].append(reason)
            g["ids"].append(int(r["case_id"]))
    rows = []
    for (label, method, _), g in groups.items():
        reason = g["reasons"][0]
        if len(set(g["reasons"])) > 1:
            reason += " (numbers differ between the cases; the first case's shown)"
        rows.append(
            [Cell(method)]
            + ([Cell(label)] if compare else [])
            + [
                Cell(str(len(g["ids"])), "fail", numeric=True),
                Cell(_id_list(sorted(g["ids"]))),
                Cell(reason),
            ]
        )
    note = (
        "No case failed."
        if total == 0
        else f"{total} failed (case, method) runs in {len(rows)} group(s) of one reason."
    )
    return Table(
        "Failed cases, grouped by reason",
        ["method", *(["result"] if compare else []), "count", "cases", "reason"],
        rows,
        note,
    )


def _history_cases(res: CampaignResults, method: str) -> tuple[list[tuple[int, str]], int]:
    """The (case id, why) pairs of the histories to show for `method`, and how many were left out.

    Its worst finished case, then its failed cases by id, at most
    :data:`campaign_figures.MAX_CASE_HISTORIES`; the count is of the failed cases left out.
    """
    rows = res.method_rows(method)
    if not len(rows):
        return [], 0
    ok = rows[rows["status"] == "ok"] if "status" in rows else rows
    out: list[tuple[int, str]] = []
    if len(ok):
        if "robustness" in ok and ok["robustness"].notna().any():
            worst = int(ok.loc[ok["robustness"].idxmin(), "case_id"])
            why = "worst robustness"
        else:
            ids = _stats(res, method).get("worst_case_id", {}) or {}
            worst = ids.get("dh_m")
            if worst is None and "terminal.dh_m" in ok:
                worst = int(ok.loc[ok["terminal.dh_m"].abs().idxmax(), "case_id"])
            why = "worst |Δh|"
        if worst is not None:
            out.append((int(worst), why))
    failed = (
        sorted(int(i) for i in rows.loc[rows["status"] != "ok", "case_id"])
        if "status" in rows
        else []
    )
    room = campaign_figures.MAX_CASE_HISTORIES - len(out)
    out += [(i, "failed") for i in failed[:room]]
    return out, max(0, len(failed) - room)


def _case_history_blocks(results: Sequence[CampaignResults]) -> list:
    blocks: list = []
    for res in results:
        if not res.has_histories:
            continue
        for method in res.methods:
            cases, left = _history_cases(res, method)
            block = report_figure(
                campaign_figures.case_histories,
                f"Case histories: {method}" + (f" ({res.label})" if len(results) > 1 else ""),
                f"Tracking errors, q and α of {method}'s worst finished case and its failed "
                f"cases (at most {campaign_figures.MAX_CASE_HISTORIES} per method"
                + (f"; {left} more failed cases not shown" if left else "")
                + "), from the saved histories.",
                res,
                method,
                cases,
            )
            if block is not None:
                blocks.append(block)
    return blocks


def _timing_items(res: CampaignResults) -> list[tuple[str, str]]:
    s, ex = res.summary, res.summary.get("execution", {}) or {}
    items = [
        ("wall time (s)", fmt(num(s.get("wall_s")), 1)),
        ("cases per second", fmt(num(s.get("cases_per_s")), 2)),
    ]
    for key in ("executor", "workers", "scheduler", "cases_run", "cases_resumed", "interrupted"):
        if key in ex and ex[key] is not None:
            items.append((key.replace("_", " "), fmt(ex[key])))
    if isinstance(ex.get("overhead_fraction"), int | float):
        items.append(("campaign overhead", f"{100 * ex['overhead_fraction']:.1f} % of wall"))
    return items


def campaign_sections(results: Sequence[CampaignResults]) -> list[Section]:
    """The body of a campaign report (or of a comparison of campaigns), after the verdict.

    Parameters
    ----------
    results : sequence of CampaignResults
        The loaded campaigns.

    Returns
    -------
    list of Section
        The tables (statistics over the cases, failures by reason, worst cases, wall time and
        throughput), then the figures (terminal scatters, distributions, drivers, and the
        worst and failed cases' histories, or a note when none were saved).
    """
    blocks: list = _campaign_tables(results)
    for extra in (_binding_table(results), _ekf_health_table(results)):
        if extra is not None:
            blocks.append(extra)
    blocks.append(_failure_table(results))
    if (w := _worst_table(results)) is not None:
        blocks.append(w)
    if len(results) > 1:
        per = [dict(_timing_items(r)) for r in results]
        keys = list(dict.fromkeys(k for d in per for k in d))
        blocks.append(
            Table(
                "Wall time and throughput",
                ["", *(r.label for r in results)],
                [[Cell(k)] + [Cell(d.get(k, "—"), numeric=True) for d in per] for k in keys],
            )
        )
    else:
        blocks.append(Facts("Wall time and throughput", _timing_items(results[0])))
    tables = Section("campaign", "Campaign: summary over the cases", blocks)
    figs = Section(
        "campaign-figures",
        "Campaign: terminal deviations (Figs. 3-5), distributions, drivers, worst and failed cases",
    )
    b = results[0].summary["bounds"]
    box = f"±{b['dh_m']:g} m, ±{b['dv_mps']:g} m/s, ±{b['dgamma_deg']:g} deg"
    many = any(campaign_figures.as_density(len(r.results)) for r in results)
    density = (
        f" Above {campaign_figures.DENSITY_ABOVE} cases a law's panel is a density (hexagons "
        "coloured by the log of their count), with each failed case (the gate's FAIL: outside "
        "the bounds, or another fail-severity requirement broken; a ring) and "
        "the worst case of each quantity (a star) drawn on top; a panel several series share, "
        f"and the 3-D view, show a seeded random {campaign_figures.SHOWN_CASES} of each."
        if many
        else ""
    )
    with figure_style():
        for method in dict.fromkeys(m for r in results for m in r.methods):
            block = report_figure(
                campaign_figures.campaign_scatter,
                f"Terminal deviations: {method}",
                f"Each finished case of {method}: 3-D scatter and its three projections, "
                f"with the Table 1 tolerance box ({box}).{density}",
                results,
                method,
            )
            if block is not None:
                figs.blocks.append(block)
        block = report_figure(
            campaign_figures.campaign_distributions,
            "Distributions",
            "Empirical CDFs over all cases of |Δh|, |ΔV|, |Δγ| (log scale) and q_max, with the "
            "region beyond each bound shaded; a failed case never counts as within, so a "
            "method with failed cases stays below 1.",
            results,
        )
        if block is not None:
            figs.blocks.append(block)
        block = report_figure(
            campaign_figures.campaign_robustness,
            "Robustness",
            "Empirical CDF over all cases of each method's robustness (normalised: 1 − "
            "value/limit of the binding requirement); the bound is at 0, left of it (shaded) a "
            "case is outside. The laws under test set the view; a comparison law's cases below "
            "it are counted at the left frame.",
            results,
        )
        if block is not None:
            figs.blocks.append(block)
        for key in dict.fromkeys(k for r in results for k in dispersed_specs(r)):
            block = report_figure(
                campaign_figures.campaign_drivers,
                f"Drivers: {key}",
                f"|Δh|, |ΔV|, |Δγ| and q_max of every finished case against the drawn {key}: "
                "one column per law under test, each on its own scale, and the comparison laws "
                "in the last; the bound is drawn where it is in view (named where it is not); "
                f"failed cases are crosses on the top edge.{density}",
                results,
                key,
            )
            if block is not None:
                figs.blocks.append(block)
    with figure_style():
        hist = _case_history_blocks(results)
    if hist:
        figs.blocks += hist
    elif not any(r.has_histories for r in results):
        figs.blocks.append(
            Paragraph(
                "No case histories: the campaign ran without --save-histories. "
                "`harness case DIR CASE_ID` writes any case as a scenario that `harness run` "
                "reproduces."
            )
        )
    return [tables, figs]
