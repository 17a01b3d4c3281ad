"""What a report says: its sections, tables and figures, built from loaded results.

:func:`build_document` makes the :class:`~reports.document.Report` of one run, one campaign, or
a comparison of several results of one kind. Tables judge each value against the bounds of its
own result (``pass``/``fail`` cells); numbers keep the precision the CLI prints.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Sequence
from typing import Any

from harness.errors import ResultsError
from harness.provenance import PACKAGES, environment
from harness.study import PAPER_TABLE2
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
    "beta_std",
    "beta_truth",
    "beta_clipped_steps",
    "beta_nees_mean",
    "robustness",
    "binding",
    "expect",
    "meets_expectation",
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


def _num(value: Any) -> float:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return math.nan


def _judged(value: Any, limit: float, digits: int) -> Cell:
    """A number judged |value| <= limit: pass, fail, or unjudged when missing."""
    v = _num(value)
    if not math.isfinite(v):
        return Cell("n/a", None, numeric=True)
    return Cell(fmt(v, digits), "pass" if abs(v) <= limit else "fail", numeric=True)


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
    if not isinstance(d, dict):
        return [(prefix.rstrip("."), d)]
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        out += _flat(v, f"{prefix}{k}.") if isinstance(v, dict) else [(f"{prefix}{k}", v)]
    return out


def _value_text(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return fmt(v)


@functools.cache
def _defaults() -> dict:
    """Every scenario key at its default, in file units (as ``Scenario.to_dict`` writes)."""
    from harness.scenario import scenario_from_dict

    return scenario_from_dict({}, "defaults.toml", require_reference=False).to_dict()


# Keys that identify a scenario rather than configure it, and tables shown on their own.
_NOT_SETTINGS = {"name", "description", "seed", "methods", "reference.file", "campaign"}
_OWN_TABLES = ("deviations", "initial", "mismatch", "bounds")


def _dispersed(res: Results) -> dict[str, dict]:
    """A campaign's dispersed keys (dotted) and their specs; empty for a run."""
    if not isinstance(res, CampaignResults):
        return {}
    disp = res.summary.get("campaign", {}).get("dispersions", {})
    if not isinstance(disp, dict):
        return {}
    return {k: (v if isinstance(v, dict) else {"dist": v}) for k, v in disp.items()}


def _spec_text(spec: dict) -> str:
    params = ", ".join(f"{k} {_value_text(v)}" for k, v in spec.items() if k != "dist")
    return f"{spec.get('dist', '?')}" + (f" ({params})" if params else "")


def _deviation_items(res: Results) -> list[tuple[str, str]]:
    """The truth plant's departures from the law's model: deviations, offsets, mismatches.

    In a campaign a dispersed key is shown as what was applied: drawn per case (its
    distribution), not the base scenario's value.
    """
    s = _settings(res)
    defaults = _defaults()
    plant = str(res.summary.get("plant", "unknown"))
    dispersed = _dispersed(res)

    def shown(table: str, key: str, value: Any) -> str:
        spec = dispersed.get(f"{table}.{key}")
        return f"drawn per case: {_spec_text(spec)}" if spec is not None else _value_text(value)

    items: list[tuple[str, str]] = [
        (f"[deviations] {k} (fraction)", shown("deviations", k, v))
        for k, v in _flat(s.get("deviations", {}))
    ]
    offsets = [
        (f"[initial] {k}", shown("initial", k, v))
        for k, v in _flat(s.get("initial", {}))
        if v or f"initial.{k}" in dispersed
    ]
    items += offsets or [("[initial] offsets", "none (truth starts on the reference)")]
    if plant != "point_mass" or any("mismatch" in t for t in s if t != "mismatch"):
        for table in [t for t in s if "mismatch" in t]:
            base = dict(_flat(defaults.get(table, {})))
            changed = [
                (f"[{table}] {k}", shown(table, k, v))
                for k, v in _flat(s[table])
                if k not in base or v != base[k] or f"{table}.{k}" in dispersed
            ]
            items += changed or [(f"[{table}]", "none (every item off)")]
    return items


def _shown_key(dotted: str) -> str:
    """``guidance.horizon`` -> ``[guidance] horizon``."""
    return f"[{dotted.rsplit('.', 1)[0]}] {dotted.rsplit('.', 1)[1]}" if "." in dotted else dotted


