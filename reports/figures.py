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
from matplotlib.patches import Patch, Rectangle

from reports.load import CampaignResults, RunResults
from reports.style import (
    BOUND_STYLE,
    FIG_WIDTH_IN,
    REFERENCE_STYLE,
    method_colour,
    mpl_text,
    result_linestyle,
    result_marker,
    shade_outside,
)

__all__ = [
    "BETA_NAMES",
    "JSBSIM_COLUMNS",
    "campaign_distributions",
    "campaign_scatter",
    "controls",
    "ekf_estimates",
    "ekf_nees",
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


def _panels(n: int, title: str, height_per_panel: float = 2.45) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=(FIG_WIDTH_IN, 1.1 + height_per_panel * n), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title)  # titles are the harness's own (mathtext allowed)
    return fig, list(axes)


def _legend(fig: Figure, methods: Sequence[str], labels: Sequence[str], extra=()) -> None:
    """Figure legend: a colour per method, a line style per compared result, then `extra`."""
    handles = [Line2D([], [], color=method_colour(m), lw=2.2, label=m) for m in methods]
    if len(labels) > 1:
        handles += [
            Line2D([], [], color="0.25", lw=1.4, ls=result_linestyle(i), label=mpl_text(lab))
            for i, lab in enumerate(labels)
        ]
    handles += list(extra)
    fig.legend(handles=handles, loc="outside lower center", ncols=min(4, len(handles)))


def _ref_handle() -> Line2D:
    return Line2D([], [], label="reference", **REFERENCE_STYLE)


def _bound_handle(label: str = "outside bounds") -> Patch:
    return Patch(label=label, **{k: v for k, v in BOUND_STYLE.items() if k != "linewidth"})


def _histories(results: Sequence[RunResults]):
    """Yield (result index, result, method, run entry, history) for every drawable history."""
    for i, res in enumerate(results):
        for run in res.runs:
            hist = res.histories.get(run["method"])
            if hist is not None and len(hist) and "t_s" in hist:
                yield i, res, run["method"], run, hist


def _methods(results: Sequence[RunResults | CampaignResults]) -> list[str]:
    return list(dict.fromkeys(m for r in results for m in r.methods))


def _line(ax: Axes, i: int, method: str, x, y, **kw) -> None:
    ax.plot(x, y, color=method_colour(method), ls=result_linestyle(i), **kw)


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


def trajectory(results: Sequence[RunResults]) -> Figure | None:
    """h, V and gamma against time for every method, with the reference (Fig. 2 a-c)."""
    if not any(True for _ in _histories(results)):
        return None
    fig, axes = _panels(3, "Trajectory: altitude, velocity, flight-path angle")
    spec = (
        ("h_m", "h_ref_m", 1e-3, "altitude h (km)"),
        ("v_mps", "v_ref_mps", 1.0, "velocity V (m/s)"),
        ("gamma_deg", "gamma_ref_deg", 1.0, r"flight-path angle $\gamma$ (deg)"),
    )
    for ax, (col, ref, scale, ylabel) in zip(axes, spec, strict=True):
        _draw_reference(ax, results, ref, scale)
        for i, _, method, _, hist in _histories(results):
            _line(ax, i, method, hist["t_s"], hist[col] * scale)
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time t (s)")
    _legend(fig, _methods(results), [r.label for r in results], [_ref_handle()])
    return fig


def tracking_errors(results: Sequence[RunResults]) -> Figure | None:
    """Truth minus reference of h, V and gamma, with the terminal tolerance at the final time.

    The y axes are symmetric-log (linear within a tenth of the tolerance), so a law that tracks
    to metres and one that misses by kilometres are both readable.
    """
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    fig, axes = _panels(3, "Tracking error (truth minus reference) and terminal tolerance")
    spec = (
        ("h_m", "h_ref_m", b["dh_m"], r"$\Delta h$ (m)"),
        ("v_mps", "v_ref_mps", b["dv_mps"], r"$\Delta V$ (m/s)"),
        ("gamma_deg", "gamma_ref_deg", b["dgamma_deg"], r"$\Delta\gamma$ (deg)"),
    )
    t_end = max(float(h["t_s"].iloc[-1]) for *_, h in _histories(results))
    for ax, (col, ref, bound, ylabel) in zip(axes, spec, strict=True):
        worst = 0.0
        for i, _, method, _, hist in _histories(results):
            err = (hist[col] - hist[ref]).to_numpy(dtype=float)
            _line(ax, i, method, hist["t_s"], err)
            if np.isfinite(err).any():
                worst = max(worst, float(np.nanmax(np.abs(err))))
        ax.axhline(0.0, **REFERENCE_STYLE)
        ax.set_yscale("symlog", linthresh=bound / 10.0)
        limit = max(2.0 * bound, 1.5 * worst)
        strip = (t_end * 0.97, t_end * 1.01)
        for lo, hi in ((bound, 10 * limit), (-10 * limit, -bound)):
            ax.fill_between(strip, lo, hi, **BOUND_STYLE)
        ax.set_ylim(-limit, limit)
        ax.set_ylabel(ylabel + "  (symlog)")
    axes[-1].set_xlabel("time t (s)")
    _legend(
        fig,
        _methods(results),
        [r.label for r in results],
        [_ref_handle(), _bound_handle("outside terminal tolerance (at the final time)")],
    )
    return fig


