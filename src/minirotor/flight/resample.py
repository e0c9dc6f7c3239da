"""Multi-rate log signals onto one uniform time base, with gaps reported, never bridged silently.

Autopilot logs sample each topic at its own, slightly jittery rate (PX4 gyro at 208 Hz and attitude at
50 Hz; ArduPilot IMU at 25-400 Hz and ATT at 10-400 Hz).  A :class:`~minirotor.flight.record.FlightRecord`
needs one uniform base.  :func:`resample` builds it this way:

1. Each :class:`RawSignal` is checked: finite values, finite and strictly increasing time (a repeated
   or decreasing timestamp is an error naming the sample, never sorted or averaged away).
   A step longer than :data:`MAX_TIME_STEP` (1 h) is a corrupt time stamp (or two flights in one
   log) and an error naming the sample: it is never resampled into millions of interpolated rows.
2. Gaps are found per signal (:func:`find_gaps`): a step longer than ``gap_factor`` times the median
   step.  By default (``on_gap="limit"``) a gap of at most :data:`FILL_STEPS_MAX` median steps (a
   logger dropout of a few samples) is interpolated across, warned with
   :class:`~minirotor.errors.DataGapWarning` and listed in ``metadata["gaps"]``; a longer gap is an
   error naming it, never smeared over.  ``on_gap="fill"`` (``--fill-gaps``; ``"warn"`` is the same)
   bridges every gap with the warning; ``on_gap="error"`` refuses every gap.  The default can be set
   for a block with :func:`gap_policy` (the command line's ``--fill-gaps``).
3. The base rate ``fs`` defaults to the slowest selected signal's median rate, so no signal is
   up-sampled beyond what it holds.  The base spans the interval common to all signals.
4. Signals faster than ``fs`` (by more than :data:`RATE_TOLERANCE`) are decimated with anti-aliasing:
   a zero-phase Butterworth low-pass of order :data:`ANTI_ALIAS_ORDER` (``scipy.signal.sosfiltfilt``,
   no phase shift, so the frequency-response phase is kept) with its corner at
   :data:`ANTI_ALIAS_CORNER` of the new Nyquist frequency, applied on the signal's own uniform grid.
5. Every signal is then evaluated on the base by cubic-spline interpolation
   (``scipy.interpolate.CubicSpline``).  Linear interpolation would attenuate a component at fs/5 by
   up to 1.8 dB (cos(pi/5)); the cubic spline keeps it within 0.1 dB.

What was done to each signal (native rate, filter, interpolation) is recorded in
``metadata["resampling"]``.
"""

from __future__ import annotations

import contextlib
import contextvars
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import ArgumentError, DataGapWarning, RecordError
from ..units import SI_UNITS
from .record import FlightRecord, check_increasing_time

__all__ = [
    "RawSignal",
    "Gap",
    "find_gaps",
    "native_rate",
    "resample",
    "GAP_FACTOR",
    "RATE_TOLERANCE",
    "ANTI_ALIAS_ORDER",
    "ANTI_ALIAS_CORNER",
    "MAX_TIME_STEP",
    "FILL_STEPS_MAX",
    "MAX_ARRAY_BYTES",
    "check_array_size",
    "gap_policy",
    "current_gap_policy",
]

GAP_FACTOR = 4.0
"""A step longer than this many median steps is a gap (dropout) of the signal."""
RATE_TOLERANCE = 0.05
"""A signal within 5 % of the base rate is interpolated only, not low-pass filtered."""
ANTI_ALIAS_ORDER = 8
"""Order of the Butterworth anti-alias filter (applied forward and backward: zero phase)."""
ANTI_ALIAS_CORNER = 0.8
"""Corner frequency of the anti-alias filter, as a fraction of the new Nyquist frequency fs/2."""

MAX_TIME_STEP = 3600.0
"""A step between two time stamps longer than this [s] is refused as a corrupt time stamp."""
MAX_ARRAY_BYTES = 1 << 30
"""An array larger than this (1 GiB) is refused before it is made, naming the option that asked for it."""

FILL_STEPS_MAX = 25.0
"""Longest gap [median steps] bridged by default (``on_gap="limit"``); a longer one is an error."""

OnGap = Literal["limit", "error", "fill", "warn"]
_GAP_POLICY: contextvars.ContextVar[OnGap] = contextvars.ContextVar("minirotor_gap_policy", default="limit")


