"""ArduPilot DataFlash (``.bin``) logs: messages, units from the log's own metadata, FlightRecords.

pymavlink (an optional extra, ``pip install pymavlink``) finds the messages and their formats
(``FMT``), the unit and multiplier tables (``UNIT``, ``MULT``) and the parameters (``PARM``).  The fields
are then decoded for all messages of a type at once with a numpy structured view of the bytes.

Units come from the log: ``FMTU`` gives each field a unit id and a multiplier id, ``UNIT`` names the unit
(``deg``, ``deg/s``, ``m/s/s``, ...) and ``MULT`` gives the factor (``B`` = 0.01 turns centi-degrees into
degrees, ``F`` = 1e-6 turns ``TimeUS`` into seconds).  A value in the named unit is
``raw * multiplier``; the format characters ``c C e E L`` carry the same factor when ``FMTU`` has none.
Logs older than ``FMTU`` (ArduPilot < 3.6) get units from :data:`LEGACY_UNITS`, a table of ArduPilot's
documented conventions for the few messages used in identification, and the record says so.  A field
with no known unit is refused unless the caller gives one.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Unpack

import numpy as np

from ..errors import DamagedLogWarning, LogFormatError, MissingDependencyError, RecordError
from ..units import to_si
from .dfformats import FMT_TYPE, redefinitions
from .record import FlightRecord
from .resample import find_gaps, native_rate
from .signals import read_signals
from .tail import DamageNotes as _Notes
from .tail import FillerTail, filler_text, read_without_filler_tail
from .tail import captured_output as _captured_output

if TYPE_CHECKING:
    from .signals import Resampling

__all__ = [
    "MessageFormat",
    "DataFlashLog",
    "open_dataflash",
    "read_dataflash",
    "has_field",
    "DEFAULT_SIGNALS",
    "LEGACY_UNITS",
    "AP_UNITS",
]

# fmt: off
# format character -> (numpy type, intrinsic multiplier) (AP_Logger LogStructure.h "Format characters")
_FORMAT_TYPES: Mapping[str, tuple[str, float | None]] = {
    "a": ("(32,)<i2", None), "b": ("i1", None), "B": ("u1", None), "h": ("<i2", None), "H": ("<u2", None),
    "i": ("<i4", None), "I": ("<u4", None), "f": ("<f4", None), "d": ("<f8", None), "g": ("<f2", None),
    "n": ("S4", None), "N": ("S16", None), "Z": ("S64", None), "c": ("<i2", 0.01), "C": ("<u2", 0.01),
    "e": ("<i4", 0.01), "E": ("<u4", 0.01), "L": ("<i4", 1e-7), "M": ("u1", None), "q": ("<i8", None),
    "Q": ("<u8", None),
}

AP_UNITS: Mapping[str, str] = MappingProxyType({
    "s": "s", "deg": "deg", "degheading": "deg", "deg/s": "deg/s", "deg/s/s": "deg/s^2", "rad": "rad",
    "rad/s": "rad/s", "rad/s/s": "rad/s^2", "m": "m", "m/s": "m/s", "m/s/s": "m/s^2", "Hz": "Hz", "V": "V",
    "A": "A", "Pa": "Pa", "degC": "degC", "%": "%", "rpm": "rpm", "": "1",
})
"""ArduPilot ``UNIT`` labels that minirotor converts to SI (``""`` is the dimensionless id ``-``)."""

PWM_LABEL = "us"
"""ArduPilot's label of unit id ``Y``: a PWM pulse width in microseconds (read raw, dimensionless)."""

_IMU = {"GyrX": "rad/s", "GyrY": "rad/s", "GyrZ": "rad/s", "AccX": "m/s/s", "AccY": "m/s/s", "AccZ": "m/s/s"}
LEGACY_UNITS: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "IMU": _IMU, "IMU2": _IMU, "IMU3": _IMU,
    "ATT": {"DesRoll": "deg", "Roll": "deg", "DesPitch": "deg", "Pitch": "deg", "DesYaw": "degheading",
            "Yaw": "degheading"},
    "AHR2": {"Roll": "deg", "Pitch": "deg", "Yaw": "degheading"},
    "RATE": {"RDes": "deg/s", "R": "deg/s", "ROut": "", "PDes": "deg/s", "P": "deg/s", "POut": "",
             "YDes": "deg/s", "Y": "deg/s", "YOut": "", "AOut": ""},
    "SIDD": {"Time": "s", "F": "Hz", "Gx": "deg/s", "Gy": "deg/s", "Gz": "deg/s", "Ax": "m/s/s", "Ay": "m/s/s",
             "Az": "m/s/s"},
    "SIDS": {"FSt": "Hz", "FSp": "Hz", "TFin": "s", "TC": "s", "TR": "s", "TFout": "s"},
    "RCIN": {f"C{i}": "us" for i in range(1, 17)},
    "RCOU": {f"C{i}": "us" for i in range(1, 17)},
})
"""Units of ArduPilot's documented fields, used only for logs that carry no ``FMTU`` messages."""

