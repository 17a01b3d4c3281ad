"""The campaign figures, in the style of the paper's Figs. 3-5.

Terminal-deviation scatters, distributions over all cases, driver scatters, and the worst and
failed cases' histories.

Figures are created inside :func:`reports.style.figure_style`; the shared layout helpers live
in :mod:`reports.figures`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import MaxNLocator

from reports.figures import (
    TRACKED,
    bound_handle,
    figure_legend,
    legend_columns,
    methods_of,
    panel_grid,
    stacked_panels,
    width,
)
from reports.load import CampaignResults
from reports.scales import under_test
from reports.style import (
    BOUND_STYLE,
    REFERENCE_STYLE,
    method_colour,
    method_linestyle,
    mpl_text,
    result_linestyle,
    result_marker,
    shade_outside,
)

__all__ = [
    "MAX_CASE_HISTORIES",
    "campaign_distributions",
    "campaign_drivers",
    "campaign_robustness",
    "campaign_scatter",
    "case_histories",
]


# --------------------------------------------------------------------------------------------
# Campaigns
# --------------------------------------------------------------------------------------------

#: Terminal deviations of a campaign: results column, bound key, axis label.
TERMINAL = (
    ("terminal.dh_m", "dh_m", r"$\Delta h$ (m)"),
    ("terminal.dv_mps", "dv_mps", r"$\Delta V$ (m/s)"),
    ("terminal.dgamma_deg", "dgamma_deg", r"$\Delta\gamma$ (deg)"),
)


#: Above this many markers a scatter of the cases is drawn as a bitmap inside the SVG, so a
#: figure's size stops growing with the cases (failed cases stay vector marks, one by one).
RASTER_ABOVE = 2000
#: Above this many finished cases a panel of one law's cases is a density (a hexbin of log
#: counts) instead of one marker a case; the failed cases (the gate's FAIL) and the worst cases are
#: still drawn one by one on top. Where several series share a panel (a comparison, the 3-D
#: view) a seeded random :data:`SHOWN_CASES` of each is drawn instead, and the caption says so.
DENSITY_ABOVE = 5000
SHOWN_CASES = 3000
#: Failed cases drawn as vector marks; beyond this many they join the bitmap.
MAX_VECTOR_MARKS = 400
#: An ECDF of more cases is drawn through this many evenly spaced quantiles plus its
#: :data:`ECDF_TAIL` extreme cases at each end, exactly: the same curve at any resolution a
#: page has, at a fixed size.
ECDF_POINTS = 1500
ECDF_TAIL = 300


def dense(n: int) -> bool:
    """Whether a scatter of `n` case markers is rasterised (:data:`RASTER_ABOVE`)."""
    return n > RASTER_ABOVE


def as_density(n: int) -> bool:
    """Whether a panel of `n` cases of one law is drawn as a density (:data:`DENSITY_ABOVE`)."""
    return n > DENSITY_ABOVE


def shown(rows: pd.DataFrame, keep: int = SHOWN_CASES) -> pd.DataFrame:
    """A seeded random `keep` of `rows` (all of them when there are fewer), in case order."""
    if len(rows) <= keep:
        return rows
    pick = np.random.default_rng(0).choice(len(rows), size=keep, replace=False)
    return rows.iloc[np.sort(pick)]


def thin_ecdf(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices of a step ECDF worth drawing.

    All of a small one; of a large one the :data:`ECDF_TAIL` cases at each end and
    :data:`ECDF_POINTS` evenly spaced ones between.
    """
    n = len(x)
    if n <= ECDF_POINTS + 2 * ECDF_TAIL:
        return x, y
    keep = np.unique(
        np.concatenate(
            [
                np.arange(ECDF_TAIL),
                np.linspace(ECDF_TAIL, n - ECDF_TAIL - 1, ECDF_POINTS).astype(int),
                np.arange(n - ECDF_TAIL, n),
            ]
        )
    )
    return x[keep], y[keep]