@contextlib.contextmanager
def gap_policy(policy: OnGap) -> Iterator[None]:
    """Within the block, readers that are not told ``on_gap`` use ``policy`` (``"error"`` or ``"fill"``)."""
    if policy not in ("limit", "error", "fill", "warn"):
        raise ArgumentError(f"gap policy {policy!r}; expected 'limit', 'error' or 'fill'")
    token = _GAP_POLICY.set(policy)
    try:
        yield
    finally:
        _GAP_POLICY.reset(token)


def current_gap_policy() -> OnGap:
    """The gap policy in force (``"limit"`` unless a :func:`gap_policy` block says otherwise)."""
    return _GAP_POLICY.get()


def check_array_size(shape: Sequence[int] | int, what: str, option: str, *, itemsize: int = 8) -> None:
    """Refuse, before it is made, an array of more than :data:`MAX_ARRAY_BYTES`, naming ``option``.

    Raises
    ------
    RecordError
        Naming the size, what it is for and the option (or value) that caused it.
    """
    n = 1
    for k in (shape,) if isinstance(shape, int) else shape:
        n *= max(int(k), 0)
    size = n * itemsize
    if size > MAX_ARRAY_BYTES:
        raise RecordError(
            f"{what} would need {size / 2**30:.3g} GiB ({n:.4g} values), more than the "
            f"{MAX_ARRAY_BYTES / 2**30:g} GiB limit; caused by {option}"
        )


@dataclass(frozen=True, slots=True)
class RawSignal:
    """One signal as logged: its own time stamps, values in SI, and where it came from.

    Parameters
    ----------
    name : str
        Name in the record (``"p"``, ``"lat"``, ...).
    time : FloatArray
        Time stamps [s], strictly increasing (checked by :func:`resample`).
    values : FloatArray
        Samples in ``unit``, one per time stamp.
    unit : str
        SI unit string (:data:`minirotor.units.SI_UNITS`).
    source : str
        The log field it was read from (``"IMU.GyrX"``, ``"sensor_combined.gyro_rad[0]"``).
    """

    name: str
    time: FloatArray
    values: FloatArray
    unit: str
    source: str = ""
    notes: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        time = np.asarray(self.time, dtype=float)
        values = np.asarray(self.values, dtype=float)
        if time.ndim != 1 or values.shape != time.shape:
            raise RecordError(
                f"signal {self.name!r} ({self.source}): {values.shape[0] if values.ndim else 0} values for "
                f"{time.size} time stamps; expected one value per time stamp"
            )
        if self.unit not in SI_UNITS:
            raise RecordError(f"signal {self.name!r} ({self.source}) has unit {self.unit!r}, which is not SI")
        object.__setattr__(self, "time", readonly(time))
        object.__setattr__(self, "values", readonly(values))


@dataclass(frozen=True, slots=True)
class Gap:
    """A dropout in one signal: no sample in ``(start, stop)`` [s]."""

    signal: str
    start: float
    stop: float
    median_step: float

    @property
    def duration(self) -> float:
        """Length of the gap [s]."""
        return self.stop - self.start


def native_rate(time: FloatArray) -> float:
    """Median sample rate of a time-stamp series [Hz] (robust to jitter and dropouts)."""
    step = np.diff(np.asarray(time, dtype=float))
    if step.size == 0:
        raise RecordError(f"a rate needs at least 2 samples, got {step.size + 1}")
    median = float(np.median(step))
    if not median > 0:
        raise RecordError(f"median time step is {median!r} s; time stamps must increase")
    return 1.0 / median


def find_gaps(time: FloatArray, *, name: str = "", gap_factor: float = GAP_FACTOR) -> tuple[Gap, ...]:
    """Steps longer than ``gap_factor`` median steps.

    Parameters
    ----------
    time : FloatArray
        Strictly increasing time stamps [s].
    name : str
        Signal name to report.
    gap_factor : float
        Threshold in median steps (default :data:`GAP_FACTOR`).
    """
    if not gap_factor > 1:
        raise RecordError(f"{gap_factor=} must exceed 1 (it is a multiple of the median step)")
    t = np.asarray(time, dtype=float)
    step = np.diff(t)
    if step.size == 0:
        return ()
    median = float(np.median(step))
    idx = np.flatnonzero(step > gap_factor * median)
    return tuple(Gap(name, float(t[i]), float(t[i + 1]), median) for i in idx)


