"""Read and write flight records: the canonical CSV and Parquet, and a column/unit mapping for others.

Canonical CSV (``docs/architecture.md``): optional ``#`` comment lines (``# name: ...``, ``# metadata: {json}``),
then a header row and one row per sample.  The header names the columns: ``time`` [s] first, then
canonical signals (``lat lon ped col u v w p q r phi theta psi ax ay az``) in their SI units, and
any other signal as ``name [unit]``.  A canonical name may also carry a unit (``p [deg/s]``); it is
converted to SI through :mod:`minirotor.units`.

Other layouts are read through a :class:`ColumnMapping`, usually a small TOML file::

    header = false              # the file has no header row: columns are numbered from 0
    delimiter = ","
    resample = "linear"         # optional: interpolate a jittered time base onto a uniform one
    [columns]
    time = { column = 0, unit = "s" }
    lat  = { column = 1, unit = "1" }
    p    = { column = 2, unit = "deg/s" }

Every problem (missing column, unknown unit, NaN, non-monotone or non-uniform time) raises a
:class:`~minirotor.errors.RecordError` that names it; nothing is dropped or guessed.
"""

from __future__ import annotations

import json
import re
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from .._files import check_regular_input, note_input, open_atomic
from .._json import jsonable
from ..errors import DataGapWarning, LogFormatError, MissingDependencyError, RecordError
from ..units import to_si
from .record import CANONICAL_UNITS, FlightRecord
from .resample import FILL_STEPS_MAX, GAP_FACTOR, current_gap_policy, find_gaps
from .tail import refuse_binary, refuse_long_lines

__all__ = [
    "Column",
    "ColumnMapping",
    "read_csv",
    "write_csv",
    "read_parquet",
    "write_parquet",
    "read_record",
    "write_record",
]

_HEADER_UNIT = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


@dataclass(frozen=True, slots=True)
class Column:
    """Where a signal is in the file and in which unit: ``si = value · scale`` converted from ``unit``."""

    column: str | int
    unit: str
    scale: float = 1.0


@dataclass(frozen=True, slots=True)
class ColumnMapping:
    """How to read a non-canonical table: signal name → :class:`Column`; ``time`` is required.

    Parameters
    ----------
    columns : Mapping[str, Column]
        Must contain ``"time"``.
    header : bool
        Whether the first non-comment row holds column names (else columns are 0-based indices).
    delimiter : str
        Field separator.
    resample : {"none", "linear"}
        ``"linear"`` interpolates every signal onto a uniform time base with the mean step (for logs
        whose timestamps jitter by more than :data:`~minirotor.flight.record.UNIFORM_RTOL`);
        recorded in the metadata.  Time must still be strictly increasing.
    """

    columns: Mapping[str, Column]
    header: bool = True
    delimiter: str = ","
    resample: Literal["none", "linear"] = "none"
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if "time" not in self.columns:
            raise RecordError(f"column mapping {self.source or ''} has no 'time' column; it maps {list(self.columns)}")
        where = f"column mapping {self.source}".rstrip()
        if self.resample not in ("none", "linear"):
            raise RecordError(f"{where}: resample={self.resample!r}; expected 'none' or 'linear'")
        if not isinstance(self.header, bool):
            raise RecordError(f"{where}: header = {self.header!r}; expected true or false (a TOML boolean)")
        if not isinstance(self.delimiter, str) or len(self.delimiter) != 1 or self.delimiter in "\n\r\"":
            raise RecordError(f"{where}: delimiter = {self.delimiter!r}; expected one character such as ',' or ';'")
        for name, col in self.columns.items():
            if isinstance(col.column, bool) or not isinstance(col.column, int | str):
                raise RecordError(f"{where}: {name!r} has column = {col.column!r}; expected a column name (string) "
                                  "or a 0-based index (integer)")
            if isinstance(col.column, int) and self.header:
                raise RecordError(f"{where}: column of {name!r} is the index {col.column} but the mapping says "
                                  "header = true")
            if not np.isfinite(col.scale) or col.scale == 0:
                raise RecordError(f"{where}: {name!r} has scale = {col.scale!r}; expected a finite non-zero number")
            _, si = to_si(0.0, col.unit)  # raises naming an unknown unit
            if name == "time" and si != "s":
                raise RecordError(f"{where}: 'time' has unit {col.unit!r} (SI {si!r}); expected a time unit "
                                  "such as 's', 'ms' or 'us'")
        object.__setattr__(self, "columns", MappingProxyType(dict(self.columns)))

    @classmethod
    def from_toml(cls, path: str | Path) -> ColumnMapping:
        """Read a mapping file (see the module docstring)."""
        path = Path(path)
        check_regular_input(path, "column mapping", RecordError)
        note_input(path, "a column mapping")
        try:
            doc = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise FileNotFoundError(f"column mapping {str(path)!r} does not exist") from None
        except (IsADirectoryError, UnicodeDecodeError):
            raise RecordError(f"column mapping {str(path)!r} is not a TOML text file") from None
        except tomllib.TOMLDecodeError as exc:
            raise RecordError(f"column mapping {path} is not valid TOML: {exc}") from None
        except RecursionError:
            raise RecordError(f"column mapping {path} nests tables or arrays too deeply") from None
        return cls.from_dict(doc, source=str(path))

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, source: str = "") -> ColumnMapping:
        """Build a mapping from the parsed TOML document."""
        unknown = set(doc) - {"header", "delimiter", "resample", "columns"}
        if unknown:
            raise RecordError(f"column mapping {source}: unknown keys {sorted(unknown)}")
        cols = {}
        for name, spec in dict(doc.get("columns", {})).items():
            if not isinstance(spec, Mapping) or "column" not in spec or "unit" not in spec:
                raise RecordError(
                    f"column mapping {source}: {name!r} needs {{ column = ..., unit = ... }}, got {spec!r}"
                )
            scale = spec.get("scale", 1.0)
            if isinstance(scale, bool) or not isinstance(scale, int | float):
                raise RecordError(f"column mapping {source}: {name!r} has scale = {scale!r}; expected a number")
            cols[name] = Column(spec["column"], str(spec["unit"]), float(scale))
        return cls(cols, doc.get("header", True), doc.get("delimiter", ","), doc.get("resample", "none"), source)