def _changed_keys(res: Results) -> list[str]:
    """Dotted keys of every other setting that differs from its default (guidance, EKF...)."""
    defaults = dict(_flat(_defaults()))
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
    defaults, flat = dict(_flat(_defaults())), dict(_flat(_settings(res)))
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
            (
                "case seeds",
                "derived per case: "
                + str(c.get("case_seed", "from the campaign seed and the case id"))
                + f", campaign seed {c.get('seed', '?')} (listed in cases.csv)",
            ),
        ]
    else:
        items.append(("seed", fmt(res.summary.get("seed"))))
    return items


# Provenance rows: the recorded field of the summary (or of its "provenance"), and the key of
# the report's build environment.
_PROVENANCE_ROWS = (
    ("harness version", "harness_version", "harness_version"),
    ("git commit", "git_commit", "git_commit"),
    ("created / built (UTC)", "created_utc", "built_utc"),
    ("python", "python", "python"),
)


def _recorded(res: Results, key: str) -> str:
    s = res.summary
    recorded = s.get("provenance", {}) if isinstance(s.get("provenance"), dict) else {}
    value = s.get(key, recorded.get(key))
    return "not recorded" if value is None else str(value)


def _provenance_table(results: Sequence[Results], env: dict[str, str]) -> Table:
    """Provenance, once: what each result recorded beside what this report was built with."""
    rows: list[list[Cell]] = []
    keys = [(label, rec, built) for label, rec, built in _PROVENANCE_ROWS]
    keys += [(name, name, name) for name in PACKAGES]
    for label, rec, built in keys:
        values = [_recorded(r, rec) for r in results]
        now = env.get(built, "unknown")
        status = (
            "differs"
            if len({*values, now} - {"not recorded"}) > 1 and label != "created / built (UTC)"
            else None
        )
        rows.append([Cell(label), *(Cell(v, status) for v in values), Cell(now, status)])
    rows.append([Cell("command"), *(Cell(_recorded(r, "command")) for r in results), Cell("—")])
    rows.append([Cell("results directory"), *(Cell(str(r.path)) for r in results), Cell("—")])
    single = len(results) == 1
    columns = ["", *(["recorded with the results"] if single else [r.label for r in results])]
    return Table(
        "Recorded with the results, and this report's build",
        [*columns, "this report built with"],
        rows,
        "A shaded value differs between the results and the report's build.",
    )


def _dispersion_table(res: CampaignResults) -> Table | None:
    disp = _dispersed(res)
    if not disp:
        return None
    rows = []
    for key, spec in disp.items():
        params = ", ".join(f"{k} {_value_text(v)}" for k, v in spec.items() if k != "dist")
        drawn = _num_stats(res.cases[key]) if key in res.cases else "—"
        rows.append([Cell(str(key)), Cell(str(spec.get("dist", "?"))), Cell(params), Cell(drawn)])
    return Table(
        "Dispersions (applied: drawn per case)",
        ["key", "distribution", "parameters", "drawn (min … max)"],
        rows,
    )


def _num_stats(column) -> str:
    try:
        lo, hi = float(column.min()), float(column.max())
    except (TypeError, ValueError):
        return "—"
    return f"{lo:.4g} … {hi:.4g}"


def _header_single(res: Results) -> Section:
    blocks: list = [
        Facts("Scenario", _scenario_items(res)),
    ]
    if isinstance(res, CampaignResults) and (t := _dispersion_table(res)) is not None:
        blocks.append(t)
    blocks.append(
        Table(
            "Deviations and mismatches applied",
            ["setting", "value"],
            [[Cell(k), Cell(v)] for k, v in _deviation_items(res)],
        )
    )
    changed = _changed_items(res)
    blocks.append(
        Table(
            "Other settings changed from the defaults",
            ["setting", "value"],
            [[Cell(k), Cell(v)] for k, v in changed],
            "" if changed else "None: every other key is at its default.",
        )
    )
    blocks.append(
        Table(
            "Constraints and bounds (Table 1)",
            ["bound", "limit"],
            [[Cell(k), Cell(v)] for k, v in _bounds_items(res)],
        )
    )
    return Section("header", "Scenario and bounds", blocks)


# In a comparison these rows are shown even when every result has the same value.
_ALWAYS_SHOWN = {"scenario", "plant", "methods"}


