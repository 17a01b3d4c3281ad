"""The report figures, in the style of the paper's Fig. 2 (runs) and Figs. 3-5 (campaigns).

Each function takes one or more results (more than one in a comparison: line style or marker
per result, colour per method) and returns a matplotlib figure with its suptitle, or None when
there is nothing to draw. Figures are created inside :func:`reports.style.figure_style`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from reports.load import CampaignResults, RunResults
from reports.scales import Series, focus_limits, mark_clipped, under_test
from reports.stats import nees_band
from reports.style import (
    BOUND_STYLE,
    FIG_WIDTH_IN,
    NARROW_WIDTH_IN,
    REFERENCE_STYLE,
    method_colour,
    method_linestyle,
    mpl_text,
    result_linestyle,
    shade_outside,
)

__all__ = [
    "BETA_NAMES",
    "JSBSIM_COLUMNS",
    "beta_truth",
    "differences",
    "elevator_stop_deg",
    "near_methods",
    "saturation_fraction",
    "controls",
    "ekf_estimates",
    "jsbsim_tracking",
    "rate_and_q",
    "tracking_errors",
    "trajectory",
]

#: The four deviations of (7): history column stem and axis label.
BETA_NAMES = {
    "drho": r"$\Delta\rho$ (density)",
    "dct": r"$\Delta C_T$ (thrust)",
    "dcl": r"$\Delta C_L$ (lift)",
    "dcd": r"$\Delta C_D$ (drag)",
}
#: JSBSim history columns drawn when present: candidates per quantity, and the axis label.
JSBSIM_COLUMNS = {
    "alpha_error_deg": (
        ("alpha_error_deg", "alpha_track_error_deg", "alpha_tracking_error_deg", "alpha_err_deg"),
        r"$\alpha$ tracking error (deg)",
    ),
    "elevator_deg": (
        ("elevator_deg", "elevator_cmd_deg", "de_deg", "delta_e_deg"),
        "elevator deflection (deg)",
    ),
}


def width(narrow: bool) -> float:
    return NARROW_WIDTH_IN if narrow else FIG_WIDTH_IN


def stacked_panels(
    n: int, title: str, height_per_panel: float = 2.45, narrow: bool = False
) -> tuple[Figure, list[Axes]]:
    h = height_per_panel * (0.95 if narrow else 1.0)
    fig = Figure(figsize=(width(narrow), 1.1 + h * n), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title, wrap=True)  # titles are the harness's own (mathtext allowed)
    return fig, list(axes)


def panel_grid(
    n: int, title: str, narrow: bool, height: float = 3.4, ncols: int = 2, **kw
) -> tuple[Figure, list[Axes]]:
    """`n` panels: `ncols` per row on a page, one per row (stacked) in the phone version."""
    cols = 1 if narrow else ncols
    rows = -(-n // cols)
    per = height * (0.8 if narrow else 1.0)
    fig = Figure(figsize=(width(narrow), 1.2 + per * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kw).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(title, wrap=True)
    return fig, list(axes[:n])


def legend_columns(fig: Figure, n: int, labels: Sequence[str] = ()) -> int:
    """Columns of a figure legend of `n` entries that fit the figure's width.

    Each column is as wide as the longest label (9 pt DejaVu Sans, about 0.55 em a
    character) plus its handle; at most 4 columns on a page and 2 on a phone.
    """
    longest = max((len(str(t)) for t in labels), default=14)
    col_in = 0.62 + longest * 0.55 * 9 / 72
    fit = max(1, int((fig.get_figwidth() - 0.3) // col_in))
    return max(1, min(2 if fig.get_figwidth() < 6 else 4, n, fit))


def figure_legend(
    fig: Figure,
    methods: Sequence[str],
    labels: Sequence[str],
    extra=(),
    names: dict[str, str] | None = None,
    marker: str | None = None,
) -> None:
    """Figure legend: one entry per method, per compared result, then `extra`.

    A method gets a colour (and, in one result, a line style), a compared result a line style;
    `names` relabels methods (e.g. with their peak value); with `marker` the method entries are
    that marker (scatter plots), not lines.
    """
    names = names or {}
    single = len(labels) <= 1
    handles = [
        Line2D(
            [],
            [],
            color=method_colour(m),
            lw=0 if marker else 2.0,
            ls="" if marker else (method_linestyle(m) if single else "-"),
            marker=marker,
            label=mpl_text(names.get(m, m)),
        )
        for m in methods
    ]
    if not single:
        handles += [
            Line2D([], [], color="0.25", lw=1.4, ls=result_linestyle(i), label=mpl_text(lab))
            for i, lab in enumerate(labels)
        ]
    handles += list(extra)
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=legend_columns(fig, len(handles), [h.get_label() for h in handles]),
    )


def _ref_handle() -> Line2D:
    return Line2D([], [], label="reference", **REFERENCE_STYLE)


def bound_handle(label: str = "outside bounds") -> Patch:
    return Patch(label=label, **{k: v for k, v in BOUND_STYLE.items() if k != "linewidth"})


def _histories(results: Sequence[RunResults]):
    """Yield (result index, result, method, run entry, history) for every drawable history."""
    for i, res in enumerate(results):
        for run in res.runs:
            hist = res.histories.get(run["method"])
            if hist is not None and len(hist) and "t_s" in hist:
                yield i, res, run["method"], run, hist


def methods_of(results: Sequence[RunResults | CampaignResults]) -> list[str]:
    return list(dict.fromkeys(m for r in results for m in r.methods))


def _line(ax: Axes, i: int, method: str, x, y, **kw) -> None:
    """Plot a method's line.

    `i` is the result's index, or None in a single result (then the method's own line style
    keeps overlapping laws apart).
    """
    ls = method_linestyle(method) if i is None else result_linestyle(i)
    ax.plot(x, y, color=method_colour(method), ls=ls, **kw)


def _styled(results: Sequence[RunResults]):
    """:func:`_histories` with the result index None for a single result (see :func:`_line`)."""
    single = len(results) == 1
    for i, res, method, run, hist in _histories(results):
        yield (None if single else i), res, method, run, hist


def _draw_reference(ax: Axes, results: Sequence[RunResults], column: str, scale: float) -> None:
    """The reference of the first result, dashed; another result's only if it differs."""
    drawn: list[np.ndarray] = []
    for _, _, _, _, hist in _histories(results):
        if column not in hist:
            continue
        y = hist[column].to_numpy() * scale
        if any(len(d) == len(y) and np.allclose(d, y, rtol=1e-9, atol=1e-9) for d in drawn):
            continue
        if any(len(d) >= len(y) and np.allclose(d[: len(y)], y) for d in drawn):
            continue  # a failed run's shorter history of the same reference
        ax.plot(hist["t_s"], y, **REFERENCE_STYLE)
        drawn.append(y)


