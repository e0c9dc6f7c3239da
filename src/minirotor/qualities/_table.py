"""Shared internal: fixed-format text and Markdown tables for the results' ``summary()``."""

from __future__ import annotations

from ..errors import QualitiesError

__all__ = ["render"]


def render(title: str, header: list[str], rows: list[list[str]], foot: list[str],
           format: str) -> str:
    """A titled table with footnotes as plain text (aligned columns) or Markdown."""
    if format == "markdown":
        lines = [f"**{title}**", "", "| " + " | ".join(header) + " |",
                 "|" + "|".join("---" for _ in header) + "|"]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        lines += [""] + [f"- {f}" for f in foot]
        return "\n".join(lines)
    if format != "text":
        raise QualitiesError(f"format {format!r} is not 'text' or 'markdown'")
    cells = [header] + rows
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    numeric = [all(_is_number(r[i]) for r in rows) for i in range(len(header))]

    def line(r: list[str]) -> str:  # numbers right-aligned, text left-aligned
        pairs = zip(r, widths, numeric, strict=True)
        return "  ".join(c.rjust(w) if num else c.ljust(w) for c, w, num in pairs).rstrip()

    out = [title, "", line(header), "  ".join("-" * w for w in widths)]
    out += [line(r) for r in rows]
    out += [""] + foot
    return "\n".join(out)


def _is_number(cell: str) -> bool:
    text = cell.strip().removesuffix("%").strip()
    if text == "n/a":
        return True
    try:
        float(text)
    except ValueError:
        return False
    return True
