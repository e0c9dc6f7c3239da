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
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

from PIL import Image  # a dependency of matplotlib: the palette reduction of png_bytes

from .._files import make_directory, write_bytes, write_text
from .._table import Table, md_escape

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

__all__ = ["STYLE", "READABLE_TEXT_PX", "smallest_text_pt", "Details", "Lead", "Paragraph", "Preformatted",
           "Html", "Table", "Figure", "Section", "Block", "png_bytes", "ReportFiles", "render_html",
           "render_markdown", "write_document"]

STYLE = """
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; margin: 1.2em auto; max-width: 1240px;
       padding: 0 12px; color: #222; line-height: 1.4; overflow-wrap: anywhere; }
h1 { border-bottom: 2px solid #1f4e79; padding-bottom: .2em; font-size: 1.7em; margin: .3em 0 .5em 0; }
h2 { color: #1f4e79; margin-top: 1.4em; }
h3 { color: #333; margin-bottom: .3em; }
table { border-collapse: collapse; font-size: 0.9em; line-height: 1.25; margin: .4em 0 1em 0; overflow-wrap: normal; }
th, td { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #eef3f8; }
td:first-child, th:first-child { text-align: left; }
.scroll { max-width: 100%; overflow-x: auto; }
.figs { max-width: 100%; overflow-x: auto; }
.figs img { max-width: 100%; height: auto; margin: .3em 0; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(min(360px, 100%), 1fr)); gap: 8px; }
.grid.wide { grid-template-columns: repeat(auto-fill, minmax(min(560px, 100%), 1fr)); }
.note { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: .6em; overflow-x: auto; overflow-wrap: normal; }
"""
"""The house style of minirotor's HTML reports (identification and vehicle)."""

_EXTRA_STYLE = """
td.text, th.text { text-align: left; }
table.matrix { font-family: Menlo, Consolas, 'DejaVu Sans Mono', monospace; font-size: 0.78em; }
table.matrix td, table.matrix th { padding: 1px 5px; text-align: center; }
table.matrix td.zero { color: #bbb; }
p.caption { color: #555; font-size: 0.88em; margin-top: 0; }
.tablenote { color: #555; font-size: 0.85em; margin: -.6em 0 1em 0; padding-left: 1.2em; }
nav { font-size: 0.9em; background: #f7f9fb; padding: .3em 1em; border: 1px solid #dde5ee; margin: .6em 0; }
nav ul { columns: 2 16em; margin: .2em 0; padding-left: 1.2em; }
nav a { color: #1f4e79; text-decoration: none; }
.lead { border: 2px solid #1f4e79; background: #f3f7fb; padding: .5em 1em; margin: .6em 0; }
.lead.good { border-color: #2e7d32; background: #f1f8f1; }
.lead.bad { border-color: #c0392b; background: #fdf2f0; }
.lead .headline { font-size: 1.15em; font-weight: bold; margin: .2em 0; }
.lead.good .headline { color: #2e7d32; }
.lead.bad .headline { color: #c0392b; }
.lead ul { margin: .3em 0; padding-left: 1.2em; }
.lead .guidelines { border-top: 1px solid #d8c9a8; margin-top: .4em; padding-top: .3em; }
.lead .guidelines .title { font-weight: bold; margin: .2em 0; }
.lead .guidelines ul { columns: 3 15em; column-gap: 2em; }
.cols { display: flex; flex-wrap: wrap; gap: 0 2em; align-items: flex-start; }
.cols > div { min-width: 0; max-width: 100%; }
details { margin: .3em 0; }
summary { cursor: pointer; color: #1f4e79; }
"""


@dataclass(frozen=True, slots=True)
class Paragraph:
    """A paragraph of plain text (escaped in HTML; rendered as is in Markdown)."""

    text: str
    note: bool = False


@dataclass(frozen=True, slots=True)
class Preformatted:
    """Fixed-width text (a result's text ``summary()``): ``<pre>`` in HTML, a fenced block in Markdown.

    ``collapsed``: the HTML shows this one line and opens the text on a click (``<details>``), for long
    text that a reader looks up rather than reads (the Markdown shows the text as is)."""

    text: str
    collapsed: str = ""


@dataclass(frozen=True, slots=True)
class Html:
    """A fragment already rendered by its producer: ``html`` in the page, ``markdown`` in the Markdown."""

    html: str
    markdown: str = ""


@dataclass(frozen=True, slots=True)
class Lead:
    """The box that opens a report: its verdict (identification) or the model's headline (vehicle).

    Rendered as ``<section id="verdict" class="lead TONE" data-lead="KIND">`` (``id`` from ``kind``:
    ``verdict`` or ``headline``), its first line marked ``data-headline``: the browser tests find the
    box by these attributes, whatever its wording.  ``tone``: ``"good"`` (green), ``"bad"`` (red) or
    ``"neutral"``.  ``lines`` follow the headline as a list; ``notes`` (title, items, remark) add a
    titled sub-list inside the box (e.g. the guidelines a fit does not meet).
    """

    kind: str
    headline: str
    lines: tuple[str, ...] = ()
    tone: str = "neutral"
    notes_title: str = ""
    notes: tuple[str, ...] = ()
    remark: str = ""