# ------------------------------------------------------------------------------------------- CSV
def _read_table(path: Path, delimiter: str, header: bool) -> tuple[list[str] | None, np.ndarray, dict[str, str]]:
    comments: dict[str, str] = {}
    head: list[str] | None = None
    skip = 0
    if path.stat().st_size == 0:
        raise LogFormatError(f"{path}: the file is empty (0 bytes); expected a CSV table with a header row")
    refuse_binary(path)
    refuse_long_lines(path)
    with path.open(encoding="utf-8-sig") as f:  # a UTF-8 byte-order mark before the first line is dropped
        try:
            for line in _head_lines(f):
                if line.startswith("#"):
                    key, _, value = line[1:].partition(":")
                    comments[key.strip()] = value.strip()
                    skip += 1
                    continue
                if not line.strip():
                    skip += 1
                    continue
                if header:
                    head = [c.strip() for c in line.rstrip("\n").split(delimiter)]
                    skip += 1
                    if len(head) > MAX_COLUMNS:
                        raise LogFormatError(f"{path}: the header has {len(head):,} columns; expected at most "
                                             f"{MAX_COLUMNS:,} (a flight record holds tens of signals)")
                break
        except UnicodeDecodeError as exc:
            raise LogFormatError(f"{path}: not a text CSV table (byte {exc.object[exc.start]:#04x} at offset "
                                 f"{exc.start} is not UTF-8)") from None
    try:
        with warnings.catch_warnings():  # no rows is refused just below, in minirotor's words
            warnings.filterwarnings("ignore", message="loadtxt: input contained no data", category=UserWarning)
            data = np.loadtxt(path, delimiter=delimiter, skiprows=skip, comments="#", ndmin=2)
    except ValueError as exc:
        raise LogFormatError(f"{path}: cannot parse the numbers: {exc}") from None
    if data.size == 0:
        raise LogFormatError(f"{path}: no data rows")
    if head is not None and data.shape[1] != len(head):
        raise LogFormatError(f"{path}: header has {len(head)} columns but the rows have {data.shape[1]}")
    return head, data, comments


MAX_COLUMNS = 10_000
"""Most columns of a CSV table (a 10^7-column header took 3.2 GB)."""


