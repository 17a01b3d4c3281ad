"""Render a :class:`~reports.document.Report` as a paginated PDF with matplotlib's ``PdfPages``.

Text pages (A4 portrait) carry the headings, facts, tables and paragraphs, laid out top to
bottom; tables are drawn as text (monospace, wrapped, pass/fail cells shaded and a failing value
marked ✗) and split across pages with their header repeated. Each figure is a vector page of
its own, also A4: every page has one size. Fonts are embedded as TrueType, so the PDF's text
is searchable and extractable.
"""

from __future__ import annotations

import io
import textwrap
from dataclasses import dataclass, field

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure as MplFigure
from matplotlib.patches import Rectangle

from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.style import figure_style, mpl_text

__all__ = ["render_pdf"]

PAGE_W, PAGE_H = 8.27, 11.69  # A4 portrait, inches
MARGIN = 0.55
TEXT_W = PAGE_W - 2 * MARGIN
MONO_EM = 0.602  # DejaVu Sans Mono advance width, in ems
_FILL = {"pass": "#e3f4e1", "warn": "#ffe8c2", "fail": "#fde0dc", "differs": "#fff3c4"}
_INK = {"pass": "#1b5e20", "warn": "#8a4b00", "fail": "#b71c1c"}


@dataclass
class _Pages:
    """The text-page flow: the current page, the cursor (inches from the top), the count."""

    pdf: PdfPages
    footer: str
    page: MplFigure | None = None
    y: float = MARGIN
    n: int = 0
    figure_pages: list[int] = field(default_factory=list)

    def new_page(self) -> MplFigure:
        self.flush()
        self.page = MplFigure(figsize=(PAGE_W, PAGE_H))
        self.y = MARGIN
        return self.page

    def need(self, height: float) -> MplFigure:
        """The current page if `height` inches still fit on it, else a new page."""
        if self.page is None or self.y + height > PAGE_H - MARGIN - 0.25:
            return self.new_page()
        return self.page

    def _footer(self, fig: MplFigure, top: float | None = None) -> None:
        """Write the page footer.

        On a figure page it goes under the caption, `top` inches from the top (the figure's
        legend owns the bottom of the page).
        """
        fig.text(
            0.5 if top is None else 1 - 0.5 / PAGE_W,
            0.22 / fig.get_figheight() if top is None else 1 - top / PAGE_H,
            mpl_text(f"{self.footer} · page {self.n}"),
            ha="center" if top is None else "right",
            va="bottom" if top is None else "baseline",
            fontsize=7,
            color="0.45",
        )

    def flush(self) -> None:
        if self.page is not None:
            self.n += 1
            self._footer(self.page)
            self.pdf.savefig(self.page)
            self.page = None

    def figure(self, block: Figure, name: str) -> None:
        """`block` as an A4 page of its own: its title, its caption under the title, the footer.

        The shared figure is set to the page size for the page, its layout kept below the
        caption (the layout keeps a strip under the suptitle), and put back as it was
        afterwards (the HTML renders it too). Every page of the PDF is A4.
        """
        self.flush()
        self.n += 1
        fig = block.figure
        w, h = fig.get_size_inches()
        caption = _wrap(
            f"{name} (page {self.n}): {block.title}. {block.caption}",
            int((PAGE_W - 1.0) * 72 / (8.5 * 0.55)),
        )
        extra = 0.62 + 0.17 * len(caption)  # the suptitle keeps its room at the top of the rect
        engine = fig.get_layout_engine()
        n_texts = len(fig.texts)
        fig.set_size_inches(PAGE_W, PAGE_H)
        if engine is not None:
            engine.set(rect=(0, 0, 1, 1 - extra / PAGE_H))
        for k, line in enumerate(caption):
            fig.text(
                0.5 / PAGE_W,
                1 - (0.42 + 0.17 * (k + 1)) / PAGE_H,
                mpl_text(line),
                fontsize=8.5,
                color="0.2",
                va="baseline",
            )
        self._footer(fig, top=0.42 + 0.17 * (len(caption) + 1))
        try:
            self.pdf.savefig(fig)
        finally:
            for t in fig.texts[n_texts:]:
                t.remove()
            fig.set_size_inches(w, h)
            if engine is not None:
                engine.set(rect=(0, 0, 1, 1))
        self.figure_pages.append(self.n)

    def text(self, x: float, text: str, size: float, *, dy: float | None = None, **kw) -> None:
        """Write one line at `x` inches from the left on the cursor line, then move down."""
        fig = self.need(size / 72 * 1.5)
        fig.text(
            x / PAGE_W,
            1 - (self.y + size / 72) / PAGE_H,
            mpl_text(text),
            fontsize=size,
            va="baseline",
            **kw,
        )
        self.y += dy if dy is not None else size / 72 * 1.45


