"""Parameter files: reading the vehicle's current values, writing the designed ones (docs/control.md §8).

* ArduPilot ``.param``/``.parm``: one ``NAME,VALUE`` (Mission Planner) or ``NAME VALUE`` (MAVProxy) per
  line, ``#`` comments (pymavlink ``mavparm.MAVParmDict.load`` reads both); names at most 16 characters
  (libraries/AP_Param/AP_Param.h, ``AP_MAX_NAME_SIZE``).  Written as ``NAME,VALUE``, only the changed
  parameters, values with 7 significant digits of their float32 value.
* QGroundControl/PX4 ``.params``: tab-separated ``vehicle-id component-id NAME VALUE TYPE`` with
  ``#`` header lines (QGroundControl src/FactSystem/ParameterManager.cc ``writeParametersToStream``);
  TYPE 9 is MAV_PARAM_TYPE_REAL32, 6 INT32.
* Renames: ArduPilot's rate feed-forward ``ATC_RAT_*_VFF`` became ``ATC_RAT_*_FF`` (ardupilot PR #19965,
  released with 4.3); ``firmware_version`` below 4.3 writes ``VFF``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .._files import write_text
from ..errors import ArgumentError

__all__ = ["read_params", "write_ardupilot_params", "write_px4_params", "changed", "ARDUPILOT_AXIS", "PX4_AXIS",
           "NAME_MAX", "ardupilot_names", "px4_names", "version_tuple"]

NAME_MAX = 16
"""AP_MAX_NAME_SIZE: the longest parameter name (also MAVLink's param_id)."""
ARDUPILOT_AXIS = {"roll": "RLL", "pitch": "PIT", "yaw": "YAW"}
PX4_AXIS = {"roll": ("ROLLRATE", "RR", "ROLL"), "pitch": ("PITCHRATE", "PR", "PITCH"), "yaw": ("YAWRATE", "YR", "YAW")}


def version_tuple(version: str) -> tuple[int, int]:
    try:
        major, minor = (int(p) for p in version.split(".")[:2])
    except ValueError:
        raise ArgumentError(f"firmware version {version!r}; expected MAJOR.MINOR, e.g. 4.5") from None
    return major, minor


def read_params(path: str | Path) -> dict[str, float]:
    """Read an ArduPilot ``.param``/``.parm`` or a QGC ``.params`` file into ``{NAME: value}``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ArgumentError(f"{str(path)!r} is not a text parameter file (not UTF-8)") from None
    out: dict[str, float] = {}
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split("\t") if "\t" in line else line.replace(",", " ").split()
        fields = [f.strip() for f in fields if f.strip()]
        if len(fields) == 5:  # QGC: vehicle component name value type
            name, value = fields[2], fields[3]
        elif len(fields) == 2:
            name, value = fields
        else:
            raise ArgumentError(f"{str(path)!r} line {number}: {raw!r}; expected NAME,VALUE, NAME VALUE or the "
                                "five tab-separated columns of a QGroundControl .params file")
        try:
            v = float(value)
        except ValueError:
            raise ArgumentError(f"{str(path)!r} line {number}: value {value!r} of {name} is not a number") from None
        if not math.isfinite(v):
            raise ArgumentError(f"{str(path)!r} line {number}: value {value!r} of {name} is not finite")
        if len(name) > NAME_MAX:
            raise ArgumentError(f"{str(path)!r} line {number}: name {name!r} is longer than {NAME_MAX} characters")
        out[name] = v
    return out


def _f32(v: float) -> float:
    return float(np.float32(v))


def changed(designed: Mapping[str, float], current: Mapping[str, float] | None) -> dict[str, float]:
    """The designed values that differ from ``current`` at float32 (all of them when ``current`` is None)."""
    if current is None:
        return dict(designed)
    return {k: v for k, v in designed.items() if k not in current or _f32(current[k]) != _f32(v)}


def _value(v: float) -> str:
    return f"{_f32(v):.7g}"


def ardupilot_names(axis: str, version: str = "4.6") -> dict[str, str]:
    """Gain name -> parameter name of one axis (``FF`` as ``VFF`` before 4.3)."""
    a = ARDUPILOT_AXIS[axis]
    ff = "VFF" if version_tuple(version) < (4, 3) else "FF"
    names = {k: f"ATC_RAT_{a}_{k}" for k in ("P", "I", "D", "IMAX", "ILMI", "FLTT", "FLTE", "FLTD", "D_FF", "PDMX")}
    names["FF"] = f"ATC_RAT_{a}_{ff}"
    names["ANG_P"] = f"ATC_ANG_{a}_P"
    return names


def px4_names(axis: str) -> dict[str, str]:
    rate, short, att = PX4_AXIS[axis]
    return {"P": f"MC_{rate}_P", "I": f"MC_{rate}_I", "D": f"MC_{rate}_D", "FF": f"MC_{rate}_FF",
            "K": f"MC_{rate}_K", "INT_LIM": f"MC_{short}_INT_LIM", "ATT_P": f"MC_{att}_P"}


def _check_names(values: Mapping[str, float]) -> None:
    long = [k for k in values if len(k) > NAME_MAX]
    if long:
        raise ArgumentError(f"parameter names longer than {NAME_MAX} characters: {long}")


def write_ardupilot_params(path: str | Path, values: Mapping[str, float]) -> Path:
    """Write ``NAME,VALUE`` lines (Mission Planner form, read by pymavlink too), sorted by name."""
    _check_names(values)
    return write_text(path, "".join(f"{k},{_value(v)}\n" for k, v in sorted(values.items())))


def write_px4_params(path: str | Path, values: Mapping[str, float], *, vehicle_id: int = 1,
                     component_id: int = 1, header: str = "") -> Path:
    """Write a QGroundControl ``.params`` file: five tab-separated columns, type 9 (REAL32)."""
    _check_names(values)
    lines = [f"# Onboard parameters for Vehicle {vehicle_id}", "#", f"# {header or 'minirotor design'}", "#",
             "# Vehicle-Id Component-Id Name Value Type"]
    lines += [f"{vehicle_id}\t{component_id}\t{k}\t{_value(v)}\t9" for k, v in sorted(values.items())]
    return write_text(path, "\n".join(lines) + "\n")
