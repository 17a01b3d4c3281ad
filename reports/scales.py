"""Axis limits that show the decision: the laws under test set the view, the far-off laws clip.

A scenario's ``[expect]`` names the laws under test (``within``): their values, and the limit
line, set each panel's limits. A comparison law whose values stay near that view widens it a
little (so ``proposed`` at 156 kPa is drawn beside ``proposed_q`` at 149 kPa and the 150 kPa
limit); one far beyond it (``mpsp`` at 668 kPa) is clipped at the frame, where an arrow marks
the time of its extreme and a label gives its value. The limit line is always inside the view.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes

__all__ = [
    "NEAR_FRACTION",
    "Series",
    "expectations",
    "focus_limits",
    "mark_clipped",
    "under_test",
]

#: A comparison law is drawn in full when it widens the view by at most this fraction of the
#: view set by the laws under test and the limit; beyond that it is clipped at the frame.
NEAR_FRACTION = 0.35
#: Padding of the view, a fraction of its span on each side.
PAD_FRACTION = 0.06


@dataclass
class Series:
    """One method's values in a panel (what the limits are computed from).

    Attributes
    ----------
    method : str
        The method (colour and label).
    x, y : numpy.ndarray
        Abscissa and values, shape (n,).
    focus : bool
        A law under test (its values always inside the view).
    """

    method: str
    x: np.ndarray
    y: np.ndarray
    focus: bool


def expectations(results: Iterable) -> dict[str, str]:
    """Method -> its ``[expect]`` value, as the run rows or the campaign rows record it.

    A method recorded with several expectations (a comparison of scenarios) keeps ``within``
    if any result expects it.
    """
    out: dict[str, str] = {}
    for res in results:
        pairs: list[tuple[str, str]] = []
        if getattr(res, "kind", "") == "run":
            pairs = [(r["method"], r.get("expect")) for r in res.runs]
        else:
            t = res.results
            if len(t) and "expect" in t and "method" in t:
                pairs = [(str(m), e) for m, e in zip(t["method"], t["expect"], strict=True)]
        for method, expect in pairs:
            if not isinstance(expect, str) or not expect:
                continue
            if out.get(method) != "within":
                out[method] = expect
    return out


def under_test(results: Sequence, fallback: Sequence[str] = ()) -> list[str]:
    """The laws under test: methods whose ``[expect]`` is ``within``, in method order.

    Parameters
    ----------
    results : sequence of RunResults or CampaignResults
        The results of the report.
    fallback : sequence of str
        The laws under test when no result records an expectation (older results).

    Returns
    -------
    list of str
        Never empty while the results have a method: with no expectation and no fallback,
        every method is under test.
    """
    methods = list(dict.fromkeys(m for r in results for m in r.methods))
    exp = expectations(results)
    if exp:
        return [m for m in methods if exp.get(m) == "within"]
    chosen = [m for m in methods if m in set(fallback)]
    return chosen or methods


def _finite(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    return a[np.isfinite(a)]


def focus_limits(
    series: Sequence[Series],
    lines: Sequence[float] = (),
    *,
    floor: float | None = None,
    near: float = NEAR_FRACTION,
    pad: float = PAD_FRACTION,
) -> tuple[float, float]:
    """The view of a panel: the laws under test and the limit lines, widened by near laws.

    Parameters
    ----------
    series : sequence of Series
        Every method drawn in the panel.
    lines : sequence of float
        Limit lines (always inside the view).
    floor : float, optional
        A value the view never goes below (0 for magnitudes).
    near : float
        A comparison law is kept in view when it widens it by at most `near` of its span.
    pad : float
        Padding on each side, a fraction of the span.

    Returns
    -------
    (float, float)
        The limits.
    """
    core = [_finite(s.y) for s in series if s.focus]
    core = [c for c in core if c.size]
    if not core:  # no law under test in this panel: every law sets it
        core = [c for c in (_finite(s.y) for s in series) if c.size]
    values = np.concatenate([*core, np.asarray(list(lines), dtype=float)]) if core or lines else []
    if not len(values):
        return (0.0, 1.0)
    lo, hi = float(np.min(values)), float(np.max(values))
    span = hi - lo if hi > lo else max(abs(hi), 1.0) * 0.1
    for s in series:
        if s.focus:
            continue
        y = _finite(s.y)
        if not y.size:
            continue
        if float(y.min()) >= lo - near * span and float(y.max()) <= hi + near * span:
            lo, hi = min(lo, float(y.min())), max(hi, float(y.max()))
    span = hi - lo if hi > lo else max(abs(hi), 1.0) * 0.1
    lo, hi = lo - pad * span, hi + pad * span
    if floor is not None:
        lo = max(lo, floor)
    return lo, hi


def mark_clipped(
    ax: Axes,
    series: Sequence[Series],
    limits: tuple[float, float],
    colour_of,
    unit: str = "",
    digits: int = 4,
) -> list[str]:
    """Mark each series that leaves `limits`: an arrow at the frame and its extreme value.

    The arrow sits at the abscissa of the extreme, on the frame it leaves by; the label
    ("mpsp max 668 kPa") is stacked inside the frame, one line per clipped law.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel (its limits are set to `limits`).
    series : sequence of Series
        The methods drawn.
    limits : (float, float)
        The view.
    colour_of : callable
        Method -> colour.
    unit : str
        The unit written after the value.
    digits : int
        Significant digits of the value.

    Returns
    -------
    list of str
        The methods clipped.
    """
    lo, hi = limits
    ax.set_ylim(lo, hi)
    clipped: list[str] = []
    n_top = n_bottom = 0
    for s in series:
        y = np.asarray(s.y, dtype=float)
        ok = np.isfinite(y)
        if not ok.any():
            continue
        for side in ("max", "min"):
            k = int(
                np.nanargmax(np.where(ok, y, -np.inf))
                if side == "max"
                else np.nanargmin(np.where(ok, y, np.inf))
            )
            v = float(y[k])
            if (side == "max" and v <= hi) or (side == "min" and v >= lo):
                continue
            top = side == "max"
            edge = hi if top else lo
            colour = colour_of(s.method)
            ax.plot(
                [s.x[k]],
                [edge],
                marker="^" if top else "v",
                ms=8,
                color=colour,
                clip_on=False,
                zorder=6,
                ls="",
            )
            row = n_top if top else n_bottom
            text = f"{s.method} {side} {v:.{digits}g} {unit}".rstrip() + (" ↑" if top else " ↓")
            ax.text(
                0.01,
                (0.955 - 0.105 * row) if top else (0.045 + 0.105 * row),
                text,
                transform=ax.transAxes,
                ha="left",
                va="top" if top else "bottom",
                fontsize=8,
                color=colour,
                zorder=7,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
            )
            if top:
                n_top += 1
            else:
                n_bottom += 1
            if s.method not in clipped:
                clipped.append(s.method)
    return clipped
