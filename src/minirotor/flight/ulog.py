"""PX4 ULog (``.ulg``) logs: topics, units, attitude from quaternions, FlightRecords.

pyulog (an optional extra, ``pip install pyulog``) parses the file into one numpy array per topic
field.  ULog files carry no unit metadata, but PX4 names its fields in SI (``gyro_rad`` [rad/s],
``accelerometer_m_s2`` [m/s²]); :data:`PX4_UNITS` lists the units of the fields used in identification
and :func:`field_unit` applies PX4's suffix conventions (``_m_s2``, ``_rad_s``, ``_m_s``) to the rest.
Any other field needs its unit from the caller.

Time stamps are PX4's microseconds since boot: ``timestamp_sample`` when the topic has it (the sensor's
sample time), else ``timestamp``; the accelerometer of ``sensor_combined`` is at
``timestamp + accelerometer_timestamp_relative``.  Euler angles ``roll pitch yaw`` of a topic with a
quaternion ``q[0..3]`` (Hamilton, scalar first, body FRD to NED) are derived on request, the yaw
unwrapped.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Unpack

import numpy as np

from ..errors import DamagedLogWarning, LogFormatError, MissingDependencyError, RecordError
from ..units import to_si
from .record import FlightRecord
from .resample import find_gaps, native_rate
from .signals import read_signals
from .tail import filler_text, read_without_filler_tail

if TYPE_CHECKING:
    from .signals import Resampling

__all__ = [
    "ULogFile",
    "open_ulog",
    "read_ulog",
    "has_field",
    "field_unit",
    "quaternion_to_euler",
    "PX4_UNITS",
    "DEFAULT_SIGNALS",
]

PX4_UNITS: Mapping[str, Mapping[str, str]] = MappingProxyType(
    {
        "sensor_combined": {
            **{f"gyro_rad[{i}]": "rad/s" for i in range(3)},
            **{f"accelerometer_m_s2[{i}]": "m/s^2" for i in range(3)},
        },
        "sensor_gyro": {"x": "rad/s", "y": "rad/s", "z": "rad/s"},
        "sensor_accel": {"x": "m/s^2", "y": "m/s^2", "z": "m/s^2"},
        "vehicle_angular_velocity": {f"xyz[{i}]": "rad/s" for i in range(3)},
        "vehicle_attitude": {
            "rollspeed": "rad/s",
            "pitchspeed": "rad/s",
            "yawspeed": "rad/s",
            "roll": "rad",
            "pitch": "rad",
            "yaw": "rad",
        },
        "vehicle_rates_setpoint": {"roll": "rad/s", "pitch": "rad/s", "yaw": "rad/s", "thrust": "1"},
        "vehicle_attitude_setpoint": {
            "roll_body": "rad",
            "pitch_body": "rad",
            "yaw_body": "rad",
            "thrust": "1",
            "roll": "rad",
            "pitch": "rad",
            "yaw": "rad",
        },
        "actuator_controls_0": {f"control[{i}]": "1" for i in range(8)},
        "vehicle_torque_setpoint": {f"xyz[{i}]": "1" for i in range(3)},
        "actuator_motors": {f"control[{i}]": "1" for i in range(12)},
        "manual_control_setpoint": {
            "x": "1",
            "y": "1",
            "z": "1",
            "r": "1",
            "roll": "1",
            "pitch": "1",
            "yaw": "1",
            "throttle": "1",
        },
        "vehicle_local_position": {
            "x": "m",
            "y": "m",
            "z": "m",
            "vx": "m/s",
            "vy": "m/s",
            "vz": "m/s",
            "ax": "m/s^2",
            "ay": "m/s^2",
            "az": "m/s^2",
        },
    }
)
"""Units of PX4 fields (PX4 logs SI; ULog has no unit metadata)."""

_SUFFIX_UNITS = (
    ("_m_s2", "m/s^2"),
    ("_m_s_s", "m/s^2"),
    ("_rad_s", "rad/s"),
    ("_m_s", "m/s"),
    ("_rad", "rad"),
    ("_m", "m"),
)

DEFAULT_SIGNALS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "p": ("vehicle_angular_velocity.xyz[0]", "sensor_combined.gyro_rad[0]", "sensor_gyro.x"),
        "q": ("vehicle_angular_velocity.xyz[1]", "sensor_combined.gyro_rad[1]", "sensor_gyro.y"),
        "r": ("vehicle_angular_velocity.xyz[2]", "sensor_combined.gyro_rad[2]", "sensor_gyro.z"),
        "ax": ("sensor_combined.accelerometer_m_s2[0]", "sensor_accel.x"),
        "ay": ("sensor_combined.accelerometer_m_s2[1]", "sensor_accel.y"),
        "az": ("sensor_combined.accelerometer_m_s2[2]", "sensor_accel.z"),
        "phi": ("vehicle_attitude.roll",),
        "theta": ("vehicle_attitude.pitch",),
        "psi": ("vehicle_attitude.yaw",),
        "lat": ("actuator_controls_0.control[0]", "vehicle_torque_setpoint.xyz[0]"),
        "lon": ("actuator_controls_0.control[1]", "vehicle_torque_setpoint.xyz[1]"),
        "ped": ("actuator_controls_0.control[2]", "vehicle_torque_setpoint.xyz[2]"),
        "col": ("actuator_controls_0.control[3]",),
    }
)
"""Canonical name -> candidate fields, used when no ``signals`` are given (the first present wins).

