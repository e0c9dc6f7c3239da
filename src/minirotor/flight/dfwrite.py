"""A small, independent ArduPilot DataFlash writer (FMT first, then UNIT/MULT/FMTU, then data).

Used by ``minirotor simulate --format bin`` (a simulated SystemID flight as an ArduPilot log, see
:mod:`minirotor.flight.sysid_log`) and by the tests that build good and damaged logs.

pymavlink has no writer of whole logs, only ``make_msgbuf`` on an open reader, so this module writes
the format itself: each message is ``0xA3 0x95 <type>`` followed by the little-endian packed fields of
its ``FMT`` format string (AP_Logger, ``LogStructure.h``).
"""

from __future__ import annotations

import struct
from pathlib import Path

from .._files import write_bytes

_STRUCT = {
    "b": "b",
    "B": "B",
    "h": "h",
    "H": "H",
    "i": "i",
    "I": "I",
    "f": "f",
    "d": "d",
    "n": "4s",
    "N": "16s",
    "Z": "64s",
    "c": "h",
    "C": "H",
    "e": "i",
    "E": "I",
    "L": "i",
    "M": "B",
    "q": "q",
    "Q": "Q",
}
_HEAD = b"\xa3\x95"

# ArduPilot's UNIT and MULT tables (AP_Logger/LogStructure.h, the subset minirotor writes)
UNITS = {
    "-": "",
    "#": "instance",
    "?": "UNKNOWN",
    "s": "s",
    "d": "deg",
    "k": "deg/s",
    "E": "rad/s",
    "o": "m/s/s",
    "n": "m/s",
    "m": "m",
    "z": "Hz",
    "h": "degheading",
    "Y": "us",
}
MULTS = {"-": 0.0, "?": 1.0, "0": 1.0, "B": 1e-2, "F": 1e-6, "C": 1e-3}


class DataFlashWriter:
    """Accumulate messages; ``write(path)`` saves the log."""

    def __init__(self, *, with_units: bool = True) -> None:
        self._buf = bytearray()
        self._formats: dict[str, tuple[int, str, tuple[str, ...]]] = {}
        self._fmt("FMT", 128, "BBnNZ", "Type,Length,Name,Format,Columns")
        self.with_units = with_units
        if with_units:
            self._fmt("UNIT", 177, "QbZ", "TimeUS,Id,Label")
            self._fmt("MULT", 178, "Qbd", "TimeUS,Id,Mult")
            self._fmt("FMTU", 179, "QBNN", "TimeUS,FmtType,UnitIds,MultIds")
            for k, v in UNITS.items():
                self.msg("UNIT", 0, ord(k), v.encode())
            for k, mult in MULTS.items():
                self.msg("MULT", 0, ord(k), mult)

    def _fmt(self, name: str, type_id: int, fmt: str, columns: str) -> None:
        size = 3 + struct.calcsize("<" + "".join(_STRUCT[c] for c in fmt))
        self._formats[name] = (type_id, fmt, tuple(columns.split(",")))
        self._buf += (
            _HEAD
            + bytes([128])
            + struct.pack("<BB4s16s64s", type_id, size, name.encode(), fmt.encode(), columns.encode())
        )

    def define(
        self, name: str, type_id: int, fmt: str, columns: str, units: str = "", mults: str = ""
    ) -> None:
        """Add a message type (``FMT``) and, when the log has units, its ``FMTU``."""
        self._fmt(name, type_id, fmt, columns)
        if self.with_units and units:
            self.msg("FMTU", 0, type_id, units.encode(), mults.encode())

    def msg(self, name: str, *values: object) -> None:
        """Append one message with stored (raw) values in column order."""
        type_id, fmt, _ = self._formats[name]
        self._buf += _HEAD + bytes([type_id]) + struct.pack("<" + "".join(_STRUCT[c] for c in fmt), *values)

    def raw(self, data: bytes) -> None:
        """Append arbitrary bytes (to build damaged logs)."""
        self._buf += data

    def bytes(self) -> bytes:
        """The log so far."""
        return bytes(self._buf)

    def write(self, path: str | Path) -> Path:
        """Save the log to ``path`` atomically (:func:`minirotor._files.write_bytes`: a temporary file and a
        rename, through a symbolic link with ``--force``, never over a device or pipe)."""
        return write_bytes(path, bytes(self._buf))