def controls(results: Sequence[RunResults]) -> Figure | None:
    """Angle of attack and throttle, commanded (thin) and applied (thick), with their bounds."""
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    fig, axes = _panels(2, r"Controls: angle of attack $\alpha$ and throttle $\varphi$")
    spec = (
        (
            "alpha_deg",
            "alpha_cmd_deg",
            b["alpha_min_deg"],
            b["alpha_max_deg"],
            r"angle of attack $\alpha$ (deg)",
        ),
        (
            "throttle",
            "throttle_cmd",
            b["throttle_min"],
            b["throttle_max"],
            r"throttle $\varphi$ (-)",
        ),
    )
    for ax, (applied, commanded, lo, hi, ylabel) in zip(axes, spec, strict=True):
        for i, _, method, _, hist in _histories(results):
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
        _bound_handle(),
    ]
    _legend(fig, _methods(results), [r.label for r in results], extra)
    return fig


def rate_and_q(results: Sequence[RunResults]) -> Figure | None:
    """Angle-of-attack rate with its bound, and dynamic pressure with the q_max line.

    The commanded rate is the command against the angle applied at the previous step (what the
    runner counts as a violation); the applied rate is that of the applied angle.
    """
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    fig, axes = _panels(2, r"Angle-of-attack rate $\dot\alpha$ and dynamic pressure q")
    ax_rate, ax_q = axes
    for i, _, method, _, hist in _histories(results):
        t = hist["t_s"].to_numpy()
        if len(t) < 2:
            continue
        dt = np.diff(t)
        applied = hist["alpha_deg"].to_numpy()
        rate_cmd = (hist["alpha_cmd_deg"].to_numpy()[1:] - applied[:-1]) / dt
        rate_app = np.diff(applied) / dt
        _line(ax_rate, i, method, t[1:], rate_cmd, lw=0.8, alpha=0.7, drawstyle="steps-pre")
        _line(ax_rate, i, method, t[1:], rate_app, lw=1.6, drawstyle="steps-pre")
    shade_outside(ax_rate, -b["alpha_rate_max_dps"], b["alpha_rate_max_dps"])
    ax_rate.set_ylabel(r"$\dot\alpha$ (deg/s)")
    for i, _, method, _, hist in _histories(results):
        _line(ax_q, i, method, hist["t_s"], hist["q_kpa"])
    ax_q.axhline(b["q_max_kpa"], color=BOUND_STYLE["color"], lw=1.0)
    shade_outside(ax_q, None, b["q_max_kpa"])
    ax_q.set_ylabel("dynamic pressure q (kPa)")
    ax_q.set_xlabel("time t (s)")
    extra = [
        Line2D([], [], color="0.3", lw=1.6, label="applied"),
        Line2D([], [], color="0.3", lw=0.8, alpha=0.7, label="commanded"),
        _bound_handle("outside bounds (q above q_max)"),
    ]
    _legend(fig, _methods(results), [r.label for r in results], extra)
    return fig


def _beta_truth(res: RunResults, run: dict) -> dict[str, float]:
    """The truth line of each deviation: the run's effective truth at the final time (final
    estimate minus error), none where the run has no effective truth."""
    if run.get("beta_truth") == "none":
        return {}
    est, err = run.get("beta_estimate"), run.get("beta_error")
    if isinstance(est, dict) and isinstance(err, dict):
        return {
            k: float(est[k]) - float(err[k])
            for k in BETA_NAMES
            if isinstance(est.get(k), int | float) and isinstance(err.get(k), int | float)
        }
    settings = res.summary.get("scenario", {}).get("settings", {})
    dev = settings.get("deviations", {}) if isinstance(settings, dict) else {}
    return {k: float(dev[k]) for k in BETA_NAMES if isinstance(dev.get(k), int | float)}


