"""What a run report says: its verdict, tables and time-history figures.

The verdict, the Table 2 analogue, the EKF and plant tables, and the time-history figures, of
one run or of several compared.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from harness.results.contract import PAPER_TABLE2, flatten, judge, robustness
from harness.results.gate import replaced_ids, row_judgement
from reports import figures
from reports.cells import (
    KNOWN_RUN_FIELDS,
    clean_reason,
    expect_cells,
    fmt,
    judged_cell,
    num,
    plain,
    report_figure,
    run_rows,
    verdict_cell,
)
from reports.document import Cell, Paragraph, Section, Table, figure_key
from reports.load import RunResults
from reports.stats import NeesBand, nees_band
from reports.style import figure_style

__all__ = ["run_sections", "verdict_run"]


def _violations_text(v: dict) -> tuple[str, int]:
    counts = [
        int(num(v.get(k)) if math.isfinite(num(v.get(k))) else 0)
        for k in ("alpha", "throttle", "alpha_rate")
    ]
    return "/".join(str(c) for c in counts), sum(counts)


_BINDING_NAMES = {
    "dh_m": ("terminal |Δh|", "dh_m", "m"),
    "dv_mps": ("terminal |ΔV|", "dv_mps", "m/s"),
    "dgamma_deg": ("terminal |Δγ|", "dgamma_deg", "deg"),
    "q_max_kpa": ("q_max", "q_max_kpa", "kPa"),
    "commanded.alpha": ("commanded α bounds", None, ""),
    "commanded.throttle": ("commanded throttle bounds", None, ""),
    "commanded.alpha_rate": ("commanded α-rate bound", None, ""),
    "failed": ("the run failed", None, ""),
}


def _robustness(run: dict, bounds: dict) -> tuple[float | None, str | None]:
    """The run's robustness and binding term.

    As recorded in the run, else from :func:`harness.results.contract.robustness`.
    """
    rob, binding = run.get("robustness"), run.get("binding")
    if isinstance(binding, str):
        return (num(rob) if rob is not None else None), binding
    value, binding = robustness(run, bounds)
    return float(value), str(binding)


def _binding_cells(run: dict, bounds: dict) -> list[Cell]:
    """The binding requirement, its margin in the bound's units, and the normalised robustness.

    A Table 1 term's robustness is ``1 - value/limit``, so its margin in units is the
    robustness times the limit (``+0.0096`` of 150 kPa is +1.4 kPa of headroom).
    """
    rob, binding = _robustness(run, bounds)
    if binding is None:
        return [Cell("—"), Cell("—"), Cell("—")]
    name, key, unit = _BINDING_NAMES.get(binding, (binding, None, ""))
    if binding == "failed":
        return [Cell(name, "fail"), Cell("—"), Cell("—")]
    req = (
        (run.get("requirements") or {}).get(binding)
        if isinstance(run.get("requirements"), dict)
        else None
    )
    scale = None
    if key is not None and isinstance(bounds.get(key), int | float):
        name += f" ≤ {bounds[key]:g} {unit}".rstrip()
        scale = float(bounds[key])
    elif isinstance(req, dict) and isinstance(req.get("scale"), int | float):
        scale = float(req["scale"])
    status = None if rob is None or not math.isfinite(rob) else ("pass" if rob >= 0 else "fail")
    if rob is None or not math.isfinite(rob):
        return [Cell(name), Cell("—"), Cell("n/a")]
    if scale is not None and key is not None:
        margin = Cell(f"{rob * scale:+.4g} {unit}".rstrip(), status, numeric=True)
    elif binding.startswith("commanded."):
        n = 0 if rob >= 1 else int(round(-rob))
        margin = Cell("no violation" if n == 0 else f"{n} steps over", status, numeric=True)
    else:
        margin = Cell("—")
    return [Cell(name), margin, Cell(f"{rob:+.4f}", status, numeric=True)]


def _times_text(t: np.ndarray) -> str:
    """``"12 steps, first t = 3.0 s, last t = 48.0 s"`` for the times `t` (s) a condition held."""
    if not len(t):
        return ""
    if len(t) == 1:
        return f"1 step, t = {t[0]:.1f} s"
    return f"{len(t)} steps, first t = {t[0]:.1f} s, last t = {t[-1]:.1f} s"


def clip_times(run: dict, hist: pd.DataFrame | None) -> dict[str, np.ndarray]:
    """Per deviation, the times (s) its EKF estimate sat at the ``beta_limit`` clip."""
    limit = run.get("beta_limit")
    if hist is None or not isinstance(limit, int | float) or "t_s" not in hist:
        return {}
    out = {}
    for k in figures.BETA_NAMES:
        col = f"{k}_est"
        if col in hist:
            est = hist[col].to_numpy(float)
            at = np.abs(est) >= float(limit) * (1 - 1e-9)
            if at.any():
                out[k] = hist["t_s"].to_numpy(float)[at]
    return out


def nees_judgement(run: dict, hist: pd.DataFrame | None) -> tuple[float, NeesBand] | None:
    """The run's mean NEES over the flight and the band of a mean over its K steps."""
    nees = num(run.get("beta_nees_mean"))
    if not math.isfinite(nees) or run.get("beta_truth") == "none":
        return None
    k = int(hist["beta_nees"].notna().sum()) if hist is not None and "beta_nees" in hist else 0
    if k <= 0:
        return None
    return nees, nees_band(len(figures.BETA_NAMES), k)


