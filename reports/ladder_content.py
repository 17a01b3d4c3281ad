"""The report of a fidelity ladder: ``ladder.json``, kind ``"ladder"`` (harness.studies.ladder).

It opens with the error budget: per method, a waterfall of each terminal error and of the q
margin along the steps (step 0's value, then each step's increment, ending at the scenario as
written), and a table of the same numbers; then the remove-one view; then the EKF's final
estimate of each deviation against the effective truth at each step (the estimate minus the
run's ``beta_error``; none where the run has no truth).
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
from reports.style import FIG_WIDTH_IN, NARROW_WIDTH_IN, figure_style, method_colour, mpl_text

__all__ = ["LADDER_FILE", "beta_figure", "ladder_report", "waterfall_figure"]

#: The ladder's document in its study directory.
LADDER_FILE = "ladder.json"

#: The waterfall panels: output, label.
WATERFALL = (
    ("dh_m", "terminal dh [m]"),
    ("dv_mps", "terminal dv [m/s]"),
    ("dgamma_deg", "terminal dgamma [deg]"),
    ("q_margin_kpa", "q margin: q_limit - q_max [kPa]"),
)
BETA_NAMES = ("drho", "dct", "dcl", "dcd")
_UP, _DOWN, _TOTAL = "#CC3311", "#0077BB", "#777777"


def _f(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def _num(x: Any) -> float:
    """A JSON number as a float; null (a NaN written to JSON) is NaN."""
    return float("nan") if x is None else float(x)


def _mean(step: dict[str, Any], method: str, name: str) -> float:
    s = step["stats"][method].get(name)
    return _num(s["mean"]) if s else float("nan")


def _std(step: dict[str, Any], method: str, name: str) -> float:
    s = step["stats"][method].get(name)
    return _num(s["std"]) if s else float("nan")


def _labels(doc: dict[str, Any]) -> list[str]:
    return [f"{s['step']} {s['name']}{' *' if s['no_change'] else ''}" for s in doc["steps"]]


def waterfall_figure(doc: dict[str, Any], method: str, narrow: bool = False) -> MplFigure:
    """Waterfall of the terminal errors and the q margin of `method` along the ladder.

    Per panel: a bar from 0 to step 0's mean, then a floating bar per step from the mean of
    the step before to its own (red: the value grew, blue: it fell; an empty slot where the
    step changes nothing), and a grey bar from 0 to the last step's mean: the scenario as
    written. Whiskers are one standard deviation over the seeds.
    """
    steps = doc["steps"]
    labels = _labels(doc)
    with figure_style():
        size = (NARROW_WIDTH_IN, 11.0) if narrow else (FIG_WIDTH_IN, 6.4)
        fig = MplFigure(figsize=size, layout="constrained")
        axes = fig.subplots(*((4, 1) if narrow else (2, 2))).ravel()
        for ax, (name, label) in zip(axes, WATERFALL, strict=True):
            means = np.array([_mean(s, method, name) for s in steps])
            stds = np.array([_std(s, method, name) for s in steps])
            x = np.arange(len(steps) + 1)
            prev = 0.0
            for i, m in enumerate(means):
                if not math.isfinite(m):
                    continue
                lo, height = (0.0, m) if i == 0 else (prev, m - prev)
                colour = _TOTAL if i == 0 else (_UP if height > 0 else _DOWN)
                if i == 0 or height != 0.0:
                    ax.bar(x[i], height, bottom=lo, color=colour, width=0.7)
                ax.errorbar(x[i], m, yerr=stds[i], color="k", lw=0.8, capsize=2)
                prev = m
            last = means[-1]
            if math.isfinite(last):
                ax.bar(x[-1], last, color=_TOTAL, width=0.7, hatch="//")
            ax.axhline(0.0, color="k", lw=0.6)
            ax.margins(y=0.08)
            ax.set_xticks(x, [mpl_text(t) for t in labels] + ["as written"], rotation=90)
            ax.set_ylabel(mpl_text(label))
        fig.suptitle(mpl_text(f"Error budget of {method}: {doc['scenario']['name']}"))
    return fig


def beta_figure(doc: dict[str, Any], method: str, narrow: bool = False) -> MplFigure:
    """The EKF's final estimate of each deviation against the effective truth, per step.

    Estimate: filled circles (the mean over the seeds) with the filter's own ±2σ (its mean
    final standard deviation) and, thick grey, one standard deviation over the seeds; truth:
    open squares (the estimate minus ``beta_error``; absent where the run has no truth);
    dashed lines: the estimate's clip ``+-beta_limit``.
    """
    steps = doc["steps"]
    labels = _labels(doc)
    clip = doc.get("beta_limit")
    x = np.arange(len(steps))
    with figure_style():
        size = (NARROW_WIDTH_IN, 10.5) if narrow else (FIG_WIDTH_IN, 6.0)
        fig = MplFigure(figsize=size, layout="constrained")
        axes = fig.subplots(*((4, 1) if narrow else (2, 2)), sharex=True).ravel()
        for ax, name in zip(axes, BETA_NAMES, strict=True):
            est = np.array([_mean(s, method, f"beta_estimate.{name}") for s in steps])
            est_sd = np.array([_std(s, method, f"beta_estimate.{name}") for s in steps])
            sigma = np.array([_mean(s, method, f"beta_std.{name}") for s in steps])
            truth = np.array([_mean(s, method, f"beta_truth.{name}") for s in steps])
            colour = method_colour(method)
            ax.errorbar(
                x,
                est,
                yerr=2.0 * sigma,
                fmt="o",
                color=colour,
                capsize=3,
                label="EKF estimate ±2σ (filter)",
            )
            ax.errorbar(
                x,
                est,
                yerr=est_sd,
                fmt="none",
                color="k",
                lw=2.5,
                alpha=0.5,
                label="spread over seeds (1 std)",
            )
            ax.plot(x, truth, "s", mfc="none", color="k", label="effective truth")
            if clip:
                for c in (clip, -clip):
                    ax.axhline(c, color="0.4", ls="--", lw=0.8)
            ax.set_title(mpl_text(name))
            ax.set_xticks(x, [mpl_text(t) for t in labels], rotation=90)
        axes[0].legend(loc="best")
        fig.suptitle(mpl_text(f"EKF estimate against the effective truth: {method}, final time"))
    return fig


def _budget_table(doc: dict[str, Any], method: str) -> Table:
    n = len(doc["seeds"])
    cols = ["step", "dh_m", "Δ dh", "dv_mps", "Δ dv", "dgamma_deg", "Δ dgamma"]
    cols += ["q_max_kpa", "Δ q_max", "robustness", "Δ rob.", "failed"]
    rows = []
    prev = None
    for s in doc["steps"]:

        def val(name: str, digits: int, s=s) -> Cell:
            text = _f(_mean(s, method, name), digits)
            if n > 1:
                text += f" ± {_f(_std(s, method, name), digits)}"
            return Cell(text, numeric=True)

        def inc(name: str, digits: int, s=s, prev=prev) -> Cell:
            if prev is None:
                return Cell("", numeric=True)
            return Cell(
                _f(_mean(s, method, name) - _mean(prev, method, name), digits), numeric=True
            )

        st = s["stats"][method]
        rows.append(
            [
                Cell(f"{s['step']} {s['name']}{' *' if s['no_change'] else ''}"),
                val("dh_m", 2),
                inc("dh_m", 2),
                val("dv_mps", 3),
                inc("dv_mps", 3),
                val("dgamma_deg", 4),
                inc("dgamma_deg", 4),
                val("q_max_kpa", 2),
                inc("q_max_kpa", 2),
                val("robustness", 3),
                inc("robustness", 3),
                Cell(str(st.get("n_failed", 0)), "fail" if st.get("n_failed") else None, True),
            ]
        )
        prev = s
    note = (
        f"Means over {n} noise seed(s) ({', '.join(str(x) for x in doc['seeds'])})"
        + (", ± one standard deviation" if n > 1 else "")
        + ", over the finished runs. Δ: the increment from the step before (the error budget); "
        "* no change (the scenario sets nothing of the group). " + doc.get("order_note", "")
    )
    return Table(f"Error budget of {method}", cols, rows, note)


def _steps_table(doc: dict[str, Any]) -> Table:
    rows = []
    for s in doc["steps"]:
        added = ", ".join(k.split(".", 1)[1] for k in s["added"])
        rows.append(
            [
                Cell(f"{s['step']} {s['name']}"),
                Cell(s["plant"]),
                Cell(s.get("adds", "")),
                Cell("no change" if s["no_change"] else added or "—"),
            ]
        )
    return Table(
        "The steps",
        ["step", "plant", "adds", "keys the scenario sets (no change: none)"],
        rows,
        "Each step flies the scenario with the keys of the later steps at their floor (schema "
        "default; point mass, GHAME3 polar and a fixed sphere for the plant's type, deck and "
        "Earth); the last step is the scenario as written.",
    )


def _remove_one_table(doc: dict[str, Any], method: str) -> Table:
    cols = ["group out", "dh_m", "dv_mps", "dgamma_deg", "q_max_kpa", "robustness"]
    cols += ["cost |dh|", "cost |dv|", "cost |dgamma|", "cost q_max", "cost rob."]
    rows = []
    for g in doc["remove_one"]:
        st, c = g["stats"][method], g["cost"][method]
        rows.append(
            [
                Cell(g["group"]),
                Cell(_f(_num(st["dh_m"]["mean"]), 2), numeric=True),
                Cell(_f(_num(st["dv_mps"]["mean"]), 3), numeric=True),
                Cell(_f(_num(st["dgamma_deg"]["mean"]), 4), numeric=True),
                Cell(_f(_num(st["q_max_kpa"]["mean"]), 2), numeric=True),
                Cell(_f(_num(st["robustness"]["mean"]), 3), numeric=True),
                Cell(_f(_num(c["abs_dh_m"]), 2), numeric=True),
                Cell(_f(_num(c["abs_dv_mps"]), 3), numeric=True),
                Cell(_f(_num(c["abs_dgamma_deg"]), 4), numeric=True),
                Cell(_f(_num(c["q_max_kpa"]), 2), numeric=True),
                Cell(_f(_num(c["robustness"]), 3), numeric=True),
            ]
        )
    return Table(
        f"Remove-one view of {method}",
        cols,
        rows,
        "The full scenario with one group back at its floor; cost = full - without the group "
        "(of the absolute terminal errors, q_max and robustness): the group's cost given all "
        "the others.",
    )


def _beta_table(doc: dict[str, Any], method: str) -> Table:
    cols = ["step", "beta_truth", "verdict", *(f"{n}: est. / truth (clipped)" for n in BETA_NAMES)]
    clip = doc.get("beta_limit")
    rows = []
    for s in doc["steps"]:
        mine = [r for r in s["runs"] if r["method"] == method]
        kinds = sorted({str(r.get("beta_truth")) for r in mine})
        verdicts = sorted({str(r.get("verdict")) for r in mine})
        row = [Cell(f"{s['step']} {s['name']}"), Cell(", ".join(kinds)), Cell(", ".join(verdicts))]
        for name in BETA_NAMES:
            est = _mean(s, method, f"beta_estimate.{name}")
            truth = _mean(s, method, f"beta_truth.{name}")
            clipped = _mean(s, method, f"beta_clipped_steps.{name}")
            at_clip = clip is not None and math.isfinite(est) and abs(est) >= clip - 1e-9
            text = f"{_f(est, 3)} / {_f(truth, 3)} ({_f(clipped, 1)})"
            row.append(Cell(text, "fail" if at_clip else None, True))
        rows.append(row)
    return Table(
        f"EKF estimate against the effective truth: {method}",
        cols,
        rows,
        "Final-time means over the seeds; truth = estimate - beta_error (n/a where the run "
        "has no truth); clipped: mean number of guidance steps the estimate sat at its clip "
        f"+-{_f(clip, 2)}. Red: the mean final estimate is at the clip.",
    )


def ladder_report(dirs: Sequence[str | Path]) -> Report | None:
    """The report of one ladder directory; None if `dirs` is not one ladder directory.

    Raises
    ------
    ResultsError
        A ladder directory given with others, or an unreadable ``ladder.json``.
    """
    hits = [Path(d) for d in dirs if (Path(d) / LADDER_FILE).is_file()]
    if not hits:
        return None
    if len(dirs) != 1:
        raise ResultsError(f"{hits[0]}: a ladder directory; report it alone (`harness report DIR`)")
    path = hits[0] / LADDER_FILE
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{path}: not a readable ladder document: {exc}") from None
    if not isinstance(doc, dict) or doc.get("kind") != "ladder":
        raise ResultsError(f"{path}: not a ladder document (kind {doc.get('kind')!r})")
    methods = doc["methods"]
    b = doc.get("bounds", {})
    header = Section(
        "header",
        "Study",
        [
            Facts(
                "Fidelity ladder",
                [
                    ("scenario", f"{doc['scenario']['name']} ({doc['scenario']['path']})"),
                    ("methods", ", ".join(methods)),
                    ("noise seeds", ", ".join(str(s) for s in doc["seeds"])),
                    ("runs", f"{doc['evaluations']} ({doc['n_failed']} failed)"),
                    (
                        "Table 1 bounds",
                        f"|dh| <= {b.get('dh_m')} m, |dv| <= {b.get('dv_mps')} m/s, "
                        f"|dgamma| <= {b.get('dgamma_deg')} deg, q <= {b.get('q_max_kpa')} kPa",
                    ),
                    ("study directory", str(hits[0])),
                ],
            )
        ],
    )
    budget: list = []
    for m in methods:
        budget.append(
            Figure(
                f"Error budget of {m}",
                waterfall_figure(doc, m),
                "Step 0's value, each step's increment (red up, blue down; * no change), "
                "the scenario as written (hatched). Whiskers: one standard deviation over "
                "the seeds.",
                make_narrow=lambda m=m: waterfall_figure(doc, m, narrow=True),
            )
        )
        budget.append(_budget_table(doc, m))
    budget.append(_steps_table(doc))
    sections = [Section("budget", "Error budget along the ladder", budget)]
    if doc.get("remove_one"):
        sections.append(
            Section(
                "remove_one",
                "Remove-one view",
                [Paragraph(doc.get("order_note", ""))]
                + [_remove_one_table(doc, m) for m in methods],
            )
        )
    beta: list = []
    for m in methods:
        beta.append(
            Figure(
                f"EKF estimate against the effective truth: {m}",
                beta_figure(doc, m),
                "Final-time EKF estimate (one standard deviation over the seeds) and the "
                "effective truth at each step; dashed: the clip.",
                make_narrow=lambda m=m: beta_figure(doc, m, narrow=True),
            )
        )
        beta.append(_beta_table(doc, m))
    sections.append(Section("beta", "EKF estimate against the effective truth", beta))
    title = f"Fidelity ladder: {doc['scenario']['name']}"
    return Report(title, f"{', '.join(methods)}; {len(doc['seeds'])} seed(s)", [header, *sections])
