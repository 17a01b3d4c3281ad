"""The one figure style of reports: a fixed colour per method, the reference dashed, bounds shaded.

Every figure of every report is drawn inside :func:`figure_style` and takes its colours from
:func:`method_colour`, so a method has the same colour in a run report, a campaign report and a
comparison. In a comparison the results differ by line style (:func:`result_linestyle`) and
marker (:func:`result_marker`); the reference is always black and dashed; regions outside a
bound are shaded light red.
"""

from __future__ import annotations

import contextlib
import zlib
from collections.abc import Iterator

import matplotlib

matplotlib.use("Agg")  # reports never open a window; must precede pyplot
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

__all__ = [
    "BOUND_STYLE",
    "FIG_WIDTH_IN",
    "NARROW_WIDTH_IN",
    "REFERENCE_STYLE",
    "figure_style",
    "mpl_text",
    "method_colour",
    "method_linestyle",
    "result_linestyle",
    "result_marker",
    "shade_outside",
]

#: Width of every figure (A4 portrait width), inches; heights follow the number of panels.
FIG_WIDTH_IN = 8.27
#: Width of the phone version of a figure (HTML below 640 px), inches: at 10 pt the text is
#: about 12 px high on a 390 px screen.
NARROW_WIDTH_IN = 4.3

#: Colours of the known methods (colour-blind safe, Okabe-Ito), fixed everywhere.
METHOD_COLOURS: dict[str, str] = {
    "proposed": "#0072B2",  # blue
    "proposed_paper_penalty": "#E69F00",  # orange: never a shade of proposed's blue
    "tmpsp_classic": "#D55E00",  # vermillion
    "mpsp": "#009E73",  # green
    "open_loop": "#CC79A7",  # purple
    "proposed_q": "#6A3D9A",  # dark violet: proposed with the q path constraint
    "nmpc": "#56B4E9",  # sky blue: the converged optimum proposed is measured against
}
#: Line styles of the known methods in a single result: where two laws overlap (proposed and
#: proposed_paper_penalty track to within metres), the gaps of the later one show the other.
METHOD_LINESTYLES: dict[str, str | tuple] = {
    "proposed": "-",
    "proposed_paper_penalty": (0, (6, 2, 1, 2)),
    "tmpsp_classic": (0, (1, 1.5)),
    "mpsp": "-.",
    "open_loop": (0, (3, 1, 1, 1, 1, 1)),
    "proposed_q": (0, (4, 1.5)),
    "nmpc": (0, (8, 2, 2, 2)),
}
# Any other method gets one of these, chosen by a stable hash of its name.
_SPARE_COLOURS = ("#8C564B", "#7F7F7F", "#BCBD22", "#17BECF", "#9467BD")

#: The reference trajectory: black, dashed, over the methods (a law that tracks it hides it).
REFERENCE_STYLE: dict = {"color": "black", "linestyle": (0, (5, 3)), "linewidth": 1.0, "zorder": 3}
#: Regions outside a bound: light red, behind the lines.
BOUND_STYLE: dict = {"color": "#E41A1C", "alpha": 0.12, "linewidth": 0, "zorder": 0}

# Line styles per compared result; none is dashed like the reference.
_RESULT_LINESTYLES = ("-", ":", "-.", (0, (1, 1, 3, 1)), (0, (6, 1, 1, 1, 1, 1)))
_RESULT_MARKERS = ("o", "^", "s", "D", "v", "P")

_RC = {
    "font.family": "DejaVu Sans",
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "figure.titlesize": 12,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.4,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "svg.fonttype": "none",  # SVG text stays text: smaller files, selectable
    "pdf.fonttype": 42,  # embedded TrueType: PDF text is searchable and extractable
    "axes.formatter.useoffset": False,
}


@contextlib.contextmanager
def figure_style() -> Iterator[None]:
    """Context in which every report figure is created and saved (matplotlib rcParams)."""
    with plt.rc_context(_RC):
        yield


def method_colour(method: str) -> str:
    """The colour of `method`, identical in every figure of every report."""
    if method in METHOD_COLOURS:
        return METHOD_COLOURS[method]
    return _SPARE_COLOURS[zlib.crc32(method.encode()) % len(_SPARE_COLOURS)]


def method_linestyle(method: str) -> str | tuple:
    """The line style of `method` in a single result (a comparison styles by result)."""
    if method in METHOD_LINESTYLES:
        return METHOD_LINESTYLES[method]
    return _RESULT_LINESTYLES[zlib.crc32(method.encode()) % len(_RESULT_LINESTYLES)]


def result_linestyle(index: int) -> str | tuple:
    """The line style of the `index`-th compared result (0 is solid; never the reference's)."""
    return _RESULT_LINESTYLES[index % len(_RESULT_LINESTYLES)]


def result_marker(index: int) -> str:
    """The scatter marker of the `index`-th compared result."""
    return _RESULT_MARKERS[index % len(_RESULT_MARKERS)]


def mpl_text(text: object) -> str:
    """`text` made safe for matplotlib: a ``$`` from a scenario or label is not mathtext."""
    return str(text).replace("$", r"\$")


def shade_outside(
    ax: Axes,
    low: float | None = None,
    high: float | None = None,
    *,
    axis: str = "y",
    label: str | None = "outside bounds",
) -> None:
    """Shade the regions of `ax` below `low` and above `high` (either may be None).

    Call it after drawing the data: the view is widened to show the bounds with a margin, and
    the shading (which reaches far beyond) does not autoscale the axis.
    """
    span = ax.axhspan if axis == "y" else ax.axvspan
    get_lim, set_lim = (ax.get_ylim, ax.set_ylim) if axis == "y" else (ax.get_xlim, ax.set_xlim)
    lo_view, hi_view = get_lim()
    if low is not None:
        lo_view = min(lo_view, low)
    if high is not None:
        hi_view = max(hi_view, high)
    if (ax.get_yscale() if axis == "y" else ax.get_xscale()) == "log":
        lo_view, hi_view = lo_view / 1.3, hi_view * 1.3
        below, above = lo_view / 100.0, hi_view * 100.0
    else:
        pad = 0.06 * (hi_view - lo_view)
        lo_view, hi_view = lo_view - pad, hi_view + pad
        far = 10.0 * (hi_view - lo_view)  # finite: huge spans mis-render in vector backends
        below, above = lo_view - far, hi_view + far
    first = True
    for lo, hi in ((below, low), (high, above)):
        if lo is None or hi is None:
            continue
        span(lo, hi, label=label if first else None, **BOUND_STYLE)
        first = False
    set_lim(lo_view, hi_view)