EKF_FIGURE = figure_key("EKF estimates")
JSBSIM_FIGURE = figure_key("JSBSim autopilot tracking")
Q_FIGURE = figure_key("Angle-of-attack rate and dynamic pressure")
TRACKING_FIGURE = figure_key("Tracking error")


def run_flags(res: RunResults, run: dict) -> list[tuple[str, str | None]]:
    """What a reader must know beside the verdict, each with the figure that shows it.

    A failure, an elevator at its stop, a clipped or inconsistent estimator, a health
    requirement not met; each says when (first and last time, count of steps).
    """
    hist = res.histories.get(run["method"])
    flags: list[tuple[str, str | None]] = []
    if run.get("status") != "ok":
        flags.append((f"failed: {clean_reason(run.get('reason'))}", None))
    frac = figures.saturation_fraction(run, hist)
    stop = figures.elevator_stop_deg(run)
    col = figures.jsbsim_column(hist, "elevator_deg") if hist is not None else None
    if frac is not None and frac > 0:
        when = ""
        if col is not None:
            at = np.abs(hist[col].to_numpy(float)) >= stop - 1e-6
            when = "; in the history at " + _times_text(hist["t_s"].to_numpy(float)[at])
        flags.append(
            (
                f"elevator at its ±{stop:g}° stop {100 * frac:.1f} % of the flight{when}",
                JSBSIM_FIGURE,
            )
        )
    elif (
        isinstance(run.get("elevator_max_deg"), int | float)
        and run["elevator_max_deg"] >= stop - 1e-6
    ):
        flags.append((f"elevator reached its ±{stop:g}° stop", JSBSIM_FIGURE))
    times = clip_times(run, hist)
    clipped = run.get("beta_clipped_steps")
    clipped = {k: n for k, n in (clipped if isinstance(clipped, dict) else {}).items() if n}
    for k in dict.fromkeys([*clipped, *times]):
        when = _times_text(times[k]) if k in times else f"{clipped[k]} steps"
        flags.append((f"EKF {k} estimate at its clip ±{run.get('beta_limit')}: {when}", EKF_FIGURE))
    judged = nees_judgement(run, hist)
    if judged is not None:
        nees, band = judged
        if not band.contains(nees):
            flags.append(
                (
                    f"EKF mean NEES {nees:.2f} over {band.n_avg} steps {band.judge(nees)} "
                    f"(outside its 95 % band [{band.low:.2f}, {band.high:.2f}])",
                    EKF_FIGURE,
                )
            )
    reqs = run.get("requirements")
    defs = requirement_definitions(res) if reqs else {}
    for rid, r in (reqs if isinstance(reqs, dict) else {}).items():
        if isinstance(r, dict) and r.get("severity") == "warn" and r.get("satisfied") is False:
            r = {**defs.get(rid, {}), **r}
            t = r.get("worst_t_s")
            at = (
                f" (worst at t = {t:.1f} s)"
                if isinstance(t, int | float) and math.isfinite(t)
                else ""
            )
            beyond, only = r.get("clip_truth_beyond_steps"), r.get("clip_estimate_only_steps")
            if isinstance(beyond, int) and isinstance(only, int) and beyond + only:
                # whose limit: the truth beyond the clip too (the law's), or the filter's fault
                at += (
                    f"; at {beyond + only} clipped steps the effective truth was beyond the "
                    f"clip too at {beyond} (the law's limit) and inside it at {only} (the "
                    "filter's lag)"
                )
            flags.append((f"{rid}: {r.get('doc') or r.get('formula', '')}{at}", None))
    return flags