def _head_lines(f: Any) -> Any:
    """The comment and blank lines and the first other line, read lazily (not the whole file)."""
    for line in f:
        yield line
        if line.strip() and not line.startswith("#"):
            return


def _has_gap(time: np.ndarray) -> bool:
    """Whether a canonical table's time base is not uniform (FlightRecord's 0.1 % rule) anywhere."""
    step = np.diff(time)
    return step.size > 1 and bool(np.ptp(step) > 1e-3 * abs(float(np.median(step))))


def _check_gaps(path: Path, time: np.ndarray, how: str = "resample = \"linear\"") -> list[tuple[str, float, float]]:
    """A mapping's ``resample = "linear"`` bridges no gap the readers would refuse (:mod:`.resample`);
    ``--fill-gaps`` on a canonical table bridges every gap, listed in a ``DataGapWarning``."""


    gaps = find_gaps(time, name="time")
    if not gaps:
        return []
    policy = current_gap_policy()
    g = max(gaps, key=lambda x: x.duration)
    listing = f"{len(gaps)} gap(s) longer than {GAP_FACTOR:g} median steps, the longest {g.duration:.6g} s from " \
              f"t={g.start:.6g} s ({g.duration / g.median_step:.4g} steps)"
    too_long = g.duration > FILL_STEPS_MAX * g.median_step
    if policy == "error" or (policy == "limit" and too_long):
        raise RecordError(f"{path}: {listing}; resample = \"linear\" does not interpolate across them: cut the "
                          "table around them, or give --fill-gaps (on_gap='fill') to interpolate across")
    warnings.warn(f"{path}: {listing}; interpolated across ({how}; listed in metadata['gaps'])",
                  DataGapWarning, stacklevel=4)
    return [("time", x.start, x.stop) for x in gaps]


def _make_record(path: Path, time: np.ndarray, signals: dict[str, np.ndarray], units: dict[str, str],
                 meta: dict[str, Any], name: str, resample: str) -> FlightRecord:
    bad = ~np.isfinite(time)
    if bad.any():
        raise RecordError(f"{path}: time is not finite at row {int(np.flatnonzero(bad)[0])}")
    for key, values in signals.items():
        nan = ~np.isfinite(values)
        if nan.any():
            k = int(np.flatnonzero(nan)[0])
            raise RecordError(
                f"{path}: signal {key!r} is not finite at row {k} (t={time[k]:.6g} s, value {float(values[k])!r})"
            )
    if resample in ("linear", "fill"):
        step = np.diff(time)
        if np.any(step <= 0):
            k = int(np.flatnonzero(step <= 0)[0])
            raise RecordError(
                f"{path}: time is not strictly increasing at row {k + 1} (t={float(time[k])!r} then "
                f"{float(time[k + 1])!r})"
            )
        gaps = _check_gaps(path, time, "resample = \"linear\"" if resample == "linear" else "--fill-gaps")
        if resample == "fill":  # the table's own rate across the gaps: its median step
            dt = float(np.median(step))
            n = int(round((time[-1] - time[0]) / dt)) + 1
        else:
            dt, n = (time[-1] - time[0]) / (time.size - 1), time.size
        jitter = float(np.max(np.abs(step - dt)) / dt)
        uniform = time[0] + dt * np.arange(n)
        signals = {k: np.interp(uniform, time, v) for k, v in signals.items()}
        meta = {**meta, "resampled": {"method": "linear", "dt": dt, "max_step_deviation": jitter}, "gaps": gaps}
        time = uniform
    try:
        return FlightRecord(time, signals, units, meta, name)
    except RecordError as exc:
        hint = ""
        if "uniformly" in str(exc):
            hint = " (set resample = \"linear\" in a column mapping to interpolate a jittered log)"
        raise RecordError(f"{path}: {exc}{hint}") from None


