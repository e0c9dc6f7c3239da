"""Bounded reading of a log file: the magic first, then the bytes without a zero-filled tail.

A log cut by a power loss often ends in zeros (flash pages erased but never written), sometimes hundreds
of MiB.  The format readers would walk them byte by byte.  :func:`read_without_zero_tail` checks the
file's magic on its first bytes before reading anything else, finds the last non-zero byte by one
backward scan in :data:`ZERO_SCAN_CHUNK` steps (memory bounded by the chunk) and reads only up to it.

Damage inside a DataFlash log makes pymavlink print one line per skipped byte; :class:`DamageNotes`
counts those lines as they arrive (:func:`captured_output`) instead of keeping them.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..errors import LogFormatError

__all__ = ["read_without_zero_tail", "ZERO_SCAN_CHUNK", "DamageNotes", "captured_output"]

ZERO_SCAN_CHUNK = 1 << 20
"""Bytes read per step of the backward scan for a zero-filled tail."""


def read_without_zero_tail(path: Path, magic: bytes, what: str, expected: str, *, keep: int) -> tuple[bytes, int]:
    """The file's bytes up to ``keep`` bytes past its last non-zero byte, and how many zero bytes were left.

    Raises
    ------
    LogFormatError
        The file is empty, or does not start with ``magic`` (checked before the rest is read).
    FileNotFoundError, IsADirectoryError
        As ``open`` raises them.
    """
    with path.open("rb") as f:
        head = f.read(max(len(magic), 4))
        if not head:
            raise LogFormatError(f"{path}: the file is empty (0 bytes); expected {what}")
        if not head.startswith(magic):
            raise LogFormatError(f"{path}: not {what} (starts with {head!r}, expected {expected})")
        size = os.fstat(f.fileno()).st_size
        end = size
        buf = bytearray(ZERO_SCAN_CHUNK)  # one buffer for the whole scan
        view = memoryview(buf)
        while end > 0:
            start = max(0, end - ZERO_SCAN_CHUNK)
            f.seek(start)
            n = f.readinto(view[: end - start])
            chunk = np.frombuffer(buf, dtype=np.uint8, count=n)
            if chunk.any():
                end = start + int(np.flatnonzero(chunk)[-1]) + 1
                break
            end = start
        end = min(size, end + keep)  # the last message may end in zero fields
        f.seek(0)
        data = f.read(end)
    return data, size - end


_BAD_HEADER = re.compile(r"bad header .* at (\d+)")
_UNKNOWN_TYPE = re.compile(r"unknown msg type .* at (\d+)")


class DamageNotes(io.TextIOBase):
    """What pymavlink prints about damage, summarised as it arrives (bounded memory for any damage).

    Its per-byte "bad header ... at N" lines are counted (with the first offset); other lines are kept
    once each, at most :attr:`MAX_LINES` of them; "unknown msg type ... at N" is where its indexer stopped.
    """

    MAX_LINES = 20

    def __init__(self) -> None:
        super().__init__()
        self.bad = 0
        self.first_bad: int | None = None
        self.stopped_at: int | None = None
        self.other: dict[str, None] = {}
        self._partial = ""

    def write(self, text: str) -> int:
        lines = (self._partial + text).split("\n")
        self._partial = lines.pop()
        for line in lines:
            self._line(line)
        return len(text)

    def _line(self, line: str) -> None:
        if not line.strip():
            return
        m = _BAD_HEADER.search(line)
        if m:
            self.bad += 1
            if self.first_bad is None:
                self.first_bad = int(m.group(1))
            return
        u = _UNKNOWN_TYPE.search(line)
        if u and self.stopped_at is None:
            self.stopped_at = int(u.group(1))
        if len(self.other) < self.MAX_LINES:
            self.other[line] = None

    def summary(self) -> tuple[str, ...]:
        if self._partial:
            self._line(self._partial)
            self._partial = ""
        out = []
        if self.bad:
            out.append(f"{self.bad} damaged bytes skipped (no message header), the first at offset {self.first_bad}")
        out.extend(self.other)
        return tuple(out)


@contextlib.contextmanager
def captured_output(notes: DamageNotes) -> Iterator[None]:
    """Collect what pymavlink prints while it indexes, from Python and from its C indexer (fd 2)."""
    sys.stderr.flush()
    with tempfile.TemporaryFile() as tmp:
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        try:
            with contextlib.redirect_stderr(notes), contextlib.redirect_stdout(notes):
                yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            for raw in tmp:  # line by line: a long damaged stretch prints one line per byte
                notes.write(raw.decode("ascii", errors="replace"))
