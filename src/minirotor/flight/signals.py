"""Fields of an opened autopilot log onto one uniform time base: :func:`read_signals`, :func:`read_fields`.

The format readers (:mod:`minirotor.flight.ulog`, :mod:`minirotor.flight.dataflash`,
:mod:`minirotor.flight.systemid`) use this module; the dispatcher :mod:`minirotor.flight.readers` sits
above them all, so no format reader imports the dispatcher (no import cycle).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypedDict

from ..errors import RecordError
from .record import CANONICAL_UNITS, FlightRecord
from .resample import OnGap, RawSignal, resample

__all__ = ["Resampling", "default_fields", "read_fields", "read_signals"]


class Resampling(TypedDict, total=False):
    """Keyword options of the autopilot-log readers, passed to :func:`minirotor.flight.resample.resample`.

    ``fs`` base rate [Hz] (default the slowest signal's); ``start``, ``stop`` time window [s since
    boot]; ``on_gap`` ``"limit"`` (default), ``"error"`` or ``"fill"`` and ``gap_factor`` the gap policy.
    """

    fs: float | None
    start: float | None
    stop: float | None
    on_gap: OnGap
    gap_factor: float


def default_fields(defaults: Mapping[str, Sequence[str]], present: Callable[[str], bool]) -> dict[str, str]:
    """Record name -> the first candidate field of ``defaults`` for which ``present(spec)`` holds."""
    chosen: dict[str, str] = {}
    for name, candidates in defaults.items():
        spec = next((c for c in candidates if present(c)), None)
        if spec is not None:
            chosen[name] = spec
    return chosen


def read_fields(
    log: Any,
    chosen: Mapping[str, str],
    *,
    units: Mapping[str, str] | None = None,
    **resampling: Any,
) -> FlightRecord:
    """Read the fields ``chosen`` (record name -> field spec) of an opened log and resample them.

    ``log`` is a :class:`~minirotor.flight.ulog.ULogFile` or :class:`~minirotor.flight.dataflash.DataFlashLog`
    (anything with ``path``, ``field(spec, unit=)`` and ``record_metadata()``); ``units`` maps field
    specs to units the log does not give; ``resampling`` (``fs``, ``start``, ``stop``, ``on_gap``,
    ``gap_factor``) goes to :func:`minirotor.flight.resample.resample`.  The record is named after
    the file and its metadata holds the log's and the chosen fields under ``"signals"``.
    """
    if not chosen:
        raise RecordError("signals is empty; name at least one field")
    units = units or {}
    raw = []
    for signal, spec in chosen.items():
        t, values, si, notes = log.field(spec, unit=units.get(spec))
        _check_canonical_unit(log.path, signal, spec, si, notes, units.get(spec))
        raw.append(RawSignal(signal, t, values, si, spec, notes))
    meta = {"source": log.path, **log.record_metadata(), "signals": dict(chosen)}
    return resample(raw, metadata=meta, name=Path(log.path).stem, **resampling)


# an example unit of each canonical SI unit, as a log would give it (for the units= hint of an error)
_UNIT_EXAMPLES: Mapping[str, str] = {"rad/s": "deg/s", "rad": "deg", "m/s": "m/s", "m/s^2": "m/s^2", "1": "1"}


def _check_canonical_unit(path: str, signal: str, spec: str, si: str, notes: Mapping[str, Any],
                          given: str | None) -> None:
    """Refuse a field read as a canonical signal whose unit does not convert to the signal's SI unit.

    Checked here, where the field, its unit in the log and the ``units=`` remedy are all known, so the
    error names them (docs/bad-inputs.md row 15) instead of only the record's signal.
    """
    expected = CANONICAL_UNITS.get(signal)
    if expected is None or si == expected:
        return
    example = _UNIT_EXAMPLES.get(expected, expected)
    fix = (f"give the field's unit with units={{{spec!r}: {example!r}}} (any unit that converts to "
           f"{expected!r})")
    other = f"read it under a name that is not canonical (signals={{'{signal}_raw': {spec!r}}})"
    if given is not None:
        origin = f"was given the unit {given!r} (units={{{spec!r}: {given!r}}}), which is {si!r} in SI"
        remedy = f"{fix}, or {other}"
    elif "log_unit" not in notes:  # e.g. a PWM pulse width, read raw
        origin = f"is read as {si!r} ({notes.get('unit_from', 'from the log')})"
        remedy = f"map {signal!r} to a field in {expected!r}, or {other}"
    elif not notes["log_unit"]:
        where = str(notes.get("unit_from", "the log")).split(":", 1)[0]
        origin = f"has no unit in the log ({where} marks it '-', dimensionless), so it reads as {si!r}"
        remedy = f"{fix}, or {other}"
    else:
        where = notes.get("unit_from", "the log")
        where = "by PX4's field convention (ULog logs carry no units)" if where == "PX4 field convention" \
            else f"in the log ({str(where).split(':', 1)[0]})"
        origin = f"has unit {notes['log_unit']!r} {where}, which is {si!r} in SI"
        remedy = f"map {signal!r} to a field in {expected!r}; if the unit is wrong, {fix}; or {other}"
    raise RecordError(
        f"{path}: field {spec!r}, read as the canonical signal {signal!r}, {origin}; {signal!r} must be in "
        f"{expected!r}: {remedy}"
    )


def read_signals(
    log: Any,
    signals: Mapping[str, str] | None,
    defaults: Mapping[str, Sequence[str]],
    present: Callable[[str], bool],
    **options: Any,
) -> FlightRecord:
    """:func:`read_fields` of ``signals``, or by default of the ``defaults`` for which ``present`` holds.

    Raises
    ------
    RecordError
        With ``signals`` None, when none of the defaults is in the log: names what it holds.
    """
    chosen = default_fields(defaults, present) if signals is None else dict(signals)
    if signals is None and not chosen:
        raise RecordError(
            f"{log.path}: none of the default signals ({', '.join(c[0] for c in defaults.values())}) is in "
            f"the log; name the fields with signals={{...}}; it holds {', '.join(log.contents)}"
        )
    return read_fields(log, chosen, **options)
