"""A small report document model (sections of paragraphs, tables and figures) and its two renderings.

One document gives both a self-contained HTML page (figures embedded as base64 PNG, the house style of
:mod:`minirotor.report.html`) and a Markdown text that diffs well in git (figures as links to PNG files
written beside it, no timestamps).  Cells are already formatted strings: every number is formatted
once, when the document is built, so the two renderings show the same digits.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .._table import Table

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

__all__ = ["STYLE", "Paragraph", "Table", "Figure", "Section", "png_bytes", "render_html", "render_markdown"]

STYLE = """
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #1f4e79; padding-bottom: .2em; }
h2 { color: #1f4e79; margin-top: 1.6em; }
h3 { color: #333; margin-bottom: .3em; }
table { border-collapse: collapse; font-size: 0.9em; margin: .4em 0 1em 0; }
th, td { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #eef3f8; }
td:first-child, th:first-child { text-align: left; }
.figs img { max-width: 100%; margin: .3em 0; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(480px, 1fr)); gap: 8px; }
.note { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: .6em; overflow-x: auto; }
"""
"""The house style of minirotor's HTML reports (identification and vehicle)."""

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
class Figure:
    """A PNG figure: ``png`` bytes, a file name for the Markdown rendering, a caption."""

    png: bytes
    filename: str
    caption: str = ""

    @classmethod
    def of(cls, fig: MplFigure, filename: str, caption: str = "", *, dpi: int = 110) -> Figure:
        """A matplotlib figure saved once as PNG bytes."""
        return cls(png_bytes(fig, dpi=dpi), filename, caption)

    @property
    def data_uri(self) -> str:
        """``data:image/png;base64,...`` of the PNG."""
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")


def png_bytes(fig: MplFigure, *, dpi: int = 110) -> bytes:
    """PNG bytes of a matplotlib figure (the one conversion: reports keep these bytes)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


@dataclass(frozen=True, slots=True)
class Section:
    """A titled sequence of blocks; ``level`` 2 (a chapter) or 3 (a sub-section)."""

    title: str
    blocks: tuple[Paragraph | Table | Figure, ...] = field(default_factory=tuple)
    level: int = 2
    anchor: str = ""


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
    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{e(title)}</title><style>{STYLE}{_EXTRA_STYLE}</style></head><body>",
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
                parts.append(block.render("html"))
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


def _md_paragraph(p: Paragraph) -> str:
    """Each line of the text its own paragraph (Markdown joins single newlines)."""
    lines = [line.strip() for line in p.text.splitlines() if line.strip()]
    text = "\n\n".join(lines)
    return f"*{text}*" if p.note and len(lines) == 1 else text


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
    parts = [f"# {title}", ""]
    for p in intro:
        parts += [_md_paragraph(p), ""]
    for s in sections:
        parts += [f"{'#' * s.level} {s.title}", ""]
        for block in s.blocks:
            if isinstance(block, Table):
                parts.append(block.render("markdown"))
            elif isinstance(block, Figure):
                parts.append(f"![{block.caption}]({figure_dir}/{block.filename})")
                if block.caption:
                    parts += ["", f"*{block.caption}*"]
            else:
                parts.append(_md_paragraph(block))
            parts.append("")
    return "\n".join(parts).rstrip() + "\n"