def _header_compare(results: Sequence[Results]) -> Section:
    """One column per result; only what differs between them (and what names them)."""
    groups: list[tuple[str, Callable[[Results], list[tuple[str, str]]]]] = [
        ("scenario", _scenario_items),
        ("deviations", _deviation_items),
        ("settings", _changed_items),
        ("bounds", _bounds_items),
    ]
    if all(isinstance(r, CampaignResults) for r in results):

        def disp(r: Results) -> list[tuple[str, str]]:
            return [(k, _spec_text(v)) for k, v in _dispersed(r).items()]

        groups.insert(2, ("dispersions", disp))
    rows: list[list[Cell]] = []
    hidden = 0

    def add(key: str, values: list[str]) -> None:
        nonlocal hidden
        differs = len(set(values)) > 1
        if not differs and key not in _ALWAYS_SHOWN:
            hidden += 1
            return
        rows.append([Cell(key)] + [Cell(v, "differs" if differs else None) for v in values])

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
        "What differs between the results (shaded)",
        ["", *(r.label for r in results)],
        rows,
        f"{hidden} settings and bounds are the same in every result and not shown."
        if hidden
        else "",
    )
    return Section("header", "Results compared: scenarios and bounds", [table])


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


_FLOAT = re.compile(r"-?\d+\.\d{4,}(?:[eE][-+]?\d+)?")


def clean_reason(text: Any) -> str:
    """A failure reason as the report prints it: long floats rounded to 6 significant digits
    (``86820.84846447305 m`` -> ``86820.8 m``)."""
    if not isinstance(text, str) or not text.strip():
        return "no reason recorded"
    return _FLOAT.sub(lambda m: f"{float(m.group()):.6g}", text.strip())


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
    """The run's recorded robustness and binding term, else :func:`harness.summary.robustness`
    where it exists, else (None, None)."""
    rob, binding = run.get("robustness"), run.get("binding")
    if isinstance(binding, str):
        return (_num(rob) if rob is not None else None), binding
    try:
        from harness.summary import robustness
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


def _expect_cells(entry: dict) -> tuple[Cell, Cell]:
    """The expectation and whether it is met; dashes where the result records none."""
    expect = entry.get("expect")
    meets = entry.get("meets_expectation")
    e = Cell(str(expect) if expect else "—")
    if isinstance(meets, bool):
        return e, Cell("yes" if meets else "NO", "pass" if meets else "fail")
    return e, Cell("—")


def _run_flags(res: RunResults, run: dict) -> list[str]:
    """What a reader must know beside PASS/FAIL: a failure, an elevator at its stop, a
    clipped or inconsistent estimator."""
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
    if isinstance(clipped, int | float) and clipped > 0:
        flags.append(f"EKF estimate clipped at {int(clipped)} steps")
    return flags