def trajectory(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """h, V and gamma against time for every method, with the reference (Fig. 2 a-c)."""
    if not any(True for _ in _histories(results)):
        return None
    fig, axes = stacked_panels(
        3, "Trajectory: altitude, velocity, flight-path angle", narrow=narrow
    )
    spec = (
        ("h_m", "h_ref_m", 1e-3, "altitude h (km)"),
        ("v_mps", "v_ref_mps", 1.0, "velocity V (m/s)"),
        ("gamma_deg", "gamma_ref_deg", 1.0, r"$\gamma$ (deg)"),
    )
    focus = set(laws_under_test(results))
    for ax, (col, ref, scale, ylabel) in zip(axes, spec, strict=True):
        _draw_reference(ax, results, ref, scale)
        series = []
        for i, _, method, _, hist in _styled(results):
            y = hist[col].to_numpy(float) * scale
            _line(ax, i, method, hist["t_s"], y)
            series.append(Series(method, hist["t_s"].to_numpy(float), y, method in focus))
            if ref in hist:
                series.append(
                    Series(
                        "reference",
                        hist["t_s"].to_numpy(float),
                        hist[ref].to_numpy(float) * scale,
                        True,
                    )
                )
        view = focus_limits(series)
        mark_clipped(ax, [s for s in series if s.method != "reference"], view, method_colour, "", 4)
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time t (s)")
    figure_legend(fig, methods_of(results), [r.label for r in results], [_ref_handle()])
    return fig


#: Tracking errors: history column, reference column, bound key, axis label.
TRACKED = (
    ("h_m", "h_ref_m", "dh_m", r"$\Delta h$ (m)"),
    ("v_mps", "v_ref_mps", "dv_mps", r"$\Delta V$ (m/s)"),
    ("gamma_deg", "gamma_ref_deg", "dgamma_deg", r"$\Delta\gamma$ (deg)"),
)


def near_methods(results: Sequence[RunResults]) -> list[str]:
    """The laws under test: methods that finished within every terminal tolerance in some result.

    The others (open loop, a failed law) are "far off" and get their own panels.
    """
    near = []
    for res in results:
        b = res.summary["bounds"]
        for run in res.runs:
            t = run.get("terminal", {}) or {}
            vals = [t.get(k) for _, _, k, _ in TRACKED]
            if run.get("status") == "ok" and all(
                isinstance(v, int | float) and np.isfinite(v) and abs(v) <= b[k]
                for v, (_, _, k, _) in zip(vals, TRACKED, strict=True)
            ):
                near.append(run["method"])
    return list(dict.fromkeys(near))


def laws_under_test(results: Sequence[RunResults]) -> list[str]:
    """The laws under test of runs: ``[expect]`` within, else those ending within tolerance."""
    return under_test(results, near_methods(results))


def requirement_marks(results: Sequence[RunResults], ids: Sequence[str]) -> list[tuple]:
    """(method, requirement id, worst time (s)) of the laws under test for `ids`.

    Read from each run's ``requirements`` (absent in older results: no marks).
    """
    focus = set(laws_under_test(results))
    out = []
    for res in results:
        for run in res.runs:
            reqs = run.get("requirements")
            if run["method"] not in focus or not isinstance(reqs, dict):
                continue
            for rid in ids:
                r = reqs.get(rid)
                t = r.get("worst_t_s") if isinstance(r, dict) else None
                if isinstance(t, int | float) and np.isfinite(t):
                    out.append((run["method"], rid, float(t)))
    return out


def draw_requirement_marks(ax: Axes, marks: Sequence[tuple]) -> bool:
    """A dotted vertical line at each worst time, in the method's colour; True if any."""
    for method, _, t in marks:
        ax.axvline(t, color=method_colour(method), ls=":", lw=1.3, zorder=4)
        ax.plot(
            [t],
            [1.0],
            marker="v",
            ms=6,
            color=method_colour(method),
            transform=ax.get_xaxis_transform(),
            clip_on=False,
            ls="",
        )
    return bool(marks)


def worst_handle() -> Line2D:
    return Line2D(
        [], [], color="0.3", ls=":", lw=1.3, marker="v", ms=5, label="worst time of a requirement"
    )


def tracking_errors(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Truth minus reference of h, V and gamma, with the terminal tolerance at the final time.

    The laws under test (``[expect]`` within) are on linear axes of their own, the comparison
    laws in separate panels.
    Returns None without histories. Each panel is linear, so a few metres are not flattened
    onto zero by a law that misses by kilometres.
    """
    drawn = list(_styled(results))
    if not drawn:
        return None
    b = results[0].summary["bounds"]
    near = set(laws_under_test(results))
    groups = [
        ("laws under test", [d for d in drawn if d[2] in near]),
        ("comparison laws", [d for d in drawn if d[2] not in near]),
    ]
    groups = [(name, g) for name, g in groups if g]
    n = len(TRACKED) * len(groups)
    fig, axes = panel_grid(
        n,
        "Tracking error (truth minus reference) and terminal tolerance",
        narrow,
        2.6,
        ncols=len(groups),
    )
    t_end = max(float(h["t_s"].iloc[-1]) for *_, h in drawn)
    marked = False
    for q, (col, ref, key, ylabel) in enumerate(TRACKED):
        bound = b[key]
        for g, (name, group) in enumerate(groups):
            ax = axes[q * len(groups) + g]
            worst = 0.0
            for i, _, method, _, hist in group:
                err = (hist[col] - hist[ref]).to_numpy(dtype=float)
                _line(ax, i, method, hist["t_s"], err)
                if np.isfinite(err).any():
                    worst = max(worst, float(np.nanmax(np.abs(err))))
            ax.axhline(0.0, **REFERENCE_STYLE)
            limit = 1.15 * worst if worst > 0 else bound
            if bound <= 3 * limit:  # the tolerance is in view: draw it at the final time
                limit = max(limit, 1.15 * bound)
                strip = (t_end * 0.96, t_end * 1.01)
                for lo, hi in ((bound, 10 * limit), (-10 * limit, -bound)):
                    ax.fill_between(strip, lo, hi, **BOUND_STYLE)
                ax.hlines(
                    (-bound, bound), t_end * 0.9, t_end * 1.01, color=BOUND_STYLE["color"], lw=1.0
                )
            else:
                ax.text(
                    0.99,
                    0.96,
                    f"terminal tolerance ±{bound:g}: beyond this view",
                    transform=ax.transAxes,
                    ha="right",
                    va="top",
                    fontsize=8.5,
                    color=BOUND_STYLE["color"],
                )
            ax.set_ylim(-limit, limit)
            ax.set_ylabel(ylabel)
            if g == 0:
                marked |= draw_requirement_marks(ax, requirement_marks(results, (key,)))
            if q == 0 or narrow:
                ax.set_title(name, fontsize=10)
            if q == len(TRACKED) - 1 or narrow:
                ax.set_xlabel("time t (s)")
    figure_legend(
        fig,
        methods_of(results),
        [r.label for r in results],
        [_ref_handle(), bound_handle("outside tolerance (final time)")]
        + ([worst_handle()] if marked else []),
    )
    return fig


def controls(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Angle of attack and throttle, commanded (thin) and applied (thick), with their bounds."""
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    fig, axes = stacked_panels(
        2, r"Controls: angle of attack $\alpha$ and throttle $\varphi$", narrow=narrow
    )
    spec = (
        ("alpha_deg", "alpha_cmd_deg", b["alpha_min_deg"], b["alpha_max_deg"], r"$\alpha$ (deg)"),
        (
            "throttle",
            "throttle_cmd",
            b["throttle_min"],
            b["throttle_max"],
            r"throttle $\varphi$ (-)",
        ),
    )
    for ax, (applied, commanded, lo, hi, ylabel) in zip(axes, spec, strict=True):
        for i, _, method, _, hist in _styled(results):
            _line(
                ax,
                i,
                method,
                hist["t_s"],
                hist[commanded],
                lw=0.8,
                alpha=0.7,
                drawstyle="steps-post",
            )
            _line(ax, i, method, hist["t_s"], hist[applied], lw=1.6, drawstyle="steps-post")
        shade_outside(ax, lo, hi)
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time t (s)")
    extra = [
        Line2D([], [], color="0.3", lw=1.6, label="applied"),
        Line2D([], [], color="0.3", lw=0.8, alpha=0.7, label="commanded"),
        bound_handle(),
    ]
    figure_legend(fig, methods_of(results), [r.label for r in results], extra)
    return fig


#: A law under test whose q comes within this fraction of q_max gets the "q near its limit"
#: panel, where the peaks a few kPa apart are distinct lines.
Q_ZOOM_WITHIN = 0.15


def _q_zoom_limits(peaks: dict[str, float], focus: set[str], limit: float) -> tuple[float, float]:
    """The view of the "q near its limit" panel: the focus peaks, the limit, the near peaks."""
    core = [v for m, v in peaks.items() if m in focus and np.isfinite(v)] + [limit]
    lo, hi = min(core), max(core)
    for m, v in peaks.items():
        if m not in focus and np.isfinite(v) and abs(v - limit) <= 0.1 * limit:
            lo, hi = min(lo, v), max(hi, v)
    span = max(hi - lo, 0.02 * limit)
    return lo - 0.25 * span, hi + 0.25 * span


def rate_and_q(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Angle-of-attack rate with its bound, and dynamic pressure with the q_max line.

    The commanded rate is the command against the angle applied at the previous step (what the
    runner counts as a violation); the applied rate is that of the applied angle. The laws under
    test set the views (:mod:`reports.scales`); a law far beyond them is clipped at the frame
    with an arrow and its extreme. Where a law under test comes within
    :data:`Q_ZOOM_WITHIN` of q_max, a third panel zooms on the peaks and the limit.
    """
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    focus = set(laws_under_test(results))
    q_lim = float(b["q_max_kpa"])
    peaks: dict[str, float] = {}
    for _, _, method, run, hist in _histories(results):
        v = run.get("q_max_kpa")
        v = float(v) if isinstance(v, int | float) else float(np.nanmax(hist["q_kpa"]))
        peaks[method] = max(peaks.get(method, -np.inf), v)
    zoom = any(peaks.get(m, -np.inf) >= (1 - Q_ZOOM_WITHIN) * q_lim for m in focus)
    fig, axes = stacked_panels(
        3 if zoom else 2, r"$\alpha$ rate and dynamic pressure q", narrow=narrow
    )
    ax_rate, ax_q = axes[0], axes[1]
    rate_series, q_series = [], []
    for i, _, method, _, hist in _styled(results):
        t = hist["t_s"].to_numpy()
        if len(t) < 2:
            continue
        dt = np.diff(t)
        applied = hist["alpha_deg"].to_numpy()
        rate_cmd = (hist["alpha_cmd_deg"].to_numpy()[1:] - applied[:-1]) / dt
        rate_app = np.diff(applied) / dt
        _line(ax_rate, i, method, t[1:], rate_cmd, lw=0.8, alpha=0.7, drawstyle="steps-pre")
        _line(ax_rate, i, method, t[1:], rate_app, lw=1.6, drawstyle="steps-pre")
        rate_series.append(
            Series(
                method,
                np.concatenate([t[1:], t[1:]]),
                np.concatenate([rate_cmd, rate_app]),
                method in focus,
            )
        )
    r_max = float(b["alpha_rate_max_dps"])
    view = focus_limits(rate_series, (-r_max, r_max))
    shade_outside(ax_rate, -r_max, r_max)
    mark_clipped(ax_rate, rate_series, view, method_colour, "deg/s", 3)
    ax_rate.set_ylabel(r"$\dot\alpha$ (deg/s)")
    for i, _, method, _, hist in _styled(results):
        _line(ax_q, i, method, hist["t_s"], hist["q_kpa"])
        q_series.append(
            Series(method, hist["t_s"].to_numpy(), hist["q_kpa"].to_numpy(float), method in focus)
        )
    ax_q.axhline(q_lim, color=BOUND_STYLE["color"], lw=1.0)
    shade_outside(ax_q, None, q_lim)
    view = focus_limits(q_series, (q_lim,), floor=0.0)
    mark_clipped(ax_q, q_series, view, method_colour, "kPa", 4)
    ax_q.set_ylabel("q (kPa)")
    marks = requirement_marks(results, ("q_max_kpa",))
    marked = draw_requirement_marks(ax_q, marks)
    if zoom:
        ax_z = axes[2]
        for i, _, method, _, hist in _styled(results):
            _line(ax_z, i, method, hist["t_s"], hist["q_kpa"])
            k = int(np.nanargmax(hist["q_kpa"].to_numpy(float)))
            ax_z.plot(
                [hist["t_s"].iloc[k]],
                [hist["q_kpa"].iloc[k]],
                "o",
                ms=4,
                color=method_colour(method),
            )
        ax_z.axhline(q_lim, color=BOUND_STYLE["color"], lw=1.4)
        lo, hi = _q_zoom_limits(peaks, focus, q_lim)
        ax_z.axhspan(q_lim, hi + (hi - lo), **BOUND_STYLE)
        ax_z.set_ylim(lo, hi)
        ax_z.set_ylabel("q near q_max (kPa)")
        draw_requirement_marks(ax_z, marks)
    axes[-1].set_xlabel("time t (s)")
    extra = [
        Line2D([], [], color="0.3", lw=1.6, label="applied"),
        Line2D([], [], color="0.3", lw=0.8, alpha=0.7, label="commanded"),
        bound_handle(f"outside bounds (q above {q_lim:g} kPa)"),
    ]
    if marked:
        extra.append(worst_handle())
    single = len(results) == 1
    names = {
        m: (f"{m} (q_max {peaks[m]:.1f})" if single and m in peaks else m)
        for m in methods_of(results)
    }
    figure_legend(fig, methods_of(results), [r.label for r in results], extra, names=names)
    return fig


def beta_truth(res: RunResults, run: dict) -> dict[str, float]:
    """The truth an estimate is judged against.

    The estimate minus ``beta_error`` (the effective truth where the plant flies drifts); none
    where ``beta_truth`` is ``"none"``.
    """
    if run.get("beta_truth") == "none":
        return {}
    est, err = run.get("beta_estimate"), run.get("beta_error")
    if isinstance(est, dict) and isinstance(err, dict):
        out = {}
        for k in BETA_NAMES:
            e, d = est.get(k), err.get(k)
            if isinstance(e, int | float) and isinstance(d, int | float):
                out[k] = float(e) - float(d)
        if out:
            return out
    settings = res.summary.get("scenario", {}).get("settings", {})
    dev = settings.get("deviations", {}) if isinstance(settings, dict) else {}
    return {k: float(dev[k]) for k in BETA_NAMES if isinstance(dev.get(k), int | float)}


#: Fraction of the flight left out when zooming the estimate panels (the initial sigma of the
#: EKF's prior sets the scale of the first seconds and would flatten the rest).
EKF_ZOOM_AFTER = 0.05


def ekf_estimates(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """The EKF's estimate of each deviation against the truth, with its +/-2 sigma band (Fig. 2).

    Also the sigmas on a log axis, and the NEES with its band where the history has it.
    """
    ekf = [(i, res, m, run, h) for i, res, m, run, h in _styled(results) if "drho_est" in h]
    if not ekf:
        return None
    has_std = any(f"{n}_std" in h for *_, h in ekf for n in BETA_NAMES)
    has_nees = any("beta_nees" in h for *_, h in ekf)
    n = 4 + int(has_std) + int(has_nees)
    fig, axes = stacked_panels(
        n, "EKF estimates of the deviations (7), ±2σ bands", height_per_panel=2.1, narrow=narrow
    )
    t_end = max(float(h["t_s"].iloc[-1]) for *_, h in ekf)
    drawn_truth = drawn_clip = False
    for ax, (name, label) in zip(axes, BETA_NAMES.items(), strict=False):
        truths: set[float] = set()
        lo, hi = np.inf, -np.inf
        for i, res, method, run, hist in ekf:
            t, est = hist["t_s"], hist[f"{name}_est"]
            colour = method_colour(method)
            late = (t >= EKF_ZOOM_AFTER * t_end).to_numpy()
            band = [est, est]
            if f"{name}_std" in hist:
                two = 2.0 * hist[f"{name}_std"]
                band = [est - two, est + two]
                ax.fill_between(t, *band, color=colour, alpha=0.16, lw=0, step="post")
            _line(ax, i, method, t, est, drawstyle="steps-post")
            if late.any():
                lo = min(lo, float(np.nanmin(band[0][late])))
                hi = max(hi, float(np.nanmax(band[1][late])))
            # the effective truth of each step (docs/method/effective_truth.md), where recorded
            column = next((c for c in (f"{name}_eff", f"{name}_truth") if c in hist), None)
            if column is not None and hist[column].notna().any():
                ax.plot(t, hist[column], drawstyle="steps-post", **REFERENCE_STYLE)
                drawn_truth = True
                if late.any():
                    lo = min(lo, float(np.nanmin(hist[column][late])))
                    hi = max(hi, float(np.nanmax(hist[column][late])))
                limit = run.get("beta_limit")
                at_clip = isinstance(limit, int | float) and (est.abs() >= limit - 1e-12).any()
                if at_clip:  # the clip the estimate sat at: the law cannot fly beyond it
                    for side in (-limit, limit):
                        ax.axhline(side, color="#D7301F", lw=0.9, ls=":")
                    drawn_clip = True
                continue
            truth = beta_truth(res, run).get(name)
            if truth is not None and round(truth, 9) not in truths:
                ax.axhline(truth, **REFERENCE_STYLE)
                drawn_truth = True
                truths.add(round(truth, 9))
                lo, hi = min(lo, truth), max(hi, truth)
        if np.isfinite(lo) and np.isfinite(hi):
            pad = 0.12 * max(hi - lo, 1e-6)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(label)
    k = 4
    if has_std:
        ax = axes[k]
        k += 1
        for name, ls in zip(BETA_NAMES, ("-", "--", ":", "-."), strict=True):
            for _, _, method, _, hist in ekf:
                if f"{name}_std" in hist:
                    ax.plot(
                        hist["t_s"], hist[f"{name}_std"], color=method_colour(method), ls=ls, lw=1.1
                    )
        ax.set_yscale("log")
        ax.set_ylabel("σ (log)")
        ax.legend(
            handles=[
                Line2D([], [], color="0.3", ls=ls, label=nm)
                for nm, ls in zip(BETA_NAMES, ("-", "--", ":", "-."), strict=True)
            ],
            ncols=4,
            fontsize=8,
            loc="upper right",
        )
    mean_band = None
    if has_nees:
        ax = axes[k]
        one = nees_band(len(BETA_NAMES))
        n_steps = max(int(h["beta_nees"].notna().sum()) for *_, h in ekf if "beta_nees" in h)
        mean_band = nees_band(len(BETA_NAMES), n_steps)
        for i, _, method, _, hist in ekf:
            if "beta_nees" in hist:
                _line(ax, i, method, hist["t_s"], hist["beta_nees"], lw=0.9, alpha=0.8)
                mean = float(np.nanmean(hist["beta_nees"].to_numpy(float)))
                ax.axhline(mean, color=method_colour(method), lw=2.0, ls="--")
        ax.axhspan(one.low, one.high, color="#4DAF4A", alpha=0.10, lw=0)
        ax.axhspan(mean_band.low, mean_band.high, color="#1B7837", alpha=0.35, lw=0)
        ax.set_yscale("log")
        ax.set_ylabel("NEES (log)")
    axes[-1].set_xlabel("time t (s)")
    extra = [Patch(color="0.5", alpha=0.25, label="±2σ (EKF)")]
    if drawn_truth:
        extra.insert(0, Line2D([], [], label="truth (effective, per step)", **REFERENCE_STYLE))
    if drawn_clip:
        extra.append(Line2D([], [], color="#D7301F", lw=0.9, ls=":", label="EKF clip ±beta_limit"))
    if mean_band is not None:
        extra += [
            Patch(color="#4DAF4A", alpha=0.25, label="95 % band, one step"),
            Patch(color="#1B7837", alpha=0.5, label=f"95 % band, mean of {mean_band.n_avg} steps"),
            Line2D([], [], color="0.3", lw=2.0, ls="--", label="mean NEES of the flight"),
        ]
    figure_legend(
        fig, list(dict.fromkeys(m for _, _, m, _, _ in ekf)), [r.label for r in results], extra
    )
    return fig


#: The 95 % band of one step's NEES of the four deviations: chi-square, 4 degrees of freedom.
NEES_BAND_95 = (0.4844, 11.143)
#: The elevator stop of the GHAME model (aircraft.autopilot_design.SURFACE_LIMIT_DEG), used
#: when a summary does not record its own.
ELEVATOR_STOP_DEG = 20.0


def elevator_stop_deg(run: dict) -> float:
    """The elevator stop of a JSBSim run (the recorded one, else the GHAME model's)."""
    for key in ("elevator_stop_deg", "elevator_limit_deg"):
        if isinstance(run.get(key), int | float):
            return float(run[key])
    return ELEVATOR_STOP_DEG


def saturation_fraction(run: dict, hist: pd.DataFrame | None) -> float | None:
    """Fraction of the flight at the elevator stop: the recorded field, else from the history."""
    v = run.get("elevator_saturation_fraction")
    if isinstance(v, int | float):
        return float(v)
    col = jsbsim_column(hist, "elevator_deg") if hist is not None else None
    if col is None or not len(hist):
        return None
    de = np.abs(hist[col].to_numpy(dtype=float))
    return float(np.mean(de >= elevator_stop_deg(run) - 1e-6))


def jsbsim_column(hist: pd.DataFrame, quantity: str) -> str | None:
    return next((c for c in JSBSIM_COLUMNS[quantity][0] if c in hist), None)


def jsbsim_tracking(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """JSBSim runs: the autopilot's alpha tracking error and the elevator with its stops."""
    quantities = [
        q for q in JSBSIM_COLUMNS if any(jsbsim_column(h, q) for *_, h in _histories(results))
    ]
    if not quantities:
        return None
    fig, axes = stacked_panels(
        len(quantities), "JSBSim plant: attitude-autopilot tracking", narrow=narrow
    )
    stops: set[float] = set()
    for ax, quantity in zip(axes, quantities, strict=True):
        for i, _, method, run, hist in _styled(results):
            col = jsbsim_column(hist, quantity)
            if col is not None:
                _line(ax, i, method, hist["t_s"], hist[col])
                if quantity == "elevator_deg":
                    stops.add(elevator_stop_deg(run))
        if quantity == "alpha_error_deg":
            ax.axhline(0.0, **REFERENCE_STYLE)
        if quantity == "elevator_deg":
            for stop in stops:
                ax.axhline(stop, color=BOUND_STYLE["color"], lw=1.2, ls="--")
                ax.axhline(-stop, color=BOUND_STYLE["color"], lw=1.2, ls="--")
            shade_outside(ax, -max(stops), max(stops), label=None)
        ax.set_ylabel(JSBSIM_COLUMNS[quantity][1])
    axes[-1].set_xlabel("time t (s)")
    extra = [Line2D([], [], color=BOUND_STYLE["color"], lw=1.2, ls="--", label="elevator stop")]
    figure_legend(fig, methods_of(results), [r.label for r in results], extra if stops else ())
    return fig


def differences(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Each later result minus the first (B − A) of h, V and gamma, per shared method.

    On the first result's time grid (linear interpolation).
    """
    if len(results) < 2:
        return None
    base = {m: h for _, _, m, _, h in _histories(results[:1])}
    pairs = []
    for j, res in enumerate(results[1:], start=1):
        for _, _, m, _, h in _histories([res]):
            if m in base:
                pairs.append((j, res, m, h))
    if not pairs:
        return None
    fig, axes = stacked_panels(
        4,
        mpl_text(f"Differences from {results[0].label} (B − A), per shared method"),
        narrow=narrow,
    )
    focus = set(laws_under_test(results))
    spec = [
        (c, lab)
        for (c, _, _, _), lab in zip(
            TRACKED, ("h: B − A (m)", "V: B − A (m/s)", r"$\gamma$: B − A (deg)"), strict=True
        )
    ]
    spec.append(("q_kpa", "q: B − A (kPa)"))
    for ax, (col, ylabel) in zip(axes, spec, strict=True):
        series = []
        for j, _, m, h in pairs:
            a = base[m]
            if col not in a or col not in h:
                continue
            t = a["t_s"].to_numpy(dtype=float)
            t = t[t <= float(h["t_s"].iloc[-1])]
            diff = np.interp(t, h["t_s"], h[col]) - np.interp(t, a["t_s"], a[col])
            _line(ax, None if len(results) == 2 else j - 1, m, t, diff)
            series.append(Series(m, t, diff, m in focus))
        ax.axhline(0.0, **REFERENCE_STYLE)
        if series:
            mark_clipped(ax, series, focus_limits(series, (0.0,)), method_colour, "", 3)
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time t (s)")
    figure_legend(
        fig,
        list(dict.fromkeys(m for _, _, m, _ in pairs)),
        [mpl_text(r.label) for r in results[1:]],
    )
    return fig
