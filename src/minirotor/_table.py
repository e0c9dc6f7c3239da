"""The one table renderer of minirotor: plain text, Markdown and HTML from the same formatted cells.

Every text table — the results' ``summary()``, the command line's tables, the vehicle and
identification reports (:mod:`minirotor.report.document`) — is a :class:`Table` of already formatted
string cells (each number is formatted once, so the renderings show the same digits), rendered by
:meth:`Table.render`:

* ``"text"``: the title, the header, a rule of dashes, aligned rows (numbers right, text left), notes;
* ``"markdown"``: a bold title, a pipe table (number columns right-aligned), notes as a list;
* ``"html"``: ``<h4>`` title, ``<table>`` (text cells of class ``text``), notes as ``<ul class="tablenote">``.

>>> print(Table(("symbol", "value"), (("Lb", "166"), ("tau_f", "0.046")), title="Parameters").render())
Parameters
<BLANKLINE>
symbol  value
------  -----
Lb        166
tau_f   0.046
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

from .errors import ArgumentError

__all__ = ["FORMATS", "Format", "Table", "check_format", "format_cell", "is_numeric", "md_escape"]

Format = Literal["text", "markdown", "html"]
FORMATS: tuple[str, ...] = ("text", "markdown", "html")


def check_format(format: str, allowed: Sequence[str] = FORMATS) -> str:
    """``format`` if it is one of ``allowed``, else :class:`~minirotor.errors.ArgumentError` naming it."""
    if format not in allowed:
        names = " or ".join(repr(a) for a in allowed)
        raise ArgumentError(f"format {format!r} is not {names}")
    return format


def format_cell(value: object, floatfmt: str = ".4g") -> str:
    """A cell: floats (and numpy floating scalars) with ``floatfmt``, anything else with ``str``."""
    kind = getattr(getattr(value, "dtype", None), "kind", None)
    if isinstance(value, float) or kind == "f":
        return format(float(value), floatfmt)  # type: ignore[arg-type]
    return str(value)


def is_numeric(cell: str) -> bool:
    """A number cell (right-aligned): ``"1.5"``, ``"−47.7"``, ``"12 %"``, ``"3 s"``, ``"n/a"``, ``"·"``."""
    text = cell.strip().replace("−", "-").removesuffix("%").strip()
    if text in ("n/a", "·", "nan"):
        return True
    try:
        float(text.split(" ")[0])
    except ValueError:
        return False
    return True


@dataclass(frozen=True, slots=True)
class Table:
    """A table of formatted cells.

    Attributes
    ----------
    header : tuple of str
    rows : tuple of tuple of str
        Each row as many cells as the header.
    title : str
        Shown above the table.
    notes : tuple of str
        Footnotes below the table.
    matrix : bool
        A system matrix: rendered compactly in HTML (monospace, zero cells ``·`` greyed) and centred
        in Markdown.
    align : {"auto", "right"}
        Plain-text alignment: numbers right and text left, or every column right (the command line's
        listings, read down the last characters).
    """

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    title: str = ""
    notes: tuple[str, ...] = ()
    matrix: bool = False
    align: Literal["auto", "right"] = "auto"

    def __post_init__(self) -> None:
        if self.align not in ("auto", "right"):
            raise ArgumentError(f"align {self.align!r} is not 'auto' or 'right'")
        n = len(self.header)
        for i, row in enumerate(self.rows):
            if len(row) != n:
                raise ArgumentError(f"table {self.title!r}: row {i} has {len(row)} cells, the header {n}")

    @classmethod
    def of(cls, header: Iterable[object], rows: Iterable[Iterable[object]], *, title: str = "",
           notes: Iterable[str] = (), floatfmt: str = ".4g", matrix: bool = False,
           align: Literal["auto", "right"] = "auto") -> Table:
        """A table from raw values, each cell formatted by :func:`format_cell`."""
        return cls(tuple(str(h) for h in header), tuple(tuple(format_cell(v, floatfmt) for v in r) for r in rows),
                   title=title, notes=tuple(notes), matrix=matrix, align=align)

    def numeric_columns(self) -> list[bool]:
        """Columns of numbers: every non-empty cell a number, and at least one."""
        out = []
        for i in range(len(self.header)):
            cells = [r[i] for r in self.rows if r[i].strip()]
            out.append(bool(cells) and all(is_numeric(c) for c in cells))
        return out

    def render(self, format: str = "text") -> str:
        """The table as ``"text"``, ``"markdown"`` or ``"html"``."""
        check_format(format)
        if format == "markdown":
            return self._markdown()
        if format == "html":
            return self._html()
        return self._text()

    def __str__(self) -> str:
        return self._text()

    def _text(self) -> str:
        cells = [self.header, *self.rows]
        widths = [max(len(r[i]) for r in cells) for i in range(len(self.header))]
        numeric = self.numeric_columns() if self.align == "auto" else [True] * len(self.header)

        def line(r: Sequence[str]) -> str:
            return "  ".join(c.rjust(w) if num else c.ljust(w)
                             for c, w, num in zip(r, widths, numeric, strict=True)).rstrip()

        out = [self.title, ""] if self.title else []
        out += [line(self.header), "  ".join("-" * w for w in widths), *(line(r) for r in self.rows)]
        if self.notes:
            out += ["", *self.notes]
        return "\n".join(out)

    def _markdown(self) -> str:
        def cell(c: str) -> str:
            return md_escape(c).replace("|", "\\|").replace("\n", " ")

        out = [f"**{md_escape(self.title)}**", ""] if self.title else []
        out.append("| " + " | ".join(cell(h) for h in self.header) + " |")
        if self.matrix:
            rule = ["---"] + [":---:"] * (len(self.header) - 1)
        else:
            rule = ["---:" if num and i else "---" for i, num in enumerate(self.numeric_columns())]
        out.append("|" + "|".join(rule) + "|")
        out += ["| " + " | ".join(cell(c) for c in row) + " |" for row in self.rows]
        if self.notes:
            out += [""] + [f"- {md_escape(n)}" for n in self.notes]
        return "\n".join(out)

    def _html(self) -> str:
        e = html.escape
        out = [f"<h4>{e(self.title)}</h4>"] if self.title else []
        numeric = self.numeric_columns()

        def cls(i: int, cell: str) -> str:
            if self.matrix:
                return ' class="zero"' if cell == "·" else ""
            return "" if numeric[i] or i == 0 else ' class="text"'

        head = "".join(f"<th{cls(i, '')}>{e(h)}</th>" for i, h in enumerate(self.header))
        body = "".join("<tr>" + "".join(f"<td{cls(i, c)}>{e(c)}</td>" for i, c in enumerate(row)) + "</tr>"
                       for row in self.rows)
        klass = ' class="matrix"' if self.matrix else ""
        out.append(f"<table{klass}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
        if self.notes:
            out.append('<ul class="tablenote">' + "".join(f"<li>{e(n)}</li>" for n in self.notes) + "</ul>")
        return "\n".join(out)


def md_escape(text: str) -> str:
    """Text from names, titles and sources for Markdown, inert: it reads as the text it is.

    ``<``, ``>`` (and ``&`` of an entity) become entities: a Markdown viewer renders raw HTML, so a
    ``<script>`` in a model's title would run.  Backslashes, backticks and square brackets are
    backslash-escaped: no ``[text](javascript:...)`` link, image or code span can form.  A ``#`` that
    starts a line (after up to three spaces) is escaped: a title cannot open a heading.
    """
    text = re.sub(r"&(?=#?\w+;)", "&amp;", str(text))  # a bare '&' (Tischler & Kanade) reads as itself
    text = text.replace("<", "&lt;").replace(">", "&gt;")
    text = re.sub(r"([\\`\[\]])", r"\\\1", text)
    return re.sub(r"^( {0,3})#", r"\1\\#", text, flags=re.MULTILINE)
