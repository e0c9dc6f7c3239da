"""Output helpers shared by the verbs: JSON encoding of numpy values, tables, progress."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Sequence
from typing import Any

from .._json import jsonable
from .._table import Table
from ..errors import ArgumentError

__all__ = ["to_jsonable", "print_json", "table", "Progress", "check_output"]


def to_jsonable(obj: object) -> Any:
    """JSON-ready form for ``--json`` output: non-finite floats become ``null``, complex ``[re, im]``."""
    return jsonable(obj, nonfinite="null")


def print_json(obj: object) -> None:
    """Print ``obj`` as indented JSON on stdout."""
    print(json.dumps(to_jsonable(obj), indent=2))


def table(header: Sequence[str], rows: Iterable[Sequence[object]], *, floatfmt: str = ".4g") -> str:
    """A plain-text table of right-aligned columns (:class:`minirotor._table.Table`)."""
    return Table.of(header, rows, floatfmt=floatfmt, align="right").render()


def check_output(path: str | None, option: str, *, directory: bool = False) -> None:
    """Raise ``ValueError`` before a long job if ``path`` cannot be written as a file (or ``directory``).

    A file target must not be a directory and its parent must be an existing directory; a directory
    target may be missing (it is created) but not be a file, nor lie under a file.
    """
    if path is None:
        return
    from pathlib import Path

    p = Path(path)
    if directory:
        if p.exists() and not p.is_dir():
            raise ArgumentError(f"{option} {path!r} is a file; expected a directory (created when missing)")
        parent = next((a for a in p.parents if a.exists()), None)
        if parent is not None and not parent.is_dir():
            raise ArgumentError(f"{option} {path!r} lies under the file {str(parent)!r}; expected a directory")
        return
    if p.is_dir():
        raise ArgumentError(f"{option} {path!r} is a directory; expected a file name")
    if not p.parent.is_dir():
        what = "is a file, not a directory" if p.parent.exists() else "does not exist"
        raise ArgumentError(f"{option} {path!r}: the directory {str(p.parent)!r} {what}")


class Progress:
    """Per-step progress lines on stderr (silent when ``quiet``)."""

    def __init__(self, quiet: bool = False) -> None:
        self.quiet = quiet

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(message, file=sys.stderr, flush=True)
