"""Flight-record and start-model helpers shared by ``identify``, ``frequency``, ``verify``, ``inspect`` and
``demo``: ``--mapping``, ``--signal``, ``--unit`` and ``--window``, the start model, ``--free``/``--fix``.

For the records:
:func:`add_log_arguments` adds the options, :func:`read_records` reads the files with them and
:func:`window_records` cuts every record to ``--window T0:T1``.  Library errors that suggest a Python
keyword (``units={'PIDR.Act': 'deg/s'}``, ``signals={...}``, ``mapping=``) are re-worded here with the
command-line option that does the same, so a message never tells a shell user to write Python.
"""

from __future__ import annotations

import argparse
import math
import re
from typing import Any

from ..errors import ArgumentError

RECORDS_HELP = (
    "flight records: canonical CSV/Parquet (.csv, .parquet, .pq), PX4 ULog (.ulg) or ArduPilot DataFlash "
    "(.bin; one record per SystemID test, input lat/lon/ped/col by the test's axis)"
)


def parse_pair(text: str, option: str = "--pairs") -> tuple[str, str]:
    """``OUT/IN`` -> (output, input)."""
    out, sep, inp = text.partition("/")
    if not sep or not out.strip() or not inp.strip() or "/" in inp:
        raise ArgumentError(f"{option} {text!r}: expected OUT/IN, e.g. p/lat")
    return out.strip(), inp.strip()


def parse_band(text: str) -> tuple[tuple[str, str], tuple[float, float]]:
    try:
        pair, rng = text.split("=")
        out, inp = pair.split("/")
        lo, hi = (float(x) for x in rng.split(":"))
    except ValueError:
        raise ArgumentError(f"--band {text!r}: expected OUT/IN=LO:HI, e.g. p/lat=2:40") from None
    return (out.strip(), inp.strip()), (lo, hi)


def load_start(spec: str) -> Any:
    """A preset from its name, its TOML file, or the name of a shipped vehicle that names one.

    Every verb that takes a model reads it here, so the names are the same everywhere: ``r50-hover``,
    ``R-50`` or ``cmu r-50`` (the vehicle's ``preset``, as ``minirotor scale R-50`` takes it), or a file.
    A bare built-in name is the built-in even when a file of that name is in the folder (``./NAME``
    reads the file; :func:`minirotor.model.load_preset` warns).
    """
    from pathlib import Path

    from ..errors import ModelError
    from ..model import load_preset

    path = Path(spec)
    try:
        return load_preset(spec)
    except ModelError as exc:
        if path.exists() or not str(exc).startswith("no preset or model file"):
            raise
        linked = _vehicle_preset(spec)
        if linked is None:
            raise ModelError(f"{exc}, or a shipped vehicle that names one (R-50, X-Cell)") from None
        return load_preset(linked)


def identified_title(start: Any, files: list[str], trustworthy: bool) -> str:
    """The title of an identified model: what it was identified from, never the start preset's own title."""
    from pathlib import Path

    names = ", ".join(Path(f).name for f in files[:3]) + (f" and {len(files) - 3} more" if len(files) > 3 else "")
    base = start.title or start.name
    return f"identified from {names} (start: {base})" + ("" if trustworthy else ", NOT TRUSTWORTHY")


def _vehicle_preset(name: str) -> str | None:
    """The model preset a shipped vehicle of that name links to (``R-50`` -> ``r50-hover``), if any."""
    from ..errors import MinirotorError
    from ..scaling.vehicles import load_vehicle

    try:
        vehicle = load_vehicle(name)
    except (MinirotorError, OSError):
        return None
    return vehicle.preset or None


def apply_free_fix(parameters: Any, free: list[str], fix: list[str]) -> Any:
    """Free and fix parameters as the command line asks."""
    both = sorted(set(free) & {item.partition("=")[0] for item in fix})
    if both:
        raise ArgumentError(f"parameters {both} are given to both --free and --fix; expected one or the other")
    for option, items in (("--free", free), ("--fix", fix)):
        seen: dict[str, str] = {}
        for item in items:
            name = item.partition("=")[0]
            if name in seen:
                raise ArgumentError(f"{option} {name!r} is given twice ({seen[name]!r} and {item!r}); expected each "
                                    "parameter once")
            seen[name] = item
    from ..model.parameters import fix_and_free

    return fix_and_free(parameters, fix, free, option="--fix")


WINDOW_HELP = ("use only the samples with T0 <= time < T1 [s] of every record (time as the record holds it, "
               "e.g. since boot for a log); either end may be left out: 30:90, 30:, :90")


def add_window_argument(parser: argparse.ArgumentParser) -> None:
    """``--window T0:T1``: the time slice of every record (see :func:`window_records`)."""
    parser.add_argument("--window", metavar="T0:T1", default=None, help=WINDOW_HELP)