def _verdict_run(results: Sequence[RunResults]) -> Section:
    compare = len(results) > 1
    rows, n_pass, n_meet, n_expect, n_total = [], 0, 0, 0, 0
    for res, r in _run_rows(results):
        ok = bool(r["within_bounds"])
        expect, meets = _expect_cells(r)
        n_total += 1
        n_pass += ok
        if isinstance(r.get("meets_expectation"), bool):
            n_expect += 1
            n_meet += r["meets_expectation"]
        rows.append(
            [Cell(r["method"])]
            + ([Cell(res.label)] if compare else [])
            + [
                _verdict(ok),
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


def _pfail_text(stats: dict) -> str | None:
    """The failure-probability bound of a campaign method, if the summary has one."""
    for key, value in stats.items():
        if "fail" not in key or not any(w in key for w in ("bound", "upper", "probability")):
            continue
        if isinstance(value, int | float) and not isinstance(value, bool):
            return f"{key.replace('_', ' ')} {value:.3g}"
        if isinstance(value, dict):
            upper = next(
                (value[k] for k in ("upper", "bound", "value", "p_upper") if k in value), None
            )
            if isinstance(upper, int | float):
                conf = value.get("confidence")
                tail = f" at {100 * conf:g} % confidence" if isinstance(conf, int | float) else ""
                return f"P(fail) ≤ {upper:.3g}{tail}"
    return None


def _finished(stats: dict) -> tuple[int, int]:
    """(finished, total) cases of a campaign method."""
    n = int(stats.get("n_cases", 0) or 0)
    done = stats.get("n_finished", stats.get("n_ok", 0))
    return int(done or 0), n


def _verdict_campaign(results: Sequence[CampaignResults]) -> Section:
    compare = len(results) > 1
    rows = []
    for method in dict.fromkeys(m for r in results for m in r.methods):
        for res in results:
            if method not in res.methods:
                continue
            s = _stats(res, method)
            done, n = _finished(s)
            within = int(s.get("n_within_bounds", 0) or 0)
            expect, meets = _expect_cells(s)
            rows.append(
                [Cell(method)]
                + ([Cell(res.label)] if compare else [])
                + [
                    Cell(f"{within} of {n}", "pass" if within == n and n else "fail"),
                    Cell(f"{done} of {n}", "pass" if done == n else "fail"),
                    Cell(_pfail_text(s) or "not computed"),
                    expect,
                    meets,
                ]
            )
    return Section(
        "verdict",
        "Verdict",
        [
            Table(
                "Verdict over the cases",
                [
                    "method",
                    *(["result"] if compare else []),
                    "within bounds",
                    "finished",
                    "failure probability bound",
                    "expected",
                    "as expected",
                ],
                rows,
                "A failed case counts as outside the bounds in every statistic of this report.",
            )
        ],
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
            _verdict(bool(r["within_bounds"])),
            _judged(t.get("dh_m"), b["dh_m"], 3),
            _judged(t.get("dv_mps"), b["dv_mps"], 3),
            _judged(t.get("dgamma_deg"), b["dgamma_deg"], 4),
            _judged(r.get("q_max_kpa"), b["q_max_kpa"], 3),
            Cell(vc_text, "fail" if vc else "pass", numeric=True),
            Cell(r["status"], "pass" if r["status"] == "ok" else "fail"),
            Cell(va_text, None, numeric=True),
            _plain(r.get("wall_s"), 2),
            Cell(
                f"{fmt(_num(step.get('median')), 2)} / {fmt(_num(step.get('p95')), 2)}",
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


def _nees_band(n_steps: int, dim: int = 4) -> tuple[float, float]:
    """95 % band of the time-averaged NEES over `n_steps` steps (chi-square, dim·n dof / n)."""
    from scipy.stats import chi2

    n = max(int(n_steps), 1)
    return float(chi2.ppf(0.025, dim * n) / n), float(chi2.ppf(0.975, dim * n) / n)


def _beta_table(results: Sequence[RunResults]) -> Table | None:
    """Final estimate of each deviation against its truth, in sigmas, with the 2-sigma mark."""
    compare = len(results) > 1
    rows = []
    for res, r in _run_rows(results):
        est, err, std = r.get("beta_estimate"), r.get("beta_error"), r.get("beta_std")
        if not isinstance(est, dict):
            continue
        no_truth = r.get("beta_truth") == "none" or not isinstance(err, dict)
        truth = figures.beta_truth(res, r)
        for name in figures.BETA_NAMES:
            e = _num(est.get(name))
            d = math.nan if no_truth else _num(err.get(name))
            sd = _num(std.get(name)) if isinstance(std, dict) else math.nan
            row = [Cell(r["method"])] + ([Cell(res.label)] if compare else []) + [Cell(name)]
            if no_truth:
                row += [
                    Cell("no truth"),
                    _plain(e, 4),
                    _plain(sd, 4),
                    Cell("—"),
                    Cell("—"),
                    Cell("—"),
                ]
            else:
                z = d / sd if math.isfinite(d) and math.isfinite(sd) and sd > 0 else math.nan
                within = (
                    Cell("—")
                    if not math.isfinite(z)
                    else (Cell("yes", "pass") if abs(z) <= 2.0 else Cell("NO", "fail"))
                )
                row += [
                    _plain(truth.get(name, math.nan), 4),
                    _plain(e, 4),
                    _plain(sd, 4),
                    _plain(d, 4),
                    _plain(z, 2),
                    within,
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
    ]
    return Table(
        "EKF: final estimates of the deviations (7)",
        columns,
        rows,
        "Truth is the effective truth the plant flew at the final time (estimate minus the "
        "recorded error); 'no truth' where the plant has no single true value.",
    )


def _ekf_consistency(results: Sequence[RunResults]) -> Table | None:
    """Per method: steps the estimate was clipped, and the mean NEES against its band."""
    compare = len(results) > 1
    rows = []
    recorded = any(
        k in r for _, r in _run_rows(results) for k in ("beta_clipped_steps", "beta_nees_mean")
    )
    for res, r in _run_rows(results):
        if not recorded or not isinstance(r.get("beta_estimate"), dict):
            continue
        clipped = r.get("beta_clipped_steps")
        clip = (
            Cell("not recorded")
            if not isinstance(clipped, int | float)
            else Cell(f"{int(clipped)} steps", "fail" if clipped else "pass", numeric=True)
        )
        nees = _num(r.get("beta_nees_mean"))
        hist = res.histories.get(r["method"])
        if r.get("beta_truth") == "none":
            nees_cells = [Cell("no truth"), Cell("—")]
        elif not math.isfinite(nees):
            nees_cells = [Cell("not recorded"), Cell("—")]
        else:
            steps = (
                int(hist["beta_nees"].notna().sum())
                if hist is not None and "beta_nees" in hist
                else 1
            )
            lo, hi = _nees_band(steps)
            nees_cells = [
                Cell(fmt(nees, 2), "pass" if lo <= nees <= hi else "fail", numeric=True),
                Cell(f"[{lo:.2f}, {hi:.2f}] over {steps} steps"),
            ]
        rows.append(
            [Cell(r["method"])] + ([Cell(res.label)] if compare else []) + [clip, *nees_cells]
        )
    if not rows:
        return None
    return Table(
        "EKF consistency",
        ["method", *(["result"] if compare else []), "estimate clipped", "mean NEES", "95 % band"],
        rows,
        "A clipped estimate hit the EKF's bounds on the deviations. The NEES of the four "
        "deviations is judged against the chi-square band of its time average.",
    )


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
    for res, r in _run_rows(results):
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
                cells.append(_plain(r.get(k), 4))
        rows.append(cells)
    return Table(
        "Plant-specific results",
        ["method", *(["result"] if compare else []), *fields],
        rows,
        "elevator_saturation_fraction: the fraction of the flight with the elevator at its "
        "stop (the recorded field, else from the elevator history).",
    )


def _failures(results: Sequence[RunResults]) -> list[Paragraph]:
    out = []
    for res, r in _run_rows(results):
        if r["status"] != "ok":
            who = f"{r['method']} ({res.label})" if len(results) > 1 else r["method"]
            out.append(Paragraph(f"{who} failed: {clean_reason(r.get('reason'))}"))
    return out


def _figure(make: Callable, title: str, caption: str, *args) -> Figure | None:
    """The figure `make(*args)` with its phone version (stacked, narrower), or None."""
    fig = make(*args)
    if fig is None:
        return None
    return Figure(title, fig, caption, narrow=make(*args, narrow=True))


def _run_sections(results: Sequence[RunResults]) -> list[Section]:
    blocks: list = [_table2(results), *_failures(results)]
    for extra in (_beta_table(results), _ekf_consistency(results), _plant_table(results)):
        if extra is not None:
            blocks.append(extra)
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
            "The EKF's estimate of each deviation with its ±2σ band against the truth (dashed; "
            "none is drawn where the plant has no single true value). The estimate panels are "
            f"zoomed to the flight after its first {100 * figures.EKF_ZOOM_AFTER:g} %, where "
            "the prior's σ no longer sets the scale; the σ panel (log scale) shows the whole "
            "flight.",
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
            block = _figure(make, title, caption, results)
            if block is not None:
                figs.blocks.append(block)
    return [tables, figs]


# --------------------------------------------------------------------------------------------
# Campaigns
# --------------------------------------------------------------------------------------------


def _stats(res: CampaignResults, method: str) -> dict:
    s = res.summary.get("methods", {}).get(method)
    if not isinstance(s, dict):
        raise ResultsError(f"{res.path / 'summary.json'}: methods: no entry for {method!r}")
    return s


def _stat_cell(value: Any, limit: float, digits: int, failed_beyond: bool) -> Cell:
    """A campaign statistic judged against all cases: a failed case is a failure, so the
    statistic fails when failed cases reach into it (`failed_beyond`)."""
    if failed_beyond:
        v = _num(value)
        text = "failed case" if not math.isfinite(v) else f"{fmt(v, digits)} + failed"
        return Cell(text, "fail", numeric=True)
    return _judged(value, limit, digits)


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
            within = int(s.get("n_within_bounds", 0) or 0)
            finished = Cell(f"{done} of {n}", "pass" if done == n else "fail", numeric=True)
            summary_rows.append(
                head
                + [
                    finished,
                    Cell(f"{within} of {n}", "pass" if within == n else "fail", numeric=True),
                    _stat_cell(m.get("dh_m"), b["dh_m"], 3, n_failed > 0),
                    _stat_cell(m.get("dv_mps"), b["dv_mps"], 3, n_failed > 0),
                    _stat_cell(m.get("dgamma_deg"), b["dgamma_deg"], 4, n_failed > 0),
                    _stat_cell(s.get("q_max_kpa"), b["q_max_kpa"], 3, n_failed > 0),
                ]
            )
            pct = s.get("percentiles", {}) or {}
            for key, label, unit, _ in _BOUND_ROWS[:4]:
                cells = [
                    _stat_cell(
                        (pct.get(p) or {}).get(key),
                        b[key],
                        _TERMINAL_DIGITS[key],
                        n > 0 and n_failed / n > 1.0 - q,
                    )
                    for p, q in (("p50", 0.50), ("p95", 0.95), ("p99", 0.99))
                ]
                worst = m.get(key) if key != "q_max_kpa" else s.get("q_max_kpa")
                pct_rows.append(
                    head
                    + [
                        Cell(f"{label} ({unit})"),
                        Cell(f"{done} of {n}", "pass" if done == n else "fail", numeric=True),
                        *cells,
                        _stat_cell(worst, b[key], _TERMINAL_DIGITS[key], n_failed > 0),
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
        "Judged against all cases: a failed case is a failure, so a maximum fails whenever a "
        "case failed ('+ failed': the value is the largest over the finished cases). 'within "
        "bounds' counts cases whose terminal deviations, q_max and commands are all within.",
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
        "A percentile that falls among the failed cases is 'failed case' (a failure). "
        + (f"Values as the campaign recorded them: {of}." if of else ""),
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


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _id_list(ids: Sequence[int], limit: int = 20) -> str:
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (f", … ({len(ids) - limit} more)" if len(ids) > limit else "")


def _failure_table(results: Sequence[CampaignResults]) -> Table:
    """Failed (case, method) runs grouped by reason: one row per method and reason (numbers
    aside), with the count and the case ids."""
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
    """(case id, why) of the histories to show for `method` — its worst finished case, then
    its failed cases by id, at most :data:`figures.MAX_CASE_HISTORIES` — and how many failed
    cases were left out."""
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
    room = figures.MAX_CASE_HISTORIES - len(out)
    out += [(i, "failed") for i in failed[:room]]
    return out, max(0, len(failed) - room)


def _case_history_blocks(results: Sequence[CampaignResults]) -> list:
    blocks: list = []
    for res in results:
        if not res.has_histories:
            continue
        for method in res.methods:
            cases, left = _history_cases(res, method)
            block = _figure(
                figures.case_histories,
                f"Case histories: {method}" + (f" ({res.label})" if len(results) > 1 else ""),
                f"Tracking errors, q and α of {method}'s worst finished case and its failed "
                f"cases (at most {figures.MAX_CASE_HISTORIES} per method"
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
    with figure_style():
        for method in dict.fromkeys(m for r in results for m in r.methods):
            block = _figure(
                figures.campaign_scatter,
                f"Terminal deviations: {method}",
                f"Each finished case of {method}: 3-D scatter and its three projections, "
                f"with the Table 1 tolerance box ({box}).",
                results,
                method,
            )
            if block is not None:
                figs.blocks.append(block)
        block = _figure(
            figures.campaign_distributions,
            "Distributions",
            "Empirical CDFs over all cases of |Δh|, |ΔV|, |Δγ| (log scale) and q_max, with the "
            "region beyond each bound shaded; a failed case never counts as within, so a "
            "method with failed cases stays below 1.",
            results,
        )
        if block is not None:
            figs.blocks.append(block)
        for key in dict.fromkeys(k for r in results for k in _dispersed(r)):
            block = _figure(
                figures.campaign_drivers,
                f"Drivers: {key}",
                f"|Δh|, |ΔV|, |Δγ| and q_max of every finished case against the drawn {key}, "
                "with each bound; failed cases are crosses on the top edge.",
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


# --------------------------------------------------------------------------------------------
# The whole report
# --------------------------------------------------------------------------------------------


def build_document(results: Sequence[Results]) -> Report:
    """The report of one result, or the comparison of several results of one kind.

    The verdict comes first, then the scenario and bounds, the tables and figures, and the
    provenance once at the end.

    Parameters
    ----------
    results : sequence of RunResults or CampaignResults
        One result, or several (a comparison; their labels must be unique).

    Returns
    -------
    Report
        Verdict, header, tables, figures and provenance; call :meth:`Report.close` once
        rendered.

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
    header = _header_single(results[0]) if single else _header_compare(results)
    if "run" in kinds:
        verdict = _verdict_run(results)  # type: ignore[arg-type]
        body = _run_sections(results)  # type: ignore[arg-type]
    else:
        verdict = _verdict_campaign(results)  # type: ignore[arg-type]
        body = _campaign_sections(results)  # type: ignore[arg-type]
    provenance = Section("provenance", "Provenance", [_provenance_table(results, env)])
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
    return Report(title, subtitle, [verdict, header, *body, provenance])
