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
from typing import Any

import numpy as np
from matplotlib.figure import Figure as MplFigure

from harness.errors import ResultsError
from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.style import FIG_WIDTH_IN, figure_style, method_colour, mpl_text

__all__ = [
    "STUDY_FILES",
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


def _f(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------


def margin_figure(doc: dict[str, Any]) -> MplFigure:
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
            figsize=(FIG_WIDTH_IN, 1.2 + 0.32 * len(keys) * max(len(methods), 1)),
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
                text = "holds" if holds else f"{r['first_fail']:.4g}"
                ax.text(x + 0.01, y, text, va="center", fontsize=7)
        ax.set_yticks(range(len(keys)), [mpl_text(k) for k in keys])
        ax.invert_yaxis()
        ax.set_xlim(0, 1.18)
        ax.set_xlabel("fraction of the axis range (from -> toward) before Table 1 fails")
        ax.legend(loc="lower right")
        fig.suptitle(mpl_text(f"Margins: {doc['scenario']['name']}"))
    return fig


def falsify_figure(doc: dict[str, Any]) -> MplFigure:
    """Best-so-far robustness against evaluations (and the LHS baseline's, if any)."""
    with figure_style():
        fig = MplFigure(figsize=(FIG_WIDTH_IN, 3.4), layout="constrained")
        ax = fig.add_subplot()
        ev = [t["evaluation"] + 1 for t in doc["trace"]]
        ax.plot(
            ev,
            [t["robustness"] for t in doc["trace"]],
            ".",
            ms=3,
            alpha=0.4,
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
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("robustness (< 0: outside Table 1)")
        finite = [t["robustness"] for t in doc["trace"] if t["robustness"] > -100]
        if finite:
            lo, hi = min(min(finite), 0.0), max(finite)
            ax.set_ylim(lo - 0.05 * (hi - lo + 1e-9), hi + 0.05 * (hi - lo + 1e-9))
        ax.legend(loc="upper right")
        fig.suptitle(mpl_text(f"Falsification of {doc['method']}: {doc['scenario']['name']}"))
    return fig


def sensitivity_figures(doc: dict[str, Any]) -> list[tuple[str, MplFigure]]:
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
            fig = MplFigure(figsize=(FIG_WIDTH_IN, 1.0 + 0.28 * len(keys)), layout="constrained")
            ax = fig.add_subplot()
            y = np.arange(len(keys))
            ax.barh(y, np.nan_to_num(vals), xerr=np.nan_to_num(conf), color="#4477aa", label=idx)
            if doc["method"] == "sobol":
                s1 = np.array([v["S1"] for _, v in ranked], dtype=float)
                ax.plot(np.nan_to_num(s1), y, "D", color="#ee6677", ms=4, label="S1")
            ax.set_yticks(y, [mpl_text(k) for k in keys])
            ax.invert_yaxis()
            ax.set_xlabel(
                f"Morris mu* of {name} ({name.rsplit('_', 1)[-1]})"
                if doc["method"] == "morris"
                else f"Sobol' total index ST of {name}"
            )
            ax.legend(loc="lower right")
            fig.suptitle(mpl_text(f"Sensitivity of {name}: {doc['scenario']['name']}"))
            out.append((name, fig))
    return out


# --------------------------------------------------------------------------------------------
# Sections
# --------------------------------------------------------------------------------------------


def _header(doc: dict[str, Any], path: Path) -> Section:
    b = doc.get("bounds", {})
    items = [
        ("scenario", f"{doc['scenario']['name']} ({doc['scenario']['path']})"),
        ("plant", str(doc.get("plant", "?"))),
        ("study directory", str(path)),
        (
            "Table 1 bounds",
            f"|dh| <= {b.get('dh_m')} m, |dv| <= {b.get('dv_mps')} m/s, "
            f"|dgamma| <= {b.get('dgamma_deg')} deg, q <= {b.get('q_max_kpa')} kPa",
        ),
    ]
    return Section("header", "Study", [Facts("Scenario", items)])


def _margin_sections(doc: dict[str, Any]) -> list[Section]:
    rows = []
    for r in doc["axes"]:
        fails = r["first_fail"] is not None
        rows.append(
            [
                Cell(r["key"]),
                Cell(r["method"]),
                Cell(_f(r["from"]), numeric=True),
                Cell(_f(r["toward"]), numeric=True),
                Cell(_f(r["last_pass"]), numeric=True),
                Cell(_f(r["first_fail"]), "fail" if fails else "pass", numeric=True),
                Cell(_f(r["tolerance"]), numeric=True),
                Cell(str(r["evaluations"]), numeric=True),
                Cell(f"{r['binding']}: {r['reason']}" if fails else "holds to toward"),
            ]
        )
    table = Table(
        "Margins to Table 1",
        [
            "axis",
            "method",
            "from",
            "toward",
            "last pass",
            "first fail",
            "tolerance",
            "runs",
            "binding / reason",
        ],
        rows,
        f"A value fails when the method fails Table 1 in at least one of "
        f"{len(doc['seeds'])} noise seeds ({', '.join(str(s) for s in doc['seeds'])}).",
    )
    fig = Figure(
        "Margins",
        margin_figure(doc),
        "Bars end at the first failing value; hatched bars hold all the way to 'toward'.",
    )
    return [Section("margin", "Margins", [table, fig])]


def _falsify_sections(doc: dict[str, Any]) -> list[Section]:
    w = doc["worst"]
    items = [
        ("method", doc["method"]),
        ("optimiser", f"{doc['optimizer']}, seed {doc['seed']}"),
        ("evaluations", f"{doc['evaluations']} of a budget of {doc['budget']}"),
        ("worst robustness", f"{_f(w['robustness'], 6)} ({w['binding']})"),
        ("worst case within Table 1", "yes" if w["within_bounds"] else "no"),
        ("worst case q_max", f"{_f(w['q_max_kpa'], 5)} kPa"),
        ("worst case seed", str(w["seed"])),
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
                    Cell(k),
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
            "Robustness of each evaluation "
            "and the lowest so far; below 0 a case is outside Table 1.",
        )
    )
    return [Section("falsify", "Falsification", blocks)]


def _sensitivity_sections(doc: dict[str, Any]) -> list[Section]:
    idx = doc["rank_index"]
    names = (
        ("mu_star", "mu", "sigma", "mu_star_conf")
        if doc["method"] == "morris"
        else ("S1", "ST", "S1_conf", "ST_conf")
    )
    blocks: list = [
        Paragraph(
            f"{doc['method']} indices of {doc['guidance_method']} over the "
            f"[campaign.dispersions] box, {doc['evaluations']} runs ({doc['n_failed']} failed), "
            f"one noise seed ({doc['seed']}); keys ranked by {idx}."
        )
    ]
    for name, per_key in doc["outputs"].items():
        ranked = sorted(per_key.items(), key=lambda kv: -np.nan_to_num(kv[1][idx], nan=-1e300))
        blocks.append(
            Table(
                f"Indices of {name}",
                ["key", *names],
                [[Cell(k), *(Cell(_f(v[n]), numeric=True) for n in names)] for k, v in ranked],
            )
        )
    for name, fig in sensitivity_figures(doc):
        blocks.append(Figure(f"Sensitivity of {name}", fig))
    return [Section("sensitivity", "Sensitivity", blocks)]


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
    try:
        body = {
            "margin": _margin_sections,
            "falsify": _falsify_sections,
            "sensitivity": _sensitivity_sections,
        }[kind](doc)
        title = f"{kind.capitalize()} study: {doc['scenario']['name']}"
        return Report(title, f"{doc.get('plant', '?')} plant", [_header(doc, path), *body])
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        what = f"missing key {exc}" if isinstance(exc, KeyError) else f"{exc}"
        raise ResultsError(
            f"{path / STUDY_FILES[kind]}: not a {kind} study document ({what})"
        ) from None