def read_csv(
    path: str | Path, *, mapping: ColumnMapping | str | Path | None = None, name: str | None = None
) -> FlightRecord:
    """Read a flight record from a canonical CSV file, or from any table through ``mapping``.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    mapping : ColumnMapping or path of a TOML mapping, optional
        Column names/indices and units of a non-canonical layout.
    name : str, optional
        Record name (default: the ``# name:`` comment, else the file stem).

    Raises
    ------
    RecordError
        Missing column, unknown unit, non-finite values, bad time base.
    """
    path = Path(path)
    if mapping is not None and not isinstance(mapping, ColumnMapping):
        mapping = ColumnMapping.from_toml(mapping)
    delimiter = mapping.delimiter if mapping else ","
    head, data, comments = _read_table(path, delimiter, mapping.header if mapping else True)
    meta: dict[str, Any] = {}
    if "metadata" in comments:
        try:
            meta = json.loads(comments["metadata"])
        except json.JSONDecodeError as exc:
            raise LogFormatError(f"{path}: '# metadata:' line is not JSON: {exc}") from None
        except RecursionError:
            raise LogFormatError(f"{path}: '# metadata:' line nests too deeply") from None
        if not isinstance(meta, dict):
            raise LogFormatError(f"{path}: '# metadata:' line is {type(meta).__name__} "
                                 f"{comments['metadata'][:40]!r}; expected a JSON object {{...}}")
    meta.setdefault("source", str(path))
    rec_name = name or comments.get("name") or path.stem
    signals: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    time = None
    if mapping is None:
        if head is None or not head:
            raise LogFormatError(f"{path}: no header row")
        for j, label in enumerate(head):
            m = _HEADER_UNIT.match(label)
            if m is None:
                raise LogFormatError(f"{path}: column header {label!r} is not 'name' or 'name [unit]'")
            key, unit = m.group("name"), m.group("unit")
            if unit is None:
                unit = "s" if key == "time" else CANONICAL_UNITS.get(key)
                if unit is None:
                    raise RecordError(f"{path}: column {key!r} is not canonical and has no unit; write it as "
                                      f"'{key} [unit]'")
            values, si = to_si(data[:, j], unit)
            if key == "time":
                if si != "s":
                    raise RecordError(f"{path}: time column has unit {unit!r}, not a time unit")
                if time is not None:
                    raise RecordError(f"{path}: column 'time' appears twice (columns {head}); expected one time column")
                time = values
            else:
                if key in signals:
                    raise RecordError(f"{path}: column {key!r} appears twice")
                signals[key], units[key] = values, si
        if time is None:
            raise RecordError(f"{path}: no 'time' column; columns are {head}")
        # --fill-gaps (gap policy "fill") applies to canonical tables too: a gap is bridged on the median step
        resample = "fill" if current_gap_policy() == "fill" and _has_gap(time) else "none"
    else:
        for key, col in mapping.columns.items():
            if isinstance(col.column, int):
                if not 0 <= col.column < data.shape[1]:
                    raise RecordError(f"{path}: {key!r} maps to column {col.column} but the file has {data.shape[1]}")
                j = col.column
            else:
                if head is None or col.column not in head:
                    raise RecordError(f"{path}: {key!r} maps to column {col.column!r}, which is not in {head}")
                j = head.index(col.column)
            values, si = to_si(data[:, j] * col.scale, col.unit)
            if key == "time":
                time = values
            else:
                signals[key], units[key] = values, si
        assert time is not None  # ColumnMapping requires a 'time' column (checked when it is built)
        resample = mapping.resample
        meta["mapping"] = mapping.source or "inline"
    return _make_record(path, time, signals, units, meta, rec_name, resample)


def write_csv(record: FlightRecord, path: str | Path) -> Path:
    """Write ``record`` as canonical CSV (SI units; full float precision; name and metadata comments)."""
    path = Path(path)
    names = list(record.names)
    header = ["time"] + [n if CANONICAL_UNITS.get(n) == record.units[n] else f"{n} [{record.units[n]}]"
                         for n in names]
    table = np.column_stack([record.time] + [record[n] for n in names])

    with open_atomic(path, "w", encoding="utf-8") as f:
        f.write(f"# name: {record.name}\n")
        metadata = json.dumps(jsonable(dict(record.metadata), nonfinite="string"))
        f.write(f"# metadata: {metadata}\n")
        f.write(",".join(header) + "\n")
        np.savetxt(f, table, delimiter=",", fmt="%.17g")
    return path


# --------------------------------------------------------------------------------------- Parquet
def _pyarrow() -> Any:
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise MissingDependencyError("Parquet needs pyarrow: pip install 'minirotor[parquet]'") from None
    return pyarrow