def density_map(colour: str) -> LinearSegmentedColormap:
    """Light to `colour`: the counts of a hexbin in a law's own colour."""
    return LinearSegmentedColormap.from_list(f"density {colour}", ["#F2F2F2", colour])


def hexbin_cases(ax: Axes, x, y, colour: str, gridsize: int = 45) -> None:
    """A density of the cases (log counts, empty cells left blank), as a bitmap in the SVG."""
    ax.hexbin(
        np.asarray(x, dtype=float),
        np.asarray(y, dtype=float),
        gridsize=gridsize,
        bins="log",
        mincnt=1,
        cmap=density_map(colour),
        linewidths=0.3,  # each hexagon's own colour: no seams between them
        edgecolors="face",
        rasterized=True,
    )


def failed_rows(res: CampaignResults, method: str, rows: pd.DataFrame) -> pd.DataFrame:
    """The rows among `rows` (a subset of ``res.method_rows(method)``) the gate judges FAIL.

    The gate's own verdicts (:meth:`CampaignResults.verdicts`): a case outside Table 1's
    box or q limit, and one that broke another fail-severity requirement inside it.
    """
    judged = res.method_rows(method)
    fail = pd.Series(np.asarray(res.verdicts(method)) == "FAIL", index=judged.index)
    return rows[fail.loc[rows.index].to_numpy()]


def worst_rows(res: CampaignResults, method: str, rows: pd.DataFrame) -> pd.DataFrame:
    """The rows of the summary's worst case of each quantity (``worst_case_id``)."""
    stats = res.summary.get("methods", {}).get(method, {})
    ids = stats.get("worst_case_id", {}) if isinstance(stats, dict) else {}
    wanted = {int(v) for v in (ids or {}).values() if isinstance(v, int | float)}
    return rows[rows["case_id"].isin(wanted)] if wanted and "case_id" in rows else rows.iloc[:0]


#: The edge colour of a failed case drawn over a density.
FAILED_COLOUR = "#C62828"
#: How a case drawn one by one over a density looks: failed; the worst of a quantity.
FAILED_MARK = {"s": 14, "facecolors": "none", "edgecolors": FAILED_COLOUR, "lw": 0.9}
WORST_MARK = {"s": 46, "marker": "*", "color": "black", "lw": 0}


def mark_cases(
    ax: Axes, failed: pd.DataFrame, worst: pd.DataFrame, columns: Sequence[str], **kw
) -> None:
    """Draw the failed cases and the worst cases one by one over a density.

    `columns` name the axes' values (two, or three on a 3-D axes); `kw` may carry
    ``transform_y`` (applied to the second column's values, e.g. ``np.abs``), the rest goes
    to ``scatter``.
    """
    ty = kw.pop("transform_y", None) or (lambda v: v)
    for z, (rows, style) in enumerate(((failed, FAILED_MARK), (worst, WORST_MARK)), start=4):
        if len(rows):
            values = [rows[c].to_numpy(dtype=float) for c in columns]
            values[1] = ty(values[1])
            ax.scatter(*values, rasterized=len(rows) > MAX_VECTOR_MARKS, zorder=z, **style, **kw)


def density_handles(n_shown: int, n: int, failed: int) -> list[Line2D]:
    """Legend entries of a density view: what the colour, the rings and the stars are."""
    handles = [
        Line2D([], [], ls="", marker="h", ms=8, color="0.55", label=f"density of {n} cases (log)")
    ]
    if n_shown < n:
        handles[0].set_label(f"density of {n} cases (log); 3-D view: a random {n_shown}")
    if failed:
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                mfc="none",
                mec=FAILED_COLOUR,
                label=f"failed, the gate's FAIL ({failed}), each case",
            )  # fmt: skip
        )
    handles.append(Line2D([], [], ls="", marker="*", ms=9, color="black", label="worst case"))
    return handles