@dataclass(frozen=True, slots=True)
class Details:
    """Blocks a reader looks up rather than reads (matrices, long tables): in HTML behind one line that
    opens them (``<details>``), in Markdown shown as they are."""

    summary: str
    blocks: tuple[Block, ...]


@dataclass(frozen=True, slots=True)
class Figure:
    """A PNG figure: ``png`` bytes, a file name for the Markdown rendering, a caption."""

    png: bytes
    filename: str
    caption: str = ""
    text_px: float = 0.0

    @classmethod
    def of(cls, fig: MplFigure, filename: str, caption: str = "", *, dpi: int = 110) -> Figure:
        """A matplotlib figure saved once as PNG bytes, with the height of its smallest text."""
        png = png_bytes(fig, dpi=dpi)  # draws the figure: its tick labels exist from here on
        return cls(png, filename, caption, smallest_text_pt(fig) * dpi / 72.0)

    @property
    def size(self) -> tuple[int, int]:
        """Width and height of the PNG [pixels] (its IHDR chunk)."""
        if self.png[:8] != b"\x89PNG\r\n\x1a\n" or len(self.png) < 24:
            return (0, 0)
        return (int.from_bytes(self.png[16:20], "big"), int.from_bytes(self.png[20:24], "big"))

    @property
    def data_uri(self) -> str:
        """``data:image/png;base64,...`` of the PNG."""
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")


READABLE_TEXT_PX = 8.0
"""The smallest text a report shows [CSS px], half the page's 16 px body text: a figure is never shown
smaller than its smallest text allows (its ``<img>`` has that minimum width, and a narrower screen
scrolls the figure sideways instead of shrinking it)."""


def smallest_text_pt(fig: MplFigure) -> float:
    """Font size [pt] of the smallest visible, non-empty text of a drawn figure (0 without text)."""
    texts: list[Any] = fig.findobj(lambda a: hasattr(a, "get_fontsize") and hasattr(a, "get_text"))
    sizes = [float(t.get_fontsize()) for t in texts if t.get_visible() and str(t.get_text()).strip()]
    return min(sizes, default=0.0)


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


Block = Paragraph | Preformatted | Html | Table | Figure | Lead | Details


@dataclass(frozen=True, slots=True)
class Section:
    """A titled sequence of blocks; ``level`` 2 (a chapter) or 3 (a sub-section).

    An empty ``title`` gives no heading (for a block that brings its own, e.g. a fit report);
    ``grid`` lays the section's figures out side by side in HTML (``wide``: in columns of 560 px or more,
    for figures drawn wider).  Every titled chapter (level 2) is listed in the page's contents; one
    without an ``anchor`` gets one from its title.
    """

    title: str
    blocks: tuple[Block, ...] = field(default_factory=tuple)
    level: int = 2
    anchor: str = ""
    grid: bool = False
    wide: bool = False


def _html_block(block: Block, *, grid: bool = False) -> str:
    e = html.escape
    if isinstance(block, Table):
        return f'<div class="scroll">{block.render("html")}</div>'
    if isinstance(block, Figure):
        width, height = block.size
        size = f' width="{width}" height="{height}"' if width and height else ""
        if width and block.text_px > 0:  # never below the width at which its smallest text is readable
            least = min(width, math.ceil(width * READABLE_TEXT_PX / block.text_px))
            size += f' data-text-px="{block.text_px:.2f}" style="min-width: {least}px"'
        image = f'<img src="{block.data_uri}"{size} alt="{e(block.caption or block.filename)}">'
        if grid:
            return image
        caption = f'\n<p class="caption">{e(block.caption)}</p>' if block.caption else ""
        return f'<div class="figs">{image}{caption}\n</div>'
    if isinstance(block, Preformatted):
        pre = f"<pre>{e(block.text)}</pre>"
        return f"<details><summary>{e(block.collapsed)}</summary>{pre}</details>" if block.collapsed else pre
    if isinstance(block, Html):
        return block.html
    if isinstance(block, Lead):
        return _lead_html(block)
    if isinstance(block, Details):
        inner = "\n".join(_html_block(b) for b in block.blocks)
        return f"<details><summary>{e(block.summary)}</summary>\n{inner}\n</details>"
    lines = "<br>".join(e(line) for line in block.text.splitlines())
    return f'<p class="note">{lines}</p>' if block.note else f"<p>{lines}</p>"


LEAD_IDS = {"verdict": "verdict", "fit": "verdict", "model": "headline"}
"""The ``id`` of the opening box by its kind (identification pages: ``verdict``; vehicle pages: ``headline``)."""