def run_verdict(run: dict, bounds: dict, replaced: frozenset[str] = frozenset()) -> str:
    """PASS, WARN or FAIL by the gate's own judge (:func:`harness.results.gate.row_judgement`).

    Table 1 again from the run's numbers against `bounds`, the other requirements as the run
    recorded them: what ``harness check`` decides, so report and gate agree.
    """
    return row_judgement(flatten(run), bounds, replaced)


def verdict_cell_of(verdict: str) -> Cell:
    """The verdict as a judged cell: PASS green, WARN amber, FAIL red."""
    return Cell(verdict, {"PASS": "pass", "WARN": "warn", "FAIL": "fail"}.get(verdict))


def compile_note(results: Sequence[RunResults]) -> str | None:
    """The one sentence saying a numba compile happened (and how long), or None.

    From the runs' ``compile_s``; in results without it, a run whose wall time is seconds
    while its guidance steps take milliseconds is named as likely including the compile.
    """
    compiled = [
        (r["method"], float(r["compile_s"]))
        for _, r in run_rows(results)
        if isinstance(r.get("compile_s"), int | float) and r["compile_s"] > 0.5
    ]
    if compiled:
        who = ", ".join(f"{m} {c:.1f} s" for m, c in compiled)
        return (
            f"A numba compile happened before the first run of a law ({who}); it is recorded as "
            "compile_s and left out of every wall time shown."
        )
    likely = [r["method"] for _, r in run_rows(results) if likely_compiled(r)]
    if likely:
        return (
            f"The wall time of {', '.join(dict.fromkeys(likely))} includes a numba compile "
            "(these results do not record compile_s separately): it is marked * and is not "
            "the law's run time."
        )
    return None


def likely_compiled(run: dict) -> bool:
    """A run without ``compile_s`` whose wall time (seconds) dwarfs its guidance steps (ms)."""
    if isinstance(run.get("compile_s"), int | float):
        return False
    wall = num(run.get("wall_s"))
    step = num((run.get("guidance_step_ms") or {}).get("p95"))
    return math.isfinite(wall) and wall > 5.0 and math.isfinite(step) and step * 0.4 < 0.2 * wall


def wall_cell(run: dict) -> Cell:
    """``wall_s`` as run time: without the compile (``compile_s``), or marked * if it has one."""
    wall = num(run.get("wall_s"))
    if likely_compiled(run):
        return Cell(f"{fmt(wall, 2)}*", "warn", numeric=True)
    return plain(run.get("wall_s"), 2)


def wind_note(results: Sequence) -> str | None:
    """Where a wind is set: ΔV is Earth-relative speed against an airspeed reference."""
    winds = {}
    for r in results:
        settings = r.summary.get("scenario", {}).get("settings", {})
        flat = flatten(settings) if isinstance(settings, dict) else {}
        for k, v in flat.items():
            if k.rsplit(".", 1)[-1].startswith("wind_") and isinstance(v, int | float) and v:
                winds[k] = v
    if not winds:
        return None
    which = ", ".join(f"{k} = {v:g} m/s" for k, v in winds.items())
    return (
        f"A wind is set ({which}). V and ΔV here are the truth's Earth-relative speed against a "
        "reference flown in airspeed, so a steady headwind reads as a ΔV of about minus its "
        "speed from the first second, although the truth starts on the reference: that offset "
        "is the wind, not a tracking error of the law."
    )