PX4's ``actuator_controls_0`` (up to v1.13) holds the normalised roll, pitch, yaw and thrust commands:
roll/pitch/yaw in -1..1 (fraction of full deflection), thrust 0..1; from v1.14 the roll/pitch/yaw
commands are ``vehicle_torque_setpoint.xyz`` (same range) and the thrust is
``vehicle_thrust_setpoint.xyz[2]`` (negative up, so not taken as ``col`` by default).
``actuator_motors`` holds one command per motor: turning those back into ``lat lon ped col`` needs
the mixer geometry, so they are never a default input (name them with ``signals=`` if wanted).
"""

_EULER = ("roll", "pitch", "yaw")


def _pyulog() -> Any:
    try:
        import pyulog
    except ImportError:
        raise MissingDependencyError(
            "reading PX4 ULog files needs pyulog: pip install pyulog (or pip install 'minirotor[logs]')"
        ) from None
    return pyulog


def field_unit(topic: str, name: str) -> str | None:
    """The unit of a PX4 field from :data:`PX4_UNITS` or PX4's name suffixes, ``None`` if unknown."""
    known = PX4_UNITS.get(topic, {})
    if name in known:
        return known[name]
    base = name.split("[", 1)[0]
    for suffix, unit in _SUFFIX_UNITS:
        if base.endswith(suffix):
            return unit
    return None