def _check_time(sig: RawSignal, where: str = "") -> None:
    t = sig.time
    label = f"{where}signal {sig.name!r} ({sig.source or 'no source'})"
    if t.size < 2:
        raise RecordError(f"{label} has {t.size} sample(s); at least 2 are needed")
    check_increasing_time(t, label)
    step = np.diff(t)
    k = int(np.argmax(step))
    if step[k] > MAX_TIME_STEP:
        raise RecordError(
            f"{label}: time jumps by {step[k]:.6g} s at sample {k + 1} (t={t[k]:.6g} s then {t[k + 1]:.6g} s), "
            f"more than {MAX_TIME_STEP:g} s: a corrupt time stamp or two flights in one log; it is not "
            "resampled; read each side separately with start/stop"
        )
    if not np.all(np.isfinite(sig.values)):
        bad_mask = ~np.isfinite(sig.values)
        bad = int(np.flatnonzero(bad_mask)[0])
        raise RecordError(
            f"{label}: {int(bad_mask.sum())} non-finite value(s), the first at t={t[bad]:.6g} s "
            f"(value {float(sig.values[bad])!r}); minirotor does not drop or fill samples"
        )


def _anti_alias(sig: RawSignal, native_fs: float, fs: float) -> tuple[FloatArray, FloatArray, dict[str, Any]]:
    """Low-pass a signal faster than ``fs`` on its own uniform grid; return (time, values, notes)."""
    import scipy.interpolate  # scipy.signal and .interpolate take 0.8 s to import: only when resampling
    import scipy.signal

    t = sig.time
    n = int(np.floor((t[-1] - t[0]) * native_fs)) + 1
    grid = t[0] + np.arange(n) / native_fs
    grid = grid[grid <= t[-1]]
    y = scipy.interpolate.CubicSpline(t, sig.values)(grid)
    corner = ANTI_ALIAS_CORNER * 0.5 * fs
    sos = scipy.signal.butter(ANTI_ALIAS_ORDER, corner, btype="low", fs=native_fs, output="sos")
    padlen = min(3 * (2 * sos.shape[0] + 1), grid.size - 1)
    y = scipy.signal.sosfiltfilt(sos, y, padlen=padlen)
    notes = {
        "anti_alias": f"zero-phase Butterworth order {ANTI_ALIAS_ORDER} (sosfiltfilt), "
        f"corner {corner:.6g} Hz",
    }
    return grid, y, notes


