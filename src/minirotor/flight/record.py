"""FlightRecord: one manoeuvre's time histories, in SI, on a uniform time base.

Canonical signal names (``docs/architecture.md``): inputs ``lat lon ped col`` [fraction of full deflection,
-1..1]; ``u v w`` [m/s]; ``p q r`` [rad/s]; ``phi theta psi`` [rad]; ``ax ay az`` [m/s², body-axis
specific force].  Other names are allowed; every signal carries an SI unit string from
:data:`minirotor.units.SI_UNITS`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import MissingDependencyError, RecordError
from ..units import SI_UNITS, to_si

__all__ = ["FlightRecord", "CANONICAL_UNITS", "INPUT_NAMES", "concatenate"]

INPUT_NAMES: tuple[str, ...] = ("lat", "lon", "ped", "col")
"""Canonical pilot-input names, in the order of Fig. 4's input vector."""

CANONICAL_UNITS: Mapping[str, str] = MappingProxyType(
    {
        "lat": "1", "lon": "1", "ped": "1", "col": "1",
        "u": "m/s", "v": "m/s", "w": "m/s",
        "p": "rad/s", "q": "rad/s", "r": "rad/s",
        "phi": "rad", "theta": "rad", "psi": "rad",
        "ax": "m/s^2", "ay": "m/s^2", "az": "m/s^2",
    }
)
"""SI unit of every canonical signal name."""

UNIFORM_RTOL = 1e-3
"""Largest allowed relative deviation of any time step from the mean step (jitter of logged clocks)."""


def check_increasing_time(time: FloatArray, label: str = "") -> None:
    """Raise RecordError unless ``time`` is finite and strictly increasing (no sorting, no dropping).

    ``label`` (e.g. ``"signal 'p' (IMU.GyrX)"``) starts the message when given.
    """
    prefix = f"{label}: " if label else ""
    if not np.all(np.isfinite(time)):
        bad = int(np.flatnonzero(~np.isfinite(time))[0])
        raise RecordError(f"{prefix}time is not finite at sample {bad} (value {float(time[bad])!r})")
    step = np.diff(time)
    if np.any(step <= 0):
        bad = int(np.flatnonzero(step <= 0)[0])
        kind = "duplicated" if step[bad] == 0 else "decreasing (non-monotone)"
        raise RecordError(
            f"{prefix}time is not strictly increasing: {kind} time stamp at sample {bad + 1} "
            f"(t={time[bad]:.9g} s then t={time[bad + 1]:.9g} s)"
        )


