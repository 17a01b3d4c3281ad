"""What a report says: its sections, tables and figures, built from loaded results.

:func:`build_document` makes the :class:`~reports.document.Report` of one run, one campaign, or
a comparison of several results of one kind. Tables judge each value against the bounds of its
own result (``pass``/``fail`` cells); numbers keep the precision the CLI prints.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from harness.errors import ResultsError
from harness.provenance import PACKAGES, environment
from harness.summary import PAPER_TABLE2, flatten, judge, number, within
from reports import figures
from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.load import CampaignResults, RunResults
from reports.style import figure_style

__all__ = ["MAX_LISTED", "build_document", "fmt"]

Results = RunResults | CampaignResults

#: At most this many failures are listed (the rest are counted).
MAX_LISTED = 40

# Fields of a run entry the Table 2 analogue shows; any other scalar field (a plant's extras,
# e.g. JSBSim's alpha-tracking RMS) goes into the "plant-specific results" table.
_KNOWN_RUN_FIELDS = {
    "method",
    "status",
    "reason",
    "terminal",
    "q_max_kpa",
    "within_bounds",
    "violations",
    "wall_s",
    "guidance_step_ms",
    "beta_estimate",
    "beta_error",
}
_BOUND_ROWS = (
    ("dh_m", "terminal |Δh|", "m", "≤"),
    ("dv_mps", "terminal |ΔV|", "m/s", "≤"),
    ("dgamma_deg", "terminal |Δγ|", "deg", "≤"),
    ("q_max_kpa", "dynamic pressure q", "kPa", "≤"),
    ("alpha_min_deg", "angle of attack α, min", "deg", "≥"),
    ("alpha_max_deg", "angle of attack α, max", "deg", "≤"),
    ("throttle_min", "throttle φ, min", "-", "≥"),
    ("throttle_max", "throttle φ, max", "-", "≤"),
    ("alpha_rate_max_dps", "|α rate|", "deg/s", "≤"),
)
_WORST_NAMES = {"dh_m": "|Δh|", "dv_mps": "|ΔV|", "dgamma_deg": "|Δγ|", "q_max_kpa": "q_max"}
_TERMINAL_DIGITS = {"dh_m": 3, "dv_mps": 3, "dgamma_deg": 4, "q_max_kpa": 3}


def fmt(value: Any, digits: int = 3) -> str:
    """A number as the report prints it: fixed `digits`, "n/a" for missing or non-finite."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}f}" if math.isfinite(value) else "n/a"
    if value is None:
        return "n/a"
    return str(value)


_num = number


def _judged(value: Any, limit: float, digits: int) -> Cell:
    """A number judged by :func:`harness.summary.within`: pass, fail, or unjudged when missing."""
    ok = within(value, limit)
    if ok is None:
        return Cell("n/a", None, numeric=True)
    return Cell(fmt(number(value), digits), "pass" if ok else "fail", numeric=True)


def _plain(value: Any, digits: int = 3) -> Cell:
    return Cell(fmt(value, digits), None, numeric=isinstance(value, int | float))


def _verdict(ok: bool) -> Cell:
    return Cell("PASS" if ok else "FAIL", "pass" if ok else "fail")


# --------------------------------------------------------------------------------------------
# Header: scenario, deviations, bounds, provenance
# --------------------------------------------------------------------------------------------


def _settings(res: Results) -> dict:
    s = res.summary.get("scenario", {}).get("settings", {})
    return s if isinstance(s, dict) else {}


def _flat(d: Any, prefix: str = "") -> list[tuple[str, Any]]:
    return list(flatten(d, prefix).items())


