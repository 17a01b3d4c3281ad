"""What a run report says: its verdict, tables and time-history figures.

The verdict, the Table 2 analogue, the EKF and plant tables, and the time-history figures, of
one run or of several compared.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from harness.results.contract import PAPER_TABLE2, judge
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
from reports.document import Cell, Paragraph, Section, Table
from reports.load import RunResults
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

    As recorded in the run, else from :func:`harness.results.contract.robustness` where it exists,
    else
    (None, None).
    """
    rob, binding = run.get("robustness"), run.get("binding")
    if isinstance(binding, str):
        return (num(rob) if rob is not None else None), binding
    try:
        from harness.results.contract import robustness
    except ImportError:
        return None, None
    value, binding = robustness(run, bounds)
    return float(value), str(binding)


def _binding_text(run: dict, bounds: dict) -> str:
    rob, binding = _robustness(run, bounds)
    if binding is None:
        return "—"
    name, key, unit = _BINDING_NAMES.get(binding, (binding, None, ""))
    if key is not None and key in bounds:
        name += f" ≤ {bounds[key]:g} {unit}".rstrip()
    if rob is not None and math.isfinite(rob) and binding != "failed":
        name += f" (margin {rob:+.2f})"
    return name


def _run_flags(res: RunResults, run: dict) -> list[str]:
    """What a reader must know beside PASS/FAIL.

    A failure, an elevator at its stop, a clipped or inconsistent estimator.
    """
    flags = []
    if run.get("status") != "ok":
        flags.append(f"failed: {clean_reason(run.get('reason'))}")
    frac = figures.saturation_fraction(run, res.histories.get(run["method"]))
    if frac is not None and frac > 0:
        flags.append(
            f"elevator at its ±{figures.elevator_stop_deg(run):g}° stop {100 * frac:.1f} % of "
            "the flight"
        )
    elif (
        isinstance(run.get("elevator_max_deg"), int | float)
        and run["elevator_max_deg"] >= figures.elevator_stop_deg(run) - 1e-6
    ):
        flags.append(f"elevator reached its ±{figures.elevator_stop_deg(run):g}° stop")
    clipped = run.get("beta_clipped_steps")
    clipped = {k: n for k, n in (clipped if isinstance(clipped, dict) else {}).items() if n}
    if clipped:
        steps = ", ".join(f"{k} {n}" for k, n in clipped.items())
        flags.append(f"EKF estimate at its clip ({steps} steps)")
    nees, band = run.get("beta_nees_mean"), run.get("beta_nees_band_95")
    if isinstance(nees, int | float) and isinstance(band, list) and len(band) == 2:
        if not band[0] <= nees <= band[1]:
            flags.append(f"EKF mean NEES {nees:.2f} outside [{band[0]:.2f}, {band[1]:.2f}]")
    return flags


def verdict_run(results: Sequence[RunResults]) -> Section:
    """The verdict section of a run report (or of a comparison of runs).

    Parameters
    ----------
    results : sequence of RunResults
        The loaded runs; more than one adds a ``result`` column.

    Returns
    -------
    Section
        A lead paragraph (runs within bounds, runs meeting their expectation) and one table
        row per method and run: PASS/FAIL against the bounds
        (:func:`harness.results.contract.judge`),
        the expectation and whether it is met, the binding bound and the flags.
    """
    compare = len(results) > 1
    rows, n_pass, n_meet, n_expect, n_total = [], 0, 0, 0, 0
    for res, r in run_rows(results):
        ok = judge(r, res.summary["bounds"])
        expect, meets = expect_cells(r)
        n_total += 1
        n_pass += ok
        if isinstance(r.get("meets_expectation"), bool):
            n_expect += 1
            n_meet += r["meets_expectation"]
        rows.append(
            [Cell(r["method"])]
            + ([Cell(res.label)] if compare else [])
            + [
                verdict_cell(ok),
                expect,
                meets,
                Cell(_binding_text(r, res.summary["bounds"])),
                Cell("; ".join(_run_flags(res, r)) or "—", "fail" if _run_flags(res, r) else None),
            ]
        )
    lead = f"{n_pass} of {n_total} runs within bounds"
    if n_expect:
        lead += f"; {n_meet} of {n_expect} meet their expectation"
    table = Table(
        "Per method",
        [
            "method",
            *(["result"] if compare else []),
            "result vs bounds",
            "expected",
            "as expected",
            "binding bound (margin)",
            "flags",
        ],
        rows,
        "PASS: terminal deviations, q_max and commands all within the bounds. The binding "
        "bound is the one with the least margin (1 − value/limit; negative is outside).",
    )
    return Section("verdict", "Verdict", [Paragraph(lead + "."), table])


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
            plain(r.get("wall_s"), 2),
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
        "counts and timings, which are not judged."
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
    """Per method: the mean NEES of beta against the recorded 95 % band, where truth is known."""
    compare = len(results) > 1
    rows = []
    for res, r in run_rows(results):
        if not isinstance(r.get("beta_estimate"), dict):
            continue
        nees = num(r.get("beta_nees_mean"))
        band = r.get("beta_nees_band_95")
        if r.get("beta_truth") == "none":
            cells = [Cell("no truth"), Cell("—")]
        elif not math.isfinite(nees) or not isinstance(band, list | tuple) or len(band) != 2:
            continue
        else:
            lo, hi = float(band[0]), float(band[1])
            cells = [
                Cell(fmt(nees, 2), "pass" if lo <= nees <= hi else "fail", numeric=True),
                Cell(f"[{lo:.2f}, {hi:.2f}]"),
            ]
        rows.append([Cell(r["method"])] + ([Cell(res.label)] if compare else []) + cells)
    if not rows:
        return None
    return Table(
        "EKF consistency",
        ["method", *(["result"] if compare else []), "mean NEES", "95 % band of one step"],
        rows,
        "NEES of the four deviations against the effective truth, averaged over the flight, "
        "against the 95 % chi-square band of one step (4 dof).",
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
    for extra in (_beta_table(results), _ekf_consistency(results), _plant_table(results)):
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
            "Truth minus reference on linear axes. The laws under test (those that end within "
            "every terminal tolerance) have their own panels; the far-off laws are drawn "
            "beside them. The terminal tolerance "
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
            "q at the guidance steps with the q_max limit.",
        ),
        figures.ekf_estimates: (
            "EKF estimates",
            "The EKF's estimate of each deviation with its ±2σ band against the effective "
            "truth at the final time (dashed; none where no effective truth exists). The "
            f"estimate panels are zoomed to the flight after its first "
            f"{100 * figures.EKF_ZOOM_AFTER:g} %, where the prior's σ no longer sets the scale; "
            "the σ panel (log scale) shows the whole flight, and the NEES panel (point-mass "
            "plant, truth known) the 95 % χ² band of one step (4 dof).",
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
    with figure_style():
        for make, (title, caption) in captions.items():
            block = report_figure(make, title, caption, results)
            if block is not None:
                figs.blocks.append(block)
    return [tables, figs]