DEFAULT_SIGNALS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "p": ("IMU.GyrX",), "q": ("IMU.GyrY",), "r": ("IMU.GyrZ",),
    "ax": ("IMU.AccX",), "ay": ("IMU.AccY",), "az": ("IMU.AccZ",),
    "phi": ("ATT.Roll",), "theta": ("ATT.Pitch",), "psi": ("ATT.Yaw",),
    "lat": ("RATE.ROut",), "lon": ("RATE.POut",), "ped": ("RATE.YOut",),
})
# fmt: on
"""Canonical name -> candidate fields, used when no ``signals`` are given (the first present wins)."""

_TIME_FIELDS = (("TimeUS", 1e-6), ("TimeMS", 1e-3))
_HEADING_UNITS = frozenset({"degheading"})


def _pymavlink_reader() -> Any:
    try:
        from pymavlink import DFReader
    except ImportError:
        raise MissingDependencyError(
            "reading ArduPilot DataFlash logs needs pymavlink: pip install pymavlink "
            "(or pip install 'minirotor[logs]')"
        ) from None
    return DFReader


@dataclass(frozen=True, slots=True)
class MessageFormat:
    """The layout and units of one DataFlash message type (from ``FMT`` and ``FMTU``)."""

    type_id: int
    name: str
    length: int
    format: str
    columns: tuple[str, ...]
    unit_labels: tuple[str | None, ...]
    multipliers: tuple[float | None, ...]
    instance_field: str | None = None
    units_from: str = "FMTU"

    @property
    def dtype(self) -> np.dtype:
        """Packed little-endian numpy dtype of the message body (without the 3-byte header)."""
        return np.dtype([(c, _FORMAT_TYPES[f][0]) for c, f in zip(self.columns, self.format, strict=True)])

    def scale(self, column: str) -> float:
        """Factor from the stored value to the value in :meth:`unit_label` units."""
        i = self.columns.index(column)
        mult = self.multipliers[i]
        if mult is not None:
            return mult
        intrinsic = _FORMAT_TYPES[self.format[i]][1]
        return 1.0 if intrinsic is None else intrinsic

    def unit_label(self, column: str) -> str | None:
        """The ArduPilot unit label of a field, ``None`` when unknown."""
        return self.unit_labels[self.columns.index(column)]


