"""Vehicle physical data: editable TOML files, every value with its source.

The six vehicles of seed Tables 5 and 6 ship in ``minirotor/scaling/vehicles/*.toml``; a user adds a
vehicle by writing a file in the same format and passing its path wherever a name is accepted.

File format (one table per quantity; ``value`` and ``source`` required, ``unit`` defaults to the SI unit
below, any unit of :mod:`minirotor.units` is converted, ``derived = true`` marks a value backed out of
other numbers rather than measured or published)::

    name = "R-50"
    title = "Yamaha R-50, empty weight"
    preset = "r50-hover"       # optional: the model preset of this vehicle

    [weight]
    value = 431.0
    unit = "N"
    source = "seed Table 5"

    [blade_area]
    value = 0.3364
    unit = "m^2"
    derived = true
    source = "T_max/W 1.75 (Table 5) with (c_T/sigma)_max 0.1 through Eq. 27"

    [printed]            # optional: the seed's printed computed values, for comparison only
    froude_number = 1230

Required quantities: ``weight`` [N], ``radius`` [m], ``rotor_speed`` [rad/s]. Optional:
``blade_count`` [-], ``chord`` [m], ``blade_area`` [m^2], ``blade_loading_max`` (c_T/σ)_max [-],
``heave_acceleration_max`` a_z,max [m/s^2], ``collective_max`` Θ_0 [rad].
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

from .._toml import read_toml
from ..errors import MissingQuantityError, ScalingError
from ..model import load_preset
from ..units import to_si
from .laws import ScalingLaw
from .laws import law as _law

__all__ = ["Quantity", "Vehicle", "load_vehicle", "vehicle_names", "scale_vehicle", "QUANTITY_UNITS"]

QUANTITY_UNITS: MappingProxyType[str, str] = MappingProxyType(
    {
        "weight": "N",
        "radius": "m",
        "rotor_speed": "rad/s",
        "blade_count": "1",
        "chord": "m",
        "blade_area": "m^2",
        "blade_loading_max": "1",
        "heave_acceleration_max": "m/s^2",
        "collective_max": "rad",
    }
)
"""SI unit of every vehicle quantity a file may give."""

_REQUIRED = ("weight", "radius", "rotor_speed")
_AREA_UNITS = {"m^2": 1.0, "m2": 1.0, "ft^2": 0.3048**2, "ft2": 0.3048**2}


@dataclass(frozen=True, slots=True)
class Quantity:
    """One physical value with its SI unit and provenance.

    Attributes
    ----------
    value : float
        Value in SI units (see :data:`QUANTITY_UNITS`).
    unit : str
        SI unit string.
    source : str
        Where the value comes from (a table, equation, document).
    derived : bool
        True when the value was backed out of other numbers (e.g. from the seed's own tables).
    note : str
        Anything else a reader should know.
    """

    value: float
    unit: str
    source: str
    derived: bool = False
    note: str = ""


@dataclass(frozen=True, slots=True)
class Vehicle:
    """Physical data of one helicopter (seed Table 5, plus rotor blade data).

    Attributes
    ----------
    name, title : str
        Short name (``"R-50"``) and description.
    quantities : Mapping[str, Quantity]
        Every value given, by quantity name (keys of :data:`QUANTITY_UNITS`), with its source.
    printed : Mapping[str, float]
        The seed's printed computed characteristics (Tables 5, 6) where the vehicle is one of the
        seed's; empty otherwise. For comparison only: nothing is computed from them.
    printed_notes : Mapping[str, str]
        Why a printed value cannot be reproduced from the seed's inputs (``[printed.notes]``).
    notes : str
        Free text.
    preset : str
        Name of the model preset of this vehicle (``minirotor.model.load_preset``), or "".
    """

    name: str
    title: str
    quantities: MappingProxyType[str, Quantity]
    printed: MappingProxyType[str, float] = field(default_factory=lambda: MappingProxyType({}))
    notes: str = ""
    preset: str = ""
    printed_notes: MappingProxyType[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        for key in _REQUIRED:
            if key not in self.quantities:
                raise ScalingError(f"vehicle {self.name!r} lacks the required quantity {key!r}")
        for key, q in self.quantities.items():
            if key not in QUANTITY_UNITS:
                raise ScalingError(f"vehicle {self.name!r}: unknown quantity {key!r}; "
                                 f"known: {', '.join(QUANTITY_UNITS)}")
            if not math.isfinite(q.value) or (q.value <= 0 and key != "collective_max"):
                raise ScalingError(f"vehicle {self.name!r}: {key} = {q.value!r} must be positive and finite")
        object.__setattr__(self, "quantities", MappingProxyType(dict(self.quantities)))
        object.__setattr__(self, "printed", MappingProxyType(dict(self.printed)))
        object.__setattr__(self, "printed_notes", MappingProxyType(dict(self.printed_notes)))

    def get(self, key: str) -> float | None:
        """Value of quantity ``key`` in SI units, or None when the file does not give it."""
        q = self.quantities.get(key)
        return None if q is None else q.value

    def __getitem__(self, key: str) -> float:
        try:
            return self.quantities[key].value
        except KeyError:
            raise MissingQuantityError(f"vehicle {self.name!r} does not give {key!r}") from None

    @property
    def weight(self) -> float:
        """Weight W [N]."""
        return self["weight"]

    @property
    def radius(self) -> float:
        """Main rotor radius R [m]."""
        return self["radius"]

    @property
    def rotor_speed(self) -> float:
        """Nominal main rotor speed Ω [rad/s]."""
        return self["rotor_speed"]

    @property
    def derived(self) -> tuple[str, ...]:
        """Names of the quantities that are derived rather than measured or published."""
        return tuple(k for k, q in self.quantities.items() if q.derived)

    @classmethod
    def from_file(cls, path: str | Path) -> Vehicle:
        """Read a vehicle from a TOML file (format in the module docstring)."""
        data = read_toml(path, what="vehicle file", expected="a vehicle TOML file", error=ScalingError)
        return cls.from_mapping(data, origin=str(path))

    @classmethod
    def from_mapping(cls, data: dict[str, Any], *, origin: str = "<mapping>") -> Vehicle:
        """Build a vehicle from the parsed content of a vehicle file."""
        if "name" not in data:
            raise ScalingError(f"{origin}: a vehicle file needs a 'name'")
        quantities: dict[str, Quantity] = {}
        for key, entry in data.items():
            if key in ("name", "title", "notes", "printed", "preset"):
                continue
            if key not in QUANTITY_UNITS:
                raise ScalingError(f"{origin}: unknown entry {key!r}; "
                                 f"known quantities: {', '.join(QUANTITY_UNITS)}")
            if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
                raise ScalingError(f"{origin}: [{key}] needs at least 'value' and 'source'")
            quantities[key] = Quantity(
                value=_to_si(entry["value"], entry.get("unit", QUANTITY_UNITS[key]), key, origin),
                unit=QUANTITY_UNITS[key],
                source=str(entry["source"]),
                derived=bool(entry.get("derived", False)),
                note=str(entry.get("note", "")),
            )
        printed_table = dict(data.get("printed", {}))
        printed_notes = {str(k): str(v) for k, v in printed_table.pop("notes", {}).items()}
        printed = {k: float(v) for k, v in printed_table.items() if k != "source"}
        return cls(str(data["name"]), str(data.get("title", data["name"])), MappingProxyType(quantities),
                   MappingProxyType(printed), str(data.get("notes", "")), str(data.get("preset", "")),
                   MappingProxyType(printed_notes))

    def to_toml(self) -> str:
        """The vehicle as a vehicle-file text (SI units), readable by :meth:`from_file`."""
        lines = [f"name = {_q(self.name)}", f"title = {_q(self.title)}"]
        if self.notes:
            lines.append(f"notes = {_q(self.notes)}")
        if self.preset:
            lines.append(f"preset = {_q(self.preset)}")
        for key, q in self.quantities.items():
            lines += ["", f"[{key}]", f"value = {q.value!r}", f"unit = {_q(q.unit)}",
                      f"source = {_q(q.source)}"]
            if q.derived:
                lines.append("derived = true")
            if q.note:
                lines.append(f"note = {_q(q.note)}")
        if self.printed:
            lines += ["", "[printed]"] + [f"{k} = {v!r}" for k, v in self.printed.items()]
        if self.printed_notes:
            lines += ["", "[printed.notes]"] + [f"{k} = {_q(v)}" for k, v in self.printed_notes.items()]
        return "\n".join(lines) + "\n"


def _q(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _to_si(value: object, unit: str, key: str, origin: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScalingError(f"{origin}: {key} value {value!r} is not a number")
    expected = QUANTITY_UNITS[key]
    unit = unit.strip()
    if unit == expected:
        return float(value)
    if expected == "m^2":
        if unit not in _AREA_UNITS:
            raise ScalingError(f"{origin}: {key} unit {unit!r}; expected one of {', '.join(_AREA_UNITS)}")
        return float(value) * _AREA_UNITS[unit]
    converted, si = to_si(float(value), unit)
    if si != expected:
        raise ScalingError(f"{origin}: {key} unit {unit!r} converts to {si!r}, expected {expected!r}")
    return float(converted)


def _data_dir() -> Path:
    return Path(str(resources.files("minirotor.scaling") / "vehicles"))


def vehicle_names() -> tuple[str, ...]:
    """Names of the vehicles that ship with minirotor (seed Tables 5 and 6 order)."""
    order = ("UH-1H", "R22", "R-50", "CMU R-50", "X-Cell", "MIT X-Cell")
    names = [Vehicle.from_file(p).name for p in sorted(_data_dir().glob("*.toml"))]
    return tuple(sorted(names, key=lambda n: (order.index(n) if n in order else len(order), n)))


def _key(name: str) -> str:
    """Case- and punctuation-insensitive lookup key: ``"CMU R-50"``, ``"cmu-r50"`` -> ``"cmur50"``."""
    return "".join(ch for ch in name.lower() if ch.isalnum())


def load_vehicle(name_or_path: str | Path) -> Vehicle:
    """Load a shipped vehicle by name or by model-preset name, or a vehicle file by path.

    Names match without regard to case and punctuation (``"cmu r-50"``, ``"MIT-X-Cell"``).  A model
    preset name (``"r50-hover"``) selects the vehicle linked to that preset whose weight is the preset's
    physical ``W`` (the airframe that was flight-tested: CMU R-50, MIT X-Cell).
    """
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.is_file():
        if not p.is_file():
            raise FileNotFoundError(f"vehicle file {str(p)!r} does not exist")
        return Vehicle.from_file(p)
    wanted = _key(str(name_or_path))
    shipped = [Vehicle.from_file(f) for f in sorted(_data_dir().glob("*.toml"))]
    stems = [f.stem for f in sorted(_data_dir().glob("*.toml"))]
    for v, stem in zip(shipped, stems, strict=True):
        if _key(v.name) == wanted or _key(stem) == wanted:
            return v
    linked = [v for v in shipped if v.preset and _key(v.preset) == wanted]
    if len(linked) > 1:
        physical = load_preset(linked[0].preset).physical
        if "W" in physical:
            linked = [v for v in linked if abs(v.weight - physical["W"].value) <= 1e-6 * physical["W"].value]
    if len(linked) == 1:
        return linked[0]
    raise ScalingError(f"unknown vehicle {str(name_or_path)!r}; shipped vehicles: {', '.join(vehicle_names())} "
                     "(or a model preset linked to one, or the path of a vehicle .toml file)")


# quantity -> Table 4 quantity whose law it follows
_FOLLOWS = {
    "weight": "weight",
    "radius": "length",
    "chord": "length",
    "rotor_speed": "frequency",
    "blade_area": "area",
}


def scale_vehicle(vehicle: Vehicle, scaling_law: ScalingLaw | str, scale: float) -> Vehicle:
    """The same design at scale ``N`` under a scaling law (Table 4).

    Lengths go as ``1/N``, weight as ``1/N^3``, rotor speed as ``N^k``; blade count, maximum blade
    loading and collective range are design properties and carry over unchanged.  A measured
    ``heave_acceleration_max`` is a flight-test result of the prototype and is not carried over (the
    scaled vehicle's thrust margin follows from Eq. 27 instead).

    Parameters
    ----------
    vehicle : Vehicle
        The prototype.
    scaling_law : ScalingLaw or str
        ``"froude"``, ``"mach"``, ``"rotor-speed"`` or any :class:`ScalingLaw`.
    scale : float
        N [-], ``R_m = R_p / N``.
    """
    lw = _law(scaling_law)
    n = float(scale)
    if not math.isfinite(n) or n <= 0:
        raise ScalingError(f"scale factor N must be positive and finite, got {scale!r}")
    where = f"{vehicle.name} scaled by the {lw.title or lw.name} law, N = {n:g}"
    out: dict[str, Quantity] = {}
    for key, q in vehicle.quantities.items():
        if key == "heave_acceleration_max":
            continue
        if key in _FOLLOWS:
            e = lw.exponent(_FOLLOWS[key])
            out[key] = dataclasses.replace(q, value=q.value * n**e, derived=True,
                                           source=f"{where} (x N^{e:g}); prototype: {q.source}")
        else:
            out[key] = q
    return Vehicle(f"{vehicle.name} {lw.name} N={n:g}", where, MappingProxyType(out), preset=vehicle.preset)
