"""Output helpers shared by the verbs: JSON encoding of numpy values, tables, progress."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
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


REPORT_FILES = {"--report": ("index.html",)}
"""Files a directory option always writes, checked up front when the call names none."""


def check_output(path: str | None, option: str, *, directory: bool = False, names: Sequence[str] = ()) -> None:
    """Raise ``ValueError`` before a long job if ``path`` cannot be written as a file (or ``directory``).

    A file target must not be a directory and its parent must be an existing directory; a directory
    target may be missing (it is created) but not be a file, nor lie under a file.  Under the command's
    :func:`minirotor._files.output_transaction` a file target (and each of ``names`` inside a directory
    target) is also refused when it is one of the command's inputs, or exists or is a symbolic link
    without ``--force`` (:func:`minirotor._files.check_target`).
    """
    if path is None:
        return
    from .._files import check_target

    p = Path(path)
    if directory:
        if p.exists() and not p.is_dir():
            raise ArgumentError(f"{option} {path!r} is a file; expected a directory (created when missing)")
        parent = next((a for a in p.parents if a.exists()), None)
        if parent is not None and not parent.is_dir():
            raise ArgumentError(f"{option} {path!r} lies under the file {str(parent)!r}; expected a directory")
        for name in names or REPORT_FILES.get(option, ()):
            check_target(p / name, option)
        _probe_writable(p if p.is_dir() else parent, path)
        return
    if path.endswith(("/", "\\")):
        raise ArgumentError(f"{option} {path!r} ends in a slash, which names a directory; expected a file name")
    if p.is_dir():
        raise ArgumentError(f"{option} {path!r} is a directory; expected a file name")
    if not p.parent.is_dir() and not p.is_symlink():
        what = "is a file, not a directory" if p.parent.exists() else "does not exist"
        raise ArgumentError(f"{option} {path!r}: the directory {str(p.parent)!r} {what}")
    check_target(p, option)
    _probe_writable(p.parent, path)


def _probe_writable(folder: Path | None, path: str) -> None:
    """Raise ``OSError`` naming ``path`` unless a file can be created in ``folder`` (then deleted at once).

    ``os.access`` alone is not enough: for root it says every folder is writable, ``/proc`` and
    read-only mounts included, and the job would run to its end before the write fails.  So a
    temporary file is created the way :func:`minirotor._files.open_atomic` will create its own.
    """
    import errno
    import os
    import tempfile

    folder = Path(".") if folder is None or not str(folder) else folder
    if not os.access(folder, os.W_OK):
        raise PermissionError(errno.EACCES, f"Permission denied (the folder {str(folder)!r} is not writable)",
                              str(path))
    try:
        fd, name = tempfile.mkstemp(prefix=".minirotor-probe.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OSError(exc.errno, f"{exc.strerror} (cannot create a file in {str(folder)!r})", str(path)) from None
    os.close(fd)
    os.unlink(name)


class Progress:
    """Per-step progress lines on stderr (silent when ``quiet``)."""

    def __init__(self, quiet: bool = False) -> None:
        self.quiet = quiet

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(message, file=sys.stderr, flush=True)
