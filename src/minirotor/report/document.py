"""A small report document model (sections of paragraphs, tables and figures) and its two renderings.

One document gives both a self-contained HTML page (figures embedded as base64 PNG, the house style of
:mod:`minirotor.report.html`) and a Markdown text that diffs well in git (figures as links to PNG files
written beside it, no timestamps).  Cells are already formatted strings: every number is formatted
once, when the document is built, so the two renderings show the same digits.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

__all__ = ["Paragraph", "Table", "Figure", "Section", "render_html", "render_markdown"]

_EXTRA_STYLE = """
td.text, th.text { text-align: left; }
table.matrix { font-family: Menlo, Consolas, 'DejaVu Sans Mono', monospace; font-size: 0.78em; }
table.matrix td, table.matrix th { padding: 1px 5px; text-align: center; }
table.matrix td.zero { color: #bbb; }
p.caption { color: #555; font-size: 0.88em; margin-top: 0; }
.tablenote { color: #555; font-size: 0.85em; margin: -.6em 0 1em 0; padding-left: 1.2em; }
nav { font-size: 0.9em; columns: 2; background: #f7f9fb; padding: .5em 1em; border: 1px solid #dde5ee; }
nav a { color: #1f4e79; text-decoration: none; }
"""


@dataclass(frozen=True, slots=True)
class Paragraph:
    """A paragraph of plain text (escaped in HTML; rendered as is in Markdown)."""

    text: str
    note: bool = False


@dataclass(frozen=True, slots=True)
class Table:
    """A table of formatted cells.

    Attributes
    ----------
    header : tuple of str
    rows : tuple of tuple of str
        Each row as many cells as the header.
    title : str
        Shown above the table (bold).
    notes : tuple of str
        Footnotes below the table.
    matrix : bool
        Render compactly in a monospace font (system matrices); zero cells greyed.
    """

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    title: str = ""
    notes: tuple[str, ...] = ()
    matrix: bool = False

    def __post_init__(self) -> None:
        n = len(self.header)
        for i, row in enumerate(self.rows):
            if len(row) != n:
                raise ValueError(f"table {self.title!r}: row {i} has {len(row)} cells, the header {n}")


@dataclass(frozen=True, slots=True)
class Figure:
    """A PNG figure: ``png`` bytes, a file name for the Markdown rendering, a caption."""

    png: bytes
    filename: str
    caption: str = ""

    @property
    def data_uri(self) -> str:
        """``data:image/png;base64,...`` of the PNG."""
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")


@dataclass(frozen=True, slots=True)
class Section:
    """A titled sequence of blocks; ``level`` 2 (a chapter) or 3 (a sub-section)."""

    title: str
    blocks: tuple[Paragraph | Table | Figure, ...] = field(default_factory=tuple)
    level: int = 2
    anchor: str = ""


def _numeric_columns(t: Table) -> list[bool]:
    """Columns of numbers (right-aligned): every non-empty cell a number, and at least one."""
    out = []
    for i in range(len(t.header)):
        cells = [r[i] for r in t.rows if r[i].strip()]
        out.append(bool(cells) and all(_is_numeric(c) for c in cells))
    return out


def _is_numeric(cell: str) -> bool:
    text = cell.strip().replace("−", "-").removesuffix("%").strip()
    if text in ("n/a", "·"):
        return True
    try:
        float(text.split(" ")[0])
    except ValueError:
        return False
    return True


def _html_table(t: Table) -> str:
    e = html.escape
    out = []
    if t.title:
        out.append(f"<h4>{e(t.title)}</h4>")
    numeric = _numeric_columns(t)
    klass = ' class="matrix"' if t.matrix else ""

    def cls(i: int, cell: str) -> str:
        if t.matrix:
            return ' class="zero"' if cell == "·" else ""
        return "" if numeric[i] or i == 0 else ' class="text"'

    head = "".join(f"<th{cls(i, '')}>{e(h)}</th>" for i, h in enumerate(t.header))
    body = "".join(
        "<tr>" + "".join(f"<td{cls(i, c)}>{e(c)}</td>" for i, c in enumerate(row)) + "</tr>" for row in t.rows
    )
    out.append(f"<table{klass}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    if t.notes:
        out.append('<ul class="tablenote">' + "".join(f"<li>{e(n)}</li>" for n in t.notes) + "</ul>")
    return "\n".join(out)


def render_html(title: str, sections: Sequence[Section], *, intro: Sequence[Paragraph] = ()) -> str:
    """The complete, self-contained HTML page (figures embedded as base64 PNG).

    Parameters
    ----------
    title : str
    sections : sequence of Section
    intro : sequence of Paragraph
        Shown under the title, before the table of contents.

    Returns
    -------
    str
    """
    from .html import _STYLE  # the house style of the identification report

    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{e(title)}</title><style>{_STYLE}{_EXTRA_STYLE}</style></head><body>",
             f"<h1>{e(title)}</h1>"]
    parts += [_html_paragraph(p) for p in intro]
    links = [f'<li><a href="#{s.anchor}">{e(s.title)}</a></li>' for s in sections if s.level == 2 and s.anchor]
    if links:
        parts.append("<nav><ul>" + "".join(links) + "</ul></nav>")
    for s in sections:
        anchor = f' id="{e(s.anchor)}"' if s.anchor else ""
        parts.append(f"<h{s.level}{anchor}>{e(s.title)}</h{s.level}>")
        for block in s.blocks:
            if isinstance(block, Table):
                parts.append(_html_table(block))
            elif isinstance(block, Figure):
                parts.append(f'<div class="figs"><img src="{block.data_uri}" alt="{e(block.caption)}">')
                if block.caption:
                    parts.append(f'<p class="caption">{e(block.caption)}</p>')
                parts.append("</div>")
            else:
                parts.append(_html_paragraph(block))
    parts.append("</body></html>")
    return "\n".join(parts)


def _html_paragraph(p: Paragraph) -> str:
    lines = "<br>".join(html.escape(line) for line in p.text.splitlines())
    return f'<p class="note">{lines}</p>' if p.note else f"<p>{lines}</p>"


def _md(text: str) -> str:
    """Text from names, titles and sources for Markdown: ``<``, ``>`` (and ``&`` of an entity) escaped.

    A Markdown viewer renders raw HTML, so a ``<script>`` in a model's title would run; escaped it reads
    as the text it is.
    """
    text = re.sub(r"&(?=#?\w+;)", "&amp;", str(text))  # a bare '&' (Tischler & Kanade) reads as itself
    return text.replace("<", "&lt;").replace(">", "&gt;")


def _md_paragraph(p: Paragraph) -> str:
    """Each line of the text its own paragraph (Markdown joins single newlines)."""
    lines = [_md(line.strip()) for line in p.text.splitlines() if line.strip()]
    text = "\n\n".join(lines)
    return f"*{text}*" if p.note and len(lines) == 1 else text


def _md_cell(cell: str) -> str:
    return _md(cell).replace("|", "\\|").replace("\n", " ")


def _md_table(t: Table) -> str:
    lines = [f"**{_md(t.title)}**", ""] if t.title else []
    numeric = _numeric_columns(t)
    lines.append("| " + " | ".join(_md_cell(h) for h in t.header) + " |")
    if t.matrix:
        rule = ["---"] + [":---:"] * (len(t.header) - 1)
    else:
        rule = ["---:" if num and i else "---" for i, num in enumerate(numeric)]
    lines.append("|" + "|".join(rule) + "|")
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in t.rows]
    if t.notes:
        lines += [""] + [f"- {_md(n)}" for n in t.notes]
    return "\n".join(lines)


def render_markdown(title: str, sections: Sequence[Section], *, intro: Sequence[Paragraph] = (),
                    figure_dir: str = "figures") -> str:
    """The Markdown rendering: the same tables, figures linked as ``figure_dir/<filename>``.

    Parameters
    ----------
    title : str
    sections : sequence of Section
    intro : sequence of Paragraph
    figure_dir : str
        Directory of the PNG files relative to the Markdown file.

    Returns
    -------
    str
    """
    parts = [f"# {_md(title)}", ""]
    for p in intro:
        parts += [_md_paragraph(p), ""]
    for s in sections:
        parts += [f"{'#' * s.level} {_md(s.title)}", ""]
        for block in s.blocks:
            if isinstance(block, Table):
                parts.append(_md_table(block))
            elif isinstance(block, Figure):
                parts.append(f"![{_md(block.caption)}]({figure_dir}/{block.filename})")
                if block.caption:
                    parts += ["", f"*{_md(block.caption)}*"]
            else:
                parts.append(_md_paragraph(block))
            parts.append("")
    return "\n".join(parts).rstrip() + "\n"
