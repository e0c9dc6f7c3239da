"""ArduPilot SystemID flights: the chirp, the test segments, and one FlightRecord per segment.

ArduCopter's SystemID mode (``mode_systemid.cpp``) injects a chirp on one axis (``SID_AXIS``) and
logs ``SIDS`` once when the mode starts (axis, magnitude, start and stop frequencies, fade-in,
constant-frequency, record and fade-out times) and ``SIDD`` every loop while in the mode
(waveform time ``Time``, waveform sample ``Targ``, frequency ``F`` [Hz], body rates ``Gx Gy Gz``
[deg/s] and specific forces ``Ax Ay Az`` [m/s²]).  ``RATE`` holds the rate-controller outputs
``ROut POut YOut`` (the mixer inputs, fraction of full deflection), i.e. the plant input of a
bare-airframe identification (docs/method.md §1: for a helicopter, ArduPilot's guidance is that model
data "would have to be gathered in a rate mode").

:func:`find_segments` finds the tests: every run of ``SIDD`` messages without a time gap is one test,
trimmed to the samples where the waveform is non-zero, with the settings of the ``SIDS`` that opened
it.  :func:`read_sysid` returns one FlightRecord per test.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from ..errors import RecordError
from ..model import manoeuvres
from ..units import to_si
from .dataflash import DataFlashLog, open_dataflash
from .record import FlightRecord
from .resample import GAP_FACTOR, OnGap, RawSignal, native_rate, resample

__all__ = ["SysIdSegment", "AXES", "ardupilot_chirp", "find_segments", "read_sysid"]


@dataclass(frozen=True, slots=True)
class _Axis:
    name: str
    kind: str  # "angle", "rate" or "mixer": what the waveform is added to (sets the unit of Targ)
    input: str  # default plant-input field
    input_name: str
    output: str  # default output field
    output_name: str


_ROLL = ("RATE.ROut", "lat", "SIDD.Gx", "p")
_PITCH = ("RATE.POut", "lon", "SIDD.Gy", "q")
_YAW = ("RATE.YOut", "ped", "SIDD.Gz", "r")
AXES: Mapping[int, _Axis] = MappingProxyType(
    {
        1: _Axis("input_roll", "angle", *_ROLL),
        2: _Axis("input_pitch", "angle", *_PITCH),
        3: _Axis("input_yaw", "rate", *_YAW),
        4: _Axis("recover_roll", "angle", *_ROLL),
        5: _Axis("recover_pitch", "angle", *_PITCH),
        6: _Axis("recover_yaw", "rate", *_YAW),
        7: _Axis("rate_roll", "rate", *_ROLL),
        8: _Axis("rate_pitch", "rate", *_PITCH),
        9: _Axis("rate_yaw", "rate", *_YAW),
        10: _Axis("mix_roll", "mixer", *_ROLL),
        11: _Axis("mix_pitch", "mixer", *_PITCH),
        12: _Axis("mix_yaw", "mixer", *_YAW),
        13: _Axis("mix_throttle", "mixer", "RATE.AOut", "col", "SIDD.Az", "az"),
    }
)
"""ArduCopter ``SID_AXIS`` values: name, what the chirp drives, and the default input/output fields."""

_TARG_UNIT = {"angle": "deg", "rate": "deg/s", "mixer": "1"}


@dataclass(frozen=True, slots=True)
class SysIdSegment:
    """One SystemID test found in a log.

    Attributes
    ----------
    index : int
        Position in the log (0, 1, ...).
    axis : int
        ``SID_AXIS`` from ``SIDS`` (0 when the test has no ``SIDS``).
    axis_name : str
        ``"mix_roll"``, ``"rate_pitch"``, ... (``"unknown"`` without ``SIDS``).
    start, stop : float
        First and last sample with a non-zero waveform [s since boot].
    samples : int
        ``SIDD`` messages in ``[start, stop]``.
    rate_hz : float
        Median ``SIDD`` rate [Hz].
    magnitude, f_start_hz, f_stop_hz, t_fade_in, t_const_freq, t_record, t_fade_out : float
        The chirp settings from ``SIDS`` (NaN without it); times [s], frequencies [Hz].
    """

    index: int
    axis: int
    axis_name: str
    start: float
    stop: float
    samples: int
    rate_hz: float
    magnitude: float = float("nan")
    f_start_hz: float = float("nan")
    f_stop_hz: float = float("nan")
    t_fade_in: float = float("nan")
    t_const_freq: float = float("nan")
    t_record: float = float("nan")
    t_fade_out: float = float("nan")

    @property
    def duration(self) -> float:
        """``stop - start`` [s]."""
        return self.stop - self.start

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form (for JSON and record metadata)."""
        return asdict(self)


