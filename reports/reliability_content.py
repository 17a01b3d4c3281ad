"""The report of a reliability study: ``reliability.json``, kind ``"reliability"``.

It shows the estimate (P(fail), CoV, confidence interval, evaluations), the level-by-level
convergence (subset simulation: each level's threshold and P(g < threshold) with its interval;
importance sampling: each iteration's lowest limit-state values), the failure region in the two
most important inputs (every evaluated point, failures marked), the inputs and their
importance, and the failing cases with their runnable scenarios.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure as MplFigure

from harness.errors import ResultsError
from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.style import FIG_WIDTH_IN, NARROW_WIDTH_IN, figure_style

__all__ = ["RELIABILITY_FILE", "convergence_figure", "region_figure", "reliability_report"]

#: The study's document in its directory (harness.studies.reliability.RELIABILITY_FILE).
RELIABILITY_FILE = "reliability.json"
_FAIL, _PASS, _LINE = "#CC3311", "#0077BB", "#444444"
#: Most failing cases listed in the report's table.
MAX_ROWS = 25


def _g(x: Any, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


def _interval(p: float, cov: float, level: float) -> tuple[float, float]:
    if p <= 0 or not math.isfinite(cov):
        return (0.0, math.inf)
    z = statistics.NormalDist().inv_cdf(0.5 * (1.0 + level))
    s = math.sqrt(math.log1p(cov * cov))
    return (p * math.exp(-z * s), p * math.exp(z * s))


def convergence_figure(doc: dict[str, Any], narrow: bool = False) -> MplFigure:
    """Level by level: the thresholds (to 0) and P(g < threshold) with its interval.

    Subset simulation: one point per level. Importance sampling: per iteration (batch of
    ``samples_per_level``), the least and the 10 % quantile of the limit-state values.
    """
    s = doc["samples"]
    g = np.asarray(s["g"], dtype=float)
    level = np.asarray(s["level"], dtype=int)
    with figure_style():
        size = (NARROW_WIDTH_IN, 6.4) if narrow else (FIG_WIDTH_IN, 3.4)
        fig = MplFigure(figsize=size, layout="constrained")
        ax1, ax2 = fig.subplots(*((2, 1) if narrow else (1, 2)))
        levels = doc.get("levels") or []
        if levels:
            k = np.arange(len(levels))
            thr = [lv["threshold"] for lv in levels]
            p = np.array([lv["probability"] for lv in levels])
            ci = [
                _interval(lv["probability"], lv["coefficient_of_variation"], 0.95) for lv in levels
            ]
            ax1.plot(k, thr, "o-", color=_LINE)
            ax1.set_xlabel("level")
            ax1.set_ylabel("threshold (limit-state value)")
            lo = p - np.array([c[0] for c in ci])
            hi = (
                np.array([c[1] if math.isfinite(c[1]) else v for c, v in zip(ci, p, strict=True)])
                - p
            )
            ax2.errorbar(k, p, yerr=[lo, hi], fmt="o-", color=_LINE, capsize=3)
            ax2.set_yscale("log")
            ax2.set_xlabel("level")
            ax2.set_ylabel("P(g < threshold), 95 % interval")
        else:
            it = np.unique(level)
            least = [g[level == i].min() for i in it]
            q10 = [np.quantile(g[level == i], 0.1) for i in it]
            ax1.plot(it, least, "o-", color=_FAIL, label="least")
            ax1.plot(it, q10, "s--", color=_LINE, label="10 % quantile")
            ax1.set_xlabel("iteration")
            ax1.set_ylabel("limit-state value")
            ax1.legend(fontsize=7)
            ax2.hist(g, bins=40, color=_PASS)
            ax2.set_xlabel("limit-state value (all evaluations)")
            ax2.set_ylabel("count")
            if doc.get("probability") is not None:
                ax2.set_title(f"P(fail) = {doc['probability']:.3g}", fontsize=8)
        from matplotlib.ticker import MaxNLocator

        ax1.axhline(0.0, color=_FAIL, lw=0.8, ls=":")
        ax1.xaxis.set_major_locator(MaxNLocator(integer=True))
        if levels:
            ax2.xaxis.set_major_locator(MaxNLocator(integer=True))
        fig.suptitle(f"Convergence: {doc['method']} ({doc.get('algorithm') or 'n/a'})", fontsize=9)
    return fig


def _top_two(doc: dict[str, Any]) -> list[int]:
    imp = [e.get("importance") for e in doc["inputs"]]
    score = [v if isinstance(v, int | float) and math.isfinite(v) else -1.0 for v in imp]
    order = sorted(range(len(score)), key=lambda j: -score[j])
    return order[:2]


def region_figure(doc: dict[str, Any], narrow: bool = False) -> MplFigure:
    """Every evaluated point in the two most important inputs, coloured by its level.

    Failures (limit-state value < 0) are red crosses; a single input is drawn against the
    limit-state value.
    """
    s = doc["samples"]
    x = np.asarray(s["x"], dtype=float).reshape(len(s["g"]), len(s["keys"]))
    g = np.asarray(s["g"], dtype=float)
    level = np.asarray(s["level"], dtype=float)
    cols = _top_two(doc)
    keys = s["keys"]
    with figure_style():
        size = (NARROW_WIDTH_IN, 4.0) if narrow else (FIG_WIDTH_IN * 0.7, 4.0)
        fig = MplFigure(figsize=size, layout="constrained")
        ax = fig.subplots()
        fail = g < 0.0
        xa = x[:, cols[0]]
        ya = x[:, cols[1]] if len(cols) > 1 else g
        sc = ax.scatter(xa[~fail], ya[~fail], c=level[~fail], s=6, cmap="viridis", alpha=0.7, lw=0)
        ax.scatter(xa[fail], ya[fail], marker="x", s=14, color=_FAIL, label="fails", lw=0.8)
        ax.set_xlabel(keys[cols[0]])
        ax.set_ylabel(keys[cols[1]] if len(cols) > 1 else "limit-state value")
        if len(cols) == 1:
            ax.axhline(0.0, color=_FAIL, lw=0.8, ls=":")
        if (~fail).any():
            fig.colorbar(sc, ax=ax, label="level" if doc.get("levels") else "iteration")
        if fail.any():
            ax.legend(fontsize=7, loc="best")
        fig.suptitle("Failure region in the two most important inputs", fontsize=9)
    return fig


def _read(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{path}: not a readable reliability document: {exc}") from None
    if not isinstance(doc, dict) or doc.get("kind") != "reliability":
        kind = doc.get("kind") if isinstance(doc, dict) else None
        raise ResultsError(f"{path}: not a reliability document (kind {kind!r})")
    return doc


def reliability_report(dirs: Sequence[str | Path]) -> Report | None:
    """The report of one reliability directory; None if `dirs` is not one.

    Raises
    ------
    ResultsError
        A reliability directory given with others, or an unreadable ``reliability.json``.
    """
    hits = [Path(d) for d in dirs if (Path(d) / RELIABILITY_FILE).is_file()]
    if not hits:
        return None
    if len(dirs) != 1:
        raise ResultsError(
            f"{hits[0]}: a reliability study directory; report it alone (`harness report DIR`)"
        )
    doc = _read(hits[0] / RELIABILITY_FILE)
    if doc["status"] == "ok":
        lo, hi = doc["confidence_interval"]
        estimate = (
            f"{_g(doc['probability'])} (CoV {_g(doc['coefficient_of_variation'], 3)}; "
            f"{100 * doc['confidence_level']:.0f} % interval [{_g(lo, 3)}, {_g(hi, 3)}])"
        )
    else:
        estimate = f"none: {doc['message']}"
    header = Section(
        "header",
        "Study",
        [
            Facts(
                "Reliability study",
                [
                    ("scenario", f"{doc['scenario']['name']} ({doc['scenario']['path']})"),
                    ("law under test", doc["law"]),
                    ("estimator", f"{doc['method']}: {doc.get('algorithm') or 'n/a'}"),
                    ("P(fail)", estimate),
                    ("evaluations", f"{doc['evaluations']} of a budget of {doc['budget']}"),
                    (
                        "failing evaluations",
                        f"{doc['n_failing']} ({doc['n_failed_runs']} runs failed to fly)",
                    ),
                    ("requirement set", ", ".join(doc["requirements"]["ids"])),
                    ("fail when", f"{doc['requirements']['rule']} < 0"),
                    ("seed", str(doc["seed"])),
                    ("study directory", str(hits[0])),
                ],
            )
        ],
    )
    conv: list = [
        Figure(
            "Level-by-level convergence",
            convergence_figure(doc),
            "Subset simulation: each level's threshold, down to 0 (the failure threshold), and "
            "the estimate of P(g < threshold) with its 95 % interval (lognormal, from the "
            "level's coefficient of variation). Importance sampling: each iteration's least "
            "and 10 % quantile limit-state value.",
            make_narrow=lambda: convergence_figure(doc, narrow=True),
        )
    ]
    if doc.get("levels"):
        conv.append(
            Table(
                "Levels",
                ["level", "threshold", "conditional P", "P(g < threshold)", "CoV"],
                [
                    [
                        Cell(str(k), numeric=True),
                        Cell(_g(lv["threshold"]), numeric=True),
                        Cell(_g(lv["conditional_probability"]), numeric=True),
                        Cell(_g(lv["probability"]), numeric=True),
                        Cell(_g(lv["coefficient_of_variation"], 3), numeric=True),
                    ]
                    for k, lv in enumerate(doc["levels"])
                ],
            )
        )
    if doc.get("proposal"):
        conv.append(
            Paragraph(f"Final proposal (standard space): {_proposal_text(doc['proposal'])}")
        )
    region: list = [
        Figure(
            "Failure region",
            region_figure(doc),
            "Every evaluated point in the two inputs of largest importance (the squared "
            "standard-space mean of the failing points, normalised), coloured by level or "
            "iteration; failures are red crosses.",
            make_narrow=lambda: region_figure(doc, narrow=True),
        ),
        Table(
            "Inputs",
            ["key", "distribution", "importance", "truncated to", "mass cut off"],
            [
                [
                    Cell(e["key"]),
                    Cell(_dist_text(e)),
                    Cell(_g(e.get("importance"), 3), numeric=True),
                    Cell(str(e["truncated_to"]) if e["truncated_to"] else "-"),
                    Cell(_g(e["truncated_mass"], 3), numeric=True),
                ]
                for e in doc["inputs"]
            ],
        ),
    ]
    keys = doc["samples"]["keys"]
    failing = doc["failing"][:MAX_ROWS]
    cases = Table(
        f"Failing cases (the {len(failing)} worst of {doc['n_failing']})",
        ["evaluation", "value", "binding", *keys, "reason", "scenario"],
        [
            [
                Cell(str(c["evaluation"]), numeric=True),
                Cell(_g(c["robustness"]), status="fail", numeric=True),
                Cell(c["binding"]),
                *[Cell(_g(c["values"][k]), numeric=True) for k in keys],
                Cell(c["reason"]),
                Cell(c["file"] or "-"),
            ]
            for c in failing
        ],
        note="Each scenario file flies its case again with `harness run`.",
    )
    sections = [
        header,
        Section("convergence", "Convergence", conv),
        Section("region", "Failure region", region),
        Section("failing", "Failing cases", [cases]),
    ]
    title = f"Reliability: {doc['scenario']['name']}"
    return Report(title, f"{doc['law']}; {doc['method']}; P(fail) {estimate}", sections)


def _dist_text(e: dict[str, Any]) -> str:
    params = {k: v for k, v in e.items() if k in ("mean", "std", "low", "high")}
    return f"{e['dist']}(" + ", ".join(f"{k} {_g(v)}" for k, v in params.items()) + ")"


def _proposal_text(p: dict[str, Any]) -> str:
    if p.get("kind") == "normal":
        m = ", ".join(_g(v, 3) for v in p["mean_u"])
        s = ", ".join(_g(v, 3) for v in p["std_u"])
        return f"normal, mean_u [{m}], std_u [{s}]"
    if p.get("kind") == "gaussian_kernel_mixture":
        return (
            f"Gaussian kernel mixture of {len(p['weights'])} kernels, bandwidth_u "
            f"[{', '.join(_g(v, 3) for v in p['bandwidth_u'])}]"
        )
    return str(p.get("kind"))