def ekf_estimates(results: Sequence[RunResults]) -> Figure | None:
    """The EKF's estimate of each deviation against the truth, with +/-2 sigma bands (Fig. 2)."""
    ekf = [(i, res, m, run, h) for i, res, m, run, h in _histories(results) if "drho_est" in h]
    if not ekf:
        return None
    fig, axes = _panels(
        4, "EKF estimates of the deviations (7) against truth, with ±2σ bands", height_per_panel=2.2
    )
    for ax, (name, label) in zip(axes, BETA_NAMES.items(), strict=True):
        truths: set[float] = set()
        for i, res, method, run, hist in ekf:
            t, est = hist["t_s"], hist[f"{name}_est"]
            colour = method_colour(method)
            if f"{name}_std" in hist:
                two = 2.0 * hist[f"{name}_std"]
                ax.fill_between(
                    t, est - two, est + two, color=colour, alpha=0.13, lw=0, step="post"
                )
            _line(ax, i, method, t, est, drawstyle="steps-post")
            truth = _beta_truth(res, run).get(name)
            if truth is not None and round(truth, 9) not in truths:
                ax.axhline(truth, **REFERENCE_STYLE)
                truths.add(round(truth, 9))
        ax.set_ylabel(label)
    axes[-1].set_xlabel("time t (s)")
    extra = [
        Line2D([], [], label="truth", **REFERENCE_STYLE),
        Patch(color="0.5", alpha=0.25, label="±2σ (EKF)"),
    ]
    _legend(fig, list(dict.fromkeys(m for _, _, m, _, _ in ekf)), [r.label for r in results], extra)
    return fig


def ekf_nees(results: Sequence[RunResults]) -> Figure | None:
    """NEES of the EKF's beta over time against the 95 % chi-square band of 4 dof."""
    runs = [(i, m, run, h) for i, _, m, run, h in _histories(results) if "beta_nees" in h]
    if not runs:
        return None
    fig, axes = _panels(1, "EKF consistency: NEES of β against its 95 % χ² band (4 dof)")
    ax = axes[0]
    band = None
    for i, method, run, hist in runs:
        _line(ax, i, method, hist["t_s"], hist["beta_nees"], drawstyle="steps-post")
        band = band or run.get("beta_nees_band_95")
    if band:
        ax.axhspan(band[0], band[1], color="0.5", alpha=0.18, lw=0)
    ax.set_yscale("log")
    ax.set_ylabel("NEES of β")
    ax.set_xlabel("time t (s)")
    extra = [Patch(color="0.5", alpha=0.3, label="95 % χ² band (4 dof)")]
    _legend(fig, list(dict.fromkeys(m for _, m, _, _ in runs)), [r.label for r in results], extra)
    return fig


def _jsbsim_column(hist: pd.DataFrame, quantity: str) -> str | None:
    return next((c for c in JSBSIM_COLUMNS[quantity][0] if c in hist), None)


def jsbsim_tracking(results: Sequence[RunResults]) -> Figure | None:
    """JSBSim runs: the autopilot's alpha tracking error and the elevator deflection."""
    quantities = [
        q for q in JSBSIM_COLUMNS if any(_jsbsim_column(h, q) for *_, h in _histories(results))
    ]
    if not quantities:
        return None
    fig, axes = _panels(len(quantities), "JSBSim plant: attitude-autopilot tracking")
    for ax, quantity in zip(axes, quantities, strict=True):
        for i, _, method, _, hist in _histories(results):
            col = _jsbsim_column(hist, quantity)
            if col is not None:
                _line(ax, i, method, hist["t_s"], hist[col])
        if quantity == "alpha_error_deg":
            ax.axhline(0.0, **REFERENCE_STYLE)
        ax.set_ylabel(JSBSIM_COLUMNS[quantity][1])
    axes[-1].set_xlabel("time t (s)")
    _legend(fig, _methods(results), [r.label for r in results])
    return fig


# --------------------------------------------------------------------------------------------
# Campaigns
# --------------------------------------------------------------------------------------------

#: Terminal deviations of a campaign: results column, bound key, axis label.
TERMINAL = (
    ("terminal.dh_m", "dh_m", r"$\Delta h$ (m)"),
    ("terminal.dv_mps", "dv_mps", r"$\Delta V$ (m/s)"),
    ("terminal.dgamma_deg", "dgamma_deg", r"$\Delta\gamma$ (deg)"),
)


def _ok_rows(res: CampaignResults, method: str) -> pd.DataFrame:
    rows = res.method_rows(method)
    rows = rows[rows["status"] == "ok"] if "status" in rows else rows
    cols = [c for c, _, _ in TERMINAL if c in rows]
    return rows.dropna(subset=cols) if cols else rows.iloc[:0]