def write_parquet(record: FlightRecord, path: str | Path) -> Path:
    """Write ``record`` as Parquet: one float64 column per signal, units/name/metadata in the schema."""
    pa = _pyarrow()
    path = Path(path)
    cols = {"time": record.time, **{n: record[n] for n in record.names}}
    metadata = jsonable(dict(record.metadata), nonfinite="string")
    info = {"name": record.name, "units": dict(record.units), "metadata": metadata}
    table = pa.table(cols).replace_schema_metadata({b"minirotor": json.dumps(info).encode()})

    with open_atomic(path, "wb") as f:
        pa.parquet.write_table(table, f)
    return path


def read_parquet(path: str | Path) -> FlightRecord:
    """Read a Parquet flight record (as written by :func:`write_parquet`, or with canonical columns)."""
    pa = _pyarrow()
    path = Path(path)
    try:
        table = pa.parquet.read_table(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise LogFormatError(f"{path}: not a readable Parquet file: {exc}") from None
    raw = (table.schema.metadata or {}).get(b"minirotor")
    try:
        info = json.loads(raw) if raw else {}
    except (UnicodeDecodeError, ValueError):
        info = None
    if not isinstance(info, dict) or not all(isinstance(info.get(k, {}), dict) for k in ("metadata", "units")):
        shown = raw[:80] if raw else raw
        raise RecordError(f"{path}: the Parquet key-value metadata 'minirotor' is {shown!r}; expected a JSON object "
                          "with 'units' and 'metadata' objects, as write_parquet writes it")
    if "time" not in table.column_names:
        raise RecordError(f"{path}: no 'time' column; columns are {table.column_names}")
    for n in table.column_names:
        _check_parquet_type(path, n, table.schema.field(n).type, pa)
    signals = {n: table.column(n).to_numpy().astype(float) for n in table.column_names if n != "time"}
    meta = dict(info.get("metadata", {}))
    meta.setdefault("source", str(path))
    return _make_record(path, _parquet_time(table.column("time"), pa), signals, info.get("units", {}), meta,
                        str(info.get("name") or path.stem), "none")


def _check_parquet_type(path: Path, name: str, dtype: Any, pa: Any) -> None:
    """A signal column is a number (integer or floating point); time may also be a timestamp or duration.

    A boolean read as 0/1 or a timestamp read as nanoseconds would be numbers of another meaning.
    """
    types = pa.types
    if types.is_integer(dtype) or types.is_floating(dtype):
        return
    if name == "time" and (types.is_timestamp(dtype) or types.is_duration(dtype)):
        return
    expected = "numbers (float or integer) or a timestamp/duration" if name == "time" else "numbers (float or integer)"
    hint = "; a boolean is no input fraction (store the deflection as a number)" if types.is_boolean(dtype) else ""
    raise RecordError(f"{path}: Parquet column {name!r} has type {dtype}; expected {expected}{hint}")


def _parquet_time(column: Any, pa: Any) -> np.ndarray:
    """Time [s]: a timestamp or duration column counted in seconds from its first value, else the numbers."""
    dtype = column.type
    if pa.types.is_timestamp(dtype) or pa.types.is_duration(dtype):
        ticks = column.cast(pa.int64()).to_numpy().astype(np.int64)
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[dtype.unit]
        return (ticks - ticks[0]).astype(float) * scale
    return np.asarray(column.to_numpy(), dtype=float)


def read_record(path: str | Path, *, mapping: ColumnMapping | str | Path | None = None) -> FlightRecord:
    """Read a record by file suffix: ``.parquet``/``.pq`` as Parquet, anything else as CSV."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"flight record {path} does not exist")
    if path.suffix.lower() in (".parquet", ".pq"):
        if mapping is not None:
            raise RecordError("a column mapping applies to CSV files only")
        return read_parquet(path)
    return read_csv(path, mapping=mapping)


def write_record(record: FlightRecord, path: str | Path) -> Path:
    """Write a record by file suffix (``.parquet``/``.pq`` or ``.csv``).

    Raises
    ------
    RecordError
        For any other suffix (nothing is written).
    """
    path = Path(path)
    if path.suffix.lower() not in (".csv", ".parquet", ".pq"):
        raise RecordError(f"cannot write a flight record to {str(path)!r}: suffix {path.suffix!r}; "
                          "expected .csv, .parquet or .pq")
    return write_parquet(record, path) if path.suffix.lower() in (".parquet", ".pq") else write_csv(record, path)