def resample(
    signals: Sequence[RawSignal],
    *,
    fs: float | None = None,
    start: float | None = None,
    stop: float | None = None,
    on_gap: OnGap | None = None,
    gap_factor: float = GAP_FACTOR,
    metadata: Mapping[str, Any] | None = None,
    name: str = "",
) -> FlightRecord:
    """Put multi-rate signals on one uniform time base (see the module notes for the method).

    Parameters
    ----------
    signals : Sequence[RawSignal]
        The signals, each with its own time stamps [s] and SI values.
    fs : float, optional
        Base sample rate [Hz]; default the slowest signal's median rate.
    start, stop : float, optional
        Keep only ``start <= time <= stop`` [s] of the interval common to all signals.
    on_gap : {"limit", "error", "fill", "warn"}, optional
        A gap (step > ``gap_factor`` median steps) raises ``RecordError`` (``"error"``), or is
        interpolated across with a ``DataGapWarning`` and listed in ``metadata["gaps"]`` (``"fill"``,
        also spelled ``"warn"``); ``"limit"`` bridges gaps of at most :data:`FILL_STEPS_MAX` median
        steps and refuses longer ones.  Default: :func:`current_gap_policy` (``"limit"``).
    gap_factor : float
        Gap threshold in median steps.
    metadata : Mapping, optional
        Added to the record's metadata.
    name : str
        Record name.

    Returns
    -------
    FlightRecord
        The signals on ``time = t0 + k / fs``.

    Raises
    ------
    RecordError
        No signals, bad time stamps, non-finite values, no common interval, or a gap with
        ``on_gap="error"``.
    """
    import scipy.interpolate  # 0.8 s to import (with scipy.signal): only when a log is resampled

    if on_gap is None:
        on_gap = current_gap_policy()
    if on_gap not in ("limit", "warn", "fill", "error"):
        raise ArgumentError(f"on_gap={on_gap!r}; expected 'limit', 'error' or 'fill'")
    if not signals:
        raise RecordError("no signals to resample")
    names = [s.name for s in signals]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise RecordError(f"signal names repeated: {dup}")
    where = f"{metadata['source']}: " if metadata and metadata.get("source") else ""
    for sig in signals:
        _check_time(sig, where)
    rates = {s.name: native_rate(s.time) for s in signals}
    if fs is None:
        fs = min(rates.values())
    elif not (np.isfinite(fs) and fs > 0):
        raise RecordError(f"{fs=} Hz must be positive and finite")

    t0 = max(float(s.time[0]) for s in signals)
    t1 = min(float(s.time[-1]) for s in signals)
    if start is not None:
        t0 = max(t0, float(start))
    if stop is not None:
        t1 = min(t1, float(stop))
    n = int(np.floor((t1 - t0) * fs + 1e-9)) + 1 if t1 > t0 else 0
    if n < 2:
        spans = ", ".join(f"{s.name} [{s.time[0]:.6g}, {s.time[-1]:.6g}] s" for s in signals)
        raise RecordError(
            f"the signals share no interval of two samples at fs={fs:.6g} Hz "
            f"(common span [{t0:.6g}, {t1:.6g}] s; {spans})"
        )
    check_array_size((n, len(signals) + 1), f"a uniform time base of {n} samples at fs={fs:.6g} Hz over "
                     f"[{t0:.6g}, {t1:.6g}] s", "fs (--fs), or start/stop around the wanted part")
    base = t0 + np.arange(n) / fs

    gaps: list[Gap] = []
    for sig in signals:
        for g in find_gaps(sig.time, name=sig.name, gap_factor=gap_factor):
            if g.stop > t0 and g.start < t1:  # only gaps inside the kept interval matter
                gaps.append(g)
    if gaps:
        listing = "; ".join(
            f"{g.signal}: {g.duration * 1e3:.4g} ms at t={g.start:.6g} s "
            f"({g.duration / g.median_step:.3g} steps)"
            for g in gaps[:8]
        )
        more = f" and {len(gaps) - 8} more" if len(gaps) > 8 else ""
        message = f"{where}{len(gaps)} gap(s) longer than {gap_factor:g} median steps: {listing}{more}"
        long = [g for g in gaps if g.duration > FILL_STEPS_MAX * g.median_step]
        if on_gap == "limit" and long:
            g = long[0]
            raise RecordError(
                f"{where}{len(long)} gap(s) longer than {FILL_STEPS_MAX:g} median steps, the first in {g.signal}: "
                f"{g.duration:.6g} s from t={g.start:.6g} s to {g.stop:.6g} s ({g.duration / g.median_step:.4g} "
                "steps); they are not interpolated across: choose start/stop around them, or give "
                "on_gap='fill' (--fill-gaps on the command line) to interpolate across them"
            )
        if on_gap == "error":
            raise RecordError(
                message + "; they are not interpolated across: choose start/stop around them, or give "
                "on_gap='fill' (--fill-gaps on the command line) to interpolate across them"
            )
        warnings.warn(
            message + "; interpolated across (listed in metadata['gaps'])", DataGapWarning, stacklevel=3
        )

    out: dict[str, FloatArray] = {}
    units: dict[str, str] = {}
    notes: dict[str, dict[str, Any]] = {}
    for sig in signals:
        native = rates[sig.name]
        info: dict[str, Any] = {"source": sig.source, "native_fs": native, **dict(sig.notes)}
        if native > fs * (1 + RATE_TOLERANCE) and sig.time.size > 3 * (2 * ANTI_ALIAS_ORDER + 1):
            t, y, extra = _anti_alias(sig, native, fs)
            info.update(extra)
        elif native > fs * (1 + RATE_TOLERANCE):
            t, y = sig.time, sig.values
            info["anti_alias"] = f"none: {sig.time.size} samples are too few for the filter's edge padding"
        else:
            t, y = sig.time, sig.values
            if native < fs * (1 - RATE_TOLERANCE):
                info["upsampled"] = True
        info["interpolation"] = "cubic spline"
        out[sig.name] = scipy.interpolate.CubicSpline(t, y)(base)
        units[sig.name] = sig.unit
        notes[sig.name] = info

    meta = dict(metadata or {})
    meta["resampling"] = notes
    meta["fs"] = fs
    meta["gaps"] = [(g.signal, g.start, g.stop) for g in gaps]
    return FlightRecord(base, out, units, meta, name)
