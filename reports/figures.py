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


def legend_columns(fig: Figure, n: int) -> int:
    return min(2 if fig.get_figwidth() < 6 else 4, n)


def figure_legend(fig: Figure, methods: Sequence[str], labels: Sequence[str], extra=()) -> None:
    """Figure legend: one entry per method, per compared result, then `extra`.

    A method gets a colour (and, in one result, a line style), a compared result a line style.
    """
    single = len(labels) <= 1
    handles = [
        Line2D(
            [],
            [],
            color=method_colour(m),
            lw=2.0,
            ls=method_linestyle(m) if single else "-",
            label=m,
        )
        for m in methods
    ]
    if not single:
        handles += [
            Line2D([], [], color="0.25", lw=1.4, ls=result_linestyle(i), label=mpl_text(lab))
            for i, lab in enumerate(labels)
        ]
    handles += list(extra)
    fig.legend(handles=handles, loc="outside lower center", ncols=legend_columns(fig, len(handles)))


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
    for ax, (col, ref, scale, ylabel) in zip(axes, spec, strict=True):
        _draw_reference(ax, results, ref, scale)
        for i, _, method, _, hist in _styled(results):
            _line(ax, i, method, hist["t_s"], hist[col] * scale)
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


def tracking_errors(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Truth minus reference of h, V and gamma, with the terminal tolerance at the final time.

    The laws under test are on linear axes of their own, the far-off laws in separate panels.
    Returns None without histories. Each panel is linear, so a few metres are not flattened
    onto zero by a law that misses by kilometres.
    """
    drawn = list(_styled(results))
    if not drawn:
        return None
    b = results[0].summary["bounds"]
    near = set(near_methods(results))
    groups = [
        ("laws under test", [d for d in drawn if d[2] in near]),
        ("far-off laws", [d for d in drawn if d[2] not in near]),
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
            if q == 0 or narrow:
                ax.set_title(name, fontsize=10)
            if q == len(TRACKED) - 1 or narrow:
                ax.set_xlabel("time t (s)")
    figure_legend(
        fig,
        methods_of(results),
        [r.label for r in results],
        [_ref_handle(), bound_handle("outside tolerance (final time)")],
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


def rate_and_q(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """Angle-of-attack rate with its bound, and dynamic pressure with the q_max line.

    The commanded rate is the command against the angle applied at the previous step (what the
    runner counts as a violation); the applied rate is that of the applied angle.
    """
    if not any(True for _ in _histories(results)):
        return None
    b = results[0].summary["bounds"]
    fig, axes = stacked_panels(2, r"$\alpha$ rate and dynamic pressure q", narrow=narrow)
    ax_rate, ax_q = axes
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
    shade_outside(ax_rate, -b["alpha_rate_max_dps"], b["alpha_rate_max_dps"])
    ax_rate.set_ylabel(r"$\dot\alpha$ (deg/s)")
    for i, _, method, _, hist in _styled(results):
        _line(ax_q, i, method, hist["t_s"], hist["q_kpa"])
    ax_q.axhline(b["q_max_kpa"], color=BOUND_STYLE["color"], lw=1.0)
    shade_outside(ax_q, None, b["q_max_kpa"])
    ax_q.set_ylabel("q (kPa)")
    ax_q.set_xlabel("time t (s)")
    extra = [
        Line2D([], [], color="0.3", lw=1.6, label="applied"),
        Line2D([], [], color="0.3", lw=0.8, alpha=0.7, label="commanded"),
        bound_handle("outside bounds (q above q_max)"),
    ]
    figure_legend(fig, methods_of(results), [r.label for r in results], extra)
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
            if f"{name}_truth" in hist:  # the effective truth over time, where recorded
                ax.plot(t, hist[f"{name}_truth"], **REFERENCE_STYLE)
                continue
            truth = beta_truth(res, run).get(name)
            if truth is not None and round(truth, 9) not in truths:
                ax.axhline(truth, **REFERENCE_STYLE)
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
    if has_nees:
        ax = axes[k]
        for i, _, method, _, hist in ekf:
            if "beta_nees" in hist:
                _line(ax, i, method, hist["t_s"], hist["beta_nees"], lw=1.0)
        band = next(
            (run["beta_nees_band_95"] for *_, run, _ in ekf if run.get("beta_nees_band_95")),
            NEES_BAND_95,
        )
        lo, hi = band
        ax.axhspan(lo, hi, color="#4DAF4A", alpha=0.12, lw=0)
        ax.set_yscale("log")
        ax.set_ylabel("NEES (log)")
    axes[-1].set_xlabel("time t (s)")
    extra = [
        Line2D([], [], label="truth", **REFERENCE_STYLE),
        Patch(color="0.5", alpha=0.25, label="±2σ (EKF)"),
    ]
    if has_nees:
        extra.append(Patch(color="#4DAF4A", alpha=0.3, label="one-step NEES 95 % band"))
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
    col = _jsbsim_column(hist, "elevator_deg") if hist is not None else None
    if col is None or not len(hist):
        return None
    de = np.abs(hist[col].to_numpy(dtype=float))
    return float(np.mean(de >= elevator_stop_deg(run) - 1e-6))


def _jsbsim_column(hist: pd.DataFrame, quantity: str) -> str | None:
    return next((c for c in JSBSIM_COLUMNS[quantity][0] if c in hist), None)


def jsbsim_tracking(results: Sequence[RunResults], narrow: bool = False) -> Figure | None:
    """JSBSim runs: the autopilot's alpha tracking error and the elevator with its stops."""
    quantities = [
        q for q in JSBSIM_COLUMNS if any(_jsbsim_column(h, q) for *_, h in _histories(results))
    ]
    if not quantities:
        return None
    fig, axes = stacked_panels(
        len(quantities), "JSBSim plant: attitude-autopilot tracking", narrow=narrow
    )
    stops: set[float] = set()
    for ax, quantity in zip(axes, quantities, strict=True):
        for i, _, method, run, hist in _styled(results):
            col = _jsbsim_column(hist, quantity)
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
        3,
        mpl_text(f"Differences from {results[0].label} (B − A), per shared method"),
        narrow=narrow,
    )
    labels = ("h: B − A (m)", "V: B − A (m/s)", r"$\gamma$: B − A (deg)")
    for ax, (col, _, _, _), ylabel in zip(axes, TRACKED, labels, strict=True):
        for j, _, m, h in pairs:
            a = base[m]
            t = a["t_s"].to_numpy(dtype=float)
            t = t[t <= float(h["t_s"].iloc[-1])]
            diff = np.interp(t, h["t_s"], h[col]) - np.interp(t, a["t_s"], a[col])
            _line(ax, None if len(results) == 2 else j - 1, m, t, diff)
        ax.axhline(0.0, **REFERENCE_STYLE)
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time t (s)")
    figure_legend(
        fig,
        list(dict.fromkeys(m for _, _, m, _ in pairs)),
        [mpl_text(r.label) for r in results[1:]],
    )
    return fig
