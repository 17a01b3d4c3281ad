"""Reports of the verification studies: ``margin.json``, ``falsify.json``, ``sensitivity.json``.

:func:`study_report` builds the :class:`~reports.document.Report` of a study directory (or
returns None for anything else, which the run/campaign report handles): the study's table and
its figure, a tornado of margins, the falsifier's best-so-far robustness, and a ranked bar
chart of the indices per output.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from matplotlib.figure import Figure as MplFigure
from matplotlib.lines import Line2D

from harness.errors import ResultsError
from harness.results.gate import TABLE1_IDS
from harness.results.provenance import environment
from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.style import FIG_WIDTH_IN, NARROW_WIDTH_IN, figure_style, method_colour, mpl_text

__all__ = [
    "STUDY_FILES",
    "requirement_name",
    "falsify_figure",
    "margin_figure",
    "sensitivity_figures",
    "study_kind",
    "study_report",
]

#: The JSON document of each study kind.
STUDY_FILES = {
    "margin": "margin.json",
    "falsify": "falsify.json",
    "sensitivity": "sensitivity.json",
}


def study_kind(path: str | Path) -> str | None:
    """The study kind of directory `path` (None: not a study directory)."""
    path = Path(path)
    for kind, name in STUDY_FILES.items():
        if (path / name).is_file():
            return kind
    return None


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} where a number belongs (a harness study writes null)")


def _read(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text(), parse_constant=_no_constant)
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{path}: not a readable study document: {exc}") from None
    if not isinstance(doc, dict) or "kind" not in doc:
        raise ResultsError(f"{path}: no 'kind' field (not a harness study?)")
    return doc


#: Human names of the dispersed keys and study outputs, with their units.
KEY_NAMES = {
    "deviations.drho": "Δρ (density, fraction)",
    "deviations.dct": "ΔC_T (thrust, fraction)",
    "deviations.dcl": "ΔC_L (lift, fraction)",
    "deviations.dcd": "ΔC_D (drag, fraction)",
    "box_scale": "box scale k (× the design box)",
    "dh_m": "|Δh| (m)",
    "dv_mps": "|ΔV| (m/s)",
    "dgamma_deg": "|Δγ| (deg)",
    "q_max_kpa": "q_max (kPa)",
    "robustness": "robustness (normalised)",
}
#: Short names (a verdict sentence): "Δρ = 0.20".
SHORT_NAMES = {
    "deviations.drho": "Δρ",
    "deviations.dct": "ΔC_T",
    "deviations.dcl": "ΔC_L",
    "deviations.dcd": "ΔC_D",
    "box_scale": "k",
}
_UNITS = (
    ("_mps2", "m/s²"),
    ("_mps", "m/s"),
    ("_kpa", "kPa"),
    ("_dps", "deg/s"),
    ("_deg", "deg"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
)


def human(key: str) -> str:
    """The human name of a key with its unit: ``mismatch.wind_east_mps`` -> "wind east (m/s)"."""
    if key in KEY_NAMES:
        return KEY_NAMES[key]
    leaf = key.rsplit(".", 1)[-1]
    for suffix, unit in _UNITS:
        if leaf.endswith(suffix):
            return f"{leaf[: -len(suffix)].replace('_', ' ')} ({unit})"
    return leaf.replace("_", " ")


def short_output(key: str) -> str:
    """An output's name without its unit (``q_max_kpa`` -> "q_max")."""
    return human(key).split(" (")[0]


def short(key: str) -> str:
    """A key's short name for a sentence (``Δρ``; else the human name without its unit)."""
    return SHORT_NAMES.get(key, human(key).split(" (")[0])