def verdict_run(results: Sequence[RunResults]) -> Section:
    """The verdict section of a run report (or of a comparison of runs).

    Parameters
    ----------
    results : sequence of RunResults
        The loaded runs; more than one adds a ``result`` column.

    Returns
    -------
    Section
        A lead paragraph on the laws under test (``[expect]`` within) and the expectations,
        then one table row per method and run: PASS/WARN/FAIL, the expectation and whether it
        is met, the binding requirement with its margin in the bound's units beside the
        normalised robustness, and the flags (each saying when, linked to its figure).
    """
    compare = len(results) > 1
    focus = set(figures.laws_under_test(results))
    recorded = any(isinstance(r.get("expect"), str) for _, r in run_rows(results))

    def tested(r: dict) -> bool:  # under test in its own result (its own [expect])
        return r.get("expect") == "within" if recorded else r["method"] in focus

    rows, n_meet, n_expect = [], 0, 0
    focus_verdicts: list[str] = []
    # the laws under test first, then the comparison laws, each in run order
    ordered = sorted(run_rows(results), key=lambda rr: not tested(rr[1]))
    for res, r in ordered:
        b = res.summary["bounds"]
        verdict = run_verdict(r, b, replaced_ids(res.summary))
        expect, meets = expect_cells(r)
        if isinstance(r.get("meets_expectation"), bool):
            n_expect += 1
            n_meet += r["meets_expectation"]
        if tested(r):
            focus_verdicts.append(verdict)
        flags = run_flags(res, r)
        link = next((lk for _, lk in flags if lk), None)
        if not tested(r):  # a comparison law: said in the expectation, the method cell is bare
            expect = Cell(f"{expect.text} (comparison law)")
        rows.append(
            [Cell(r["method"])]
            + ([Cell(res.label)] if compare else [])
            + [
                verdict_cell_of(verdict),
                expect,
                meets,
                *_binding_cells(r, b),
                Cell("; ".join(t for t, _ in flags) or "—", "warn" if flags else None, link=link),
            ]
        )
    names = list(dict.fromkeys(r["method"] for _, r in run_rows(results) if tested(r)))
    lead = (
        f"Laws under test ({', '.join(names)}): {focus_verdicts.count('PASS')} PASS, "
        f"{focus_verdicts.count('WARN')} WARN, {focus_verdicts.count('FAIL')} FAIL of "
        f"{len(focus_verdicts)} runs"
    )
    if n_expect:
        lead += f"; {n_meet} of {n_expect} runs meet their expectation" + (
            " (every one)" if n_meet == n_expect else ""
        )
    blocks: list = [Paragraph(lead + ".", "verdict")]
    blocks.append(
        Table(
            "Per method",
            [
                "method",
                *(["result"] if compare else []),
                "verdict",
                "expected",
                "as expected",
                "binding requirement",
                "margin",
                "robustness",
                "flags",
            ],
            rows,
            "PASS: every fail-severity requirement (Table 1's bounds by default) met; WARN: met, "
            "but a health requirement is not; FAIL: a bound broken. The binding requirement is "
            "the one of least robustness (1 − value/limit, normalised; negative is outside); its "
            "margin is in the bound's own units. A comparison law is one not expected within.",
        )
    )
    if (note := compile_note(results)) is not None:
        blocks.append(Paragraph(note, "warning"))
    if (note := wind_note(results)) is not None:
        blocks.append(Paragraph(note, "warning", TRACKING_FIGURE))
    return Section("verdict", "Verdict", blocks)


def requirement_definitions(res: RunResults) -> dict[str, dict]:
    """Per requirement id: its formula, scale and doc, as the run row records them or not.

    A run row records each requirement's robustness, verdict and worst time; the formula is
    the scenario's ``[requirements]`` entry, else the default set's
    (:func:`harness.results.requirements.default_requirements` on the summary's bounds).
    """
    defs: dict[str, dict] = {}
    bounds, plant = res.summary.get("bounds", {}), str(res.summary.get("plant", "point_mass"))
    try:
        from harness.results.requirements import default_requirements

        for q in default_requirements(bounds, plant=plant):
            defs[q.id] = {"formula": q.formula, "scale": q.scale, "doc": q.doc}
    except Exception:  # noqa: BLE001 - older harness, or bounds it cannot template: no formulas
        defs = {}
    custom = res.summary.get("scenario", {}).get("settings", {}).get("requirements")
    for rid, entry in (custom if isinstance(custom, dict) else {}).items():
        if isinstance(entry, dict):
            defs.setdefault(rid, {}).update(
                {k: entry[k] for k in ("formula", "scale", "doc") if k in entry}
            )
    return defs