def add_log_arguments(parser: argparse.ArgumentParser, *, units: bool = False, window: bool = False) -> None:
    """``--mapping`` (tables) and ``--signal`` (logs); with ``units`` ``--unit FIELD=UNIT`` (logs), with
    ``window`` ``--window T0:T1`` (every record).  A verb asks for the last two only when its ``run``
    passes ``args.unit`` to :func:`read_records` and ``args.window`` to :func:`window_records`, so no
    option is ever accepted and ignored."""
    parser.add_argument("--mapping", metavar="FILE", default=None,
                        help="TOML column/unit mapping for non-canonical CSV files (e.g. header-less logs)")
    parser.add_argument("--signal", action="append", default=[], metavar="NAME=FIELD",
                        help="logs: read FIELD as signal NAME, added to the defaults (repeatable), e.g. "
                             "lat=RCOU.C1 or lat=actuator_controls_0.control[0]")
    if units:
        parser.add_argument("--unit", action="append", default=[], metavar="FIELD=UNIT",
                            help="logs: the unit of a log FIELD the log gives wrongly or not at all "
                                 "(repeatable), e.g. PIDR.Act=deg/s; converted to SI on reading")
    if window:
        add_window_argument(parser)


def parse_window(text: str | None) -> tuple[float, float] | None:
    """``"T0:T1"`` -> (t0, t1) [s]; a missing end is ∓inf.  None stays None."""
    if text is None:
        return None
    start, sep, stop = text.partition(":")
    try:
        if not sep:
            raise ValueError
        t0 = float(start) if start.strip() else -math.inf
        t1 = float(stop) if stop.strip() else math.inf
    except ValueError:
        raise ArgumentError(f"--window {text!r}: expected T0:T1 in seconds, e.g. 30:90, 30: or :90") from None
    if not (math.isfinite(t0) or math.isfinite(t1)) or math.isnan(t0) or math.isnan(t1):
        raise ArgumentError(f"--window {text!r}: give at least one finite end, e.g. 30:90, 30: or :90")
    if t1 <= t0:
        raise ArgumentError(f"--window {text!r}: the end {t1:g} s must be after the start {t0:g} s")
    return t0, t1


def window_records(records: list[Any], window: tuple[float, float] | None,
                   labels: list[str] | None = None) -> tuple[list[Any], list[str]]:
    """Every record cut to ``t0 <= time < t1``, and the labels of the records the window leaves out.

    A record with fewer than 2 samples in the window (e.g. another SystemID test of the same log) is
    left out and named; when the window leaves out every record, the error names each record's span.
    """
    if window is None:
        return list(records), []
    t0, t1 = window
    kept, left_out, spans = [], [], []
    for k, rec in enumerate(records):
        label = labels[k] if labels else (rec.name or "(unnamed)")
        inside = int(((rec.time >= t0) & (rec.time < t1)).sum())
        if inside < 2:
            left_out.append(label)
            spans.append(f"{label} from {rec.time[0]:.6g} to {rec.time[-1]:.6g} s")
            continue
        cut = rec.segment(t0, t1)
        kept.append(cut.with_metadata(window_s=[float(cut.time[0]), float(cut.time[-1])]))
    if not kept:
        raise ArgumentError(f"--window {_fmt(t0)}:{_fmt(t1)} holds fewer than 2 samples of every record "
                         f"({'; '.join(spans)}); expected a window inside a record's span")
    return kept, left_out


def _fmt(t: float) -> str:
    return "" if math.isinf(t) else f"{t:g}"


def parse_units(items: list[str] | None) -> dict[str, str]:
    """``["PIDR.Act=deg/s"]`` -> ``{"PIDR.Act": "deg/s"}``, checking each unit converts to SI."""
    from ..units import to_si

    out: dict[str, str] = {}
    for item in items or []:
        field, sep, unit = item.partition("=")
        if not sep or not field.strip() or not unit.strip():
            raise ArgumentError(f"--unit {item!r}: expected FIELD=UNIT, e.g. PIDR.Act=deg/s")
        to_si(1.0, unit.strip())  # raises naming the unit and the known ones
        out[field.strip()] = unit.strip()
    return out


_UNITS_HINT = re.compile(r"units=\{'([^']+)': '([^']+)'\}")
_SIGNALS_HINT = re.compile(r"signals=\{'([^']+)': '([^']+)'\}")


_NUMERIC_COLUMN = re.compile(r"column '([-+0-9.eE]+)' is not canonical")

MAPPING_HINT = ("the file seems to have no header row (its first line is numbers): describe its columns in a "
                "TOML mapping (header = false, [columns] time = {{ column = 0, unit = \"s\" }}, ...; "
                "docs/guide.md, 'CSV with a column mapping') and pass it with --mapping FILE")