def _ok_rows(res: CampaignResults, method: str) -> pd.DataFrame:
    rows = res.method_rows(method)
    rows = rows[rows["status"] == "ok"] if "status" in rows else rows
    cols = [c for c, _, _ in TERMINAL if c in rows]
    return rows.dropna(subset=cols) if cols else rows.iloc[:0]


def campaign_scatter(
    results: Sequence[CampaignResults], method: str, narrow: bool = False
) -> Figure | None:
    """Terminal deviations of `method` over every case (Figs. 3-5).

    A 3-D scatter, its three projections and the tolerance box. Axes are zoomed to the data;
    the box's half-widths are written in each panel when it lies beyond the view.
    """
    data = [(i, _ok_rows(r, method)) for i, r in enumerate(results)]
    data = [(i, d) for i, d in data if len(d) and all(c in d for c, _, _ in TERMINAL)]
    if not data:
        return None
    b = results[0].summary["bounds"]
    half = [b[k] for _, k, _ in TERMINAL]
    span = []
    for j, (col, _, _) in enumerate(TERMINAL):
        m = max(float(np.abs(d[col]).max()) for _, d in data)
        span.append(1.15 * m if m > 0 else 0.1 * half[j])
    rows, cols = (4, 1) if narrow else (2, 2)
    fig = Figure(figsize=(width(narrow), 13.0 if narrow else 8.0), layout="constrained")
    fig.suptitle(mpl_text(f"Terminal deviations over the cases: {method}"), wrap=True)
    ax3 = fig.add_subplot(rows, cols, 1, projection="3d")
    colour = method_colour(method)
    # many cases of one result: a density, with the failed cases and the worst ones on top
    density = len(data) == 1 and as_density(len(data[0][1]))
    marks = [
        (failed_rows(results[i], method, d), worst_rows(results[i], method, d)) for i, d in data
    ]
    big = any(as_density(len(d)) for _, d in data)
    for (i, d), (out, worst) in zip(data, marks, strict=True):
        d = shown(d) if big else d
        ax3.scatter(
            *(d[c] for c, _, _ in TERMINAL),
            s=7,
            color=colour,
            marker=result_marker(i),
            depthshade=False,
            alpha=0.75,
            rasterized=dense(len(d)),
        )
        if big:
            mark_cases(ax3, out, worst, [c for c, _, _ in TERMINAL], depthshade=False)
    lims = [(-s, s) for s in span]
    _box3d(ax3, half, lims)
    for setter, (lo, hi) in zip((ax3.set_xlim, ax3.set_ylim, ax3.set_zlim), lims, strict=True):
        setter(lo, hi)
    # The 3-D view shows the shape; its numbers are read in the projections (3-D tick labels
    # collide with the axis labels at any size a page or a phone allows).
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=3, symmetric=True))
        axis.set_ticklabels([])
    ax3.set_xlabel(TERMINAL[0][2], labelpad=-10)
    ax3.set_ylabel(TERMINAL[1][2], labelpad=-10)
    ax3.set_zlabel(TERMINAL[2][2], labelpad=-10)
    ax3.set_title("3-D view (values in the projections)", fontsize=9)
    ax3.set_box_aspect(None, zoom=0.78)
    for slot, (a, c) in zip((2, 3, 4), ((0, 1), (0, 2), (1, 2)), strict=True):
        ax = fig.add_subplot(rows, cols, slot)
        ax.add_patch(
            Rectangle(
                (-half[a], -half[c]),
                2 * half[a],
                2 * half[c],
                fill=True,
                facecolor="#4DAF4A",
                alpha=0.10,
                edgecolor="#2E7D32",
                lw=1.2,
            )
        )
        for (i, d), (out, worst) in zip(data, marks, strict=True):
            xa, ya = TERMINAL[a][0], TERMINAL[c][0]
            if density:
                hexbin_cases(ax, d[xa], d[ya], colour)
            else:
                d = shown(d) if big else d
                ax.scatter(
                    d[xa],
                    d[ya],
                    s=8,
                    color=colour,
                    marker=result_marker(i),
                    alpha=0.75,
                    lw=0,
                    rasterized=dense(len(d)),
                )
            if big:
                mark_cases(ax, out, worst, (xa, ya))
        ax.set_xlim(-span[a], span[a])
        ax.set_ylim(-span[c], span[c])
        ax.set_xlabel(TERMINAL[a][2])
        ax.set_ylabel(TERMINAL[c][2])
        beyond = [k for k in (a, c) if span[k] < half[k]]
        if beyond:
            ax.text(
                0.02,
                0.97,
                "tolerance box beyond view\n("
                + ", ".join(f"{TERMINAL[k][2]} ±{half[k]:g}" for k in beyond)
                + ")",
                transform=ax.transAxes,
                va="top",
                fontsize=7.5,
                color="#2E7D32",
            )
    handles = [
        Patch(facecolor="#4DAF4A", alpha=0.25, edgecolor="#2E7D32", label="tolerance box (Table 1)")
    ]
    if len(results) > 1:
        handles = [
            Line2D([], [], ls="", marker=result_marker(i), color=colour, label=mpl_text(r.label))
            for i, r in enumerate(results)
        ] + handles
    n = sum(len(d) for _, d in data)
    total = sum(len(r.method_rows(method)) for r in results)
    if big:
        n_out = sum(len(out) for out, _ in marks)
        n_shown = sum(min(len(d), SHOWN_CASES) for _, d in data)
        if density:
            handles = density_handles(n_shown, n, n_out) + handles
        else:
            handles += density_handles(n_shown, n, n_out)[1:]
            handles.append(
                Line2D([], [], ls="", label=f"a random {SHOWN_CASES} of each result's cases")
            )
    handles.insert(
        0,
        Line2D(
            [],
            [],
            ls="",
            marker="o",
            color=colour,
            label=f"{method}: {n} of {total} cases finished",
        ),
    )
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=legend_columns(fig, len(handles), [h.get_label() for h in handles]),
    )
    return fig


