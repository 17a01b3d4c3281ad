"""The content of a report, independent of its format: sections of facts, tables and figures.

:mod:`reports.content` fills a :class:`Report` from results; :mod:`reports.html` and
:mod:`reports.pdf` render the same :class:`Report`, so the two formats cannot disagree. Every
string here is plain text (from a scenario, a result or the harness); the renderers escape it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from matplotlib.figure import Figure as MplFigure

__all__ = ["Cell", "Facts", "Figure", "Paragraph", "Report", "Section", "Table", "figure_key"]

Status = Literal["pass", "warn", "fail", "differs"] | None


@dataclass(frozen=True)
class Cell:
    """One table cell: its text and, when it is judged, ``pass``/``warn``/``fail``.

    ``warn`` is amber: within the bounds but a health requirement (or a margin within 1.5x of
    its range) asks for a look. ``differs`` marks a value that is not the same in every
    compared result. ``link`` is the key of a figure that shows what the cell says (the HTML
    links to it, the PDF names it).
    """

    text: str
    status: Status = None
    numeric: bool = False
    link: str | None = None


@dataclass
class Table:
    """A table with a header row; ``rows`` are lists of :class:`Cell` as long as ``columns``."""

    title: str
    columns: list[str]
    rows: list[list[Cell]]
    note: str = ""

    def __post_init__(self) -> None:
        for row in self.rows:
            if len(row) != len(self.columns):
                raise ValueError(
                    f"table {self.title!r}: a row of {len(row)} cells, expected {len(self.columns)}"
                )


@dataclass
class Facts:
    """Name/value pairs (scenario, provenance), rendered as a two-column list."""

    title: str
    items: list[tuple[str, str]]


@dataclass
class Paragraph:
    """A paragraph of plain text.

    ``kind`` styles it: ``"verdict"`` (the sentence a report opens with), ``"warning"`` (what
    looks wrong and why), or plain (``""``); ``link`` names a figure it refers to.
    """

    text: str
    kind: str = ""
    link: str | None = None


@dataclass
class Figure:
    """A matplotlib figure with its title and caption (the figure has its own suptitle).

    ``narrow`` is the same figure drawn for a phone (stacked panels, narrower), which the
    HTML shows below its breakpoint; the PDF uses ``figure``. ``make_narrow`` draws it on
    first use (:meth:`phone`), so a report that never shows it never draws it.
    """

    title: str
    figure: MplFigure
    caption: str = ""
    narrow: MplFigure | None = None
    make_narrow: Callable[[], MplFigure | None] | None = None

    @property
    def key(self) -> str:
        """A stable anchor for the figure (``fig-`` and its title, lower case, dashed)."""
        return figure_key(self.title)

    def phone(self) -> MplFigure | None:
        """The phone version, drawn now if it was not yet (None if the figure has none)."""
        if self.narrow is None and self.make_narrow is not None:
            self.narrow = self.make_narrow()
            self.make_narrow = None
        return self.narrow


def figure_key(title: str) -> str:
    """The anchor of the figure titled `title` (what a :class:`Cell`'s ``link`` names)."""
    return "fig-" + ("-".join(re.findall(r"\w+", title.lower())) or "figure")


Block = Table | Facts | Paragraph | Figure


@dataclass
class Section:
    """A titled section; ``key`` is a stable identifier (the HTML ``id``)."""

    key: str
    title: str
    blocks: list[Block] = field(default_factory=list)

    @property
    def figures(self) -> list[Figure]:
        """The figures of the section, in order."""
        return [b for b in self.blocks if isinstance(b, Figure)]

    @property
    def tables(self) -> list[Table]:
        """The tables of the section, in order."""
        return [b for b in self.blocks if isinstance(b, Table)]


@dataclass
class Report:
    """A whole report: a title, a subtitle and its sections in reading order."""

    title: str
    subtitle: str
    sections: list[Section]

    @property
    def figures(self) -> list[Figure]:
        """Every figure of the report, in order."""
        return [f for s in self.sections for f in s.figures]

    def close(self) -> None:
        """Release the matplotlib figures (call once every format is rendered)."""
        import matplotlib.pyplot as plt

        for f in self.figures:
            plt.close(f.figure)
            if f.narrow is not None:
                plt.close(f.narrow)