def _value_text(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return fmt(v)


def _defaults(res: Results) -> dict:
    """Every scenario key at its default, in file units, as the summary recorded them."""
    d = res.summary.get("scenario", {}).get("defaults", {})
    return d if isinstance(d, dict) else {}


# Keys that identify a scenario rather than configure it, and tables shown on their own.
_NOT_SETTINGS = {"name", "description", "seed", "methods", "reference.file", "campaign"}
_OWN_TABLES = ("deviations", "initial", "mismatch", "bounds")


def _deviation_items(res: Results) -> list[tuple[str, str]]:
    """The truth plant's departures from the law's model: deviations, offsets, mismatches."""
    s = _settings(res)
    defaults = _defaults(res)
    plant = str(res.summary.get("plant", "unknown"))
    items: list[tuple[str, str]] = [("plant", plant)]
    items += [
        (f"[deviations] {k} (fraction)", _value_text(v)) for k, v in _flat(s.get("deviations", {}))
    ]
    offsets = [(f"[initial] {k}", _value_text(v)) for k, v in _flat(s.get("initial", {})) if v]
    items += offsets or [("[initial] offsets", "none (truth starts on the reference)")]
    if plant != "point_mass" or any("mismatch" in t for t in s if t != "mismatch"):
        for table in [t for t in s if "mismatch" in t]:
            base = dict(_flat(defaults.get(table, {})))
            changed = [
                (f"[{table}] {k}", _value_text(v))
                for k, v in _flat(s[table])
                if k not in base or v != base[k]
            ]
            items += changed or [(f"[{table}]", "none (every item off)")]
    return items


def _shown_key(dotted: str) -> str:
    """``guidance.horizon`` -> ``[guidance] horizon``."""
    return f"[{dotted.rsplit('.', 1)[0]}] {dotted.rsplit('.', 1)[1]}" if "." in dotted else dotted


def _changed_keys(res: Results) -> list[str]:
    """Dotted keys of every other setting that differs from its default (guidance, EKF...)."""
    defaults = dict(_flat(_defaults(res)))
    out = []
    for key, value in _flat(_settings(res)):
        table = key.split(".")[0]
        if key in _NOT_SETTINGS or table in _NOT_SETTINGS or table in _OWN_TABLES:
            continue
        default = defaults.get(key)
        if isinstance(value, str) and isinstance(default, str) and value.endswith(default):
            continue  # a path the loader made absolute
        if key not in defaults or value != default:
            out.append(key)
    return out


def _changed_items(res: Results) -> list[tuple[str, str]]:
    defaults, flat = dict(_flat(_defaults(res))), dict(_flat(_settings(res)))
    return [
        (_shown_key(k), f"{_value_text(flat[k])} (default {_value_text(defaults.get(k))})")
        for k in _changed_keys(res)
    ]


def _bounds_items(res: Results) -> list[tuple[str, str]]:
    b = res.summary["bounds"]
    return [
        (f"{label} ({unit})", f"{sign} {b[key]:g}")
        for key, label, unit, sign in _BOUND_ROWS
        if key in b
    ]


def _scenario_items(res: Results) -> list[tuple[str, str]]:
    sc = res.summary.get("scenario", {})
    items = [
        ("scenario", str(sc.get("name", "unknown"))),
        ("description", str(sc.get("description", "") or "(none)")),
        ("scenario file", str(sc.get("path", "unknown"))),
        ("plant", str(res.summary.get("plant", "unknown"))),
        ("methods", ", ".join(res.methods)),
        ("seed", fmt(res.summary.get("seed"))),
    ]
    if isinstance(res, CampaignResults):
        c = res.summary.get("campaign", {})
        items += [
            (
                "cases",
                f"{res.summary.get('n_cases_done', '?')} of {res.summary.get('n_cases', '?')}"
                + ("" if res.summary.get("complete", True) else " (incomplete)"),
            ),
            ("sampler", f"{c.get('sampler', '?')}, campaign seed {c.get('seed', '?')}"),
        ]
    return items


def _provenance_items(res: Results) -> list[tuple[str, str]]:
    s = res.summary
    recorded = s.get("provenance", {}) if isinstance(s.get("provenance"), dict) else {}
    items = [
        ("harness version", str(s.get("harness_version", "unknown"))),
        ("git commit", str(s.get("git_commit", recorded.get("git_commit", "not recorded")))),
        ("created (UTC)", str(s.get("created_utc", "unknown"))),
        ("command", str(s.get("command", "unknown"))),
        ("seed", fmt(s.get("seed"))),
        ("results directory", str(res.path)),
    ]
    items += [(f"{k} (recorded)", str(v)) for k, v in recorded.items() if k != "git_commit"]
    return items


def _build_items(env: dict[str, str]) -> list[tuple[str, str]]:
    return [
        ("report built (UTC)", env["built_utc"]),
        ("harness version", env["harness_version"]),
        ("git commit", env["git_commit"]),
        ("python", env["python"]),
        *((name, env[name]) for name in PACKAGES),
    ]


def _dispersion_table(res: CampaignResults) -> Table | None:
    disp = res.summary.get("campaign", {}).get("dispersions", {})
    if not isinstance(disp, dict) or not disp:
        return None
    rows = []
    for key, spec in disp.items():
        spec = spec if isinstance(spec, dict) else {"dist": spec}
        params = ", ".join(f"{k} {_value_text(v)}" for k, v in spec.items() if k != "dist")
        rows.append([Cell(str(key)), Cell(str(spec.get("dist", "?"))), Cell(params)])
    return Table("Dispersions (drawn per case)", ["key", "distribution", "parameters"], rows)


def _header_single(res: Results, env: dict[str, str]) -> Section:
    blocks: list = [
        Facts("Scenario", _scenario_items(res)),
        Table(
            "Deviations and mismatches applied",
            ["setting", "value"],
            [[Cell(k), Cell(v)] for k, v in _deviation_items(res)],
        ),
    ]
    changed = _changed_items(res)
    blocks.append(
        Table(
            "Other settings changed from the defaults",
            ["setting", "value"],
            [[Cell(k), Cell(v)] for k, v in changed],
            "" if changed else "None: every other key is at its default.",
        )
    )
    if isinstance(res, CampaignResults) and (t := _dispersion_table(res)) is not None:
        blocks.append(t)
    blocks += [
        Table(
            "Constraints and bounds (Table 1)",
            ["bound", "limit"],
            [[Cell(k), Cell(v)] for k, v in _bounds_items(res)],
        ),
        Facts("Provenance (recorded with the results)", _provenance_items(res)),
        Facts("Report built with", _build_items(env)),
    ]
    return Section("header", "Scenario, bounds and provenance", blocks)


def _header_compare(results: Sequence[Results], env: dict[str, str]) -> Section:
    """One column per result; a value that is not the same in every result is marked."""
    groups: list[tuple[str, Callable[[Results], list[tuple[str, str]]]]] = [
        ("scenario", _scenario_items),
        ("deviations", _deviation_items),
        ("settings", _changed_items),
        ("bounds", _bounds_items),
        ("provenance", _provenance_items),
    ]
    if all(isinstance(r, CampaignResults) for r in results):

        def disp(r: Results) -> list[tuple[str, str]]:
            t = _dispersion_table(r)  # type: ignore[arg-type]
            return (
                []
                if t is None
                else [(row[0].text, f"{row[1].text}: {row[2].text}") for row in t.rows]
            )

        groups.insert(2, ("dispersions", disp))
    rows: list[list[Cell]] = []

    def add(key: str, values: list[str]) -> None:
        status = "differs" if len(set(values)) > 1 else None
        rows.append([Cell(key)] + [Cell(v, status) for v in values])

    for name, items_of in groups:
        if name == "settings":  # every result's value of any key changed in one of them
            keys = list(dict.fromkeys(k for r in results for k in _changed_keys(r)))
            flats = [dict(_flat(_settings(r))) for r in results]
            for key in keys:
                add(_shown_key(key), [_value_text(f.get(key, "—")) for f in flats])
            continue
        per = [dict(items_of(r)) for r in results]
        for key in dict.fromkeys(k for d in per for k in d):
            add(key, [d.get(key, "—") for d in per])
    table = Table(
        "Results compared (a shaded value differs between results)",
        ["", *(r.label for r in results)],
        rows,
    )
    return Section(
        "header",
        "Results compared: scenarios, bounds and provenance",
        [table, Facts("Report built with", _build_items(env))],
    )


# --------------------------------------------------------------------------------------------
# Runs: the Table 2 analogue and the figures
# --------------------------------------------------------------------------------------------


def _violations_text(v: dict) -> tuple[str, int]:
    counts = [
        int(_num(v.get(k)) if math.isfinite(_num(v.get(k))) else 0)
        for k in ("alpha", "throttle", "alpha_rate")
    ]
    return "/".join(str(c) for c in counts), sum(counts)


def _run_rows(results: Sequence[RunResults]):
    """(result, run entry) pairs ordered by method, then result."""
    methods = list(dict.fromkeys(m for r in results for m in r.methods))
    for method in methods:
        for res in results:
            for run in res.runs:
                if run["method"] == method:
                    yield res, run


def _table2(results: Sequence[RunResults]) -> Table:
    compare = len(results) > 1
    columns = [
        "method",
        *(["result"] if compare else []),
        "status",
        "Δh (m)",
        "ΔV (m/s)",
        "Δγ (deg)",
        "q_max (kPa)",
        "cmd viol. α/φ/rate",
        "applied viol. α/φ/rate",
        "wall (s)",
        "step median (ms)",
        "step p95 (ms)",
        "result vs bounds",
    ]
    rows = []
    for res, r in _run_rows(results):
        b = res.summary["bounds"]
        t = r.get("terminal", {}) or {}
        vc_text, vc = _violations_text(r["violations"].get("commanded", {}))
        va_text, _ = _violations_text(r["violations"].get("applied", {}))
        step = r.get("guidance_step_ms", {}) or {}
        row = [Cell(r["method"])]
        if compare:
            row.append(Cell(res.label))
        row += [
            Cell(r["status"], "pass" if r["status"] == "ok" else "fail"),
            _judged(t.get("dh_m"), b["dh_m"], 3),
            _judged(t.get("dv_mps"), b["dv_mps"], 3),
            _judged(t.get("dgamma_deg"), b["dgamma_deg"], 4),
            _judged(r.get("q_max_kpa"), b["q_max_kpa"], 3),
            Cell(vc_text, "fail" if vc else "pass", numeric=True),
            Cell(va_text, None, numeric=True),
            _plain(r.get("wall_s"), 2),
            _plain(step.get("median"), 3),
            _plain(step.get("p95"), 3),
            _verdict(judge(r, b)),
        ]
        rows.append(row)
    note = (
        "Signed terminal deviations (truth minus reference at the final time), the largest q "
        "over every integration step, and counts of guidance steps whose command (cmd) or "
        "applied control broke a bound (α / throttle φ / α rate). A method passes when its "
        "terminal deviations, q_max and commands are all within the bounds."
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
    compare = len(results) > 1
    rows = []
    for res, r in _run_rows(results):
        est, err = r.get("beta_estimate"), r.get("beta_error")
        if not isinstance(est, dict):
            continue
        for name in figures.BETA_NAMES:
            e = _num(est.get(name))
            d = _num(err.get(name)) if isinstance(err, dict) else math.nan
            row = [Cell(r["method"])] + ([Cell(res.label)] if compare else [])
            row += [
                Cell(name),
                _plain(e - d if math.isfinite(d) else math.nan, 4),
                _plain(e, 4),
                _plain(d, 4),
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
        "error",
    ]
    return Table("EKF: final estimates of the deviations (7)", columns, rows)


def _plant_table(results: Sequence[RunResults]) -> Table | None:
    """Scalar run fields a plant adds (e.g. JSBSim's alpha-tracking RMS, max elevator)."""
    fields = list(
        dict.fromkeys(
            k
            for res in results
            for r in res.runs
            for k, v in r.items()
            if k not in _KNOWN_RUN_FIELDS and isinstance(v, int | float | str | bool)
        )
    )
    if not fields:
        return None
    compare = len(results) > 1
    rows = []
    for res, r in _run_rows(results):
        rows.append(
            [Cell(r["method"])]
            + ([Cell(res.label)] if compare else [])
            + [_plain(r.get(k), 4) for k in fields]
        )
    return Table(
        "Plant-specific results", ["method", *(["result"] if compare else []), *fields], rows
    )


def _failures(results: Sequence[RunResults]) -> list[Paragraph]:
    out = []
    for res, r in _run_rows(results):
        if r["status"] != "ok":
            who = f"{r['method']} ({res.label})" if len(results) > 1 else r["method"]
            out.append(Paragraph(f"{who} failed: {r.get('reason') or 'no reason recorded'}"))
    return out


def _run_sections(results: Sequence[RunResults]) -> list[Section]:
    blocks: list = [_table2(results), *_failures(results), _paper_table()]
    for extra in (_beta_table(results), _plant_table(results)):
        if extra is not None:
            blocks.append(extra)
    tables = Section("run", "Run: terminal accuracy and constraints", blocks)
    figs = Section("figures", "Run: time histories (in the style of the paper's Fig. 2)")
    captions = {
        figures.trajectory: ("Trajectory", "Every method against the reference (dashed)."),
        figures.tracking_errors: (
            "Tracking error",
            "Truth minus reference; the shaded strip at the final time lies "
            "outside the terminal tolerance (symmetric-log axes: linear within a tenth of it).",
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
            "The EKF's estimate of each deviation with its ±2σ band, against "
            "the truth of the scenario's [deviations] (dashed).",
        ),
        figures.jsbsim_tracking: (
            "JSBSim autopilot tracking",
            "α tracking error of the attitude autopilot and the elevator deflection it uses.",
        ),
    }
    with figure_style():
        for make, (title, caption) in captions.items():
            fig = make(results)
            if fig is not None:
                figs.blocks.append(Figure(title, fig, caption))
    return [tables, figs]


# --------------------------------------------------------------------------------------------
# Campaigns
# --------------------------------------------------------------------------------------------


def _stats(res: CampaignResults, method: str) -> dict:
    s = res.summary.get("methods", {}).get(method)
    if not isinstance(s, dict):
        raise ResultsError(f"{res.path / 'summary.json'}: methods: no entry for {method!r}")
    return s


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
            n, ok, within = s.get("n_cases", 0), s.get("n_ok", 0), s.get("n_within_bounds", 0)
            summary_rows.append(
                head
                + [
                    _plain(n),
                    Cell(fmt(ok), "pass" if ok == n else "fail", numeric=True),
                    Cell(
                        fmt(s.get("n_failed", 0)),
                        "pass" if not s.get("n_failed") else "fail",
                        numeric=True,
                    ),
                    Cell(fmt(within), "pass" if within == n else "fail", numeric=True),
                    _judged(m.get("dh_m"), b["dh_m"], 3),
                    _judged(m.get("dv_mps"), b["dv_mps"], 3),
                    _judged(m.get("dgamma_deg"), b["dgamma_deg"], 4),
                    _judged(s.get("q_max_kpa"), b["q_max_kpa"], 3),
                ]
            )
            pct = s.get("percentiles", {}) or {}
            for key, label, unit, _ in _BOUND_ROWS[:4]:
                cells = [
                    _judged((pct.get(p) or {}).get(key), b[key], _TERMINAL_DIGITS[key])
                    for p in ("p50", "p95", "p99")
                ]
                worst = m.get(key) if key != "q_max_kpa" else s.get("q_max_kpa")
                pct_rows.append(
                    head
                    + [
                        Cell(f"{label} ({unit})"),
                        *cells,
                        _judged(worst, b[key], _TERMINAL_DIGITS[key]),
                        Cell(f"{b[key]:g}", numeric=True),
                    ]
                )
    summary = Table(
        "Per-method summary over the cases",
        lead
        + [
            "cases",
            "ok",
            "failed",
            "within bounds",
            "max |Δh| (m)",
            "max |ΔV| (m/s)",
            "max |Δγ| (deg)",
            "max q_max (kPa)",
        ],
        summary_rows,
        "Worst case over the finished (ok) cases; 'within bounds' counts cases whose terminal "
        "deviations, q_max and commands are all within the bounds.",
    )
    pct = Table(
        "Percentiles over the finished cases",
        lead + ["quantity", "p50", "p95", "p99", "max", "bound"],
        pct_rows,
        "Of |Δh|, |ΔV|, |Δγ| and q_max over the ok cases.",
    )
    return [summary, pct]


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
                cells += [Cell(_WORST_NAMES.get(quantity, quantity)), _plain(int(case_id))]
                cells += [_plain(_num(r.get(k)), 4) for k in drawn]
                cells += [
                    _judged(r.get("terminal.dh_m"), b["dh_m"], 3),
                    _judged(r.get("terminal.dv_mps"), b["dv_mps"], 3),
                    _judged(r.get("terminal.dgamma_deg"), b["dgamma_deg"], 4),
                    _judged(r.get("q_max_kpa"), b["q_max_kpa"], 3),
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


def _failure_table(results: Sequence[CampaignResults]) -> Table:
    compare = len(results) > 1
    rows, total = [], 0
    for res in results:
        t = res.results
        if not len(t) or "status" not in t:
            continue
        failed = t[t["status"] != "ok"]
        total += len(failed)
        for _, r in failed.iterrows():
            if len(rows) >= MAX_LISTED:
                break
            reason = r.get("reason")
            rows.append(
                [Cell(str(r["method"]))]
                + ([Cell(res.label)] if compare else [])
                + [
                    _plain(int(r["case_id"])),
                    Cell(str(reason) if isinstance(reason, str) else "no reason"),
                ]
            )
    note = (
        "No case failed."
        if total == 0
        else (
            f"{total} failed (case, method) runs"
            + (f"; the first {MAX_LISTED} are listed." if total > MAX_LISTED else ".")
        )
    )
    return Table(
        "Failed cases, with reasons",
        ["method", *(["result"] if compare else []), "case", "reason"],
        rows,
        note,
    )


def _timing_items(res: CampaignResults) -> list[tuple[str, str]]:
    s, ex = res.summary, res.summary.get("execution", {}) or {}
    items = [
        ("wall time (s)", fmt(_num(s.get("wall_s")), 1)),
        ("cases per second", fmt(_num(s.get("cases_per_s")), 2)),
    ]
    for key in ("executor", "workers", "scheduler", "cases_run", "cases_resumed", "interrupted"):
        if key in ex and ex[key] is not None:
            items.append((key.replace("_", " "), fmt(ex[key])))
    if isinstance(ex.get("overhead_fraction"), int | float):
        items.append(("campaign overhead", f"{100 * ex['overhead_fraction']:.1f} % of wall"))
    return items


def _campaign_sections(results: Sequence[CampaignResults]) -> list[Section]:
    blocks: list = _campaign_tables(results)
    if (w := _worst_table(results)) is not None:
        blocks.append(w)
    blocks.append(_failure_table(results))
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
        "campaign-figures", "Campaign: terminal deviations (Figs. 3-5) and distributions"
    )
    b = results[0].summary["bounds"]
    box = f"±{b['dh_m']:g} m, ±{b['dv_mps']:g} m/s, ±{b['dgamma_deg']:g} deg"
    with figure_style():
        for method in dict.fromkeys(m for r in results for m in r.methods):
            fig = figures.campaign_scatter(results, method)
            if fig is not None:
                figs.blocks.append(
                    Figure(
                        f"Terminal deviations: {method}",
                        fig,
                        f"Each finished case of {method}: 3-D scatter and its three projections, "
                        f"with the Table 1 tolerance box ({box}).",
                    )
                )
        fig = figures.campaign_distributions(results)
        if fig is not None:
            figs.blocks.append(
                Figure(
                    "Distributions",
                    fig,
                    "Empirical CDFs over the finished cases of |Δh|, |ΔV|, "
                    "|Δγ| (log scale) and q_max, with the region beyond each bound shaded.",
                )
            )
    return [tables, figs]


# --------------------------------------------------------------------------------------------
# The whole report
# --------------------------------------------------------------------------------------------


def build_document(results: Sequence[Results]) -> Report:
    """The report of one result, or the comparison of several results of one kind.

    Parameters
    ----------
    results : sequence of RunResults or CampaignResults
        One result, or several (a comparison; their labels must be unique).

    Returns
    -------
    Report
        Header, tables and figures; call :meth:`Report.close` once rendered.

    Raises
    ------
    ResultsError
        No results, or runs mixed with campaigns.
    """
    if not results:
        raise ResultsError("no results to report")
    kinds = {r.kind for r in results}
    if len(kinds) > 1:
        first = {k: next(r for r in results if r.kind == k) for k in kinds}
        raise ResultsError(
            f"{first['run'].path}: a run and {first['campaign'].path}: a campaign "
            "cannot be compared; compare runs with runs, campaigns with campaigns"
        )
    env = environment()
    single = len(results) == 1
    header = _header_single(results[0], env) if single else _header_compare(results, env)
    if "run" in kinds:
        body = _run_sections(results)  # type: ignore[arg-type]
    else:
        body = _campaign_sections(results)  # type: ignore[arg-type]
    names = list(dict.fromkeys(r.summary.get("scenario", {}).get("name", "?") for r in results))
    if single:
        r = results[0]
        title = f"{'Run' if r.kind == 'run' else 'Campaign'} report: {names[0]}"
        subtitle = (
            f"{r.summary.get('plant', 'unknown')} plant; methods {', '.join(r.methods)}; "
            f"created {r.summary.get('created_utc', 'unknown')}"
        )
    else:
        title = f"Comparison: {' vs '.join(r.label for r in results)}"
        subtitle = f"{len(results)} {results[0].kind} results; scenarios {', '.join(names)}"
    return Report(title, subtitle, [header, *body])
