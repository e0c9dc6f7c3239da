"""One entry point for every log format: :func:`read_log`, :func:`read_flight_records`, :func:`describe_log`.

The format is chosen by the file suffix: ``.ulg`` PX4 ULog (:mod:`minirotor.flight.ulog`), ``.bin``
ArduPilot DataFlash (:mod:`minirotor.flight.dataflash`), ``.csv`` and ``.parquet`` tidy tables
(:mod:`minirotor.flight.io`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._files import check_regular_input, note_input
from ..errors import DataGapWarning, LogFormatError, RecordError
from .plausible import check_plausible
from .record import INPUT_NAMES, FlightRecord
from .resample import gap_policy
from .signals import Resampling, default_fields, read_fields, read_signals

if TYPE_CHECKING:
    from .io import ColumnMapping

__all__ = [
    "read_log",
    "read_flight_records",
    "select_records",
    "group_records",
    "default_inputs",
    "holdings",
    "describe_log",
    "log_format",
    "read_fields",
    "read_signals",
    "default_fields",
    "LogSummary",
    "MessageSummary",
    "SUFFIXES",
    "SERVO_FUNCTIONS",
    "Resampling",
]

LogFormat = Literal["ulog", "dataflash", "csv", "parquet"]
SUFFIXES: Mapping[str, LogFormat] = {
    ".ulg": "ulog",
    ".bin": "dataflash",
    ".csv": "csv",
    ".parquet": "parquet",
    ".pq": "parquet",
}
"""File suffix -> log format."""


def log_format(path: str | Path) -> LogFormat:
    """The format of a log from its suffix.

    Raises
    ------
    LogFormatError
        For a suffix minirotor does not read.
    """
    if Path(path).is_dir():
        raise LogFormatError(f"{path} is a directory; expected a flight record or log file ({', '.join(SUFFIXES)})")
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
    mapping: ColumnMapping | str | Path | None = None,
    **options: Any,
) -> FlightRecord:
    """Read any supported log into a FlightRecord in SI on a uniform time base.

    Parameters
    ----------
    path : str or Path
        ``.ulg``, ``.bin``, ``.csv`` or ``.parquet``/``.pq``.
    signals : Mapping[str, str], optional
        Autopilot logs: record name -> field (``"IMU.GyrX"``, ``"sensor_combined.gyro_rad[0]"``);
        default the canonical signals the log holds.
    mapping : ColumnMapping or path of a TOML mapping, optional
        CSV tables: the column layout (:class:`minirotor.flight.io.ColumnMapping`).
    **options
        Autopilot logs: ``units``, ``fs``, ``start``, ``stop``, ``on_gap``, ``gap_factor`` of
        :func:`minirotor.flight.ulog.read_ulog` / :func:`minirotor.flight.dataflash.read_dataflash`.

    Raises
    ------
    LogFormatError
        Unknown suffix, or a file that is not of its suffix's format.
    TypeError
        An option that does not apply to the file's format (never ignored silently).
    """
    kind = log_format(path)
    if kind == "ulog":
        _no_mapping(kind, mapping)
        from .ulog import read_ulog

        return read_ulog(path, signals, **options)
    if kind == "dataflash":
        _no_mapping(kind, mapping)
        from .dataflash import read_dataflash

        return read_dataflash(path, signals, **options)
    _no_log_options(kind, signals, options)
    from .io import read_record

    return read_record(path, mapping=mapping)


def _no_mapping(kind: str, mapping: object) -> None:
    if mapping is not None:
        raise TypeError(f"mapping= applies to CSV tables, not to a {kind} log; name fields with signals=")


def _no_log_options(kind: str, signals: object, options: Mapping[str, Any]) -> None:
    given = {"signals": signals, **options}
    misplaced = sorted(k for k, v in given.items() if v is not None)
    if misplaced:
        raise TypeError(f"options {misplaced} apply to autopilot logs (.ulg, .bin), not to a {kind} table")


def read_flight_records(
    path: str | Path,
    *,
    mapping: ColumnMapping | str | Path | None = None,
    signals: Mapping[str, str] | None = None,
    **options: Any,
) -> list[FlightRecord]:
    """The flight records of a file, ready for a frequency-response or identification run.

    * ArduPilot ``.bin`` with SystemID tests: one record per test (:func:`minirotor.flight.systemid.read_sysid`),
      the input named by the test's axis (roll ``lat``, pitch ``lon``, yaw ``ped``, throttle ``col``)
      from ``RATE.ROut/POut/YOut/AOut``, the response ``p``/``q``/``r``/``az`` from ``SIDD``, in SI.
    * ArduPilot ``.bin`` without SystemID: one record of the canonical signals the log holds
      (:data:`minirotor.flight.dataflash.DEFAULT_SIGNALS`); the inputs from ``RATE.ROut/POut/YOut``
      (the mixer inputs) or, without ``RATE``, from the ``RCOU`` channels whose ``SERVOn_FUNCTION`` is
      aileron (4), elevator (19) or rudder (21), as fractions of full deflection with the trim removed
      (:func:`minirotor.flight.normalise.normalise_inputs`, mapping in ``metadata["input_normalisation"]``).
    * PX4 ``.ulg``: one record of the canonical signals the log holds
      (:data:`minirotor.flight.ulog.DEFAULT_SIGNALS`); the inputs from ``actuator_controls_0`` or
      ``vehicle_torque_setpoint`` (normalised -1..1), when logged.
    * ``.csv``, ``.parquet``, ``.pq``: the one record of :func:`minirotor.flight.io.read_record`.

    Any other suffix is refused (:class:`~minirotor.errors.LogFormatError` naming it), so a file is
    never read in a format it was not written in.

    Parameters
    ----------
    path : str or Path
        The file.
    mapping : ColumnMapping or path of a TOML mapping, optional
        CSV tables only: the column layout.
    signals : Mapping[str, str], optional
        Autopilot logs only: record name -> field spec, added to (and replacing) the defaults, in
        every record of the file (``{"lat": "RCOU.C1"}``, ``{"lat": "actuator_controls_0.control[0]"}``).
    **options
        Autopilot logs only: ``units``, ``fs``, ``on_gap`` (and, without SystemID tests, ``start``,
        ``stop``, ``gap_factor``), as for :func:`read_log`.

    Returns
    -------
    list[FlightRecord]
        At least one record; ``metadata["input_source"]`` says where the inputs came from.
    """
    kind = log_format(path)
    check_regular_input(path, "flight file", LogFormatError)  # a FIFO would wait forever
    note_input(path, "a flight record")
    if kind in ("csv", "parquet"):
        _no_log_options(kind, signals, options)
        from .io import read_record

        record = read_record(path, mapping=mapping)
        check_plausible(record, str(path), _table_remedy if mapping is None else _mapping_remedy)
        return [record]
    _no_mapping(kind, mapping)
    if kind == "ulog":
        from .ulog import DEFAULT_SIGNALS, has_field, open_ulog

        log = open_ulog(path)
        present = partial(has_field, log)
        chosen = {**default_fields(DEFAULT_SIGNALS, present), **dict(signals or {})}
        # an empty choice means no default is present: read_signals then says what the log holds
        record = read_signals(log, chosen or None, DEFAULT_SIGNALS, present, **options)
        check_plausible(record, str(path), partial(_log_remedy, record), saturation=False)
        return [_with_input_source(record, chosen, signals, DEFAULT_SIGNALS)]
    from .dataflash import open_dataflash
    from .systemid import find_segments, read_sysid

    df_log = open_dataflash(path)
    sysid = bool(find_segments(df_log))
    records = list(read_sysid(df_log, extra=signals, **options)) if sysid else [
        _dataflash_record(df_log, signals, options)]
    for record in records:
        check_plausible(record, str(path), partial(_log_remedy, record), saturation=False)
    if sysid:
        return [r.with_metadata(input_source=f"SystemID test: {r.metadata['signals']}") for r in records]
    return records


def _table_remedy(name: str, unit: str) -> str:
    return (f"declare it in a column mapping, {name} = {{ column = \"{name}\", unit = \"{unit}\" }} (--mapping FILE; "
            "docs/guide.md, 'CSV with a column mapping')")


def _mapping_remedy(name: str, unit: str) -> str:
    return f"give {name} = {{ ..., unit = \"{unit}\" }} in the column mapping"


def _log_remedy(record: FlightRecord, name: str, unit: str) -> str:
    field = dict(record.metadata.get("signals", {})).get(name)
    return f"give --unit {field}={unit}" if field else f"give --unit FIELD={unit} for the field read as {name!r}"


SERVO_FUNCTIONS: Mapping[int, str] = MappingProxyType({4: "lat", 19: "lon", 21: "ped"})
"""ArduPilot ``SERVOn_FUNCTION`` -> canonical input: aileron, elevator, rudder."""


def _dataflash_record(log: Any, signals: Mapping[str, str] | None, options: Mapping[str, Any]) -> FlightRecord:
    from .dataflash import DEFAULT_SIGNALS, has_field
    from .normalise import normalise_inputs, servo_mapping

    present = partial(has_field, log)
    chosen = default_fields(DEFAULT_SIGNALS, present)
    servos: dict[str, int] = {}
    if not any(name in chosen for name in INPUT_NAMES) and log.count("RCOU") >= 2:
        for channel in range(1, 17):
            function = log.params.get(f"SERVO{channel}_FUNCTION")
            name = SERVO_FUNCTIONS.get(int(function)) if function is not None else None
            if name is not None and name not in servos and present(f"RCOU.C{channel}"):
                servos[name] = channel  # the first channel of a function (a second elevator is a copy)
                chosen[name] = f"RCOU.C{channel}"
    for name in signals or {}:
        servos.pop(name, None)
    chosen.update(signals or {})
    record = read_signals(log, chosen or None, DEFAULT_SIGNALS, present, **options)
    if servos:
        maps = {name: servo_mapping(log.params, channel) for name, channel in servos.items()}
        record = normalise_inputs(record, maps)
    servo_fields = {n: (f"RCOU.Cn of SERVOn_FUNCTION={f}",) for f, n in SERVO_FUNCTIONS.items()}
    looked = {n: (*DEFAULT_SIGNALS.get(n, ()), *servo_fields.get(n, ())) for n in INPUT_NAMES}
    return _with_input_source(record, chosen, signals, looked)


def _with_input_source(
    record: FlightRecord,
    chosen: Mapping[str, str],
    given: Mapping[str, str] | None,
    defaults: Mapping[str, Sequence[str]],
) -> FlightRecord:
    inputs = {n: chosen[n] for n in INPUT_NAMES if n in chosen}
    if inputs:
        how = "given" if given and set(inputs) <= set(given) else "default fields"
        return record.with_metadata(input_source=f"{how}: {inputs}")
    looked = "; ".join(f"{n} from {' or '.join(defaults[n])}" for n in INPUT_NAMES if defaults.get(n))
    return record.with_metadata(input_source=f"none in the log (looked for {looked})")


def holdings(records: Sequence[FlightRecord]) -> str:
    """What each record holds, and where its inputs came from, for error messages."""
    return "; ".join(
        f"{r.name or 'record'} holds {', '.join(r.names)}"
        + (f" (inputs: {r.metadata['input_source']})" if "input_source" in r.metadata else "")
        for r in records
    )


def default_inputs(records: Sequence[FlightRecord], *, source: str = "the files") -> tuple[str, ...]:
    """The canonical inputs (``lat lon ped col``) of the first record that holds any.

    Raises
    ------
    RecordError
        When no record holds a canonical input: names what each holds.
    """
    for r in records:
        found = tuple(n for n in INPUT_NAMES if n in r.signals)
        if found:
            return found
    raise RecordError(
        f"{source}: no input signal ({', '.join(INPUT_NAMES)}) in any record; {holdings(records)}; "
        "name the input fields with signals={...} (--signal NAME=FIELD on the command line)"
    )


def select_records(
    records: Sequence[FlightRecord],
    inputs: Sequence[str] = (),
    outputs: Sequence[str] = (),
    *,
    source: str = "the files",
) -> list[FlightRecord]:
    """The records that hold every signal of ``inputs`` and ``outputs``.

    A record without one of them is left out (a SystemID log holds one record per axis, each with its
    own input); the caller says which were left out.

    Raises
    ------
    RecordError
        When no record holds them all: names the missing signals and what each record holds.
    """
    wanted = [*inputs, *outputs]
    kept = [r for r in records if all(n in r.signals for n in wanted)]
    if kept:
        return kept
    missing = [n for n in wanted if not any(n in r.signals for r in records)]
    if missing:
        what = ", ".join(f"{'input' if n in inputs else 'output'} {n!r}" for n in missing)
        raise RecordError(f"{source}: no record holds the {what}; {holdings(records)}")
    raise RecordError(f"{source}: no single record holds all of {wanted}; {holdings(records)}")


def group_records(
    records: Sequence[FlightRecord],
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    source: str = "the files",
) -> list[tuple[tuple[str, ...], tuple[str, ...], list[FlightRecord]]]:
    """The records grouped by which of ``inputs`` and ``outputs`` they hold, in first-seen order.

    Each group is ``(inputs, outputs, records)``, both tuples non-empty and in the order asked; a
    record with none of the inputs or none of the outputs is in no group.  A SystemID log with a
    roll and a pitch test gives two groups (``lat -> p`` and ``lon -> q``) for a full model.

    Raises
    ------
    RecordError
        When no record holds one of the inputs together with one of the outputs.
    """
    groups: dict[tuple[tuple[str, ...], tuple[str, ...]], list[FlightRecord]] = {}
    for r in records:
        ins = tuple(n for n in inputs if n in r.signals)
        outs = tuple(n for n in outputs if n in r.signals)
        if ins and outs:
            groups.setdefault((ins, outs), []).append(r)
    if not groups:
        raise RecordError(
            f"{source}: no record holds one of the inputs {list(inputs)} together with one of the outputs "
            f"{list(outputs)}; {holdings(records)}"
        )
    return [(ins, outs, rs) for (ins, outs), rs in groups.items()]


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
        raise RecordError(f"{path}: a column mapping applies to CSV tables, not to a {kind} log")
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

    with gap_policy("fill"), warnings.catch_warnings():  # inspect counts the gaps a mapping bridges
        warnings.simplefilter("ignore", DataGapWarning)
        rec = read_record(path, mapping=mapping)
    gaps = len(rec.metadata.get("gaps", ()))
    messages = tuple(
        MessageSummary(
            name, len(rec), rec.fs, float(rec.time[0]), float(rec.time[-1]), gaps, (name,), (rec.units[name],)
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