def _box3d(ax, half: list[float], lims: list[tuple[float, float]]) -> None:
    """The edges of the tolerance box, clipped to the view."""
    clip = [(max(-h, lo), min(h, hi)) for h, (lo, hi) in zip(half, lims, strict=True)]
    corners = np.array([[x, y, z] for x in clip[0] for y in clip[1] for z in clip[2]])
    for p in range(8):
        for q in range(p + 1, 8):
            if np.count_nonzero(corners[p] != corners[q]) == 1:
                ax.plot(*zip(corners[p], corners[q], strict=True), color="#2E7D32", lw=0.9)


def _ecdf(values: np.ndarray, total: int) -> tuple[np.ndarray, np.ndarray]:
    """ECDF of the finished cases' `values` over all `total` cases.

    A failed case never reaches any bound, so the curve stops at the finished fraction.
    """
    x = np.sort(values)
    return x, np.arange(1, len(x) + 1) / max(total, len(x), 1)


#: Campaign quantities judged against a bound: results column, bound key, axis label, |.|?
JUDGED = (
    ("terminal.dh_m", "dh_m", r"$|\Delta h|$ (m)", True),
    ("terminal.dv_mps", "dv_mps", r"$|\Delta V|$ (m/s)", True),
    ("terminal.dgamma_deg", "dgamma_deg", r"$|\Delta\gamma|$ (deg)", True),
    ("q_max_kpa", "q_max_kpa", r"$q_\max$ (kPa)", False),
)