def cli_hint(message: str, *, mapping: bool = False) -> str:
    """A library message re-worded with the command-line options (``--unit``, ``--signal``, ``--mapping``).

    ``mapping`` says whether ``--mapping`` was given (then a header-less table is not the likely cause).
    """
    message = _UNITS_HINT.sub(r"--unit \1=\2", message)
    message = _SIGNALS_HINT.sub(r"--signal \1=\2", message)
    message = message.replace("signals={...}", "--signal NAME=FIELD")
    if not mapping and _NUMERIC_COLUMN.search(message):
        message = f"{message}; {MAPPING_HINT.format()}"
    return message


def read_records(paths: list[str], mapping: str | None, signals: list[str] | None = None,
                 units: list[str] | None = None, progress: Any = None) -> list[tuple[str, Any]]:
    """(file, record) pairs: every record of each file (a SystemID log gives one per test).

    ``mapping`` applies to the CSV tables among ``paths``; ``signals`` (``NAME=FIELD``) and ``units``
    (``FIELD=UNIT``) to the logs; ``progress`` gets a line per file read (0.1-1 s each).
    """
    from ..errors import MinirotorError
    from ..flight.readers import log_format, read_flight_records

    named = {}
    for item in signals or []:
        name, sep, spec = item.partition("=")
        if not sep or not name.strip() or not spec.strip():
            raise ArgumentError(f"--signal {item!r}: expected NAME=FIELD, e.g. lat=RCOU.C1")
        named[name.strip()] = spec.strip()
    given_units = parse_units(units)
    logs = {p for p in paths if log_format(p) in ("ulog", "dataflash")}
    if mapping is not None and logs == set(paths):
        raise ArgumentError(f"--mapping applies to CSV tables, not to the logs {sorted(logs)}; use --signal NAME=FIELD")
    out: list[tuple[str, Any]] = []
    for p in paths:
        try:
            if p in logs:
                options: dict[str, Any] = {}
                if named:
                    options["signals"] = named
                if given_units:
                    options["units"] = given_units
                records = read_flight_records(p, **options)
            elif named or given_units:
                option = "--signal" if named else "--unit"
                raise ArgumentError(f"{option} applies to .ulg and .bin logs, not to {p}; use --mapping for tables")
            else:
                records = read_flight_records(p, mapping=mapping)
        except MinirotorError as exc:
            hinted = cli_hint(str(exc), mapping=mapping is not None)
            if hinted == str(exc):
                raise
            raise type(exc)(hinted) from exc
        out.extend((p, r) for r in records)
        if progress is not None:
            progress(f"read {p}: {len(records)} record{'s' * (len(records) != 1)}, "
                     f"{sum(r.duration for r in records):.1f} s")
    _refuse_same_samples(out)
    return out


def _refuse_same_samples(pairs: list[tuple[str, Any]]) -> None:
    """Refuse two records holding the same samples (the values of every signal, bit for bit), whatever
    their files' names, formats (CSV and Parquet round-trip exactly) or time offsets: one flight counted
    twice would weigh twice as independent data."""
    import hashlib

    import numpy as np

    seen: dict[str, str] = {}
    for path, record in pairs:
        h = hashlib.sha256()
        for name in sorted(record.names):
            h.update(name.encode() + b"\0")
            h.update(np.ascontiguousarray(record[name], dtype=np.float64).tobytes())
        key = h.hexdigest()
        label = f"{path} ({record.name})" if record.name else path
        if key in seen:
            raise ArgumentError(f"FLIGHT {label!r} holds the same samples as {seen[key]!r} (every signal equal, "
                                "whatever the time offset or file format): one record would count twice as "
                                "independent data; give each record once")
        seen[key] = label


def read_windowed_records(args: argparse.Namespace, progress: Any) -> tuple[list[tuple[str, Any]], bool]:
    """The (file, record) pairs of ``args.records`` (``--mapping``, ``--signal``, ``--unit``) cut to
    ``--window``, and whether a file held several records; a record the window misses is left out
    with a progress line naming it."""
    window = parse_window(args.window)
    pairs = read_records(args.records, args.mapping, args.signal, args.unit, progress=progress)
    several = len(pairs) > len(args.records)
    if window is not None:
        labels = [record_label(p, r, several) for p, r in pairs]
        cut, outside = window_records([r for _, r in pairs], window, labels)
        kept = [q for q, lab in zip(pairs, labels, strict=True) if lab not in outside]
        pairs = [(p, c) for (p, _), c in zip(kept, cut, strict=True)]
        if outside:
            progress(f"left out {', '.join(outside)}: no samples in --window {args.window}")
    return pairs, several


def record_label(path: str, record: Any, several: bool) -> str:
    """The file's name, with the record's when the file holds several (SystemID tests)."""
    from pathlib import Path

    return f"{Path(path).name}:{record.name}" if several else Path(path).name