def ardupilot_chirp(
    time: np.ndarray,
    *,
    magnitude: float,
    f_start_hz: float,
    f_stop_hz: float,
    t_record: float,
    t_fade_in: float,
    t_fade_out: float,
    t_const_freq: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The chirp of a SystemID test from its ``SIDS`` settings, as ``SIDD`` logs it (``Targ`` and ``F``).

    The formula is :func:`minirotor.model.manoeuvres.ardupilot_chirp` (``AP_Math/chirp.cpp``); this
    form takes the settings under their ``SIDS`` names and also returns the frequency.

    Parameters
    ----------
    time : ndarray
        Waveform time [s] (ArduCopter starts it ``SYSTEM_ID_DELAY`` = 1 s after entering the mode).
    magnitude : float
        ``SID_MAGNITUDE`` (deg, deg/s or fraction, by axis).
    f_start_hz, f_stop_hz : float
        Start and stop frequency [Hz].
    t_record, t_fade_in, t_fade_out, t_const_freq : float
        Record length, fade-in, fade-out and constant-frequency dwell [s].

    Returns
    -------
    (waveform, omega)
        The waveform sample and its instantaneous frequency [rad/s].
    """
    band = dict(f_start_hz=f_start_hz, f_stop_hz=f_stop_hz, record=t_record, const_freq=t_const_freq)
    waveform = manoeuvres.ardupilot_chirp(time, magnitude=magnitude, fade_in=t_fade_in, fade_out=t_fade_out, **band)
    return waveform, manoeuvres.ardupilot_chirp_frequency(time, **band)


def _as_log(path: str | Path | DataFlashLog) -> DataFlashLog:
    return path if isinstance(path, DataFlashLog) else open_dataflash(path)


def find_segments(
    path: str | Path | DataFlashLog, *, gap_factor: float = GAP_FACTOR
) -> tuple[SysIdSegment, ...]:
    """The SystemID tests in a DataFlash log (empty when it has no ``SIDD`` messages).

    A test is a run of ``SIDD`` messages without a step longer than ``gap_factor`` median steps,
    trimmed to the non-zero waveform samples; its settings come from the last ``SIDS`` logged before
    the run starts.
    """
    log = _as_log(path)
    if log.count("SIDD") < 2:
        return ()
    rows = log.message("SIDD")
    t = log.time("SIDD")
    if np.any(np.diff(t) <= 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise RecordError(
            f"{log.path}: SIDD time stamps do not increase at message {bad + 1} (t={t[bad + 1]!r} s)"
        )
    targ = rows["Targ"].astype(float)
    median = float(np.median(np.diff(t)))
    breaks = np.flatnonzero(np.diff(t) > gap_factor * median) + 1
    runs = np.split(np.arange(t.size), breaks)
    setups: list[tuple[float, Any]] = []
    if log.count("SIDS"):
        sids = log.message("SIDS")
        setups = list(zip(log.time("SIDS"), sids, strict=True))
    segments: list[SysIdSegment] = []
    previous_end = -np.inf
    for run in runs:
        run_start, run_end = t[run[0]], t[run[-1]]
        active = run[targ[run] != 0]
        # the SIDS written when this run's mode started: after the previous run, before this one
        setup = None
        for ts, s in setups:
            if previous_end < ts <= run_start + median:
                setup = s
        previous_end = run_end
        if active.size < 2:
            continue  # the mode was entered but no waveform was injected
        t0, t1 = float(t[active[0]]), float(t[active[-1]])
        seg_rate = native_rate(t[active])
        if setup is None:
            segments.append(SysIdSegment(len(segments), 0, "unknown", t0, t1, int(active.size), seg_rate))
            continue
        axis = int(setup["Ax"])
        segments.append(
            SysIdSegment(
                len(segments),
                axis,
                AXES[axis].name if axis in AXES else f"axis_{axis}",
                t0,
                t1,
                int(active.size),
                seg_rate,
                float(setup["Mag"]),
                float(setup["FSt"]),
                float(setup["FSp"]),
                float(setup["TFin"]),
                float(setup["TC"]),
                float(setup["TR"]),
                float(setup["TFout"]),
            )
        )
    return tuple(segments)


def read_sysid(
    path: str | Path | DataFlashLog,
    *,
    input: str | None = None,
    output: str | None = None,
    extra: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    fs: float | None = None,
    on_gap: OnGap | None = None,
    segments: Sequence[int] | None = None,
) -> tuple[FlightRecord, ...]:
    """One FlightRecord per SystemID test: plant input, response, and the injected chirp.

    Parameters
    ----------
    path : str, Path or DataFlashLog
        The DataFlash log.
    input : str, optional
        Field of the plant input (default by axis: ``RATE.ROut``/``POut``/``YOut``/``AOut``, named
        ``lat``/``lon``/``ped``/``col``).  Give ``"MSG.Field"`` or ``"name=MSG.Field"``.
    output : str, optional
        Field of the response (default ``SIDD.Gx``/``Gy``/``Gz``/``Az`` as ``p``/``q``/``r``/``az``;
        ``IMU.GyrX`` etc. also work).  Same syntax as ``input``.
    extra : Mapping[str, str], optional
        More signals, record name -> field spec.
    units : Mapping[str, str], optional
        Field spec -> unit for fields without unit metadata.
    fs : float, optional
        Base rate [Hz]; default the slowest of the chosen signals.
    on_gap : {"error", "fill"}, optional (default: minirotor.flight.resample.current_gap_policy)
        Gap policy inside a test (see :func:`minirotor.flight.resample.resample`).
    segments : Sequence[int], optional
        Indices of the tests to read (default all).

    Returns
    -------
    tuple[FlightRecord, ...]
        One record per test, named ``sysid<i>_<axis>``, with ``chirp`` (the ``SIDD.Targ`` waveform in
        SI by axis kind) and ``metadata["sysid"]`` holding the :class:`SysIdSegment` fields.

    Raises
    ------
    RecordError
        No SystemID test in the log, or a required field missing.
    """
    log = _as_log(path)
    found = find_segments(log)
    if not found:
        raise RecordError(
            f"{log.path}: no SystemID test in the log (no SIDD messages with a non-zero waveform)"
        )
    chosen = found if segments is None else tuple(found[i] for i in segments)
    units = dict(units or {})
    out = []
    for seg in chosen:
        axis = AXES.get(seg.axis)
        in_name, in_spec = _named(input, None if axis is None else (axis.input_name, axis.input), "input")
        out_name, out_spec = _named(
            output, None if axis is None else (axis.output_name, axis.output), "output"
        )
        specs = {in_name: in_spec, out_name: out_spec, **dict(extra or {})}
        raw = []
        for name, spec in specs.items():
            t, values, si, notes = log.field(spec, unit=units.get(spec))
            raw.append(RawSignal(name, t, values, si, spec, notes))
        if axis is not None:
            t = log.time("SIDD")
            targ, si = to_si(log.message("SIDD")["Targ"].astype(float), _TARG_UNIT[axis.kind])
            raw.append(RawSignal("chirp", t, targ, si, "SIDD.Targ", {"unit_from": f"SID_AXIS {seg.axis}"}))
        meta = {
            "source": log.path,
            "format": "ArduPilot DataFlash",
            "time_origin": "seconds since boot",
            "sysid": seg.to_dict(),
            "signals": specs,
        }
        out.append(
            resample(
                raw,
                fs=fs,
                start=seg.start,
                stop=seg.stop,
                on_gap=on_gap,
                metadata=meta,
                name=f"sysid{seg.index}_{seg.axis_name}",
            )
        )
    return tuple(out)


def _named(given: str | None, default: tuple[str, str] | None, role: str) -> tuple[str, str]:
    if given is None:
        if default is None:
            raise RecordError(f"the test has no SIDS message, so its axis is unknown; give the {role} field")
        return default
    if "=" in given:
        name, _, spec = given.partition("=")
        return name.strip(), spec.strip()
    return given.split(".")[-1], given