def _f(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------


def margin_figure(doc: dict[str, Any], narrow: bool = False) -> MplFigure:
    """Tornado of margins: per axis and method, the fraction of ``toward - from`` reached.

    A bar reaching 1 with an arrow holds all the way; otherwise it ends at the first failing
    value, written beside it.
    """
    rows = doc["axes"]
    keys = list(dict.fromkeys(r["key"] for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    h = 0.8 / max(len(methods), 1)
    with figure_style():
        fig = MplFigure(
            figsize=(
                NARROW_WIDTH_IN if narrow else FIG_WIDTH_IN,
                1.9 + 0.36 * len(keys) * max(len(methods), 1),
            ),
            layout="constrained",
        )
        ax = fig.add_subplot()
        for j, method in enumerate(methods):
            for i, key in enumerate(keys):
                r = next((r for r in rows if r["key"] == key and r["method"] == method), None)
                if r is None:
                    continue
                span = r["toward"] - r["from"]
                holds = r["first_fail"] is None
                x = 1.0 if holds else (r["first_fail"] - r["from"]) / span
                y = i + (j - (len(methods) - 1) / 2) * h
                ax.barh(
                    y,
                    x,
                    height=h * 0.9,
                    color=method_colour(method),
                    hatch="//" if holds else None,
                    label=mpl_text(method) if i == 0 else None,
                )
                text = "holds" if holds else f"{r['first_fail']:.3g}"
                ax.text(x + 0.01, y, text, va="center", fontsize=8)
        for i, key in enumerate(keys):
            r0 = next(r for r in rows if r["key"] == key)
            d = design_limit(doc, key)
            if d is not None and r0["toward"] != r0["from"]:
                xd = (d - r0["from"]) / (r0["toward"] - r0["from"])
                ax.plot([xd, xd], [i - 0.45, i + 0.45], color="#2E7D32", lw=2.0, ls="--")
        ax.set_yticks(range(len(keys)), [mpl_text(short(k)) for k in keys])
        ax.invert_yaxis()
        ax.set_xlim(0, 1.22)
        ax.set_xlabel("fraction of the searched range (from → toward)")
        handles, labels = ax.get_legend_handles_labels()
        handles.append(Line2D([], [], color="#2E7D32", lw=2.0, ls="--"))
        labels.append("design range (campaign box)")
        fig.legend(handles, labels, loc="outside lower center", ncols=2 if narrow else 3)
        fig.suptitle(mpl_text(f"Margins: {doc['scenario']['name']}"), wrap=True)
    return fig


def falsify_figure(doc: dict[str, Any], narrow: bool = False) -> MplFigure:
    """Best-so-far robustness against evaluations (and the LHS baseline's, if any)."""
    with figure_style():
        fig = MplFigure(
            figsize=(NARROW_WIDTH_IN if narrow else FIG_WIDTH_IN, 4.2 if narrow else 3.8),
            layout="constrained",
        )
        ax = fig.add_subplot()
        ev = [t["evaluation"] + 1 for t in doc["trace"]]
        ax.plot(
            ev,
            [t["robustness"] for t in doc["trace"]],
            "o",
            ms=4,
            alpha=0.55,
            color=method_colour(doc["method"]),
            label="each evaluation",
        )
        ax.step(
            ev,
            [t["best"] for t in doc["trace"]],
            where="post",
            color=method_colour(doc["method"]),
            label=f"{doc['optimizer']} best so far",
        )
        base = doc.get("baseline")
        if base:
            b = base["best_so_far"]
            ax.step(
                range(1, len(b) + 1),
                b,
                where="post",
                color="0.4",
                ls="--",
                label=f"LHS campaign of {base['cases']} cases, best so far",
            )
        ax.axhline(0.0, color="#E41A1C", lw=1.2)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("robustness (normalised)")
        finite = [t["robustness"] for t in doc["trace"] if t["robustness"] > -100]
        if finite:
            lo, hi = min(min(finite), 0.0), max(finite)
            ax.set_ylim(lo - 0.05 * (hi - lo + 1e-9), hi + 0.05 * (hi - lo + 1e-9))
        fig.legend(loc="outside lower center", ncols=1 if narrow else 3)
        fig.suptitle(
            mpl_text(f"Falsification of {doc['method']}: {doc['scenario']['name']}"), wrap=True
        )
    return fig


def sensitivity_figures(doc: dict[str, Any], narrow: bool = False) -> list[tuple[str, MplFigure]]:
    """One ranked horizontal bar chart per output (Morris mu_star, or Sobol' ST and S1)."""
    idx = doc["rank_index"]
    out = []
    for name, per_key in doc["outputs"].items():
        ranked = sorted(
            per_key.items(),
            key=lambda kv: -kv[1][idx] if math.isfinite(kv[1][idx]) else math.inf,
        )
        keys = [k for k, _ in ranked]
        vals = np.array([v[idx] for _, v in ranked], dtype=float)
        conf = np.array([v.get(f"{idx}_conf", np.nan) for _, v in ranked], dtype=float)
        with figure_style():
            fig = MplFigure(
                figsize=(NARROW_WIDTH_IN if narrow else FIG_WIDTH_IN, 2.0 + 0.42 * len(keys)),
                layout="constrained",
            )
            ax = fig.add_subplot()
            y = np.arange(len(keys))
            ax.barh(
                y,
                np.nan_to_num(vals),
                xerr=np.nan_to_num(conf),
                color="#4477aa",
                label=f"{INDEX_NAMES.get(idx, idx)} with its 95 % interval",
            )
            if doc["method"] == "sobol":
                s1 = np.array([v["S1"] for _, v in ranked], dtype=float)
                ax.plot(np.nan_to_num(s1), y, "D", color="#ee6677", ms=5, ls="", label="S1")
            ax.set_yticks(y, [mpl_text(short(k)) for k in keys])
            ax.invert_yaxis()
            ax.axvline(0.0, color="0.3", lw=0.8)
            ax.set_xlabel(
                mpl_text(f"Morris μ* of {human(name)}")
                if doc["method"] == "morris"
                else mpl_text(f"Sobol' index of {human(name)}")
            )
            fig.legend(loc="outside lower center", ncols=2)
            fig.suptitle(mpl_text(f"Sensitivity of {human(name)}"), wrap=True)
            out.append((name, fig))
    return out


# --------------------------------------------------------------------------------------------
# Sections
# --------------------------------------------------------------------------------------------


def design_limit(doc: dict[str, Any], key: str, toward: float | None = None) -> float | None:
    """The end of the design range of `key` on the side the margin search goes.

    The range is the scenario's ``[campaign.dispersions]`` (for the paper, the (52) box): a
    uniform's ``low``/``high``, a normal's mean ± 2σ; the box scale's is 1 (the box itself).
    None when the study's scenario records no range for `key`.
    """
    if key == "box_scale":
        return 1.0
    study = doc.get("_study", {})
    disp = (study.get("scenario", {}) or {}).get("campaign", {}).get("dispersions", {}) or {}
    spec = disp.get(key)
    if not isinstance(spec, dict):
        return None
    axis = next((r for r in doc.get("axes", []) if r.get("key") == key), None)
    if toward is None and axis is not None:
        toward = axis["toward"] - axis["from"]
    up = toward is None or toward >= 0
    if "low" in spec and "high" in spec:
        return float(spec["high"] if up else spec["low"])
    if "mean" in spec and ("std" in spec or "sigma" in spec):
        sd = float(spec.get("std", spec.get("sigma")))
        return float(spec["mean"]) + (2 * sd if up else -2 * sd)
    return None


def margin_ratio(doc: dict[str, Any], row: dict[str, Any]) -> float | None:
    """How many design ranges the margin is: (first fail − from) / (design − from).

    Infinite where the method holds all the way; None without a design range.
    """
    d = design_limit(doc, row["key"], row["toward"] - row["from"])
    if d is None or d == row["from"]:
        return None
    if row["first_fail"] is None:
        return math.inf
    return (row["first_fail"] - row["from"]) / (d - row["from"])


def margin_status(ratio: float | None) -> str | None:
    """Green beyond 1.5 design ranges, amber from 1 to 1.5, red inside the design range."""
    if ratio is None:
        return None
    if ratio >= 1.5:
        return "pass"
    return "warn" if ratio >= 1.0 else "fail"


_TABLE1 = frozenset(TABLE1_IDS)  # the gate's own list of the Table 1 requirement ids


def requirement_name(doc: dict[str, Any]) -> str:
    """What a study searched against, in words: "Table 1", "Table 1 and x", "requirement x"."""
    used = doc.get("requirement_set")
    if not isinstance(used, list) or not used or set(used) == _TABLE1:
        return "Table 1"
    extra = [r for r in used if r not in _TABLE1]
    if _TABLE1 <= set(used):
        return "Table 1 and " + ", ".join(extra)
    return ("requirement " if len(used) == 1 else "requirements ") + ", ".join(used)


def _margin_verdict(doc: dict[str, Any]) -> str:
    req = requirement_name(doc)
    parts = []
    for method in dict.fromkeys(r["method"] for r in doc["axes"]):
        rows = [r for r in doc["axes"] if r["method"] == method]
        failing = [r for r in rows if r["first_fail"] is not None]
        if not failing:
            parts.append(f"{method} holds {req} over every searched range")
            continue
        ratios = [(margin_ratio(doc, r), r) for r in failing]
        known = [(q, r) for q, r in ratios if q is not None]
        q, r = min(known, key=lambda t: t[0]) if known else (None, failing[0])
        text = f"{method} holds {req} to {short(r['key'])} = {r['last_pass']:.3g}"
        if q is not None:
            d = design_limit(doc, r["key"])
            text += f", {q:.1f}× the design range ({d:g})"
            if q < 1:
                text += ": it FAILS inside the design range"
        parts.append(text + f" (binding {short_output(r['binding'])})")
    return "; ".join(parts) + "."


def _header(doc: dict[str, Any], path: Path) -> Section:
    b = doc.get("bounds", {})
    items = [
        ("scenario", f"{doc['scenario']['name']} ({doc['scenario']['path']})"),
        ("plant", str(doc.get("plant", "?"))),
        ("study directory", str(path)),
        (
            "Table 1 bounds",
            f"|Δh| ≤ {b.get('dh_m')} m, |ΔV| ≤ {b.get('dv_mps')} m/s, "
            f"|Δγ| ≤ {b.get('dgamma_deg')} deg, q ≤ {b.get('q_max_kpa')} kPa",
        ),
    ]
    study = doc.get("_study", {})
    disp = (study.get("scenario", {}) or {}).get("campaign", {}).get("dispersions", {}) or {}
    if disp:
        items.append(
            (
                "design range ([campaign.dispersions])",
                ", ".join(
                    f"{short(k)} ∈ [{v.get('low', '?')}, {v.get('high', '?')}]"
                    for k, v in disp.items()
                    if isinstance(v, dict)
                ),
            )
        )
    return Section("header", "Study", [Facts("Scenario", items)])


def _study_provenance(doc: dict[str, Any], path: Path) -> Section:
    """What the study recorded beside this report's build (the run reports' table)."""
    from reports.content import provenance_table

    summary = dict(doc)
    manifest = path / "manifest.jsonl"
    if manifest.is_file():
        summary.setdefault("command", f"runs recorded in {manifest.name}")
    record = SimpleNamespace(summary=summary, path=path, label=path.name)
    return Section("provenance", "Provenance", [provenance_table([record], environment())])


def _margin_sections(doc: dict[str, Any]) -> list[Section]:
    rows = []
    for r in doc["axes"]:
        fails = r["first_fail"] is not None
        ratio = margin_ratio(doc, r)
        d = design_limit(doc, r["key"], r["toward"] - r["from"])
        rows.append(
            [
                Cell(human(r["key"])),
                Cell(r["method"]),
                Cell(f"{_f(r['from'])} → {_f(r['toward'])}", numeric=True),
                Cell(_f(r["last_pass"]), numeric=True),
                Cell(_f(r["first_fail"]) if fails else "holds", margin_status(ratio), numeric=True),
                Cell("—" if d is None else f"{d:g}", numeric=True),
                Cell(
                    "—" if ratio is None else ("∞" if math.isinf(ratio) else f"{ratio:.2f}×"),
                    margin_status(ratio),
                    numeric=True,
                ),
                Cell(str(r["evaluations"]), numeric=True),
                Cell(f"{human(r['binding'])}: {r['reason']}" if fails else "holds to the end"),
            ]
        )
    table = Table(
        "Margins to Table 1",
        [
            "axis",
            "method",
            "searched",
            "last pass",
            "first fail",
            "design range",
            "margin",
            "runs",
            "binding / reason",
        ],
        rows,
        "margin = (first fail − from) / (design range − from): green beyond 1.5 design ranges, "
        "amber from 1 to 1.5, red where the law fails inside the design range. A value fails "
        f"when the law fails Table 1 in at least one of {len(doc['seeds'])} noise seeds "
        f"({', '.join(str(s) for s in doc['seeds'])}); the search stops within its tolerance.",
    )
    fig = Figure(
        "Margins",
        margin_figure(doc),
        "Each bar ends at the first failing value (written beside it), as a fraction of the "
        "searched range; a hatched bar holds all the way. The dashed green tick is the design "
        "range: a bar that ends left of it fails inside the design range.",
        make_narrow=lambda: margin_figure(doc, narrow=True),
    )
    return [
        Section("verdict", "Verdict", [Paragraph(_margin_verdict(doc), "verdict")]),
        Section("margin", "Margins", [table, fig]),
    ]


def _falsify_verdict(doc: dict[str, Any]) -> str:
    w, req = doc["worst"], requirement_name(doc)
    if w["within_bounds"]:
        text = (
            f"{doc['method']} held {req} in all {doc['evaluations']} evaluations of the "
            "search: the least robustness found is "
            f"{_f(w['robustness'], 3)} (binding {short_output(w['binding'])})"
        )
    else:
        text = (
            f"{doc['method']} is falsified: the search found {doc['n_outside']} of "
            f"{doc['evaluations']} cases outside {req}, the worst at robustness "
            f"{_f(w['robustness'], 3)} (binding {short_output(w['binding'])})"
        )
    return text + " (a search, not a proof: a falsifier that finds nothing bounds no probability)."


def _falsify_sections(doc: dict[str, Any]) -> list[Section]:
    w = doc["worst"]
    items = [
        ("method", doc["method"]),
        ("optimiser", f"{doc['optimizer']}, seed {doc['seed']}"),
        ("evaluations", f"{doc['evaluations']} of a budget of {doc['budget']}"),
        ("worst robustness", f"{_f(w['robustness'], 6)} (binding {human(w['binding'])})"),
        ("worst case within Table 1", "yes" if w["within_bounds"] else "no"),
        ("worst case q_max (kPa)", f"{_f(w['q_max_kpa'], 5)}"),
        ("worst case noise seed", str(w["seed"])),
        ("evaluations outside Table 1", str(doc["n_outside"])),
    ]
    if w.get("reason"):
        items.append(("reason", w["reason"]))
    blocks: list = [Facts("Worst case found", items)]
    blocks.append(
        Table(
            "Worst case: dispersed values",
            ["key", "value", "box low", "box high"],
            [
                [
                    Cell(human(k)),
                    Cell(_f(v, 6), numeric=True),
                    Cell(_f(doc["box"][k][0]), numeric=True),
                    Cell(_f(doc["box"][k][1]), numeric=True),
                ]
                for k, v in w["values"].items()
            ],
            "worst.toml in the study directory is this case; `harness run` flies it again.",
        )
    )
    base = doc.get("baseline")
    if base:
        bw = base["worst"]
        verdict = "no higher than" if w["robustness"] <= bw["robustness"] else "HIGHER than"
        blocks.append(
            Paragraph(
                f"Acceptance: the falsifier's worst robustness {_f(w['robustness'], 6)} is "
                f"{verdict} the worst of the LHS campaign of {base['cases']} cases "
                f"({_f(bw['robustness'], 6)}, {bw['binding']}, q_max {_f(bw['q_max_kpa'], 5)} "
                f"kPa; {base['n_outside']} cases outside Table 1)."
            )
        )
    blocks.append(
        Figure(
            "Best so far",
            falsify_figure(doc),
            "Dots: the robustness of each evaluation; line: the lowest so far. Below the red "
            "line at 0 a case is outside Table 1.",
            make_narrow=lambda: falsify_figure(doc, narrow=True),
        )
    )
    return [
        Section("verdict", "Verdict", [Paragraph(_falsify_verdict(doc), "verdict")]),
        Section("falsify", "Falsification", blocks),
    ]


#: The confidence half-width a sensitivity index should reach to be read (absolute).
INDEX_PRECISION = 0.05


def samples_for(n: int, half_width: float, target: float = INDEX_PRECISION) -> int:
    """Base samples that bring a bootstrap half-width from `half_width` at `n` to `target`.

    The half-width shrinks as 1/sqrt(N); the result is rounded up to a power of two (the
    Saltelli and Sobol' sequences are balanced there).
    """
    need = n * (half_width / target) ** 2
    return int(2 ** math.ceil(math.log2(max(need, n + 1))))


def sensitivity_warnings(doc: dict[str, Any]) -> list[str]:
    """Warnings where an index cannot be read: an interval wider than the index, or S1 < 0."""
    names = ("S1", "ST") if doc["method"] == "sobol" else ("mu_star",)
    worst, bad = 0.0, []
    for out, per_key in doc["outputs"].items():
        for key, v in per_key.items():
            for name in names:
                val, conf = v.get(name), v.get(f"{name}_conf")
                if not isinstance(val, int | float) or not isinstance(conf, int | float):
                    continue
                if not (math.isfinite(val) and math.isfinite(conf)):
                    continue
                if (val < 0 and name != "mu_star") or conf > abs(val):
                    bad.append((out, key, name, val, conf))
                    worst = max(worst, conf)
    if not bad:
        return []
    n = int(doc.get("samples", 0) or 0)
    negative = [b for b in bad if b[3] < 0]
    wide = [b for b in bad if b[4] > abs(b[3])]
    unit = "base samples" if doc["method"] == "sobol" else "trajectories"
    d = len(doc.get("keys", []))
    runs_per = (d + 2) if doc["method"] == "sobol" else (d + 1)
    need = samples_for(n, worst) if n else None
    text = f"Warning: {n} {unit} are too few to read these indices: "
    facts = []
    if negative:
        o, k, nm, v, c = min(negative, key=lambda b: b[3])
        facts.append(
            f"{len(negative)} negative (worst {nm} = {v:.2f} ± {c:.2f}, {short(k)} on {human(o)})"
        )
    if wide:
        o, k, nm, v, c = max(wide, key=lambda b: b[4])
        facts.append(
            f"{len(wide)} intervals wider than their index (widest {nm} = {v:.2f} ± {c:.2f}, "
            f"{short(k)} on {human(o)})"
        )
    text += "; ".join(facts) + "."
    if need:
        text += (
            f" Intervals shrink as 1/√N: bringing the widest to ±{INDEX_PRECISION:g} needs about "
            f"{need} {unit} ({need * runs_per} runs), `--samples {need}`."
        )
    return [text]


#: The indices as a reader names them.
INDEX_NAMES = {"mu_star": "μ*", "mu": "μ", "sigma": "σ", "S1": "S1", "ST": "ST"}


def _sensitivity_verdict(doc: dict[str, Any]) -> str:
    idx = doc["rank_index"]
    shown = INDEX_NAMES.get(idx, idx)
    parts = []
    for name, per_key in doc["outputs"].items():
        ranked = sorted(per_key.items(), key=lambda kv: -np.nan_to_num(kv[1][idx], nan=-1e300))
        if ranked:
            k, v = ranked[0]
            parts.append(f"{human(name)}: {short(k)} ({shown} {_f(v[idx], 2)})")
    return (
        f"Largest {shown} of {doc['guidance_method']} over the design box, per output: "
        + "; ".join(parts)
        + "."
    )


def _sensitivity_sections(doc: dict[str, Any]) -> list[Section]:
    idx = doc["rank_index"]
    names = (
        ("mu_star", "mu", "sigma", "mu_star_conf")
        if doc["method"] == "morris"
        else ("S1", "ST", "S1_conf", "ST_conf")
    )
    heads = {
        "mu_star": "μ*",
        "mu": "μ",
        "sigma": "σ",
        "mu_star_conf": "μ* ± (95 %)",
        "S1": "S1",
        "ST": "ST",
        "S1_conf": "S1 ± (95 %)",
        "ST_conf": "ST ± (95 %)",
    }
    warnings = sensitivity_warnings(doc)
    verdict = [Paragraph(_sensitivity_verdict(doc), "verdict")]
    verdict += [Paragraph(w, "warning") for w in warnings]
    blocks: list = [
        Paragraph(
            f"{'Morris' if doc['method'] == 'morris' else 'Sobol' + chr(39)} indices of "
            f"{doc['guidance_method']} over the [campaign.dispersions] box, {doc['evaluations']} "
            f"runs ({doc['n_failed']} failed), one noise seed ({doc['seed']}); keys ranked by "
            f"{INDEX_NAMES.get(idx, idx)}."
        )
    ]
    for name, per_key in doc["outputs"].items():
        ranked = sorted(per_key.items(), key=lambda kv: -np.nan_to_num(kv[1][idx], nan=-1e300))
        rows = []
        for k, v in ranked:
            cells = [Cell(human(k))]
            for n in names:
                val = v.get(n)
                bad = (
                    n in ("S1", "ST")
                    and isinstance(val, int | float)
                    and (val < 0 or (v.get(f"{n}_conf") or 0) > abs(val))
                )
                cells.append(Cell(_f(val, 3), "warn" if bad else None, numeric=True))
            rows.append(cells)
        blocks.append(Table(f"Indices of {human(name)}", ["key", *(heads[n] for n in names)], rows))
    for (name, fig), narrow in zip(sensitivity_figures(doc), _lazy_narrow(doc), strict=True):
        blocks.append(
            Figure(
                f"Sensitivity of {human(name)}",
                fig,
                f"Keys ranked by {INDEX_NAMES.get(idx, idx)}; the bars carry their 95 % bootstrap "
                "intervals" + ("; diamonds are S1." if doc["method"] == "sobol" else "."),
                make_narrow=narrow,
            )
        )
    return [
        Section("verdict", "Verdict", verdict),
        Section("sensitivity", "Sensitivity", blocks),
    ]


def _lazy_narrow(doc: dict[str, Any]):
    names = list(doc["outputs"])
    cache: dict[str, list] = {}

    def make(i: int):
        def draw():
            if "figs" not in cache:
                cache["figs"] = sensitivity_figures(doc, narrow=True)
            return cache["figs"][i][1]

        return draw

    return [make(i) for i in range(len(names))]


def study_report(dirs: Sequence[str | Path]) -> Report | None:
    """The report of one study directory; None if `dirs` is not exactly one study directory.

    Raises
    ------
    ResultsError
        A study directory given with others, or an unreadable study document.
    """
    kinds = [study_kind(d) for d in dirs]
    if not any(kinds):
        return None
    if len(dirs) != 1:
        d = next(d for d, k in zip(dirs, kinds, strict=True) if k)
        raise ResultsError(f"{d}: a study directory; report it alone (`harness report DIR`)")
    path = Path(dirs[0])
    kind = kinds[0]
    doc = _read(path / STUDY_FILES[kind])
    study = path / "study.json"
    if study.is_file():  # the study's scenario: its design ranges
        try:
            doc["_study"] = json.loads(study.read_text(), parse_constant=_no_constant)
        except (OSError, ValueError):
            doc["_study"] = {}
    try:
        body = {
            "margin": _margin_sections,
            "falsify": _falsify_sections,
            "sensitivity": _sensitivity_sections,
        }[kind](doc)
        title = f"{kind.capitalize()} study: {doc['scenario']['name']}"
        verdict, rest = body[0], body[1:]
        return Report(
            title,
            f"{doc.get('plant', '?')} plant",
            [verdict, _header(doc, path), *rest, _study_provenance(doc, path)],
        )
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        what = f"missing key {exc}" if isinstance(exc, KeyError) else f"{exc}"
        raise ResultsError(
            f"{path / STUDY_FILES[kind]}: not a {kind} study document ({what})"
        ) from None
