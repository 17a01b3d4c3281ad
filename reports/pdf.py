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

__all__ = ["MIN_FILL", "MIN_SPLIT_ROWS", "render_pdf", "render_pdf_pages", "write_outline"]

PAGE_W, PAGE_H = 8.27, 11.69  # A4 portrait, inches
MARGIN = 0.55
TEXT_W = PAGE_W - 2 * MARGIN
#: The lowest a text line may reach (inches from the top; the footer is below).
BOTTOM = PAGE_H - MARGIN - 0.25
MONO_EM = 0.602  # DejaVu Sans Mono advance width, in ems
_FILL = {"pass": "#e3f4e1", "warn": "#ffe8c2", "fail": "#fde0dc", "differs": "#fff3c4"}
_INK = {"pass": "#1b5e20", "warn": "#8a4b00", "fail": "#b71c1c"}


#: A text page less full than this (a fraction of its height) is joined to the figure that
#: follows it (the figure is drawn below the text, on the same page), unless it ends a section.
MIN_FILL = 1 / 3
#: A table splits across pages only with at least this many rows on each side.
MIN_SPLIT_ROWS = 3


@dataclass
class _Pages:
    """The text-page flow: the drawing operations of the current page, the cursor, the count.

    A page is a list of operations (each draws on a matplotlib figure), replayed when the page
    is written, so a short page can be carried onto the figure page that follows it, and a
    table that would split badly can be taken back and started on the next page.
    """

    pdf: PdfPages
    footer: str
    ops: list | None = None
    y: float = MARGIN
    n: int = 0
    figure_pages: list[int] = field(default_factory=list)
    #: (level, title, page index from 0) of each section and figure: the PDF outline.
    outline: list[tuple[int, str, int]] = field(default_factory=list)
    #: Page fill of every text page written: (page number, fraction, ends a section).
    fills: list[tuple[int, float, bool]] = field(default_factory=list)
    section_end: bool = False

    @property
    def page(self) -> list | None:
        return self.ops

    def new_page(self) -> list:
        self.flush()
        self.ops = []
        self.y = MARGIN
        return self.ops

    def need(self, height: float) -> list:
        """The current page if `height` inches still fit on it, else a new page."""
        if self.ops is None or self.y + height > BOTTOM:
            return self.new_page()
        return self.ops

    def add(self, op) -> None:
        """Add a drawing operation ``op(fig)`` to the current page."""
        if self.ops is None:
            self.new_page()
        self.ops.append(op)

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

    def fill(self) -> float:
        """How full the current page is (a fraction of the usable height)."""
        return (self.y - MARGIN) / (BOTTOM - MARGIN)

    def flush(self) -> None:
        if self.ops is not None and self.ops:
            self.n += 1
            self.fills.append((self.n, self.fill(), self.section_end))
            page = MplFigure(figsize=(PAGE_W, PAGE_H))
            for op in self.ops:
                op(page)
            self._footer(page)
            self.pdf.savefig(page)
        self.ops = None
        self.section_end = False

    def mark(self, level: int, title: str) -> None:
        """An outline entry for `title` on the current page."""
        if self.ops is None:
            self.new_page()
        self.outline.append((level, title, self.n))  # the page being filled is number n + 1

    def figure(self, block: Figure, name: str) -> None:
        """`block` on a page: below the short text page before it, else on an A4 page of its own.

        Its title and caption go above it, the footer under the caption. The shared figure is
        set to the page size for the page, its layout kept below the caption (and below the
        carried text), and put back as it was afterwards (the HTML renders it too). Every
        page of the PDF is A4.
        """
        fig = block.figure
        w, h = fig.get_size_inches()
        carried: list = []
        top0 = 0.0
        natural = h * min(1.0, TEXT_W / w)
        if self.ops and self.fill() < MIN_FILL and natural <= BOTTOM - self.y - 1.0:
            carried, top0 = self.ops, self.y  # the short page's text goes above the figure
            self.ops = None
        else:
            self.flush()
        self.n += 1
        caption = _wrap(
            f"{name} (page {self.n}): {block.title}. {block.caption}",
            int((PAGE_W - 1.0) * 72 / (8.5 * 0.55)),
        )
        extra = top0 + 0.62 + 0.17 * len(caption)  # the suptitle keeps its room
        engine = fig.get_layout_engine()
        n_texts, n_artists = len(fig.texts), len(fig.artists)
        fig.set_size_inches(PAGE_W, PAGE_H)
        if engine is not None:
            engine.set(rect=(0, 0, 1, 1 - extra / PAGE_H))
        for op in carried:
            op(fig)
        for k, line in enumerate(caption):
            fig.text(
                0.5 / PAGE_W,
                1 - (top0 + 0.42 + 0.17 * (k + 1)) / PAGE_H,
                mpl_text(line),
                fontsize=8.5,
                color="0.2",
                va="baseline",
            )
        self._footer(fig, top=top0 + 0.42 + 0.17 * (len(caption) + 1))
        self.outline.append((1, f"{name}: {block.title}", self.n - 1))
        try:
            self.pdf.savefig(fig)
        finally:
            for t in fig.texts[n_texts:]:
                t.remove()
            for a in fig.artists[n_artists:]:
                a.remove()
            fig.set_size_inches(w, h)
            if engine is not None:
                engine.set(rect=(0, 0, 1, 1))
        self.figure_pages.append(self.n)

    def text(self, x: float, text: str, size: float, *, dy: float | None = None, **kw) -> None:
        """Write one line at `x` inches from the left on the cursor line, then move down."""
        self.need(size / 72 * 1.5)
        y = self.y
        self.add(
            lambda fig: fig.text(
                x / PAGE_W,
                1 - (y + size / 72) / PAGE_H,
                mpl_text(text),
                fontsize=size,
                va="baseline",
                **kw,
            )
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
        top = p.y

        def op(fig: MplFigure) -> None:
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

        p.add(op)
        p.y += height

    wrapped_rows = [
        cells([c.text + (" ✗" if c.status == "fail" else "") for c in row]) for row in table.rows
    ]
    heights = [max(len(c) for c in w) * line_h + 0.05 for w in wrapped_rows]
    header_h = max(len(c) for c in header) * line_h + 0.05
    n = len(table.rows)

    def start(title: str, gap: float) -> None:
        _heading(p, title, 9.5, gap)
        p.need(header_h + heights[0])
        if show_header:
            draw_row(header, [None] * len(widths), bold=True)

    def fitting(i: int) -> int:
        """The end of the rows from `i` that fit on this page, split by the rules."""
        y, j = p.y, i
        while j < n and y + heights[j] <= BOTTOM:
            y += heights[j]
            j += 1
        if j < n and n - j < MIN_SPLIT_ROWS:  # leave at least 3 rows for the next page
            j = n - MIN_SPLIT_ROWS
        return j

    fresh = p.ops is None or p.y <= MARGIN + 1e-9
    p.need(0.4)
    snapshot = (p.ops, len(p.ops or []), p.y, p.n)
    start(table.title, 0.12)
    j = fitting(0)
    if j < min(MIN_SPLIT_ROWS, n) and not fresh and p.n == snapshot[3] and p.ops is snapshot[0]:
        # fewer than three rows fit here: take the table back and start it on the next page
        del p.ops[snapshot[1] :]
        p.y = snapshot[2]
        p.new_page()
        start(table.title, 0.0)
        j = fitting(0)
    i = 0
    while i < n:
        j = max(j, i + 1)  # a row taller than a page still goes somewhere
        for k in range(i, j):
            draw_row(wrapped_rows[k], [c.status for c in table.rows[k]], bold=False)
        i = j
        if i < n:
            p.new_page()
            start(table.title + " (continued)", 0.0)
            j = fitting(i)
    if table.note:
        p.y += 0.05
        _paragraph(p, table.note, 7.5, "0.35")


def _facts(p: _Pages, facts: Facts) -> None:
    rows = [[Cell(k), Cell(v)] for k, v in facts.items]
    _table(p, Table(facts.title, ["", ""], rows), show_header=False)


def _section(p: _Pages, section: Section, first_figure: int) -> int:
    p.section_end = False
    _heading(p, section.title, 13, 0.25)
    p.mark(0, section.title)
    figs = section.figures
    if figs:
        last = first_figure + len(figs) - 1
        _paragraph(
            p,
            f"Figures {first_figure}–{last} follow."
            if len(figs) > 1
            else f"Figure {first_figure} follows.",
        )
    for block in section.blocks:
        if isinstance(block, Table):
            _table(p, block)
        elif isinstance(block, Facts):
            _facts(p, block)
        elif isinstance(block, Paragraph):
            colour = {"warning": "#8a4b00", "verdict": "0.05"}.get(
                block.kind, "#b71c1c" if " failed: " in block.text else "0.1"
            )
            size = 9.5 if block.kind == "verdict" else 8.5
            _paragraph(p, block.text, size, colour)
    p.section_end = True
    for k, f in enumerate(figs):
        p.figure(f, f"Figure {first_figure + k}")
    return first_figure + len(figs)


def _pdf_string(text: str) -> bytes:
    """A PDF text string (UTF-16BE with its byte-order mark: any title, escaped by the writer)."""
    return b"\xfe\xff" + text.encode("utf-16-be")


def write_outline(pdf: PdfPages, outline: list[tuple[int, str, int]]) -> None:
    """Add the PDF outline (bookmarks): each section, its figures beneath it.

    Written through matplotlib's PDF writer before the file is closed: the outline items, and
    the catalog again (the writer's cross-reference table keeps its last copy) naming them
    and opening the viewer on them.
    """
    from matplotlib.backends.backend_pdf import Name

    f = pdf._file  # the open PdfFile: the only way to reach its catalog
    pages = f.pageList
    entries = [(lv, t, pg) for lv, t, pg in outline if 0 <= pg < len(pages)]
    if not entries:
        return
    root = f.reserveObject("outlines")
    refs = [f.reserveObject("outline item") for _ in entries]
    parents: list[int | None] = []
    last_top: int | None = None
    for k, (level, _, _) in enumerate(entries):
        if level == 0 or last_top is None:
            parents.append(None)
            last_top = k
        else:
            parents.append(last_top)
    children: dict[int | None, list[int]] = {}
    for k, parent in enumerate(parents):
        children.setdefault(parent, []).append(k)
    for k, (_, title, page) in enumerate(entries):
        siblings = children[parents[k]]
        at = siblings.index(k)
        item = {
            "Title": _pdf_string(title),
            "Parent": root if parents[k] is None else refs[parents[k]],
            "Dest": [pages[page], Name("XYZ"), None, None, None],
        }
        if at > 0:
            item["Prev"] = refs[siblings[at - 1]]
        if at < len(siblings) - 1:
            item["Next"] = refs[siblings[at + 1]]
        kids = children.get(k, [])
        if kids:
            item.update(First=refs[kids[0]], Last=refs[kids[-1]], Count=len(kids))
        f.writeObject(refs[k], item)
    top = children[None]
    f.writeObject(
        root,
        {"Type": Name("Outlines"), "First": refs[top[0]], "Last": refs[top[-1]], "Count": len(top)},
    )
    f.writeObject(
        f.rootObject,
        {
            "Type": Name("Catalog"),
            "Pages": f.pagesObject,
            "Outlines": root,
            "PageMode": Name("UseOutlines"),
        },
    )


def render_pdf(report: Report) -> bytes:
    """The whole report as PDF bytes, with its outline (one entry per section and figure).

    Text pages flow the headings, tables and paragraphs; each figure follows its section's
    text, on the same page when that page is less than a third full, else on a page of its
    own. Tables split only between rows, with at least three rows on each side, and repeat
    their header.
    """
    return render_pdf_pages(report)[0]


def render_pdf_pages(report: Report) -> tuple[bytes, list[tuple[int, float, bool]]]:
    """:func:`render_pdf` and the fill of each text page (page, fraction, ends a section)."""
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
        p.section_end = True
        p.flush()
        write_outline(pdf, p.outline)
    return buf.getvalue(), p.fills