@dataclass(frozen=True, slots=True)
class DataFlashLog:
    """A parsed DataFlash log: raw bytes, formats, message offsets and parameters.

    Build one with :func:`open_dataflash`.  :meth:`message` decodes every message of a type.
    """

    path: str
    data: bytes = field(repr=False)
    formats: Mapping[str, MessageFormat]
    offsets: Mapping[str, np.ndarray] = field(repr=False)
    params: Mapping[str, float]
    parser_notes: tuple[str, ...] = ()
    truncated_bytes: int = 0

    @property
    def message_names(self) -> tuple[str, ...]:
        """Names of the message types that occur in the log, in type-id order."""
        return tuple(n for n in self.formats if self.offsets.get(n) is not None and self.offsets[n].size)

    @property
    def contents(self) -> tuple[str, ...]:
        """The message types of the log (:attr:`message_names`)."""
        return self.message_names

    def record_metadata(self) -> dict[str, Any]:
        """What a FlightRecord read from this log says about its origin (and its damage)."""
        meta: dict[str, Any] = {"format": "ArduPilot DataFlash", "time_origin": "seconds since boot"}
        if self.truncated_bytes:
            meta["truncated_bytes"] = self.truncated_bytes
        if self.parser_notes:
            meta["parser_notes"] = list(self.parser_notes)
        return meta

    def count(self, name: str) -> int:
        """Number of complete messages of a type."""
        offs = self.offsets.get(name)
        return 0 if offs is None else int(offs.size)

    def message(self, name: str) -> np.ndarray:
        """All messages of type ``name`` as a structured array of stored (unscaled) values."""
        fmt = self._format(name)
        offs = self.offsets.get(name)
        if offs is None or offs.size == 0:
            raise RecordError(f"{self.path}: message {name!r} does not occur in the log")
        return _decode(self.data, fmt, offs)

    def _format(self, name: str) -> MessageFormat:
        try:
            return self.formats[name]
        except KeyError:
            present = ", ".join(self.message_names)
            raise RecordError(f"{self.path}: no message {name!r} in the log; it has {present}") from None

    def time(self, name: str, rows: np.ndarray | None = None) -> np.ndarray:
        """Time stamps [s] of a message type (from ``TimeUS`` or ``TimeMS``)."""
        fmt = self._format(name)
        rows = self.message(name) if rows is None else rows
        for col, default in _TIME_FIELDS:
            if col in fmt.columns:
                mult = fmt.multipliers[fmt.columns.index(col)]
                return rows[col].astype(float) * (default if mult is None else mult)
        raise RecordError(
            f"{self.path}: message {name!r} has no time field (TimeUS or TimeMS); {fmt.columns}"
        )

    def field(
        self, spec: str, *, unit: str | None = None
    ) -> tuple[np.ndarray, np.ndarray, str, dict[str, Any]]:
        """Time [s], values in SI, SI unit and notes of one field, ``"MSG.Field"`` or ``"MSG[i].Field"``.

        ``unit`` overrides the log's unit for the field (needed when the log gives none).
        """
        name, instance, column = parse_field_spec(spec)
        fmt = self._format(name)
        if column not in fmt.columns:
            raise RecordError(
                f"{self.path}: message {name!r} has no field {column!r}; it has {list(fmt.columns)}"
            )
        rows = self.message(name)
        notes: dict[str, Any] = {}
        if fmt.instance_field is not None:
            inst = rows[fmt.instance_field]
            wanted = 0 if instance is None else instance
            present = sorted(int(v) for v in np.unique(inst))
            if wanted not in present:
                raise RecordError(
                    f"{self.path}: {name} has instances {present}, not {wanted} (asked {spec!r})"
                )
            rows = rows[inst == wanted]
            notes["instance"] = wanted
        elif instance is not None and instance != 0:
            raise RecordError(
                f"{self.path}: message {name!r} has no instance field; {spec!r} asks instance {instance}"
            )
        t = self.time(name, rows)
        raw = rows[column].astype(float) * fmt.scale(column)
        label = fmt.unit_label(column)
        if unit is None and label == PWM_LABEL:
            # ArduPilot's unit id 'Y': a servo or RC pulse width, not a time; kept raw for normalise_inputs
            unit = "1"
            notes["unit_from"] = (
                f"{fmt.units_from}: PWM pulse width [us], raw; see minirotor.flight.normalise"
            )
        elif unit is None:
            if label is None or label not in AP_UNITS:
                raise RecordError(
                    f"{self.path}: field {spec!r} has unit {label!r} in the log ({fmt.units_from}), "
                    f"which cannot be converted to SI; give its unit explicitly "
                    f"(e.g. units={{'{spec}': 'deg/s'}}); "
                    f"convertible labels: {sorted(AP_UNITS)}"
                )
            unit = AP_UNITS[label]
            notes["unit_from"] = f"{fmt.units_from}: {label or '-'} x {fmt.scale(column):g}"
            notes["log_unit"] = label  # '' when the log marks the field dimensionless or unitless ('-')
        else:
            notes["unit_from"] = f"given: {unit}"
        values, si = to_si(raw, unit)
        if label in _HEADING_UNITS or (unit in ("deg", "rad") and column.lower() == "yaw"):
            values = np.unwrap(values)
            notes["unwrapped"] = True
        return t, values, si, notes


def parse_field_spec(spec: str) -> tuple[str, int | None, str]:
    """Split ``"MSG.Field"`` / ``"MSG[1].Field"`` into (message, instance or None, field)."""
    if not isinstance(spec, str) or spec.count(".") != 1:
        raise RecordError(f"field spec {spec!r}: expected 'MESSAGE.Field' or 'MESSAGE[instance].Field'")
    msg, column = spec.split(".")
    instance = None
    if msg.endswith("]") and "[" in msg:
        msg, _, idx = msg[:-1].partition("[")
        if not idx.isdigit():
            raise RecordError(f"field spec {spec!r}: instance {idx!r} is not a non-negative integer")
        instance = int(idx)
    if not msg or not column:
        raise RecordError(f"field spec {spec!r}: expected 'MESSAGE.Field' or 'MESSAGE[instance].Field'")
    return msg, instance, column


