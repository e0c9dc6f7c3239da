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
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

from PIL import Image  # a dependency of matplotlib: the palette reduction of png_bytes

from .._files import make_directory, write_bytes, write_text
from .._table import Table, md_escape

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

__all__ = ["STYLE", "Paragraph", "Preformatted", "Html", "Table", "Figure", "Section", "Block", "png_bytes",
           "ReportFiles", "render_html", "render_markdown", "write_document"]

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
class Preformatted:
    """Fixed-width text (a result's text ``summary()``): ``<pre>`` in HTML, a fenced block in Markdown."""

    text: str


@dataclass(frozen=True, slots=True)
class Html:
    """A fragment already rendered by its producer: ``html`` in the page, ``markdown`` in the Markdown."""

    html: str
    markdown: str = ""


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
    """PNG bytes of a matplotlib figure (the one conversion: reports keep these bytes).

    The PNG is reduced to an adaptive 256-colour palette (Pillow, a dependency of matplotlib): line plots
    keep their look at a third to a quarter of the size, which keeps a demo report of ~28 figures near
    1 MB (issue 10's budget is 1.5 MB).  When Pillow cannot quantise it, the full-colour PNG is kept.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    try:
        small = io.BytesIO()
        image = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
        image.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(small, format="PNG", optimize=True)
    except (OSError, ValueError):
        return buf.getvalue()
    return small.getvalue() if small.tell() < buf.tell() else buf.getvalue()


Block = Paragraph | Preformatted | Html | Table | Figure


@dataclass(frozen=True, slots=True)
class Section:
    """A titled sequence of blocks; ``level`` 2 (a chapter) or 3 (a sub-section).

    An empty ``title`` gives no heading (for a block that brings its own, e.g. a fit report);
    ``grid`` lays the section's figures out side by side in HTML.
    """

    title: str
    blocks: tuple[Block, ...] = field(default_factory=tuple)
    level: int = 2
    anchor: str = ""
    grid: bool = False


def _html_block(block: Block, *, grid: bool = False) -> str:
    e = html.escape
    if isinstance(block, Table):
        return block.render("html")
    if isinstance(block, Figure):
        image = f'<img src="{block.data_uri}" alt="{e(block.caption or block.filename)}">'
        if grid:
            return image
        caption = f'\n<p class="caption">{e(block.caption)}</p>' if block.caption else ""
        return f'<div class="figs">{image}{caption}\n</div>'
    if isinstance(block, Preformatted):
        return f"<pre>{e(block.text)}</pre>"
    if isinstance(block, Html):
        return block.html
    lines = "<br>".join(e(line) for line in block.text.splitlines())
    return f'<p class="note">{lines}</p>' if block.note else f"<p>{lines}</p>"


def _md_block(block: Block, figure_dir: str) -> str:
    if isinstance(block, Table):
        return block.render("markdown")
    if isinstance(block, Figure):
        caption = md_escape(block.caption)
        link = f"![{caption}]({figure_dir}/{block.filename})"
        return link + (f"\n\n*{caption}*" if block.caption else "")
    if isinstance(block, Preformatted):
        return f"```text\n{block.text}\n```"
    if isinstance(block, Html):
        return block.markdown
    lines = [md_escape(line.strip()) for line in block.text.splitlines() if line.strip()]  # one paragraph each
    text = "\n\n".join(lines)
    return f"*{text}*" if block.note and len(lines) == 1 else text


def render_html(title: str, sections: Sequence[Section], *, intro: Sequence[Block] = ()) -> str:
    """The complete, self-contained HTML page (figures embedded as base64 PNG).

    Parameters
    ----------
    title : str
    sections : sequence of Section
    intro : sequence of blocks
        Shown under the title, before the table of contents.

    Returns
    -------
    str
    """
    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{e(title)}</title><style>{STYLE}{_EXTRA_STYLE}</style></head><body>",
             f"<h1>{e(title)}</h1>"]
    parts += [_html_block(b) for b in intro]
    links = [f'<li><a href="#{s.anchor}">{e(s.title)}</a></li>' for s in sections if s.level == 2 and s.anchor]
    if links:
        parts.append("<nav><ul>" + "".join(links) + "</ul></nav>")
    for s in sections:
        anchor = f' id="{e(s.anchor)}"' if s.anchor else ""
        if s.title:
            parts.append(f"<h{s.level}{anchor}>{e(s.title)}</h{s.level}>")
        blocks = [_html_block(b, grid=s.grid) for b in s.blocks]
        parts += ['<div class="grid figs">', *blocks, "</div>"] if s.grid else blocks
    parts.append("</body></html>")
    return "\n".join(p for p in parts if p)


def render_markdown(title: str, sections: Sequence[Section], *, intro: Sequence[Block] = (),
                    figure_dir: str = "figures") -> str:
    """The Markdown rendering: the same tables, figures linked as ``figure_dir/<filename>``.

    Parameters
    ----------
    title : str
    sections : sequence of Section
    intro : sequence of blocks
    figure_dir : str
        Directory of the PNG files relative to the Markdown file.

    Returns
    -------
    str
    """
    parts = [f"# {md_escape(title)}", ""]
    for b in intro:
        parts += [_md_block(b, figure_dir), ""]
    for s in sections:
        if s.title:
            parts += [f"{'#' * s.level} {md_escape(s.title)}", ""]
        for b in s.blocks:
            text = _md_block(b, figure_dir)
            if text:
                parts += [text, ""]
    return "\n".join(parts).rstrip() + "\n"


class ReportFiles(TypedDict):
    """The files :func:`write_document` wrote."""

    html: Path
    markdown: Path
    figures: list[Path]


def write_document(directory: str | Path, title: str, sections: Sequence[Section], *,
                   intro: Sequence[Block] = ()) -> ReportFiles:
    """Write ``index.html`` (self-contained), ``report.md`` and the PNGs it links (``figures/``).

    Parameters
    ----------
    directory : str or Path
        Created when missing.
    title : str
    sections : sequence of Section
    intro : sequence of blocks

    Returns
    -------
    ReportFiles
    """
    folder = Path(directory)
    folder = make_directory(directory)  # removed again if the command fails
    figures = make_directory(folder / "figures")
    written = []
    for s in sections:
        for block in s.blocks:
            if isinstance(block, Figure):
                path = figures / block.filename
                write_bytes(path, block.png)
                written.append(path)
    page = folder / "index.html"
    write_text(page, render_html(title, sections, intro=intro))
    md = folder / "report.md"
    write_text(md, render_markdown(title, sections, intro=intro, figure_dir="figures"))
    return ReportFiles(html=page, markdown=md, figures=written)
