"""Bounded reading of a log file: the magic first, then the bytes without a zero-filled tail.

A log cut by a power loss often ends in zeros (flash pages erased but never written), sometimes hundreds
of MiB.  The format readers would walk them byte by byte.  :func:`read_without_zero_tail` checks the
file's magic on its first bytes before reading anything else, finds the last non-zero byte by one
backward scan in :data:`ZERO_SCAN_CHUNK` steps (memory bounded by the chunk) and reads only up to it.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import LogFormatError

__all__ = ["read_without_zero_tail", "ZERO_SCAN_CHUNK"]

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