def campaign_distributions(
    results: Sequence[CampaignResults], narrow: bool = False
) -> Figure | None:
    """ECDFs over all cases of |terminal deviation| (log scale) and of q_max, per method.

    The bounds are shaded; failed cases keep each curve below 1.
    """
    methods = methods_of(results)
    if not any(len(_ok_rows(r, m)) for r in results for m in methods):
        return None
    b = results[0].summary["bounds"]
    fig, axes = panel_grid(4, "Distribution over all cases: empirical CDFs", narrow, 3.5)
    for ax, (col, key, xlabel, log) in zip(axes, JUDGED, strict=True):
        bound = b[key]
        for i, res in enumerate(results):
            for method in methods:
                rows = _ok_rows(res, method)
                if col not in rows or not len(rows):
                    continue
                v = rows[col].to_numpy(dtype=float)
                x, y = thin_ecdf(*_ecdf(np.abs(v) if log else v, len(res.method_rows(method))))
                if log:
                    x = np.maximum(x, bound * 1e-6)
                ls = method_linestyle(method) if len(results) == 1 else result_linestyle(i)
                ax.step(x, y, where="post", color=method_colour(method), ls=ls)
        if log:
            ax.set_xscale("log")
            lo, hi = ax.get_xlim()
            ax.set_xlim(max(lo, bound * 1e-6), hi)
        shade_outside(ax, None, bound, axis="x")
        ax.axvline(bound, color=BOUND_STYLE["color"], lw=1.0)
        ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fraction of all cases")
        ax.set_ylim(0, 1.04)
    figure_legend(fig, methods, [r.label for r in results], [bound_handle()])
    return fig


def campaign_robustness(results: Sequence[CampaignResults], narrow: bool = False) -> Figure | None:
    """ECDF over all cases of each method's robustness, with the bound at 0.

    A failed case has the lowest robustness there is; it is drawn at the left frame.
    """
    methods = methods_of(results)
    data = []
    for i, res in enumerate(results):
        for m in methods:
            rows = res.method_rows(m)
            if "robustness" in rows and len(rows):
                r = pd.to_numeric(rows["robustness"], errors="coerce").to_numpy(float)
                data.append((i, m, r))
    if not data:
        return None
    focus = set(under_test(results))
    fig, axes = panel_grid(1, "Robustness over all cases: empirical CDF", narrow, 3.6, ncols=1)
    ax = axes[0]
    sets = [r[np.isfinite(r) & (r > -100)] for _, m, r in data if m in focus]
    if not any(len(c) for c in sets):  # no law under test: every law sets the view
        sets = [r[np.isfinite(r) & (r > -100)] for _, _, r in data]
    core = np.concatenate(sets or [np.zeros(1)])
    lo = min(float(np.min(core)) if core.size else 0.0, 0.0)
    hi = max(float(np.max(core)) if core.size else 1.0, 0.0)
    span = max(hi - lo, 0.05)
    lo, hi = lo - 0.25 * span, hi + 0.08 * span
    for i, m, r in data:
        x = np.sort(np.where(np.isfinite(r), r, -np.inf))
        y = np.arange(1, len(x) + 1) / len(x)
        ls = method_linestyle(m) if len(results) == 1 else result_linestyle(i)
        below = int(np.sum(x < lo))
        xs, ys = thin_ecdf(x, y)
        ax.step(np.clip(xs, lo, hi), ys, where="post", color=method_colour(m), ls=ls, lw=1.8)
        if below:
            ax.annotate(
                f"{m}: {below} of {len(x)} cases below {lo:.2g}",
                (lo, below / len(x)),
                xytext=(6, -4),
                textcoords="offset points",
                fontsize=8,
                color=method_colour(m),
                va="top",
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
            )
    ax.axvline(0.0, color=BOUND_STYLE["color"], lw=1.4)
    ax.axvspan(lo - span, 0.0, **BOUND_STYLE)
    ax.set_xlim(lo, hi)
    ax.set_ylim(0, 1.04)
    ax.set_xlabel("robustness (normalised; < 0: outside the bounds)")
    ax.set_ylabel("fraction of all cases")
    figure_legend(
        fig, methods, [r.label for r in results], [bound_handle("outside (robustness < 0)")]
    )
    return fig