DECODE_CHUNK = 1 << 16
"""Messages gathered per step by :func:`_decode`: its byte-index matrix stays under 8 x 65536 x 255 B."""


def _decode(data: bytes, fmt: MessageFormat, offs: np.ndarray) -> np.ndarray:
    """Every message at ``offs`` as one structured array, gathered in chunks (bounded index memory)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    width = np.arange(fmt.length - 3)
    out = np.empty((offs.size, fmt.length - 3), dtype=np.uint8)
    for k in range(0, offs.size, DECODE_CHUNK):
        part = offs[k:k + DECODE_CHUNK]
        out[k:k + part.size] = buf[part[:, None] + 3 + width]
    return out.view(fmt.dtype).ravel()


def _text(b: bytes) -> str:
    return b.split(b"\0", 1)[0].decode("ascii", errors="replace")


def open_dataflash(path: str | Path) -> DataFlashLog:
    """Parse a DataFlash ``.bin`` log (formats, units, parameters, message offsets).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    LogFormatError
        If the file is empty, is not a DataFlash log, or is too damaged to hold any message.
    MissingDependencyError
        If pymavlink is not installed.
    """
    path = Path(path)
    DFReader = _pymavlink_reader()
    data, zero_tail, filler, filler_start = _read_bounded(path)
    notes = _Notes()

    binary_reader: Any = DFReader.DFReader_binary  # pymavlink has no types

    class _Index(binary_reader):
        """pymavlink's indexer on the bytes read here (without a zero tail), without its clock search.

        pymavlink maps the whole file; the indexer is given ``data`` instead, so a zero-filled tail is
        never indexed byte by byte (each skipped byte costs a printed "bad header" line).
        """

        data_map: Any  # pymavlink's map of the file; replaced by ``data`` in _use_data

        def init_arrays(self, progress_callback: Any = None) -> None:
            self._use_data()
            super().init_arrays(progress_callback)

        def init_arrays_fast(self, progress_callback: Any = None) -> None:
            self._use_data()
            super().init_arrays_fast(progress_callback)

        def _use_data(self) -> None:
            self.data_map.close()
            self.data_map = data
            self.data_len = len(data)

        def init_clock(self) -> None:
            self.clock = None

        def close(self) -> None:
            self.filehandle.close()

    try:
        # pymavlink reports damaged bytes on stdout/stderr; keep them as notes instead.
        with _captured_output(notes):
            reader = _Index(str(path), zero_time_base=True)
    except Exception as exc:  # pymavlink raises bare Exception, struct.error, IndexError... on damage
        raise LogFormatError(f"{path}: not a readable DataFlash log ({type(exc).__name__}: {exc})") from exc
    try:
        raw_formats = dict(reader.formats)
        offsets_by_id = {t: np.asarray(reader.offsets[t], dtype=np.int64) for t in range(256)}
        unit_lookup = dict(reader.unit_lookup)
        mult_lookup = dict(reader.mult_lookup)
    finally:
        with contextlib.suppress(Exception):
            reader.close()

    redefined = []
    for type_id, (at, name, old, new) in redefinitions(data, offsets_by_id.get(FMT_TYPE, np.empty(0))).items():
        offs = offsets_by_id.get(type_id, np.empty(0, np.int64))
        offsets_by_id[type_id] = offs[offs > at]  # the messages written in the last layout only
        redefined.append(f"FMT of message type {type_id} ({name!r}) is redefined at offset {at} (format {old!r} -> "
                         f"{new!r}); the {int((offs < at).sum())} messages before it, in the old layout, are not read")
    formats: dict[str, MessageFormat] = {}
    offsets: dict[str, np.ndarray] = {}
    truncated = 0
    for type_id, f in raw_formats.items():
        if not isinstance(type_id, int) or not f.name:
            continue
        fmt_chars = f.format.split("\0", 1)[0] if isinstance(f.format, str) else ""
        columns = tuple(c for c in f.columns)
        if any(c not in _FORMAT_TYPES for c in fmt_chars) or len(columns) != len(fmt_chars):
            continue  # a damaged or unsupported FMT: its messages cannot be decoded
        try:
            size = np.dtype([(f"f{i}", _FORMAT_TYPES[c][0]) for i, c in enumerate(fmt_chars)]).itemsize
        except (TypeError, ValueError):
            continue
        if size + 3 != f.len or len(set(columns)) != len(columns):
            continue
        offs = offsets_by_id.get(type_id, np.empty(0, np.int64))
        complete = offs + f.len <= len(data)
        truncated += int((~complete).sum())
        offsets[f.name] = offs[complete]
        formats[f.name] = MessageFormat(
            type_id, f.name, f.len, fmt_chars, columns, (None,) * len(columns), (None,) * len(columns)
        )
    if not any(o.size for n, o in offsets.items() if n != "FMT"):
        raise LogFormatError(f"{path}: no complete DataFlash message found (damaged or truncated log)")

    formats = _apply_units(data, formats, offsets, unit_lookup, mult_lookup)
    params: dict[str, float] = {}
    parm = formats.get("PARM")
    if parm is not None and {"Name", "Value"} <= set(parm.columns) and offsets["PARM"].size:
        rows = _decode(data, parm, offsets["PARM"])
        for name, value in zip(rows["Name"], rows["Value"], strict=True):
            params[_text(name)] = float(value)  # the last value logged wins, as in ArduPilot's tools
    tail = 0
    if truncated:
        last_end = max(int(o[-1]) + formats[n].length for n, o in offsets.items() if o.size)
        tail = len(data) - last_end
    if zero_tail:
        notes.forget_from(filler_start)  # the kept filler bytes are no damage
    lines = notes.summary()
    damage = []
    if notes.bad:
        damage.append(f"{notes.bad} damaged bytes skipped (no message header), the first at offset "
                      f"{notes.first_bad}")
    if notes.stopped_at is not None:
        damage.append(f"reading stopped at an unknown message type at offset {notes.stopped_at}: the last "
                      f"{len(data) - notes.stopped_at} bytes were not read")
    if damage:
        warnings.warn(f"{path}: {'; '.join(damage)} (garbage or a damaged tail)", DamagedLogWarning, stacklevel=2)
    for message in redefined:
        lines = (*lines, f"{path}: {message}")
        warnings.warn(f"{path}: {message}", DamagedLogWarning, stacklevel=2)
    if zero_tail:
        message = (f"{path}: the log ends in {zero_tail} {filler_text(filler)} (from offset {len(data)}, as after "
                   f"a power loss); skipped without reading them")
        lines = (*lines, message)
        warnings.warn(message, DamagedLogWarning, stacklevel=2)
    return DataFlashLog(
        str(path),
        data,
        MappingProxyType(formats),
        MappingProxyType(offsets),
        MappingProxyType(params),
        lines,
        tail,
    )


ZERO_TAIL_KEPT = 528
"""Zero bytes after the last non-zero byte that are still read: the last message may end in zero fields
(a message is at most 255 bytes; pymavlink also tolerates 528 bytes of end-of-file padding)."""


def _read_bounded(path: Path) -> FillerTail:
    """The log's bytes without a filler tail (zeros, 0xFF, any constant byte), the tail's length and the
    filler byte (:func:`.tail.read_without_filler_tail`).

    The magic (``0xA3 0x95``) is checked on the first bytes before anything else is read.
    """
    return read_without_filler_tail(path, b"\xa3\x95", "an ArduPilot DataFlash log", "the header 0xA3 0x95",
                                    keep=ZERO_TAIL_KEPT)


def _apply_units(
    data: bytes,
    formats: dict[str, MessageFormat],
    offsets: dict[str, np.ndarray],
    unit_lookup: Mapping[str, str],
    mult_lookup: Mapping[str, float],
) -> dict[str, MessageFormat]:
    """Attach units and multipliers from FMTU (or the legacy table) to every format."""
    fmtu: dict[int, tuple[str, str]] = {}
    if "FMTU" in formats and offsets["FMTU"].size:
        f = formats["FMTU"]
        if {"FmtType", "UnitIds", "MultIds"} <= set(f.columns):
            rows = _decode(data, f, offsets["FMTU"])
            for r in rows:
                fmtu[int(r["FmtType"])] = (_text(r["UnitIds"]), _text(r["MultIds"]))
    out: dict[str, MessageFormat] = {}
    for name, f in formats.items():
        if f.type_id in fmtu:
            unit_ids, mult_ids = fmtu[f.type_id]
            labels: list[str | None] = []
            mults: list[float | None] = []
            instance = None
            for i, col in enumerate(f.columns):
                uid = unit_ids[i] if i < len(unit_ids) else "?"
                mid = mult_ids[i] if i < len(mult_ids) else "?"
                if uid == "#":
                    instance = col
                label = unit_lookup.get(uid) if uid not in ("?", "#") else None
                labels.append("" if uid == "-" else label)
                m = mult_lookup.get(mid)
                # '-' (logged as 0) means "no multiplier"; '?' means unknown: fall back to the format char
                mults.append(
                    None if mid in ("-", "?") or m is None or m == 0 or not math.isfinite(m) else float(m)
                )
            out[name] = MessageFormat(
                f.type_id, name, f.length, f.format, f.columns, tuple(labels), tuple(mults), instance, "FMTU"
            )
        else:
            legacy = LEGACY_UNITS.get(name, {})
            labels = [legacy.get(c) for c in f.columns]
            out[name] = MessageFormat(
                f.type_id,
                name,
                f.length,
                f.format,
                f.columns,
                tuple(labels),
                (None,) * len(f.columns),
                None,
                "minirotor table of ArduPilot units (the log has no FMTU)",
            )
    return out


def read_dataflash(
    path: str | Path | DataFlashLog,
    signals: Mapping[str, str] | None = None,
    *,
    units: Mapping[str, str] | None = None,
    **resampling: Unpack[Resampling],
) -> FlightRecord:
    """Read an ArduPilot DataFlash log into a FlightRecord in SI on a uniform time base.

    Parameters
    ----------
    path : str, Path or DataFlashLog
        The ``.bin`` file (or an already opened log).
    signals : Mapping[str, str], optional
        Record name -> field spec (``{"p": "IMU.GyrX", "lat": "RATE.ROut"}``).  Default: every entry of
        :data:`DEFAULT_SIGNALS` whose field is in the log.
    units : Mapping[str, str], optional
        Field spec -> unit, for fields whose unit the log does not give.
    **resampling
        ``fs``, ``start``, ``stop``, ``on_gap``, ``gap_factor`` (:class:`~minirotor.flight.signals.Resampling`):
        base rate [Hz], time window [s since boot], gap policy.

    Returns
    -------
    FlightRecord
        Time in seconds since boot; ``metadata`` holds the source, every field's unit origin and the
        resampling notes.

    Raises
    ------
    LogFormatError
        The file is not a readable DataFlash log.
    RecordError
        A requested field is missing or has no convertible unit, or its time stamps are bad.
    """

    log = path if isinstance(path, DataFlashLog) else open_dataflash(path)
    return read_signals(log, signals, DEFAULT_SIGNALS, lambda spec: has_field(log, spec), units=units, **resampling)


def has_field(log: DataFlashLog, spec: str) -> bool:
    """Whether ``"MSG.Field"`` is in the log with at least two messages."""
    msg, _, column = parse_field_spec(spec)
    return log.count(msg) >= 2 and column in log.formats[msg].columns


def message_table(log: DataFlashLog) -> list[dict[str, Any]]:
    """Per message type (and instance, ``"IMU[1]"``): count, median rate [Hz], first/last time [s], gaps."""
    rows = []
    for name in log.message_names:
        fmt = log.formats[name]
        timed = any(c in fmt.columns for c, _ in _TIME_FIELDS)
        records = log.message(name)
        groups: list[tuple[str, np.ndarray]] = [(name, np.ones(records.size, dtype=bool))]
        if fmt.instance_field is not None:
            values = records[fmt.instance_field]
            instances = np.unique(values)
            if instances.size > 1:
                groups = [(f"{name}[{int(i)}]", values == i) for i in instances]
        t_all = log.time(name, records) if timed else None
        for label, mask in groups:
            entry: dict[str, Any] = {
                "name": label,
                "count": int(mask.sum()),
                "fields": list(fmt.columns),
                "units": [u if u is not None else "?" for u in fmt.unit_labels],
                "rate_hz": float("nan"),
                "start": float("nan"),
                "stop": float("nan"),
                "gaps": 0,
            }
            if t_all is not None:
                t = t_all[mask]
                if t.size:
                    entry["start"], entry["stop"] = float(t[0]), float(t[-1])
                if t.size >= 3 and np.all(np.diff(t) > 0):
                    entry["rate_hz"] = native_rate(t)
                    entry["gaps"] = len(find_gaps(t, name=label))
            rows.append(entry)
    return rows