def requirements_table(results: Sequence[RunResults]) -> Table | None:
    """Each requirement of each law under test (and every one another law breaks).

    Columns: the id, its formula, the normalised robustness, the margin in units where its
    scale is known, and the time of the worst value; None without recorded requirements.
    """
    compare = len(results) > 1
    focus = set(figures.laws_under_test(results))
    rows = []
    for res, r in run_rows(results):
        reqs = r.get("requirements")
        if not isinstance(reqs, dict):
            continue
        b = res.summary["bounds"]
        defs = requirement_definitions(res)
        for rid, q in reqs.items():
            if not isinstance(q, dict):
                continue
            q = {**defs.get(rid, {}), **q}
            sat = q.get("satisfied")
            if r["method"] not in focus and sat is not False:
                continue
            rob = num(q.get("robustness"))
            sev = str(q.get("severity", "fail"))
            status = (
                None if sat is None else ("pass" if sat else ("warn" if sev == "warn" else "fail"))
            )
            scale = q.get("scale", b.get(rid))
            unit = _BINDING_NAMES.get(rid, (None, None, ""))[2]
            margin = (
                Cell(f"{rob * float(scale):+.4g} {unit}".rstrip(), status, numeric=True)
                if isinstance(scale, int | float) and math.isfinite(rob) and unit
                else Cell("—")
            )
            t = num(q.get("worst_t_s"))
            link = (
                Q_FIGURE
                if rid == "q_max_kpa"
                else (TRACKING_FIGURE if rid in ("dh_m", "dv_mps", "dgamma_deg") else None)
            )
            rows.append(
                [Cell(r["method"])]
                + ([Cell(res.label)] if compare else [])
                + [
                    Cell(rid),
                    Cell(str(q.get("formula", "—"))),
                    Cell(fmt(rob, 4) if math.isfinite(rob) else "n/a", status, numeric=True),
                    margin,
                    Cell(fmt(t, 1) if math.isfinite(t) else "—", numeric=True, link=link),
                    Cell(sev),
                ]
            )
    if not rows:
        return None
    return Table(
        "Requirements",
        [
            "method",
            *(["result"] if compare else []),
            "requirement",
            "formula",
            "robustness",
            "margin",
            "worst at t (s)",
            "severity",
        ],
        rows,
        "Every requirement of the laws under test, and each one another law breaks. The "
        "robustness is normalised by the requirement's scale; the worst time is marked on the "
        "figure that shows the signal (dotted line).",
    )


def _table2(results: Sequence[RunResults]) -> Table:
    compare = len(results) > 1
    columns = [
        "method",
        *(["result"] if compare else []),
        "result vs bounds",
        "Δh (m)",
        "ΔV (m/s)",
        "Δγ (deg)",
        "q_max (kPa)",
        "cmd viol. α/φ/rate",
        "status",
        "applied viol. α/φ/rate",
        "wall (s)",
        "step median / p95 (ms)",
    ]
    rows = []
    for res, r in run_rows(results):
        b = res.summary["bounds"]
        t = r.get("terminal", {}) or {}
        vc_text, vc = _violations_text(r["violations"].get("commanded", {}))
        va_text, _ = _violations_text(r["violations"].get("applied", {}))
        step = r.get("guidance_step_ms", {}) or {}
        row = [Cell(r["method"])]
        if compare:
            row.append(Cell(res.label))
        row += [
            verdict_cell(judge(r, b)),
            judged_cell(t.get("dh_m"), b["dh_m"], 3),
            judged_cell(t.get("dv_mps"), b["dv_mps"], 3),
            judged_cell(t.get("dgamma_deg"), b["dgamma_deg"], 4),
            judged_cell(r.get("q_max_kpa"), b["q_max_kpa"], 3),
            Cell(vc_text, "fail" if vc else "pass", numeric=True),
            Cell(r["status"], "pass" if r["status"] == "ok" else "fail"),
            Cell(va_text, None, numeric=True),
            wall_cell(r),
            Cell(
                f"{fmt(num(step.get('median')), 2)} / {fmt(num(step.get('p95')), 2)}",
                numeric=True,
            ),
        ]
        rows.append(row)
    note = (
        "Judged columns first: signed terminal deviations (truth minus reference at the final "
        "time), the largest q over every integration step, and counts of guidance steps whose "
        "command (cmd) broke a bound (α / throttle φ / α rate); then the applied-control "
        "counts and timings, which are not judged. wall (s) is the run's time without the "
        "numba compile (compile_s); * marks a wall time that includes it (older results)."
    )
    return Table(
        "Terminal accuracy and constraints (the paper's Table 2 analogue)", columns, rows, note
    )


