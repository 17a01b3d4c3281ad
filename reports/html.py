"""Render a :class:`~reports.document.Report` as one self-contained HTML file.

Figures are embedded as SVG data URIs; the page loads nothing (its Content-Security-Policy
forbids any fetch and any script); every string is escaped with :func:`html.escape`; the layout
reflows to a phone's width: below 640 px each table row becomes a card of labelled values (no
sideways scrolling) and each figure is swapped for its phone version (stacked, narrower
panels, so its text stays about as large as the page's).
"""

from __future__ import annotations

import base64
import html
import io

from reports.document import Cell, Facts, Figure, Paragraph, Report, Section, Table
from reports.style import figure_style

__all__ = ["figure_svg", "render_html"]

_CSS = """
:root { --pass: #e3f4e1; --pass-ink: #1b5e20; --fail: #fde0dc; --fail-ink: #b71c1c;
        --differs: #fff3c4; --warn: #ffe8c2; --warn-ink: #8a4b00;
        --rule: #d0d4da; --muted: #5f6670; }
* { box-sizing: border-box; }
body { margin: 0 auto; max-width: 1180px; padding: 0 1rem 3rem;
       font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: #1d2125; background: #fff; }
header.report { padding: 1.2rem 0 0.6rem; border-bottom: 2px solid #1d2125; }
h1 { font-size: 1.55rem; margin: 0 0 0.3rem; overflow-wrap: anywhere; }
h2 { font-size: 1.25rem; margin: 2.2rem 0 0.6rem; padding-bottom: 0.2rem;
     border-bottom: 1px solid var(--rule); }
h3 { font-size: 1.02rem; margin: 1.4rem 0 0.4rem; }
p.subtitle, p.note, figcaption { color: var(--muted); }
p.note { font-size: 0.88rem; margin: 0.3rem 0 0; }
nav.toc ol { margin: 0.6rem 0; padding-left: 1.3rem; }
.table-wrap { overflow-x: auto; -webkit-overflow-scrolling: touch; max-width: 100%; }
table { border-collapse: collapse; font-size: 0.86rem; margin: 0.2rem 0; }
th, td { border: 1px solid var(--rule); padding: 0.22rem 0.5rem; text-align: left;
         vertical-align: top; }
th { background: #f1f3f5; font-weight: 600; min-width: 4.5em; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.pass { background: var(--pass); color: var(--pass-ink); }
td.fail { background: var(--fail); color: var(--fail-ink); font-weight: 600; }
td.fail::after { content: " \\2717"; }
td.differs { background: var(--differs); }
td.warn { background: var(--warn); color: var(--warn-ink); }
td a, p a { color: inherit; }
p.verdict { font-weight: 600; font-size: 1.05rem; }
p.warning { background: var(--warn); color: var(--warn-ink); border-radius: 4px;
            padding: 0.35rem 0.6rem; overflow-wrap: anywhere; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: 0.15rem 1rem;
           margin: 0.2rem 0; font-size: 0.9rem; }
dl.facts dt { color: var(--muted); }
dl.facts dd { margin: 0; overflow-wrap: anywhere; font-family: ui-monospace, "DejaVu Sans Mono",
              monospace; font-size: 0.85rem; }
figure { margin: 1.2rem 0 1.8rem; }
figure img { display: block; width: 100%; max-width: 820px; height: auto; }
figcaption { font-size: 0.88rem; max-width: 820px; margin-top: 0.3rem; }
p.failure { color: var(--fail-ink); overflow-wrap: anywhere; }
footer { margin-top: 3rem; color: var(--muted); font-size: 0.8rem; }
section#verdict { background: #f6f8fa; border: 1px solid var(--rule); border-radius: 6px;
                  padding: 0.2rem 1rem 0.8rem; margin-top: 1rem; }
section#verdict h2 { margin-top: 0.8rem; }
section#verdict > p:first-of-type { font-weight: 600; font-size: 1.05rem; }
@media (max-width: 640px) {
  body { font-size: 14px; padding: 0 0.6rem 2rem; }
  h1 { font-size: 1.25rem; }
  dl.facts { grid-template-columns: 1fr; }
  dl.facts dt { margin-top: 0.35rem; }
  table.cards, table.cards thead, table.cards tbody, table.cards tr, table.cards td {
    display: block; }
  table { font-size: 0.85rem; }
  table.cards { border: 0; }
  table.cards thead { display: none; }
  table.cards tr { border: 1px solid var(--rule); border-radius: 4px; margin: 0 0 0.5rem; }
  table.cards td { border: 0; border-bottom: 1px solid #eef0f2; display: grid;
       grid-template-columns: minmax(6.5em, 42%) 1fr; gap: 0.5rem; text-align: left;
       white-space: normal; overflow-wrap: anywhere; }
  table.cards td.num { text-align: left; white-space: normal; }
  table.cards td::before { content: attr(data-label); color: var(--muted); font-weight: 400; }
  table.cards td.fail::before { content: attr(data-label) " \\2717"; }
  table.cards td.fail::after { content: none; }
  table.cards td:first-child { font-weight: 600; background: #f1f3f5; }
  td { overflow-wrap: anywhere; }
  .table-wrap { overflow-x: visible; }
  section#verdict { padding: 0.1rem 0.5rem 0.5rem; }
}
@media print { nav.toc { display: none; } figure { break-inside: avoid; } }
"""

_CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def figure_svg(block: Figure, narrow: bool = False) -> bytes:
    """The figure (or its phone version) as SVG.

    Text is kept as text, and there is no timestamp, so the output is reproducible.
    """
    buf = io.BytesIO()
    with figure_style():
        small = block.phone() if narrow else None
        fig = small if small is not None else block.figure
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def _cell(cell: Cell, tag: str = "td", label: str = "") -> str:
    classes = [c for c in (cell.status, "num" if cell.numeric else None) if c]
    attrs = f' class="{" ".join(classes)}"' if classes else ""
    if label:
        attrs += f' data-label="{_e(label)}"'
    if cell.status == "fail":
        attrs += ' title="breaks a bound"'
    elif cell.status == "differs":
        attrs += ' title="differs between the compared results"'
    elif cell.status == "warn":
        attrs += ' title="asks for a look"'
    text = _e(cell.text)
    if cell.link:
        text = f'<a href="#{_e(cell.link)}">{text}</a>'
    return f"<{tag}{attrs}>{text}</{tag}>"


def _table(t: Table) -> str:
    if not t.rows:
        note = f'<p class="note">{_e(t.note)}</p>'
        return f'<div class="block table"><h3>{_e(t.title)}</h3>{note}</div>'
    head = "".join(f"<th>{_e(c)}</th>" for c in t.columns)
    body = "\n".join(
        "<tr>" + "".join(_cell(c, label=h) for c, h in zip(row, t.columns, strict=True)) + "</tr>"
        for row in t.rows
    )
    note = f'<p class="note">{_e(t.note)}</p>' if t.note else ""
    # Below the breakpoint a table of more than three columns becomes one card per row.
    cls = ' class="cards"' if len(t.columns) > 3 else ""
    return (
        f'<div class="block table"><h3>{_e(t.title)}</h3><div class="table-wrap"><table{cls}>'
        f"<thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table></div>{note}</div>"
    )


def _facts(f: Facts) -> str:
    items = "".join(f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in f.items)
    return f'<div class="block facts"><h3>{_e(f.title)}</h3><dl class="facts">{items}</dl></div>'


#: A figure whose SVG is larger than this (one marker per case: a large campaign's scatters) is
#: embedded once, scaled by the layout on a phone, so the report does not double with the cases.
ONCE_ABOVE_BYTES = 1_000_000


def _figure(f: Figure, phone: bool) -> str:
    wide = figure_svg(f)
    data = base64.b64encode(wide).decode("ascii")
    source = ""
    phone = phone and len(wide) <= ONCE_ABOVE_BYTES
    if phone:
        with figure_style():  # drawn on first use, in the report's style
            f.phone()
    if phone and f.narrow is not None:
        small = base64.b64encode(figure_svg(f, narrow=True)).decode("ascii")
        source = f'<source media="(max-width: 640px)" srcset="data:image/svg+xml;base64,{small}">'
    return (
        f'<figure id="{_e(f.key)}"><picture>{source}<img src="data:image/svg+xml;base64,{data}" '
        f'alt="{_e(f.title)}"></picture>'
        f"<figcaption><strong>{_e(f.title)}.</strong> {_e(f.caption)}</figcaption></figure>"
    )


def _block(b, phone: bool) -> str:
    if isinstance(b, Table):
        return _table(b)
    if isinstance(b, Facts):
        return _facts(b)
    if isinstance(b, Figure):
        return _figure(b, phone)
    if isinstance(b, Paragraph):
        kind = b.kind or ("failure" if " failed: " in b.text else "")
        cls = f' class="{_e(kind)}"' if kind else ""
        link = f' <a href="#{_e(b.link)}">(figure)</a>' if b.link else ""
        return f"<p{cls}>{_e(b.text)}{link}</p>"
    raise TypeError(f"unknown report block {type(b).__name__}")


def _section(s: Section, phone: bool) -> str:
    inner = "\n".join(_block(b, phone) for b in s.blocks)
    return f'<section id="{_e(s.key)}">\n<h2>{_e(s.title)}</h2>\n{inner}\n</section>'


def render_html(report: Report, phone: bool = True) -> str:
    """The whole report as one HTML document (a string).

    Parameters
    ----------
    report : Report
        The report to render.
    phone : bool
        Embed each figure's phone version too (shown below the breakpoint); without it a
        phone shows the wide figure scaled down.
    """
    toc = "".join(f'<li><a href="#{_e(s.key)}">{_e(s.title)}</a></li>' for s in report.sections)
    sections = "\n".join(_section(s, phone) for s in report.sections)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy" content="{_CSP}">
<title>{_e(report.title)}</title>
<style>{_CSS}</style>
</head>
<body>
<header class="report"><h1>{_e(report.title)}</h1><p class="subtitle">{_e(report.subtitle)}</p>
<nav class="toc" aria-label="contents"><ol>{toc}</ol></nav></header>
<main>
{sections}
</main>
<footer>Generated by tmpsp-harness <code>harness report</code>. Cells are judged against the
bounds of their own result: pass (green), warn (amber) or fail (red, ✗).</footer>
</body>
</html>
"""