def campaign_drivers(
    results: Sequence[CampaignResults], key: str, narrow: bool = False
) -> Figure | None:
    """Each terminal error and q_max against the dispersed `key`: one column per law under test.

    Each law under test has its own panels on its own scale (so a few metres of ``proposed``
    are not flattened by ``open_loop``'s kilometres); the comparison laws share a last column.
    A failed case is a cross on the top edge of its panel.
    """
    data = [r for r in results if key in r.results]
    if not data:
        return None
    b = results[0].summary["bounds"]
    methods = methods_of(results)
    focus = [m for m in under_test(results) if m in methods]
    others = [m for m in methods if m not in focus]
    groups = [(m, [m]) for m in focus] + ([("comparison laws", others)] if others else [])
    ncols = len(groups)
    nrows = len(JUDGED)
    per = 2.5 if narrow else 2.2
    cols = 1 if narrow else ncols
    fig = Figure(
        figsize=(width(narrow), 1.3 + per * nrows * (ncols if narrow else 1)), layout="constrained"
    )
    grid = fig.subplots(nrows * (ncols if narrow else 1), cols, squeeze=False)
    fig.suptitle(
        mpl_text(f"Terminal errors and q_max against {key}, per law under test"), wrap=True
    )
    # each law's finished rows and its failed ones, once for all its panels
    ok_rows = {(i, m): _ok_rows(res, m) for i, res in enumerate(data) for m in methods}
    failed = {
        (i, m): failed_rows(data[i], m, ok) for (i, m), ok in ok_rows.items() if as_density(len(ok))
    }
    any_failed = any_density = any_subset = False
    n_failed = 0
    for g, (name, group) in enumerate(groups):
        for q, (col, bkey, ylabel, absolute) in enumerate(JUDGED):
            ax = grid[g * nrows + q, 0] if narrow else grid[q, g]
            top = 0.0
            series = [
                (i, res, method, ok)
                for i, res in enumerate(data)
                for method in group
                for ok in [ok_rows[i, method]]
                if col in ok and len(ok)
            ]
            alone = len(series) == 1
            for i, res, method, ok in series:
                y = ok[col].to_numpy(dtype=float)
                y = np.abs(y) if absolute else y
                big = as_density(len(ok))
                if big and alone:
                    any_density = True
                    hexbin_cases(ax, ok[key], y, method_colour(method), gridsize=30)
                else:
                    s = shown(ok) if big else ok
                    shown_y = s[col].to_numpy(dtype=float)
                    ax.scatter(
                        s[key],
                        np.abs(shown_y) if absolute else shown_y,
                        s=12,
                        color=method_colour(method),
                        marker=result_marker(i),
                        alpha=0.8,
                        lw=0,
                        rasterized=dense(len(s)),
                    )
                    any_subset |= big
                if big:
                    out = failed[i, method]
                    n_failed = max(n_failed, len(out))
                    mark_cases(
                        ax, out, worst_rows(res, method, ok), (key, col),
                        transform_y=np.abs if absolute else None,
                    )  # fmt: skip
                if np.isfinite(y).any():
                    top = max(top, float(np.nanmax(y)))
            bound = float(b[bkey])
            # the bound stays inside; a law far inside it keeps its own scale
            view_top = 1.12 * max(top, bound) if top >= 0.2 * bound else 1.15 * top
            for method in group:
                for res in data:
                    rows = res.method_rows(method)
                    bad = rows[rows["status"] != "ok"] if "status" in rows else rows.iloc[:0]
                    if len(bad):
                        any_failed = True
                        ax.scatter(
                            bad[key],
                            np.full(len(bad), view_top),
                            marker="x",
                            s=28,
                            color=method_colour(method),
                            lw=1.6,
                            clip_on=False,
                        )
            if view_top >= bound:
                ax.axhline(bound, color=BOUND_STYLE["color"], lw=1.0)
                ax.axhspan(bound, view_top * 10, **BOUND_STYLE)
            else:
                ax.text(
                    0.98,
                    0.95,
                    f"bound {bound:g}: beyond this view",
                    transform=ax.transAxes,
                    ha="right",
                    va="top",
                    fontsize=7.5,
                    color=BOUND_STYLE["color"],
                )
            ax.set_ylim(0, view_top if view_top > 0 else 1.0)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=4))
            ax.yaxis.set_major_locator(MaxNLocator(nbins=4))
            ax.set_ylabel(ylabel)
            if q == 0 or narrow:
                ax.set_title(mpl_text(name), fontsize=9.5)
            if q == nrows - 1 or narrow:
                ax.set_xlabel(mpl_text(key))
    extra = [Line2D([], [], color=BOUND_STYLE["color"], lw=1.0, label="bound")]
    if any_density or any_subset:
        n = max(len(ok) for ok in ok_rows.values())
        marks = density_handles(n, n, n_failed)
        extra += marks if any_density else marks[1:]
        if any_subset:
            extra.append(Line2D([], [], ls="", label=f"shared panels: a random {SHOWN_CASES}"))
    if any_failed:
        extra.insert(
            0, Line2D([], [], ls="", marker="x", color="0.3", label="failed case (top edge)")
        )
    figure_legend(fig, methods, [r.label for r in results], extra, marker="o")
    return fig