def _paper_table() -> Table:
    rows = [
        [
            Cell(m),
            Cell(f"{dh:.2f}", numeric=True),
            Cell(f"{dv:.2f}", numeric=True),
            Cell(f"{dg:.3f}", numeric=True),
        ]
        for m, (dh, dv, dg) in PAPER_TABLE2.items()
    ]
    return Table(
        "The paper's Table 2 (Ou et al. 2023): another vehicle and scenario, for scale",
        ["method", "Δh (m)", "ΔV (m/s)", "Δγ (deg)"],
        rows,
        "Published values, not computed by this harness.",
    )


def _beta_table(results: Sequence[RunResults]) -> Table | None:
    """Final estimate of each deviation against its truth, in sigmas, with the 2-sigma mark."""
    compare = len(results) > 1
    rows = []
    for res, r in run_rows(results):
        est, err, std = r.get("beta_estimate"), r.get("beta_error"), r.get("beta_std")
        if not isinstance(est, dict):
            continue
        no_truth = r.get("beta_truth") == "none" or not isinstance(err, dict)
        clipped = r.get("beta_clipped_steps")
        clipped = clipped if isinstance(clipped, dict) else {}
        for name in figures.BETA_NAMES:
            e = num(est.get(name))
            d = math.nan if no_truth else num(err.get(name))
            sd = num(std.get(name)) if isinstance(std, dict) else math.nan
            row = [Cell(r["method"])] + ([Cell(res.label)] if compare else []) + [Cell(name)]
            n_clip = clipped.get(name)
            clip = (
                Cell("—")
                if not isinstance(n_clip, int | float)
                else Cell(str(int(n_clip)), "fail" if n_clip else "pass", numeric=True)
            )
            if no_truth:
                # no four numbers describe the plant (e.g. the GHAME6 deck)
                row += [Cell("none"), plain(e, 4), plain(sd, 4), Cell("—"), Cell("—")]
                row += [Cell("—"), clip]
            else:
                z = d / sd if math.isfinite(d) and math.isfinite(sd) and sd > 0 else math.nan
                within = (
                    Cell("—")
                    if not math.isfinite(z)
                    else (Cell("yes", "pass") if abs(z) <= 2.0 else Cell("NO", "fail"))
                )
                row += [
                    plain(e - d if math.isfinite(d) else math.nan, 4),
                    plain(e, 4),
                    plain(sd, 4),
                    plain(d, 4),
                    plain(z, 2),
                    within,
                    clip,
                ]
            rows.append(row)
    if not rows:
        return None
    columns = [
        "method",
        *(["result"] if compare else []),
        "deviation",
        "truth",
        "final estimate",
        "σ",
        "error",
        "error / σ",
        "within 2σ",
        "steps at clip",
    ]
    return Table(
        "EKF: final estimates of the deviations (7)",
        columns,
        rows,
        "Truth is the effective truth the plant flew at the final time (estimate minus the "
        "recorded error); 'none' where no four numbers describe the plant. Steps at clip: "
        "guidance steps the estimate sat at the EKF's clip.",
    )