def _wrap(text: str, width: int) -> list[str]:
    lines: list[str] = []
    for part in str(text).splitlines() or [""]:
        lines += textwrap.wrap(part, width, break_long_words=True, break_on_hyphens=False) or [""]
    return lines


def _heading(p: _Pages, text: str, size: float, gap: float) -> None:
    p.need(gap + size / 72 * 3.5)  # keep a heading with what follows
    if p.y > MARGIN:
        p.y += gap
    for line in _wrap(text, int(TEXT_W * 72 / (size * 0.58))):
        p.text(MARGIN, line, size, weight="bold")


def _paragraph(p: _Pages, text: str, size: float = 8.5, colour: str = "0.1") -> None:
    for line in _wrap(text, int(TEXT_W * 72 / (size * 0.52))):
        p.text(MARGIN, line, size, color=colour)
    p.y += 0.04


def _layout(table: Table) -> tuple[float, list[int]]:
    """Font size and column widths (characters) that fit the table on the text width.

    Columns shrink widest first, but not below their longest header word and their longest
    value (values up to 24 characters are never broken) unless nothing else fits.
    """
    cells = [
        [row[j].text + (" ✗" if row[j].status == "fail" else "") for row in table.rows]
        for j in range(len(table.columns))
    ]
    natural = [
        max([len(table.columns[j]), *(len(t) for t in cells[j])]) for j in range(len(table.columns))
    ]
    floor = [
        max([*(len(w) for w in table.columns[j].split()), 4, *(min(len(t), 24) for t in cells[j])])
        for j in range(len(table.columns))
    ]
    widths = natural
    for hard in (False, True):
        for size in (7.5, 7.0, 6.5, 6.0, 5.5):
            capacity = int(TEXT_W * 72 / (size * MONO_EM))
            widths = [min(w, 60) for w in natural]
            low = (
                [4] * len(widths)
                if hard
                else [min(f, w) for f, w in zip(floor, widths, strict=True)]
            )
            while sum(widths) + 2 * len(widths) > capacity:
                shrinkable = [j for j in range(len(widths)) if widths[j] > low[j]]
                if not shrinkable:
                    break
                widths[max(shrinkable, key=widths.__getitem__)] -= 1
            if sum(widths) + 2 * len(widths) <= capacity:
                return size, widths
    return 5.5, widths


