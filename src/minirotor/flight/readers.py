"""One entry point for every log format: :func:`read_log` and :func:`describe_log`.

The format is chosen by the file suffix: ``.ulg`` PX4 ULog (:mod:`minirotor.flight.ulog`), ``.bin``
ArduPilot DataFlash (:mod:`minirotor.flight.dataflash`), ``.csv`` and ``.parquet`` tidy tables
(:mod:`minirotor.flight.io`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import LogFormatError
from .record import FlightRecord
from .resample import GAP_FACTOR, OnGap

if TYPE_CHECKING:
    from .io import ColumnMapping

__all__ = ["read_log", "describe_log", "log_format", "LogSummary", "MessageSummary", "SUFFIXES"]

LogFormat = Literal["ulog", "dataflash", "csv", "parquet"]
SUFFIXES: Mapping[str, LogFormat] = {
    ".ulg": "ulog",
    ".bin": "dataflash",
    ".csv": "csv",
    ".parquet": "parquet",
}
"""File suffix -> log format."""


def log_format(path: str | Path) -> LogFormat:
    """The format of a log from its suffix.

    Raises
    ------
    LogFormatError
        For a suffix minirotor does not read.
    """
    suffix = Path(path).suffix.lower()
    try:
        return SUFFIXES[suffix]
    except KeyError:
        raise LogFormatError(
            f"{path}: unknown log suffix {suffix!r}; expected one of {', '.join(SUFFIXES)}"
        ) from None


def read_log(
    path: str | Path,
    signals: Mapping[str, str] | None = None,
    *,
    units: Mapping[str, str] | None = None,
    fs: float | None = None,
    start: float | None = None,
    stop: float | None = None,
    on_gap: OnGap = "warn",
    gap_factor: float = GAP_FACTOR,
    mapping: ColumnMapping | str | Path | None = None,
) -> FlightRecord:
    """Read any supported log into a FlightRecord in SI on a uniform time base.

    Parameters
    ----------
    path : str or Path
        ``.ulg``, ``.bin``, ``.csv`` or ``.parquet``/``.pq``.
    signals : Mapping[str, str], optional
        Autopilot logs: record name -> field (``"IMU.GyrX"``, ``"sensor_combined.gyro_rad[0]"``);
        default the canonical signals the log holds.
    units : Mapping[str, str], optional
        Autopilot logs: field -> unit, for fields whose unit the log does not give.
    fs, start, stop, on_gap, gap_factor
        Autopilot logs: resampling (:func:`minirotor.flight.resample.resample`).
    mapping : ColumnMapping or path of a TOML mapping, optional
        CSV tables: the column layout (:class:`minirotor.flight.io.ColumnMapping`).

    Raises
    ------
    LogFormatError
        Unknown suffix, or a file that is not of its suffix's format.
    TypeError
        An option that does not apply to the file's format (never ignored silently).
    """
    kind = log_format(path)
    if kind in ("ulog", "dataflash"):
        if mapping is not None:
            raise TypeError(f"mapping= applies to CSV tables, not to a {kind} log; name fields with signals=")
        common = dict(units=units, fs=fs, start=start, stop=stop, on_gap=on_gap, gap_factor=gap_factor)
        if kind == "ulog":
            from .ulog import read_ulog

            return read_ulog(path, signals, **common)
        from .dataflash import read_dataflash

        return read_dataflash(path, signals, **common)
    given = {"signals": signals, "units": units, "fs": fs, "start": start, "stop": stop}
    misplaced = sorted(k for k, v in given.items() if v is not None)
    if on_gap != "warn" or gap_factor != GAP_FACTOR:
        misplaced.append("on_gap/gap_factor")
    if misplaced:
        raise TypeError(f"options {misplaced} apply to autopilot logs (.ulg, .bin), not to a {kind} table")
    from .io import read_record

    return read_record(path, mapping=mapping)


@dataclass(frozen=True, slots=True)
class MessageSummary:
    """One message type (DataFlash) or topic (ULog) of a log."""

    name: str
    count: int
    rate_hz: float
    start: float
    stop: float
    gaps: int
    fields: tuple[str, ...]
    units: tuple[str, ...]

    @property
    def duration(self) -> float:
        """``stop - start`` [s]."""
        return self.stop - self.start


@dataclass(frozen=True, slots=True)
class LogSummary:
    """What a log holds: messages with rates and durations, SystemID tests, header information."""

    path: str
    format: str
    start: float
    stop: float
    messages: tuple[MessageSummary, ...]
    segments: tuple[Any, ...] = ()
    info: Mapping[str, Any] = field(default_factory=dict)
    dropouts: tuple[tuple[float, float], ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        """``stop - start`` [s]."""
        return self.stop - self.start

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form for JSON output."""
        out = asdict(self)
        out["duration"] = self.duration
        out["segments"] = [s.to_dict() for s in self.segments]
        out["info"] = {k: str(v) for k, v in self.info.items()}
        return out


