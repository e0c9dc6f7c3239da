"""Bounded reading of a log file: the magic first, then the bytes without a constant filler tail.

A log cut by a power loss often ends in filler, sometimes hundreds of MiB: zeros (a file system's
pre-allocated or sparse blocks), 0xFF (erased NAND or NOR flash reads all ones), or another constant
byte (0x01 from some loggers' padding).  The format readers would walk it byte by byte.
:func:`read_without_filler_tail` checks the file's magic on its first bytes before reading anything
else, takes the last byte of the file as the candidate filler, finds the last byte that differs from it
by one backward scan in :data:`ZERO_SCAN_CHUNK` steps (memory bounded by the chunk) and reads only up to
it, plus ``keep`` bytes (a last message may end in filler-valued fields).  A log that simply ends in a
few equal bytes loses nothing: a run no longer than ``keep`` is no tail.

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
from typing import NamedTuple

import numpy as np

from ..errors import LogFormatError

__all__ = ["read_without_filler_tail", "FillerTail", "refuse_binary", "refuse_long_lines", "MAX_LINE_BYTES",
           "TEXT_PROBE", "filler_text", "ZERO_SCAN_CHUNK", "DamageNotes",
           "captured_output"]

ZERO_SCAN_CHUNK = 1 << 20
"""Bytes read per step of the backward scan for a zero-filled tail."""


def filler_text(filler: int) -> str:
    """How a warning names a tail of ``filler`` bytes: ``zero bytes``, ``0xFF bytes of erased flash``."""
    if filler == 0:
        return "zero bytes"
    if filler == 0xFF:
        return "0xFF bytes of erased flash"
    return f"bytes of the constant filler {filler:#04x}"


class FillerTail(NamedTuple):
    """What :func:`read_without_filler_tail` read: ``data``, the ``skipped`` filler bytes left unread, the
    ``filler`` byte value and ``start``, the offset of the first filler byte (``len(data)`` minus the
    filler bytes kept)."""

    data: bytes
    skipped: int
    filler: int
    start: int


def read_without_filler_tail(path: Path, magic: bytes, what: str, expected: str, *, keep: int) -> FillerTail:
    """The file's bytes up to ``keep`` bytes past its last byte that differs from its last byte, how many
    filler bytes were left unread, the filler byte and where the filler starts.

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
        f.seek(size - 1)
        filler = f.read(1)[0]
        end = size
        buf = bytearray(ZERO_SCAN_CHUNK)  # one buffer for the whole scan
        view = memoryview(buf)
        while end > 0:
            start = max(0, end - ZERO_SCAN_CHUNK)
            f.seek(start)
            n = f.readinto(view[: end - start])
            chunk = np.frombuffer(buf, dtype=np.uint8, count=n)
            differs = chunk != filler if filler else chunk
            if differs.any():
                end = start + int(np.flatnonzero(differs)[-1]) + 1
                break
            end = start
        start = end
        end = min(size, end + keep)  # the last message may end in filler-valued fields
        f.seek(0)
        data = f.read(end)
    return FillerTail(data, size - end, filler, start)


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

    def forget_from(self, offset: int) -> None:
        """Drop the damage found at or after ``offset`` when all of it lies there (the kept bytes of a
        filler tail, which the reader walks as bytes without a message header)."""
        if self.first_bad is not None and self.first_bad >= offset:
            self.bad, self.first_bad = 0, None
        if self.stopped_at is not None and self.stopped_at >= offset:
            self.stopped_at = None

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


# ------------------------------------------------------------------ text tables (flight.io.read_csv)
MAX_LINE_BYTES = 1 << 20
"""Longest line of a CSV table (1 MiB: 10,000 columns of 100 characters); one 100 MB line took 806 MB."""

def refuse_long_lines(path: Path) -> None:
    """Refuse a line longer than :data:`MAX_LINE_BYTES`, found by one pass over the bytes in 1 MiB blocks."""
    with path.open("rb") as f:
        offset, last_newline = 0, -1
        while block := f.read(1 << 20):
            newlines = np.flatnonzero(np.frombuffer(block, dtype=np.uint8) == 10) + offset
            ends = np.concatenate([[last_newline], newlines])
            if ends.size > 1 and np.max(np.diff(ends)) > MAX_LINE_BYTES + 1:
                k = int(np.argmax(np.diff(ends)))
                raise LogFormatError(f"{path}: the line starting at byte {int(ends[k]) + 1} is longer than "
                                     f"{MAX_LINE_BYTES:,} bytes; expected a CSV table of flight-record rows")
            if newlines.size:
                last_newline = int(newlines[-1])
            offset += len(block)
            if offset - last_newline - 1 > MAX_LINE_BYTES:
                raise LogFormatError(f"{path}: the line starting at byte {last_newline + 1} is longer than "
                                     f"{MAX_LINE_BYTES:,} bytes; expected a CSV table of flight-record rows")


TEXT_PROBE = 1 << 16
"""Bytes probed at each end of a CSV file for NUL bytes before it is parsed."""


def refuse_binary(path: Path) -> None:
    """A NUL byte near either end (a binary file, a sparse or zero-padded file) is refused before parsing.

    Checked on :data:`TEXT_PROBE` bytes at the start and at the end, so a 2 GB file of zeros is refused
    at once instead of being parsed in full.
    """
    size = path.stat().st_size
    with path.open("rb") as f:
        for start in sorted({0, max(0, size - TEXT_PROBE)}):
            f.seek(start)
            block = f.read(TEXT_PROBE)
            k = block.find(b"\0")
            if k >= 0:
                raise LogFormatError(f"{path}: not a text CSV table (a NUL byte at offset {start + k} of "
                                     f"{size} bytes: a binary, sparse or zero-padded file)")