def _table(p: _Pages, table: Table, show_header: bool = True) -> None:
    if not table.rows:
        _heading(p, table.title, 9.5, 0.12)
        _paragraph(p, table.note, 7.5, "0.35")
        return
    size, widths = _layout(table)
    char = size * MONO_EM / 72
    line_h = size / 72 * 1.3
    xs = [MARGIN]
    for w in widths:
        xs.append(xs[-1] + (w + 2) * char)

    def cells(texts: list[str]) -> list[list[str]]:
        return [_wrap(t, w) for t, w in zip(texts, widths, strict=True)]

    header = cells(table.columns)

    def draw_row(wrapped: list[list[str]], statuses: list, bold: bool) -> None:
        height = max(len(c) for c in wrapped) * line_h + 0.05
        fig = p.page
        top = p.y
        for j, lines in enumerate(wrapped):
            status = statuses[j]
            colour = "#eceff2" if bold else _FILL.get(status)
            if colour:
                fig.add_artist(
                    Rectangle(
                        (xs[j] / PAGE_W, 1 - (top + height) / PAGE_H),
                        (xs[j + 1] - xs[j]) / PAGE_W,
                        height / PAGE_H,
                        transform=fig.transFigure,
                        facecolor=colour,
                        edgecolor="none",
                        zorder=0,
                    )
                )
            for k, line in enumerate(lines):
                fig.text(
                    (xs[j] + char) / PAGE_W,
                    1 - (top + 0.035 + (k + 0.78) * line_h) / PAGE_H,
                    mpl_text(line),
                    fontsize=size,
                    family="DejaVu Sans Mono",
                    weight="bold" if bold or status == "fail" else "normal",
                    color=_INK.get(status, "0.1"),
                    va="baseline",
                )
        fig.add_artist(
            Rectangle(
                (MARGIN / PAGE_W, 1 - (top + height) / PAGE_H),
                (xs[-1] - MARGIN) / PAGE_W,
                0.0008,
                transform=fig.transFigure,
                facecolor="#c9ced4",
                edgecolor="none",
            )
        )
        p.y += height

    header_h = max(len(c) for c in header) * line_h + 0.05
    _heading(p, table.title, 9.5, 0.12)
    p.need(header_h * 2)
    if show_header:
        draw_row(header, [None] * len(widths), bold=True)
    for row in table.rows:
        wrapped = cells([c.text + (" ✗" if c.status == "fail" else "") for c in row])
        h = max(len(c) for c in wrapped) * line_h + 0.05
        if p.y + h > PAGE_H - MARGIN - 0.25:
            p.new_page()
            _heading(p, table.title + " (continued)", 9.5, 0.0)
            if show_header:
                draw_row(header, [None] * len(widths), bold=True)
        draw_row(wrapped, [c.status for c in row], bold=False)
    if table.note:
        p.y += 0.05
        _paragraph(p, table.note, 7.5, "0.35")


def _facts(p: _Pages, facts: Facts) -> None:
    rows = [[Cell(k), Cell(v)] for k, v in facts.items]
    _table(p, Table(facts.title, ["", ""], rows), show_header=False)


def _section(p: _Pages, section: Section, first_figure: int) -> int:
    _heading(p, section.title, 13, 0.25)
    figs = section.figures
    if figs:
        last = first_figure + len(figs) - 1
        _paragraph(
            p,
            f"Figures {first_figure}-{last} follow, one per page."
            if len(figs) > 1
            else f"Figure {first_figure} follows on the next page.",
        )
    for block in section.blocks:
        if isinstance(block, Table):
            _table(p, block)
        elif isinstance(block, Facts):
            _facts(p, block)
        elif isinstance(block, Paragraph):
            _paragraph(p, block.text, 8.5, "#b71c1c" if " failed: " in block.text else "0.1")
    for k, f in enumerate(figs):
        p.figure(f, f"Figure {first_figure + k}")
    return first_figure + len(figs)


def render_pdf(report: Report) -> bytes:
    """The whole report as PDF bytes: text pages, then each section's figure pages."""
    buf = io.BytesIO()
    with (
        figure_style(),
        PdfPages(buf, metadata={"Title": report.title, "Creator": "tmpsp-harness reports"}) as pdf,
    ):
        p = _Pages(pdf, footer=report.title)
        p.new_page()
        for line in _wrap(report.title, 60):
            p.text(MARGIN, line, 17, weight="bold")
        _paragraph(p, report.subtitle, 9, "0.35")
        n_fig = 1
        for section in report.sections:
            n_fig = _section(p, section, n_fig)
        p.flush()
    return buf.getvalue()
