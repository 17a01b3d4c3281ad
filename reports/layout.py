"""Layout checks of report figures: text boxes that overlap once the figure is drawn.

The layout test renders every report kind's figures (page and phone versions) and fails on any
pair of visible text boxes (tick labels, axis labels, titles, legend entries, annotations) whose
extents overlap, as matplotlib lays them out when the figure is drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

__all__ = ["TextBox", "text_boxes", "text_overlaps"]

#: Overlaps smaller than this (pixels at 100 dpi, each way) are rounding, not a collision.
TOLERANCE_PX = 1.0


@dataclass(frozen=True)
class TextBox:
    """One drawn text: its string and its extent in display pixels."""

    text: str
    box: Bbox


def text_boxes(fig: Figure, dpi: float = 100.0) -> list[TextBox]:
    """The extents of every visible, non-empty text of `fig` once drawn at `dpi`.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (drawn here, on its own Agg canvas, so constrained layout has run).
    dpi : float
        Resolution of the drawing.

    Returns
    -------
    list of TextBox
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    old = fig.dpi
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    drawn: list[Text] = []
    original = Text.draw

    def record(self: Text, renderer) -> None:  # only the texts the draw really draws
        drawn.append(self)
        return original(self, renderer)

    Text.draw = record  # type: ignore[method-assign]
    try:
        canvas.draw()
    finally:
        Text.draw = original  # type: ignore[method-assign]
    try:
        renderer = canvas.get_renderer()
        out = []
        for t in dict.fromkeys(drawn):
            if not t.get_visible() or not t.get_text().strip():
                continue
            box = t.get_window_extent(renderer)
            if box.width <= 0 or box.height <= 0:
                continue
            out.append(TextBox(t.get_text(), box))
        return out
    finally:
        fig.set_dpi(old)


def text_overlaps(fig: Figure, dpi: float = 100.0) -> list[tuple[str, str]]:
    """Pairs of visible texts of `fig` whose boxes overlap by more than a pixel each way.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to check.
    dpi : float
        Resolution of the drawing.

    Returns
    -------
    list of (str, str)
        The strings of each overlapping pair (empty: a clean layout).
    """
    boxes = text_boxes(fig, dpi)
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            w = min(a.box.x1, b.box.x1) - max(a.box.x0, b.box.x0)
            h = min(a.box.y1, b.box.y1) - max(a.box.y0, b.box.y0)
            if w > TOLERANCE_PX and h > TOLERANCE_PX:
                out.append((a.text, b.text))
    return out