def _lead_html(block: Lead) -> str:
    e = html.escape
    tone = block.tone if block.tone in ("good", "bad") else "neutral"
    parts = [f'<section id="{LEAD_IDS.get(block.kind, "headline")}" class="lead {tone}" data-lead="{e(block.kind)}">',
             f'<p class="headline" data-headline>{e(block.headline)}</p>']
    if block.lines:
        parts.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in block.lines) + "</ul>")
    if block.notes_title or block.notes:
        parts.append(f'<div class="guidelines"><p class="title">{e(block.notes_title)}</p>')
        if block.notes:
            parts.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in block.notes) + "</ul>")
        if block.remark:
            parts.append(f'<p class="note">{e(block.remark)}</p>')
        parts.append("</div>")
    parts.append("</section>")
    return "".join(parts)


def _md_block(block: Block, figure_dir: str) -> str:
    if isinstance(block, Table):
        return block.render("markdown")
    if isinstance(block, Figure):
        caption = md_escape(block.caption)
        link = f"![{caption}]({figure_dir}/{block.filename})"
        return link + (f"\n\n*{caption}*" if block.caption else "")
    if isinstance(block, Preformatted):
        return _fenced(block.text)
    if isinstance(block, Html):
        return block.markdown
    if isinstance(block, Details):
        return "\n\n".join(_md_block(b, figure_dir) for b in block.blocks)
    if isinstance(block, Lead):
        out = [f"**{md_escape(_one_line(block.headline))}**"]
        out += [f"- {md_escape(_one_line(x))}" for x in block.lines]
        if block.notes_title or block.notes:
            out += ["", f"**{md_escape(_one_line(block.notes_title))}**", ""]
            out += [f"- {md_escape(_one_line(x))}" for x in block.notes]
        if block.remark:
            out += ["", f"*{md_escape(_one_line(block.remark))}*"]
        return "\n".join(out)
    lines = [md_escape(line.strip()) for line in block.text.splitlines() if line.strip()]  # one paragraph each
    text = "\n\n".join(lines)
    return f"*{text}*" if block.note and len(lines) == 1 else text


def _one_line(text: str) -> str:
    """Text for one Markdown line (a heading, a list item): line breaks become spaces, so a title cannot
    start a heading or a list of its own."""
    return " ".join(str(text).split())


def _fenced(text: str) -> str:
    """A fenced code block whose fence is longer than any run of backticks in ``text``: the text cannot
    close it and carry Markdown (a heading, a link) out of it."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return f"{fence}text\n{text}\n{fence}"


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
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             f"<title>{e(title)}</title><style>{STYLE}{_EXTRA_STYLE}</style></head><body>",
             f"<h1>{e(title)}</h1>"]
    parts += [_html_block(b) for b in intro]
    anchors = _anchors(sections)
    links = [f'<li><a href="#{e(a)}">{e(s.title)}</a></li>' for s, a in zip(sections, anchors, strict=True)
             if s.level == 2 and s.title]
    if links:
        parts.append("<nav><ul>" + "".join(links) + "</ul></nav>")
    for s, a in zip(sections, anchors, strict=True):
        anchor = f' id="{e(a)}"' if a else ""
        if s.title:
            parts.append(f"<h{s.level}{anchor}>{e(s.title)}</h{s.level}>")
        blocks = [_html_block(b, grid=s.grid) for b in s.blocks]
        parts += [f'<div class="grid figs{" wide" if s.wide else ""}">', *blocks, "</div>"] if s.grid else blocks
    parts.append("</body></html>")
    return "\n".join(p for p in parts if p)


def _anchors(sections: Sequence[Section]) -> list[str]:
    """Each section's anchor: its own, or for a titled chapter one made from its title (unique)."""
    taken = {s.anchor for s in sections if s.anchor}
    out = []
    for s in sections:
        anchor = s.anchor
        if not anchor and s.title and s.level == 2:
            base = re.sub(r"[^a-z0-9]+", "-", s.title.lower()).strip("-") or "section"
            anchor, k = base, 1
            while anchor in taken:
                k += 1
                anchor = f"{base}-{k}"
            taken.add(anchor)
        out.append(anchor)
    return out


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
    parts = [f"# {md_escape(_one_line(title))}", ""]
    for b in intro:
        parts += [_md_block(b, figure_dir), ""]
    for s in sections:
        if s.title:
            parts += [f"{'#' * s.level} {md_escape(_one_line(s.title))}", ""]
        for b in s.blocks:
            text = _md_block(b, figure_dir)
            if text:
                parts += [text, ""]
    return "\n".join(parts).rstrip() + "\n"


def _flat(blocks: Sequence[Block]) -> list[Block]:
    """The blocks with those inside :class:`Details` in their place."""
    out: list[Block] = []
    for b in blocks:
        out += _flat(b.blocks) if isinstance(b, Details) else [b]
    return out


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
        for block in _flat(s.blocks):
            if isinstance(block, Figure):
                path = figures / block.filename
                write_bytes(path, block.png)
                written.append(path)
    page = folder / "index.html"
    write_text(page, render_html(title, sections, intro=intro))
    md = folder / "report.md"
    write_text(md, render_markdown(title, sections, intro=intro, figure_dir="figures"))
    return ReportFiles(html=page, markdown=md, figures=written)
