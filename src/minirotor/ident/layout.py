"""The fixed-layout report of the identification results: titled sections of lines and tables, rendered
as text (lmfit ``fit_report`` style), Markdown and HTML (:mod:`minirotor.ident.results`)."""

from __future__ import annotations

import html
from dataclasses import dataclass

from .._table import check_format

__all__ = ["Section", "Report"]


@dataclass(frozen=True, slots=True)
class Section:
    """One titled block of a report: key–value lines and/or a table."""

    title: str
    lines: tuple[str, ...] = ()
    header: tuple[str, ...] = ()
    rows: tuple[tuple[str, ...], ...] = ()


def _row(cells: tuple[str, ...], widths: list[int]) -> str:
    text = "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths, strict=True)))
    return "    " + text.rstrip()


@dataclass(frozen=True, slots=True)
class Report:
    """A fixed-layout report in text, Markdown and HTML."""

    title: str
    sections: tuple[Section, ...]

    def as_text(self) -> str:
        """Plain text in the style of lmfit's ``fit_report``."""
        out = [f"[[{self.title}]]"]
        for sec in self.sections:
            out.append(f"[[{sec.title}]]")
            out.extend(f"    {line}" for line in sec.lines)
            if sec.rows:
                widths = [max(len(r[i]) for r in (sec.header, *sec.rows)) for i in range(len(sec.header))]
                out.extend(_row(r, widths) for r in (sec.header, *sec.rows))
        return "\n".join(out)

    def as_markdown(self) -> str:
        """GitHub-flavoured Markdown."""
        out = [f"## {self.title}"]
        for sec in self.sections:
            out += ["", f"### {sec.title}"]
            out.extend(f"- {line}" for line in sec.lines)
            if sec.rows:
                out += ["", "| " + " | ".join(sec.header) + " |", "|" + "---|" * len(sec.header)]
                out.extend("| " + " | ".join(r) + " |" for r in sec.rows)
        return "\n".join(out)

    def as_html(self) -> str:
        """An HTML fragment (no page head)."""
        e = html.escape
        out = [f"<h2>{e(self.title)}</h2>"]
        for sec in self.sections:
            out.append(f"<h3>{e(sec.title)}</h3>")
            if sec.lines:
                out.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in sec.lines) + "</ul>")
            if sec.rows:
                head = "".join(f"<th>{e(h)}</th>" for h in sec.header)
                body = "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in sec.rows)
                out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
        return "\n".join(out)

    def render(self, format: str = "text") -> str:
        """The report as ``"text"``, ``"markdown"`` or ``"html"`` (the ``format`` of every ``summary()``)."""
        check_format(format)
        return {"text": self.as_text, "markdown": self.as_markdown, "html": self.as_html}[format]()

    def _repr_html_(self) -> str:
        return self.as_html()

    def __str__(self) -> str:
        return self.as_text()
