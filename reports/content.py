"""What a report says: its sections, tables and figures, built from loaded results.

:func:`build_document` makes the :class:`~reports.document.Report` of one run, one campaign, or
a comparison of several results of one kind: the verdict first, then the scenario and bounds
(here), the run (:mod:`reports.run_content`) or campaign (:mod:`reports.campaign_content`)
tables and figures, and the provenance once at the end. Tables judge each value against the
bounds of its own result (``pass``/``fail`` cells); numbers keep the precision the CLI prints.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from harness.errors import ResultsError
from harness.results.contract import flatten
from harness.results.provenance import PACKAGES, environment
from reports.campaign_content import campaign_sections, verdict_campaign
from reports.cells import (
    BOUND_ROWS,
    MAX_LISTED,
    Results,
    clean_reason,
    dispersed_specs,
    fmt,
    spec_text,
    value_text,
)
from reports.document import Cell, Facts, Report, Section, Table
from reports.load import CampaignResults
from reports.run_content import run_sections, verdict_run

__all__ = ["MAX_LISTED", "build_document", "clean_reason", "fmt", "provenance_table"]

# --------------------------------------------------------------------------------------------
# Header: scenario, deviations, bounds, provenance
# --------------------------------------------------------------------------------------------


def _settings(res: Results) -> dict:
    s = res.summary.get("scenario", {}).get("settings", {})
    return s if isinstance(s, dict) else {}


def _flat(d: Any, prefix: str = "") -> list[tuple[str, Any]]:
    return list(flatten(d, prefix).items())


def _defaults(res: Results) -> dict:
    """Every scenario key at its default, in file units, as the summary recorded them."""
    d = res.summary.get("scenario", {}).get("defaults", {})
    return d if isinstance(d, dict) else {}


# Keys that identify a scenario rather than configure it, and tables shown on their own.


_NOT_SETTINGS = {"name", "description", "seed", "methods", "reference.file", "campaign"}


_OWN_TABLES = ("deviations", "initial", "mismatch", "bounds")


def _deviation_items(res: Results) -> list[tuple[str, str]]:
    """The truth plant's departures from the law's model: deviations, offsets, mismatches.

    In a campaign a dispersed key is shown as what was applied: drawn per case (its
    distribution), not the base scenario's value.
    """
    s = _settings(res)
    defaults = _defaults(res)
    plant = str(res.summary.get("plant", "unknown"))
    dispersed = dispersed_specs(res)

    def shown(table: str, key: str, value: Any) -> str:
        spec = dispersed.get(f"{table}.{key}")
        return f"drawn per case: {spec_text(spec)}" if spec is not None else value_text(value)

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
        (_shown_key(k), f"{value_text(flat[k])} (default {value_text(defaults.get(k))})")
        for k in _changed_keys(res)
    ]


def _bounds_items(res: Results) -> list[tuple[str, str]]:
    b = res.summary["bounds"]
    return [
        (f"{label} ({unit})", f"{sign} {b[key]:g}")
        for key, label, unit, sign in BOUND_ROWS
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


def provenance_table(results: Sequence[Results], env: dict[str, str]) -> Table:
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
    disp = dispersed_specs(res)
    if not disp:
        return None
    rows = []
    for key, spec in disp.items():
        params = ", ".join(f"{k} {value_text(v)}" for k, v in spec.items() if k != "dist")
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
            return [(k, spec_text(v)) for k, v in dispersed_specs(r).items()]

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
                add(_shown_key(key), [value_text(f.get(key, "—")) for f in flats])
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
        verdict = verdict_run(results)  # type: ignore[arg-type]
        body = run_sections(results)  # type: ignore[arg-type]
    else:
        verdict = verdict_campaign(results)  # type: ignore[arg-type]
        body = campaign_sections(results)  # type: ignore[arg-type]
    provenance = Section("provenance", "Provenance", [provenance_table(results, env)])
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