def campaign_scatter(results: Sequence[CampaignResults], method: str) -> Figure | None:
    """Terminal deviations of `method` over every case: 3-D scatter, its three projections and
    the tolerance box (Figs. 3-5). Axes are zoomed to the data; the box's half-widths are
    written in each panel when it lies beyond the view."""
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
    fig = Figure(figsize=(FIG_WIDTH_IN, 8.0), layout="constrained")
    fig.suptitle(mpl_text(f"Terminal deviations over the cases: {method}"))
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    colour = method_colour(method)
    for i, d in data:
        ax3.scatter(
            *(d[c] for c, _, _ in TERMINAL),
            s=7,
            color=colour,
            marker=result_marker(i),
            depthshade=False,
            alpha=0.75,
        )
    lims = [(-s, s) for s in span]
    _box3d(ax3, half, lims)
    for setter, (lo, hi) in zip((ax3.set_xlim, ax3.set_ylim, ax3.set_zlim), lims, strict=True):
        setter(lo, hi)
    ax3.set_xlabel(TERMINAL[0][2], labelpad=2)
    ax3.set_ylabel(TERMINAL[1][2], labelpad=2)
    ax3.set_zlabel(TERMINAL[2][2], labelpad=2)
    ax3.tick_params(labelsize=7)
    ax3.set_box_aspect(None, zoom=0.82)  # keep the z label clear of the next panel
    for slot, (a, c) in zip((2, 3, 4), ((0, 1), (0, 2), (1, 2)), strict=True):
        ax = fig.add_subplot(2, 2, slot)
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
        for i, d in data:
            ax.scatter(
                d[TERMINAL[a][0]],
                d[TERMINAL[c][0]],
                s=8,
                color=colour,
                marker=result_marker(i),
                alpha=0.75,
                lw=0,
            )
        ax.set_xlim(-span[a], span[a])
        ax.set_ylim(-span[c], span[c])
        ax.set_xlabel(TERMINAL[a][2])
        ax.set_ylabel(TERMINAL[c][2])
        beyond = [f"±{half[k]:g}" for k in (a, c) if span[k] < half[k]]
        if beyond:
            ax.text(
                0.02,
                0.97,
                "tolerance box beyond view\n("
                + ", ".join(
                    f"{TERMINAL[k][2]} {'±' + format(half[k], 'g')}"
                    for k in (a, c)
                    if span[k] < half[k]
                )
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
    handles.insert(
        0, Line2D([], [], ls="", marker="o", color=colour, label=f"{method}: {n} finished case(s)")
    )
    fig.legend(handles=handles, loc="outside lower center", ncols=min(4, len(handles)))
    return fig


def _box3d(ax, half: list[float], lims: list[tuple[float, float]]) -> None:
    """The edges of the tolerance box, clipped to the view."""
    clip = [(max(-h, lo), min(h, hi)) for h, (lo, hi) in zip(half, lims, strict=True)]
    corners = np.array([[x, y, z] for x in clip[0] for y in clip[1] for z in clip[2]])
    for p in range(8):
        for q in range(p + 1, 8):
            if np.count_nonzero(corners[p] != corners[q]) == 1:
                ax.plot(*zip(corners[p], corners[q], strict=True), color="#2E7D32", lw=0.9)


def _ecdf(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.sort(values)
    return x, np.arange(1, len(x) + 1) / len(x)


def campaign_distributions(results: Sequence[CampaignResults]) -> Figure | None:
    """ECDFs of |terminal deviation| (log scale) and of q_max, per method, bounds shaded."""
    methods = _methods(results)
    if not any(len(_ok_rows(r, m)) for r in results for m in methods):
        return None
    b = results[0].summary["bounds"]
    fig = Figure(figsize=(FIG_WIDTH_IN, 7.6), layout="constrained")
    fig.suptitle("Distribution over the cases: empirical CDFs")
    axes = fig.subplots(2, 2).ravel()
    abs_labels = (r"$|\Delta h|$ (m)", r"$|\Delta V|$ (m/s)", r"$|\Delta\gamma|$ (deg)")
    spec = [
        (col, b[key], lab, True) for (col, key, _), lab in zip(TERMINAL, abs_labels, strict=True)
    ]
    spec.append(("q_max_kpa", b["q_max_kpa"], r"$q_\max$ (kPa)", False))
    for ax, (col, bound, xlabel, log) in zip(axes, spec, strict=True):
        for i, res in enumerate(results):
            for method in methods:
                rows = _ok_rows(res, method)
                if col not in rows or not len(rows):
                    continue
                v = rows[col].to_numpy(dtype=float)
                x, y = _ecdf(np.abs(v) if log else v)
                if log:
                    x = np.maximum(x, bound * 1e-6)
                ax.step(x, y, where="post", color=method_colour(method), ls=result_linestyle(i))
        if log:
            ax.set_xscale("log")
            lo, hi = ax.get_xlim()
            ax.set_xlim(max(lo, bound * 1e-6), hi)
        shade_outside(ax, None, bound, axis="x")
        ax.axvline(bound, color=BOUND_STYLE["color"], lw=1.0)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fraction of cases")
        ax.set_ylim(0, 1.02)
    _legend(fig, methods, [r.label for r in results], [_bound_handle()])
    return fig