@dataclass(frozen=True, slots=True)
class FlightRecord:
    """Time histories of one manoeuvre on a uniform time base, all in SI.

    Parameters
    ----------
    time : FloatArray
        Sample times [s], strictly increasing and uniform to within :data:`UNIFORM_RTOL`.
    signals : Mapping[str, FloatArray]
        Signal name to samples, each of the length of ``time`` and finite.
    units : Mapping[str, str]
        Signal name to SI unit string.  Canonical names may be omitted (their unit is implied by
        :data:`CANONICAL_UNITS`); other names must be given.
    metadata : Mapping[str, Any]
        Free-form provenance: source file, manoeuvre, input normalisation, ...
    name : str
        A short label (e.g. ``"sweep_lat_1"``).

    Raises
    ------
    RecordError
        On a bad time base, mismatched lengths, non-finite values, or a unit that is not SI.
    """

    time: FloatArray
    signals: Mapping[str, FloatArray]
    units: Mapping[str, str] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)
    name: str = ""

    def __post_init__(self) -> None:
        time = np.asarray(self.time, dtype=float)
        if time.ndim != 1:
            raise RecordError(f"time must be one-dimensional, got shape {time.shape}")
        if time.size < 2:
            raise RecordError(f"a flight record needs at least 2 samples, got {time.size}")
        check_increasing_time(time)
        step = np.diff(time)
        dt = (time[-1] - time[0]) / (time.size - 1)
        dev = np.abs(step - dt) / dt
        if np.max(dev) > UNIFORM_RTOL:
            bad = int(np.argmax(dev))
            raise RecordError(
                f"time is not uniformly sampled: step {float(step[bad]):.6g} s at sample {bad + 1} differs from the "
                f"mean step {float(dt):.6g} s by {100 * dev[bad]:.2g} % (allowed {100 * UNIFORM_RTOL:g} %); "
                "resample the log first (minirotor.flight.resample)"
            )
        signals: dict[str, np.ndarray] = {}
        units: dict[str, str] = {}
        given_units = dict(self.units)
        for key, values in self.signals.items():
            arr = np.asarray(values, dtype=float)
            if arr.shape != time.shape:
                raise RecordError(
                    f"signal {key!r} has shape {arr.shape}, expected {time.shape} (one value per time sample)"
                )
            if not np.all(np.isfinite(arr)):
                bad = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise RecordError(
                    f"signal {key!r} is not finite at sample {bad} (t={time[bad]:.6g} s, value {float(arr[bad])!r})"
                )
            unit = given_units.pop(key, CANONICAL_UNITS.get(key))
            if unit is None:
                raise RecordError(f"signal {key!r} has no unit; give one of {sorted(SI_UNITS)}")
            if unit not in SI_UNITS:
                raise RecordError(
                    f"signal {key!r} has unit {unit!r}, which is not SI; convert it with minirotor.units.to_si"
                )
            expected = CANONICAL_UNITS.get(key)
            if expected is not None and unit != expected:
                raise RecordError(f"canonical signal {key!r} must be in {expected!r}, got {unit!r}")
            signals[key] = readonly(arr)
            units[key] = unit
        if given_units:
            raise RecordError(f"units given for signals that are not in the record: {sorted(given_units)}")
        object.__setattr__(self, "time", readonly(time))
        object.__setattr__(self, "signals", MappingProxyType(signals))
        object.__setattr__(self, "units", MappingProxyType(units))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))

    # ----------------------------------------------------------------------------------------- access
    @property
    def dt(self) -> float:
        """Mean sample interval [s]."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))

    @property
    def fs(self) -> float:
        """Sample rate [Hz]."""
        return 1.0 / self.dt

    @property
    def duration(self) -> float:
        """Length of the record, ``n * dt`` [s]."""
        return float(self.time.size * self.dt)

    @property
    def names(self) -> tuple[str, ...]:
        """Signal names in insertion order."""
        return tuple(self.signals)

    def __len__(self) -> int:
        return int(self.time.size)

    def __contains__(self, name: object) -> bool:
        return name in self.signals

    def __getitem__(self, name: str) -> FloatArray:
        try:
            return self.signals[name]
        except KeyError:
            raise RecordError(
                f"signal {name!r} is not in record {self.name or '(unnamed)'}; it has {list(self.signals)}"
            ) from None

    def matrix(self, names: Sequence[str]) -> FloatArray:
        """Stack the named signals into an array of shape (len(names), n)."""
        return np.stack([self[n] for n in names]) if names else np.empty((0, len(self)))

    # -------------------------------------------------------------------------------------- changes
    def with_signals(
        self, signals: Mapping[str, FloatArray], units: Mapping[str, str] | None = None
    ) -> FlightRecord:
        """Return a record with ``signals`` added or replaced."""
        merged = dict(self.signals)
        merged.update(signals)
        all_units = {k: v for k, v in self.units.items()}
        all_units.update(units or {})
        for k in signals:
            if k not in (units or {}) and k in CANONICAL_UNITS:
                all_units[k] = CANONICAL_UNITS[k]
        return FlightRecord(self.time, merged, all_units, self.metadata, self.name)

    def select(self, names: Iterable[str]) -> FlightRecord:
        """Return a record with only the named signals (each must exist)."""
        keep = list(names)
        for n in keep:
            self[n]  # raises RecordError naming the missing signal
        return FlightRecord(
            self.time, {n: self.signals[n] for n in keep}, {n: self.units[n] for n in keep}, self.metadata, self.name
        )

    def rename(self, mapping: Mapping[str, str]) -> FlightRecord:
        """Return a record with signals renamed (``old -> new``)."""
        for old in mapping:
            self[old]
        sig = {mapping.get(k, k): v for k, v in self.signals.items()}
        uni = {mapping.get(k, k): v for k, v in self.units.items()}
        return FlightRecord(self.time, sig, uni, self.metadata, self.name)

    def segment(self, start: float, stop: float) -> FlightRecord:
        """Return the samples with ``start <= time < stop`` [s]."""
        mask = (self.time >= start) & (self.time < stop)
        if mask.sum() < 2:
            raise RecordError(
                f"segment [{start}, {stop}) s holds {int(mask.sum())} samples of record spanning "
                f"[{self.time[0]:.6g}, {self.time[-1]:.6g}] s"
            )
        return FlightRecord(
            self.time[mask], {k: v[mask] for k, v in self.signals.items()}, self.units, self.metadata, self.name
        )

    def detrend(self, kind: Literal["linear", "constant"] = "linear") -> FlightRecord:
        """Remove the mean (``"constant"``) or the least-squares line (``"linear"``) from every signal.

        Tischler & Remple pre-process each record this way before concatenation (docs/method.md §1).
        """
        if kind not in ("linear", "constant"):
            raise RecordError(f"kind={kind!r}; expected 'linear' or 'constant'")
        if not self.signals:
            return self
        # least squares on the sample index, as scipy.signal.detrend (numpy only: importing scipy.signal
        # costs the command line ~1 s at start-up)
        data = self.matrix(self.names)
        data = data - data.mean(axis=1, keepdims=True)
        if kind == "linear":
            x = np.arange(data.shape[1]) - 0.5 * (data.shape[1] - 1)
            data = data - np.outer(data @ x / (x @ x), x)
        return FlightRecord(self.time, dict(zip(self.names, data, strict=True)), self.units, self.metadata, self.name)

    def with_metadata(self, **items: Any) -> FlightRecord:
        """Return a record with metadata items added or replaced."""
        meta = dict(self.metadata)
        meta.update(items)
        return FlightRecord(self.time, self.signals, self.units, meta, self.name)

    # ------------------------------------------------------------------------------------ pandas
    @classmethod
    def from_dataframe(cls, frame: Any, *, time: str | None = "time", time_unit: str = "s",
                       units: Mapping[str, str] | None = None, metadata: Mapping[str, Any] | None = None,
                       name: str | None = None, resample: bool | float = False) -> FlightRecord:
        """A record from a pandas DataFrame: one column per signal (what pyulog and pymavlink users hold).

        Parameters
        ----------
        frame : pandas.DataFrame
            Numeric columns.  ``frame.attrs`` written by :meth:`to_dataframe` (units, metadata, name)
            are used when the arguments do not give them.
        time : str or None
            The time column (default ``"time"``); None takes the index (numbers, or a datetime or
            timedelta index, counted in seconds from its first entry).
        time_unit : str
            Unit of a numeric time column or index, e.g. ``"us"`` for a ULog ``timestamp``.
        units : Mapping[str, str], optional
            Column -> unit, converted to SI (:func:`minirotor.units.to_si`); canonical names default to
            their SI unit, any other column needs one.
        resample : bool or float
            A logger's time stamps jitter (a PX4 ULog topic's by tens of µs), which a record refuses.
            ``True`` puts every column on a uniform base at the median rate, a number on one of that rate
            [Hz], through :func:`minirotor.flight.resample.resample`: cubic spline, a zero-phase anti-alias
            filter when decimating, gaps as the readers treat them (``--fill-gaps``, ``gap_policy``),
            listed in ``metadata["gaps"]`` and ``metadata["resampled"]``.

        Raises
        ------
        RecordError
            A missing time column, a non-numeric column, or what :class:`FlightRecord` refuses.
        """
        pd = _pandas()

        attrs = dict(getattr(frame, "attrs", {}) or {})
        given = dict(attrs.get("units", {}))
        given.update(units or {})
        if time is None:
            index = frame.index
            if isinstance(index, pd.DatetimeIndex | pd.TimedeltaIndex):
                t = np.asarray((index - index[0]) / pd.Timedelta(seconds=1), dtype=float)
            else:
                t = to_si(np.asarray(index, dtype=float), time_unit)[0]
            columns = list(frame.columns)
        else:
            if time not in frame.columns:
                raise RecordError(f"no time column {time!r} in the DataFrame; it has {list(frame.columns)} "
                                  "(pass time=None to use the index)")
            t = to_si(np.asarray(frame[time], dtype=float), given.pop(time, time_unit))[0]
            columns = [c for c in frame.columns if c != time]
        bad = [c for c in columns if not pd.api.types.is_numeric_dtype(frame[c])]
        if bad:
            raise RecordError(f"columns {bad} are not numeric; a flight record holds numeric signals only")
        signals, si_units = {}, {}
        for c in columns:
            key = str(c)
            unit = given.pop(key, None)
            values = np.asarray(frame[c], dtype=float)
            if unit is not None:
                values, unit = to_si(values, unit)
                si_units[key] = unit
            signals[key] = values
        if given:
            raise RecordError(f"units given for columns that are not in the DataFrame: {sorted(given)}")
        meta = {**dict(attrs.get("metadata", {})), **dict(metadata or {})}
        record_name = attrs.get("name", "") if name is None else name
        if resample is not False:
            return _resampled(t, signals, si_units, meta, record_name, resample)
        return cls(t, signals, si_units, meta, record_name)

    def to_dataframe(self) -> Any:
        """A pandas DataFrame: a ``time`` column [s] and one column per signal, in SI.

        ``attrs`` holds ``units`` (signal -> SI unit), ``metadata`` and ``name``, so
        :meth:`from_dataframe` gives the record back.
        """
        frame = _pandas().DataFrame({"time": np.array(self.time), **{k: np.array(v) for k, v in self.signals.items()}})
        frame.attrs.update(units=dict(self.units), metadata=dict(self.metadata), name=self.name)
        return frame


def _resampled(t: FloatArray, signals: dict[str, FloatArray], units: dict[str, str], meta: dict[str, Any],
               name: str, resample: bool | float) -> FlightRecord:
    """``from_dataframe(resample=...)``: the columns through :func:`minirotor.flight.resample.resample`."""
    from .resample import RawSignal
    from .resample import resample as resample_signals

    if resample is True:
        fs = None
    elif isinstance(resample, bool) or not isinstance(resample, int | float) or not 0 < resample < math.inf:
        raise RecordError(f"resample={resample!r}; expected True (the median rate) or a sample rate in Hz")
    else:
        fs = float(resample)
    missing = [k for k in signals if k not in units and k not in CANONICAL_UNITS]
    if missing:
        raise RecordError(f"columns {missing} have no unit; give them with units={{...}} (canonical names default "
                          "to their SI unit)")
    raw = [RawSignal(k, t, v, units.get(k) or CANONICAL_UNITS[k], source=f"column {k!r}") for k, v in signals.items()]
    out = resample_signals(raw, fs=fs, metadata=meta, name=name)
    return out.with_metadata(resampled={"method": "minirotor.flight.resample", "fs": out.fs,
                                        "max_step_deviation": float(np.max(np.abs(np.diff(t) - 1 / out.fs)) * out.fs)})


def _pandas() -> Any:
    """pandas, imported on first use (an optional dependency: only the DataFrame conversions need it)."""
    try:
        import pandas
    except ImportError:
        raise MissingDependencyError(
            "FlightRecord.from_dataframe/to_dataframe need pandas: pip install pandas") from None
    return pandas


def concatenate(records: Sequence[FlightRecord], *, name: str = "") -> FlightRecord:
    """Join records of one axis end to end on a continuous time base.

    All records must share the sample interval (to :data:`UNIFORM_RTOL`) and the signal names.  The
    joins are not smoothed: detrend each record first, as CIFER does, so that the jumps are small.
    """
    if not records:
        raise RecordError("concatenate needs at least one record, got none")
    first = records[0]
    for rec in records[1:]:
        if set(rec.names) != set(first.names):
            raise RecordError(
                f"cannot concatenate records with different signals: {sorted(first.names)} vs {sorted(rec.names)}"
            )
        if abs(rec.dt - first.dt) > UNIFORM_RTOL * first.dt:
            raise RecordError(f"cannot concatenate records with different sample intervals: {first.dt} vs {rec.dt} s")
    n = sum(len(r) for r in records)
    time = first.time[0] + first.dt * np.arange(n)
    signals = {k: np.concatenate([r[k] for r in records]) for k in first.names}
    meta = {"concatenated_from": [r.name or r.metadata.get("source", "") for r in records],
            "segment_lengths": [len(r) for r in records]}
    return FlightRecord(time, signals, dict(first.units), meta, name or "+".join(r.name for r in records))
