"""A DataFlash ``FMT`` redefined part-way through a log (docs/bad-inputs.md row 101).

pymavlink keeps the last ``FMT`` of each message type, so when a logger (or a concatenation of two logs
from different firmware) defines a type again with another layout, every earlier message of that type
would be decoded with the new layout: numbers of another meaning.  :func:`redefinitions` finds, from the
``FMT`` messages themselves, each type whose layout changes, and the offset of its last definition; the
reader keeps only the messages after it and says how many it left out.
"""

from __future__ import annotations

import numpy as np

__all__ = ["redefinitions", "FMT_TYPE"]

FMT_TYPE = 128
"""Message type of ``FMT`` in every ArduPilot log (AP_Logger's LOG_FORMAT_MSG)."""

_FMT_LENGTH = 89
"""Bytes of one FMT message: head (3), Type, Length, Name[4], Format[16], Columns[64]."""


def _text(raw: bytes) -> str:
    return raw.split(b"\0", 1)[0].decode("ascii", errors="replace")


def redefinitions(data: bytes, fmt_offsets: np.ndarray) -> dict[int, tuple[int, str, str, str]]:
    """Type -> (offset of its last layout change, name, old format, new format), for every type whose FMT
    changes layout (length, format or columns) part-way through ``data``."""
    layouts: dict[int, tuple[int, int, str, str, str]] = {}
    changed: dict[int, tuple[int, str, str, str]] = {}
    for offset in np.asarray(fmt_offsets, dtype=np.int64).tolist():
        if offset + _FMT_LENGTH > len(data):
            continue
        type_id, length = data[offset + 3], data[offset + 4]
        name, fmt, columns = (_text(data[offset + 5:offset + 9]), _text(data[offset + 9:offset + 25]),
                              _text(data[offset + 25:offset + 89]))
        previous = layouts.get(type_id)
        if previous is not None and previous[1:] != (length, name, fmt, columns):
            changed[type_id] = (offset, name, previous[3], fmt)
        layouts[type_id] = (offset, length, name, fmt, columns)
    return changed