def _ekf_consistency(results: Sequence[RunResults]) -> Table | None:
    """Per method: the mean NEES over the flight against the band of a mean over K steps."""
    compare = len(results) > 1
    rows, formula = [], ""
    for res, r in run_rows(results):
        if not isinstance(r.get("beta_estimate"), dict):
            continue
        hist = res.histories.get(r["method"])
        if r.get("beta_truth") == "none":
            cells = [Cell("no truth"), Cell("—"), Cell("—"), Cell("—")]
        elif (judged := nees_judgement(r, hist)) is None:
            continue
        else:
            nees, band = judged
            formula = band.formula
            ok = band.contains(nees)
            cells = [
                Cell(fmt(nees, 2), "pass" if ok else "warn", numeric=True),
                Cell(f"{band.n_avg} steps", numeric=True),
                Cell(f"[{band.low:.2f}, {band.high:.2f}]"),
                Cell(band.judge(nees), "pass" if ok else "warn"),
            ]
        rows.append([Cell(r["method"])] + ([Cell(res.label)] if compare else []) + cells)
    if not rows:
        return None
    one = nees_band(len(figures.BETA_NAMES))
    return Table(
        "EKF consistency: mean NEES of the flight",
        [
            "method",
            *(["result"] if compare else []),
            "mean NEES",
            "averaged over",
            "95 % band of that mean",
            "reading",
        ],
        rows,
        "NEES of the four deviations against the effective truth, averaged over the K "
        f"guidance steps of the flight, judged against the band of a mean over K steps: {formula}. "
        f"(One step's band is {one.formula}; a mean is judged against its own, narrower band.) "
        "Below the band the filter is conservative (its σ larger than its errors), above it "
        "optimistic. The steps of one flight are correlated, so the band is a yardstick, not "
        "an exact test.",
    )


def _estimator_warnings(results: Sequence[RunResults]) -> list[Paragraph]:
    """A warning per run whose beta estimate sat at its clip.

    Then the value is the clip, not an estimate.
    """
    out = []
    for res, r in run_rows(results):
        who = f"{r['method']} ({res.label})" if len(results) > 1 else r["method"]
        clipped = r.get("beta_clipped_steps")
        clipped = {k: n for k, n in (clipped if isinstance(clipped, dict) else {}).items() if n}
        if clipped:
            steps = ", ".join(f"{k} {n}" for k, n in clipped.items())
            out.append(
                Paragraph(
                    f"Warning: {who}: the EKF estimate sat at its clip ±{r.get('beta_limit')} "
                    f"for {steps} guidance steps; there the guidance flew the clip, "
                    "not an estimate."
                )
            )
    return out


def _plant_table(results: Sequence[RunResults]) -> Table | None:
    """Scalar run fields a plant adds (e.g. JSBSim's alpha-tracking RMS, max elevator)."""
    fields = list(
        dict.fromkeys(
            k
            for res in results
            for r in res.runs
            for k, v in r.items()
            if k not in KNOWN_RUN_FIELDS and isinstance(v, int | float | str | bool)
        )
    )
    jsbsim = any(
        figures.saturation_fraction(r, res.histories.get(r["method"])) is not None
        for res in results
        for r in res.runs
    )
    if jsbsim and "elevator_saturation_fraction" not in fields:
        fields.append("elevator_saturation_fraction")
    if not fields:
        return None
    compare = len(results) > 1
    rows = []
    for res, r in run_rows(results):
        cells = [Cell(r["method"])] + ([Cell(res.label)] if compare else [])
        for k in fields:
            if k == "elevator_saturation_fraction":
                frac = figures.saturation_fraction(r, res.histories.get(r["method"]))
                cells.append(
                    Cell("n/a", numeric=True)
                    if frac is None
                    else Cell(f"{100 * frac:.1f} %", "fail" if frac > 0 else "pass", numeric=True)
                )
            elif k == "elevator_max_deg" and isinstance(r.get(k), int | float):
                at = r[k] >= figures.elevator_stop_deg(r) - 1e-6
                cells.append(
                    Cell(
                        fmt(float(r[k]), 2) + (" (stop)" if at else ""),
                        "fail" if at else None,
                        numeric=True,
                    )
                )
            else:
                cells.append(plain(r.get(k), 4))
        rows.append(cells)
    return Table(
        "Plant- and law-specific results",
        ["method", *(["result"] if compare else []), *fields],
        rows,
        "elevator_saturation_fraction: the fraction of the flight with the elevator at its "
        "stop (the recorded field, else from the elevator history)."
        if "elevator_saturation_fraction" in fields
        else "",
    )