def describe_log(path: str | Path, *, mapping: ColumnMapping | str | Path | None = None) -> LogSummary:
    """Summarise a log: messages, rates, durations, gaps, SystemID tests.

    A ``.ulg`` or ``.bin`` log lists its topics or messages; a CSV/Parquet flight record (read through
    ``mapping`` when given) lists its signals, all at the record's rate.
    """
    kind = log_format(path)
    if mapping is not None and kind in ("ulog", "dataflash"):
        raise TypeError(f"mapping= applies to CSV tables, not to a {kind} log")
    if kind == "ulog":
        from .ulog import open_ulog, topic_table

        log = open_ulog(path)
        rows = topic_table(log)
        messages = tuple(_summary(r) for r in rows)
        return LogSummary(
            str(path),
            "PX4 ULog",
            log.start,
            log.stop,
            messages,
            (),
            dict(log.info),
            log.dropouts,
            log.parser_notes,
        )
    if kind == "dataflash":
        from .dataflash import message_table, open_dataflash
        from .systemid import find_segments

        df = open_dataflash(path)
        rows = message_table(df)
        messages = tuple(_summary(r) for r in rows)
        starts = [m.start for m in messages if np.isfinite(m.start)]
        stops = [m.stop for m in messages if np.isfinite(m.stop)]
        info: dict[str, Any] = {}
        if df.count("MSG"):
            texts = [m.split(b"\0", 1)[0].decode("ascii", "replace") for m in df.message("MSG")["Message"]]
            info["firmware"] = next((t for t in texts if t.startswith(("Ardu", "APM"))), texts[0])
        notes = df.parser_notes
        if df.truncated_bytes:
            notes = (
                *notes,
                f"the log ends in a partial message ({df.truncated_bytes} bytes): it is truncated",
            )
        return LogSummary(
            str(path),
            "ArduPilot DataFlash",
            min(starts, default=float("nan")),
            max(stops, default=float("nan")),
            messages,
            find_segments(df),
            info,
            (),
            notes,
        )
    from .io import read_record

    rec = read_record(path, mapping=mapping)
    messages = tuple(
        MessageSummary(
            name, len(rec), rec.fs, float(rec.time[0]), float(rec.time[-1]), 0, (name,), (rec.units[name],)
        )
        for name in rec.names
    )
    return LogSummary(
        str(path),
        f"flight record ({kind})",
        float(rec.time[0]),
        float(rec.time[-1]),
        messages,
        (),
        {"name": rec.name},
    )


def _summary(row: Mapping[str, Any]) -> MessageSummary:
    return MessageSummary(
        row["name"],
        row["count"],
        row["rate_hz"],
        row["start"],
        row["stop"],
        row["gaps"],
        tuple(row["fields"]),
        tuple(str(u) for u in row["units"]),
    )