#: At most this many case histories per method in a campaign report: the worst case and the
#: first failed cases (by case id).
MAX_CASE_HISTORIES = 6


def case_histories(
    res: CampaignResults,
    method: str,
    cases: Sequence[tuple[int, str]],
    narrow: bool = False,
) -> Figure | None:
    """Tracking errors, q and alpha of the saved histories of `cases` of `method`.

    `cases` are (case id, why) pairs of one campaign: the worst case and failed cases.
    """
    hists = [(cid, why, res.case_history(cid, method)) for cid, why in cases]
    hists = [(cid, why, h) for cid, why, h in hists if h is not None and len(h) and "t_s" in h]
    if not hists:
        return None
    b = res.summary["bounds"]
    fig, axes = stacked_panels(5, mpl_text(f"Case histories: {method}"), 1.9, narrow=narrow)
    styles = ("-", "--", ":", "-.", (0, (5, 1, 1, 1)), (0, (1, 1)))
    palette = ("#000000", "#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00")
    labels = []
    for k, (cid, why, h) in enumerate(hists):
        style = {"color": palette[k % len(palette)], "ls": styles[k % len(styles)], "lw": 1.3}
        for ax, (col, ref, _, _) in zip(axes, TRACKED, strict=False):
            if col in h and ref in h:
                ax.plot(h["t_s"], h[col] - h[ref], **style)
        if "q_kpa" in h:
            axes[3].plot(h["t_s"], h["q_kpa"], **style)
        if "alpha_deg" in h:
            axes[4].plot(h["t_s"], h["alpha_deg"], **style)
        labels.append(Line2D([], [], label=f"case {cid} ({why})", **style))
    for ax, (_, _, _, ylabel) in zip(axes, TRACKED, strict=False):
        ax.set_ylabel(ylabel)
        ax.axhline(0.0, **REFERENCE_STYLE)
    axes[3].axhline(b["q_max_kpa"], color=BOUND_STYLE["color"], lw=1.0)
    axes[3].set_ylabel("q (kPa)")
    for lim in (b["alpha_min_deg"], b["alpha_max_deg"]):
        axes[4].axhline(lim, color=BOUND_STYLE["color"], lw=1.0)
    axes[4].set_ylabel(r"$\alpha$ (deg)")
    axes[-1].set_xlabel("time t (s)")
    fig.legend(
        handles=labels,
        loc="outside lower center",
        ncols=legend_columns(fig, len(labels), [h.get_label() for h in labels]),
    )
    return fig