def _failures(results: Sequence[RunResults]) -> list[Paragraph]:
    out = []
    for res, r in run_rows(results):
        if r["status"] != "ok":
            who = f"{r['method']} ({res.label})" if len(results) > 1 else r["method"]
            out.append(Paragraph(f"{who} failed: {clean_reason(r.get('reason'))}"))
    return out


def run_sections(results: Sequence[RunResults]) -> list[Section]:
    """The body of a run report (or of a comparison of runs), after the verdict.

    Parameters
    ----------
    results : sequence of RunResults
        The loaded runs.

    Returns
    -------
    list of Section
        The tables (the Table 2 analogue, failures, the beta, EKF-consistency and plant
        tables, estimator warnings, the paper's Table 2), then the time-history figures in the
        style of the paper's Fig. 2.
    """
    blocks: list = [_table2(results), *_failures(results)]
    for extra in (
        requirements_table(results),
        _beta_table(results),
        _ekf_consistency(results),
        _plant_table(results),
    ):
        if extra is not None:
            blocks.append(extra)
    blocks += _estimator_warnings(results)
    blocks.append(_paper_table())
    tables = Section("run", "Run: terminal accuracy and constraints", blocks)
    figs = Section("figures", "Run: time histories (in the style of the paper's Fig. 2)")
    b = results[0].summary["bounds"]
    captions = {
        figures.trajectory: ("Trajectory", "Every method against the reference (dashed)."),
        figures.tracking_errors: (
            "Tracking error",
            "Truth minus reference on linear axes. The laws under test (expected within) have "
            "their own panels; the comparison laws are drawn beside them, on their own scale. "
            "The terminal tolerance "
            f"(±{b['dh_m']:g} m, ±{b['dv_mps']:g} m/s, ±{b['dgamma_deg']:g} deg) is the red "
            "strip at the final time, or named where it lies beyond the view.",
        ),
        figures.controls: (
            "Controls",
            "Applied controls (thick) and the law's commands (thin), with the "
            "regions outside the Table 1 bounds shaded.",
        ),
        figures.rate_and_q: (
            "Angle-of-attack rate and dynamic pressure",
            "α rate (commanded against the previously applied α, and applied) with its bound; "
            f"q at the guidance steps with the {b['q_max_kpa']:g} kPa limit. The laws under test "
            "set each view; a comparison law far beyond it is clipped at the frame, where a "
            "triangle marks the time of its extreme and a label gives the value. Where a law "
            "under test comes near the limit the last panel zooms on the peaks (dots; the "
            "legend gives each law's q_max over every integration step).",
        ),
        figures.ekf_estimates: (
            "EKF estimates",
            "The EKF's estimate of each deviation with its ±2σ band against the effective "
            "truth at the final time (dashed; none where no effective truth exists). The "
            f"estimate panels are zoomed to the flight after its first "
            f"{100 * figures.EKF_ZOOM_AFTER:g} %, where the prior's σ no longer sets the scale; "
            "the σ panel (log scale) shows the whole flight. The NEES panel (point-mass plant, "
            "truth known) draws each step's NEES against the one-step band "
            f"{nees_band(4).formula}, and the flight's mean (dashed) against the band of a mean "
            "over the K steps, χ²_{4K}(0.025…0.975)/K (dark green).",
        ),
        figures.jsbsim_tracking: (
            "JSBSim autopilot tracking",
            "α tracking error of the attitude autopilot and the elevator deflection it uses, "
            "with the elevator stops (dashed red).",
        ),
        figures.differences: (
            "Differences between the results",
            "Each later result minus the first (B − A) for every method they share, on the "
            "first result's time grid.",
        ),
    }
    if wind_note(results) is not None:
        title, caption = captions[figures.tracking_errors]
        captions[figures.tracking_errors] = (
            title,
            caption + " A wind is set: ΔV is Earth-relative speed against the reference's "
            "airspeed, so a headwind shows as a negative ΔV from the start (see the verdict).",
        )
    with figure_style():
        for make, (title, caption) in captions.items():
            block = report_figure(make, title, caption, results)
            if block is not None:
                figs.blocks.append(block)
    return [tables, figs]