def quaternion_to_euler(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch, yaw [rad] (3-2-1 Euler) of unit quaternions ``q`` of shape (4, n), scalar first."""
    w, x, y, z = np.asarray(q, dtype=float)
    norm = np.sqrt(w * w + x * x + y * y + z * z)
    if np.any(~np.isfinite(norm)) or np.any(norm == 0):
        bad = int(np.flatnonzero(~np.isfinite(norm) | (norm == 0))[0])
        raise RecordError(f"quaternion {bad} is not a rotation (norm {norm[bad]!r})")
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


@dataclass(frozen=True, slots=True)
class ULogFile:
    """A parsed ULog: topics (``"name"`` or ``"name:instance"``) to field arrays, plus header info."""

    path: str
    topics: Mapping[str, Mapping[str, np.ndarray]] = field(repr=False)
    info: Mapping[str, Any]
    parameters: Mapping[str, float]
    dropouts: tuple[tuple[float, float], ...]
    start: float
    stop: float
    parser_notes: tuple[str, ...] = ()

    def _topic(self, topic: str) -> Mapping[str, np.ndarray]:
        try:
            return self.topics[topic]
        except KeyError:
            raise RecordError(
                f"{self.path}: no topic {topic!r} in the log; it has {sorted(self.topics)}"
            ) from None

    @property
    def contents(self) -> tuple[str, ...]:
        """The topics of the log, sorted."""
        return tuple(sorted(self.topics))

    def record_metadata(self) -> dict[str, Any]:
        """What a FlightRecord read from this log says about its origin."""
        return {"format": "PX4 ULog", "time_origin": "seconds since boot", "dropouts": list(self.dropouts)}

    def time(self, topic: str) -> np.ndarray:
        """Sample times of a topic [s since boot]: ``timestamp_sample`` if logged, else ``timestamp``."""
        data = self._topic(topic)
        key = "timestamp_sample" if "timestamp_sample" in data else "timestamp"
        return data[key].astype(float) * 1e-6

    def field(
        self, spec: str, *, unit: str | None = None
    ) -> tuple[np.ndarray, np.ndarray, str, dict[str, Any]]:
        """Time [s], values in SI, SI unit and notes of ``"topic.field"`` / ``"topic:instance.field"``."""
        topic, column = parse_field_spec(spec)
        data = self._topic(topic)
        base = topic.split(":", 1)[0]
        notes: dict[str, Any] = {}
        t = self.time(topic)
        if column in _EULER and column not in data and all(f"q[{i}]" in data for i in range(4)):
            angles = dict(
                zip(_EULER, quaternion_to_euler(np.stack([data[f"q[{i}]"] for i in range(4)])), strict=True)
            )
            values = angles[column]
            notes["derived"] = f"{column} from quaternion {base}.q[0..3] (3-2-1 Euler)"
            logged_unit: str | None = "rad"
        else:
            if column not in data:
                raise RecordError(
                    f"{self.path}: topic {topic!r} has no field {column!r}; it has {sorted(data)}"
                )
            values = data[column].astype(float)
            logged_unit = field_unit(base, column)
            if base == "sensor_combined" and column.startswith("accelerometer_m_s2"):
                rel = data["accelerometer_timestamp_relative"].astype(np.int64)
                if np.any(rel == np.iinfo(np.int32).max):
                    raise RecordError(
                        f"{self.path}: sensor_combined accelerometer time stamps are marked invalid"
                    )
                t = (data["timestamp"].astype(np.int64) + rel).astype(float) * 1e-6
                notes["time"] = "timestamp + accelerometer_timestamp_relative"
        if unit is None:
            if logged_unit is None:
                raise RecordError(
                    f"{self.path}: the unit of {spec!r} is unknown (ULog logs carry none and PX4's "
                    f"names do not say); give it explicitly, e.g. units={{'{spec}': 'rad/s'}}"
                )
            unit = logged_unit
            notes["unit_from"] = "PX4 field convention"
            notes["log_unit"] = logged_unit
        else:
            notes["unit_from"] = f"given: {unit}"
        values, si = to_si(values, unit)
        if column in ("yaw", "yaw_body") and si == "rad":
            values = np.unwrap(values)
            notes["unwrapped"] = True
        return t, values, si, notes


def parse_field_spec(spec: str) -> tuple[str, str]:
    """Split ``"topic.field"`` or ``"topic:1.field"`` into (topic key, field)."""
    if not isinstance(spec, str) or "." not in spec:
        raise RecordError(f"field spec {spec!r}: expected 'topic.field' or 'topic:instance.field'")
    topic, column = spec.split(".", 1)
    if topic.endswith(":0"):
        topic = topic[:-2]
    name, _, inst = topic.partition(":")
    if not name or not column or (inst and not inst.isdigit()):
        raise RecordError(f"field spec {spec!r}: expected 'topic.field' or 'topic:instance.field'")
    return topic, column


ZERO_TAIL_KEPT = 4096
"""Zero bytes after the last non-zero byte still given to pyulog (the last message may end in zeros)."""


ULOG_MAGIC = b"ULog\x01\x12\x35"
"""The first 7 bytes of every ULog file (then the version byte)."""


def open_ulog(path: str | Path, *, topics: list[str] | None = None) -> ULogFile:
    """Parse a ULog file (optionally only some topics).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    LogFormatError
        If the file is empty, not a ULog, or too damaged to hold any data.
    MissingDependencyError
        If pyulog is not installed.
    """
    path = Path(path)
    pyulog = _pyulog()
    if path.stat().st_size == 0:  # FileNotFoundError propagates
        raise LogFormatError(f"{path}: the file is empty (0 bytes); expected a PX4 ULog file")
    raw, zero_tail, filler, filler_start = read_without_filler_tail(path, ULOG_MAGIC, "a PX4 ULog file",
                                                                   "b'ULog\\x01\\x125'", keep=ZERO_TAIL_KEPT)
    damage: list[str] = []
    second = raw.find(ULOG_MAGIC, len(ULOG_MAGIC))
    if second > 0:  # two logs written one after the other (a logger that appends): read the first only
        damage.append(f"a second ULog starts at offset {second} (two logs concatenated); only the first "
                      f"{second} bytes are read: split the file to read the second")
        raw = raw[:second]
    notes = io.StringIO()
    try:
        with contextlib.redirect_stdout(notes), contextlib.redirect_stderr(notes):
            ulog = pyulog.ULog(io.BytesIO(raw), topics)
            if zero_tail and getattr(ulog, "file_corruption", False) and second < 0:
                # the filler bytes kept after the last message read as corrupt headers: without them,
                # is the log clean?  (then only a last message ending in filler-valued fields is cut)
                trimmed = pyulog.ULog(io.BytesIO(raw[:filler_start]), topics)
                if not getattr(trimmed, "file_corruption", False):
                    ulog = trimmed
    except Exception as exc:  # pyulog raises ULogException, struct.error, IndexError... on damage
        raise LogFormatError(f"{path}: not a readable ULog file ({type(exc).__name__}: {exc})") from exc
    del raw
    if getattr(ulog, "file_corruption", False):  # a size or type field out of range: pyulog resynchronised
        n = sum(len(d.data.get("timestamp", ())) for d in ulog.data_list)
        damage.append(f"corrupt messages (a size or type field out of range) were skipped "
                      f"where pyulog lost and found the message stream again; read {n} data samples of "
                      f"{len(ulog.data_list)} topics around them: the data there are missing")
    for message in damage:
        warnings.warn(f"{path}: {message}", DamagedLogWarning, stacklevel=2)
    tail_note: tuple[str, ...] = tuple(f"{path}: {m}" for m in damage)
    if zero_tail:
        message = (f"{path}: the log ends in {zero_tail} {filler_text(filler)} (as after a power loss); skipped "
                   "without reading them")
        tail_note = (*tail_note, message)
        warnings.warn(message, DamagedLogWarning, stacklevel=2)
    data: dict[str, dict[str, np.ndarray]] = {}
    for d in ulog.data_list:
        key = d.name if d.multi_id == 0 else f"{d.name}:{d.multi_id}"
        if "timestamp" in d.data and len(d.data["timestamp"]):
            data[key] = {k: np.asarray(v) for k, v in d.data.items()}
    if not data:
        raise LogFormatError(f"{path}: the ULog file holds no data messages (damaged or truncated)")
    params = {}
    for k, v in ulog.initial_parameters.items():
        with contextlib.suppress(TypeError, ValueError):
            params[str(k)] = float(v)
    dropouts = tuple((d.timestamp * 1e-6, d.duration * 1e-3) for d in ulog.dropouts)
    lines = (*dict.fromkeys(line for line in notes.getvalue().splitlines() if line.strip()), *tail_note)
    return ULogFile(
        str(path),
        MappingProxyType(data),
        MappingProxyType(dict(ulog.msg_info_dict)),
        MappingProxyType(params),
        dropouts,
        ulog.start_timestamp * 1e-6,
        ulog.last_timestamp * 1e-6,
        lines,
    )


def read_ulog(
    path: str | Path | ULogFile,
    signals: Mapping[str, str] | None = None,
    *,
    units: Mapping[str, str] | None = None,
    **resampling: Unpack[Resampling],
) -> FlightRecord:
    """Read a PX4 ULog into a FlightRecord in SI on a uniform time base.

    Parameters
    ----------
    path : str, Path or ULogFile
        The ``.ulg`` file (or an already opened one).
    signals : Mapping[str, str], optional
        Record name -> field spec (``{"p": "sensor_combined.gyro_rad[0]", "phi": "vehicle_attitude.roll"}``).
        Default: every entry of :data:`DEFAULT_SIGNALS` whose field is in the log.
    units : Mapping[str, str], optional
        Field spec -> unit, for fields PX4's conventions do not cover.
    **resampling
        ``fs``, ``start``, ``stop``, ``on_gap``, ``gap_factor`` (:class:`~minirotor.flight.signals.Resampling`):
        base rate [Hz], time window [s since boot], gap policy.

    Raises
    ------
    LogFormatError
        The file is not a readable ULog.
    RecordError
        A requested field is missing or has no known unit, or its time stamps are bad.
    """

    log = path if isinstance(path, ULogFile) else open_ulog(path)
    return read_signals(log, signals, DEFAULT_SIGNALS, lambda spec: has_field(log, spec), units=units, **resampling)


def has_field(log: ULogFile, spec: str) -> bool:
    """Whether ``"topic.field"`` is in the log with at least two samples (Euler angles from ``q`` count)."""
    topic, column = parse_field_spec(spec)
    data = log.topics.get(topic)
    if data is None or len(data["timestamp"]) < 2:
        return False
    return column in data or (column in _EULER and all(f"q[{i}]" in data for i in range(4)))


def topic_table(log: ULogFile) -> list[dict[str, Any]]:
    """Per topic: count, median rate [Hz], first/last time [s], number of gaps, fields."""
    rows = []
    for key, data in log.topics.items():
        t = log.time(key)
        entry: dict[str, Any] = {
            "name": key,
            "count": int(t.size),
            "fields": [k for k in data if k != "timestamp"],
            "units": [field_unit(key.split(":")[0], k) or "?" for k in data if k != "timestamp"],
            "rate_hz": float("nan"),
            "start": float(t[0]),
            "stop": float(t[-1]),
            "gaps": 0,
        }
        step = np.diff(t)
        if t.size >= 3 and np.all(step > 0):
            entry["rate_hz"] = native_rate(t)
            entry["gaps"] = len(find_gaps(t, name=key))
        elif t.size >= 3:
            entry["repeated_timestamps"] = int((step == 0).sum())
        rows.append(entry)
    return rows
