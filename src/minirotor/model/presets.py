"""Vehicle presets: a structure, a parameter set and physical data, stored as editable TOML.

Built-in presets live in ``minirotor/model/presets/*.toml``; :func:`load_preset` takes a built-in
name (``"r50-hover"``, ``"xcell-hover"``) or the path of a user's file in the same format::

    [preset]
    name = "r50-hover"
    title = "Yamaha R-50, hover"
    notes = "..."
    # parameters_from = "r50-hover"   # start from another preset's parameters and physical data:
    #                                 # [parameters] entries then override (a partial table changes only
    #                                 # the fields it names) and parameters the structure no longer
    #                                 # uses are not taken (the notes list them)

    [structure]            # a built-in base, changed without code ...
    base = "hover"
    remove = ["F[p,w]"]
    add = ["F[u,v] = Xv"]
    # ... or from scratch: states = [...], inputs = [...], outputs = [...], entries = ["F[p,b] = Lb", ...]
    # keep_states / keep_inputs / keep_outputs cut a base down (e.g. a roll-only model)

    [parameters]
    Lb = { value = 166.0, unit = "1/s^2", free = true, lower = 0.0, source = "seed Table 1" }
    tau_f_lon = { value = 0.046, unit = "s", tie = "tau_f" }

    [physical]
    Ixx = { value = 5.98, unit = "kg*m^2", source = "seed Table 2" }

Every parameter the structure uses needs a value, and every value must be used by the structure.
"""

from __future__ import annotations

import contextvars
import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import tomli_w

from .._files import write_text
from .._toml import read_toml
from ..errors import ModelError, NameShadowWarning, ParameterError
from ._schema import check_bounds_and_ties, check_preset_types
from .hover import hover_structure
from .linear import LinearModel
from .parameters import Parameter, ParameterSet
from .structure import ModelStructure

__all__ = ["PhysicalQuantity", "Preset", "load_preset", "list_presets", "BASE_STRUCTURES"]

BASE_STRUCTURES = {"hover": hover_structure}
"""Built-in structures a preset's ``[structure] base`` may name."""

_PARAMETER_KEYS = {"value", "unit", "free", "lower", "upper", "tie", "source", "note"}
_HEAD_KEYS = {"name", "title", "notes", "parameters_from", "caveats"}


@dataclass(frozen=True, slots=True)
class PhysicalQuantity:
    """A measured or published physical value (not a model parameter), with its unit and source."""

    value: float
    unit: str
    source: str = ""


@dataclass(frozen=True, slots=True)
class Preset:
    """A named vehicle model: structure, parameters, physical data and notes."""

    name: str
    title: str
    structure: ModelStructure
    parameters: ParameterSet
    physical: Mapping[str, PhysicalQuantity] = field(default_factory=dict)
    notes: str = ""
    structure_table: Mapping[str, Any] = field(default_factory=dict, repr=False)
    caveats: tuple[str, ...] = ()
    """Predictions from this preset's physical data that its source says do not match the flown vehicle
    (printed by ``minirotor physics`` and the reports beside the numbers they concern)."""

    def __post_init__(self) -> None:
        used = set(self.structure.parameter_names)
        given = set(self.parameters)
        missing = [p for p in self.structure.parameter_names if p not in given]
        if missing:
            raise ParameterError(f"preset {self.name!r}: the structure uses parameters with no value: {missing}")
        unused = [p for p in self.parameters if p not in used and not self.parameters.tied_to(p)]
        if unused:
            raise ParameterError(
                f"preset {self.name!r}: unknown parameters {unused} (not used by the structure; its parameters "
                f"are {sorted(used)})"
            )
        object.__setattr__(self, "physical", MappingProxyType(dict(self.physical)))
        if not self.structure_table:
            object.__setattr__(self, "structure_table", MappingProxyType(self.structure.to_dict()))

    def model(self) -> LinearModel:
        """The LinearModel of this preset."""
        return LinearModel.from_parameters(self.structure, self.parameters, name=self.name)

    def with_parameters(self, parameters: ParameterSet, *, name: str | None = None, notes: str | None = None,
                        structure: ModelStructure | None = None) -> Preset:
        """Return the preset with another parameter set (e.g. identified values), and ``structure`` when
        that changed too: the structure table then stays this preset's, with the actuators the new
        structure adds (the servo lag ``identify`` may keep), or is the new structure's own."""
        new = self.structure if structure is None else structure
        table: Mapping[str, Any] = self.structure_table
        if new != self.structure:
            added = {u: a for u, a in new.actuators.items() if u not in self.structure.actuators}
            if added and self.structure.with_actuators(added) == new:
                specs = {**dict(table.get("actuators", {})), **{u: a.to_spec() for u, a in added.items()}}
                table = {**table, "actuators": specs}
            else:
                table = new.to_dict()
        return Preset(name or self.name, self.title, new, parameters, self.physical,
                      self.notes if notes is None else notes, table, self.caveats)

    # ---------------------------------------------------------------------------------------- TOML
    @classmethod
    def from_file(cls, path: str | Path) -> Preset:
        """Read a preset TOML file."""
        data = read_toml(path, what="model file", expected="a preset TOML file", error=ModelError)
        return cls.from_dict(data, origin=str(path))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, origin: str = "") -> Preset:
        """Build a preset from the parsed TOML tables."""
        where = f" in {origin!r}" if origin else ""
        unknown = sorted(set(data) - {"preset", "structure", "parameters", "physical"})
        if unknown:
            raise ModelError(f"unknown tables {unknown}{where}; expected preset, structure, parameters, physical")
        check_preset_types(data, where)
        head = dict(data.get("preset", {}))
        bad_head = sorted(set(head) - _HEAD_KEYS)
        if bad_head:
            raise ModelError(f"unknown keys {bad_head} in [preset]{where}; known: {sorted(_HEAD_KEYS)}")
        table = dict(data.get("structure", {"base": "hover"}))
        base_name = table.get("base")
        base = None
        if base_name is not None:
            if base_name not in BASE_STRUCTURES:
                raise ModelError(f"unknown base structure {base_name!r}{where}; built-in: {sorted(BASE_STRUCTURES)}")
            base = BASE_STRUCTURES[base_name]()
        structure = ModelStructure.from_dict(table, base=base)
        inherited: dict[str, Parameter] = {}
        physical: dict[str, PhysicalQuantity] = {}
        notes = str(head.get("notes", ""))
        caveats = head.get("caveats", [])
        if not isinstance(caveats, list) or not all(isinstance(c, str) for c in caveats):
            raise ModelError(f"[preset] caveats{where} = {caveats!r}; expected a list of strings")
        parent_name = head.get("parameters_from")
        if parent_name is not None:
            parent = _load_parent(str(parent_name), origin)
            used = set(structure.parameter_names)
            inherited = {k: p for k, p in parent.parameters.items() if k in used}
            physical = dict(parent.physical)
            caveats = [*parent.caveats, *caveats]
            dropped = [k for k in parent.parameters if k not in used]
            notes = (notes + "\n" if notes else "") + (
                f"Parameters and physical data from preset {parent.name!r}"
                + (f"; not used by this structure, so not taken: {', '.join(dropped)}." if dropped else ".")
            )
        explicit = dict(data.get("parameters", {}))
        params = dict(inherited)
        for pname, spec in explicit.items():
            if not isinstance(spec, Mapping):
                spec = {"value": spec}
            bad = sorted(set(spec) - _PARAMETER_KEYS)
            if bad:
                raise ParameterError(
                    f"parameter {pname!r}{where} has unknown keys {bad}; known: {sorted(_PARAMETER_KEYS)}"
                )
            free = spec.get("free", True)
            if not isinstance(free, bool):
                raise ParameterError(f"parameter {pname!r}{where}: free = {free!r}; expected true or false")
            if pname in inherited:  # a partial table changes only the fields it names
                params[pname] = replace(inherited[pname], **spec)  # Parameter checks the numbers
                continue
            if "value" not in spec:
                raise ParameterError(f"parameter {pname!r}{where} has no value")
            params[pname] = Parameter(
                pname, spec["value"], spec.get("unit", "1"), free,
                spec.get("lower", -math.inf), spec.get("upper", math.inf),
                spec.get("tie"), spec.get("source", ""), spec.get("note", ""),
            )
        for qname, spec in dict(data.get("physical", {})).items():
            if not isinstance(spec, Mapping) or "value" not in spec:
                raise ModelError(f"physical quantity {qname!r}{where} needs a table with a value")
            physical[qname] = PhysicalQuantity(float(spec["value"]), str(spec.get("unit", "1")),
                                               str(spec.get("source", "")))
        parameter_set = ParameterSet(params.values())
        check_bounds_and_ties(parameter_set, where)
        return cls(str(head.get("name", Path(origin).stem if origin else "model")), str(head.get("title", "")),
                   structure, parameter_set, physical, notes, table, tuple(caveats))

    def to_toml(self) -> str:
        """The preset as TOML text (readable by :meth:`from_file`)."""
        lines = ["[preset]", f"name = {_str(self.name)}", f"title = {_str(self.title)}"]
        if self.notes:
            lines.append(f"notes = {_str(self.notes)}")
        if self.caveats:
            lines.append("caveats = [" + ", ".join(_str(c) for c in self.caveats) + "]")
        lines += ["", "[structure]"]
        for key, value in self.structure_table.items():
            lines.append(f"{_key(key)} = {_value(value)}")
        lines += ["", "[parameters]"]
        for _, p in self.parameters.items():
            items = [f"value = {_num(p.value)}", f"unit = {_str(p.unit)}"]
            if not p.free:
                items.append("free = false")
            if p.lower != -math.inf:
                items.append(f"lower = {_num(p.lower)}")
            if p.upper != math.inf:
                items.append(f"upper = {_num(p.upper)}")
            if p.tie:
                items.append(f"tie = {_str(p.tie)}")
            if p.source:
                items.append(f"source = {_str(p.source)}")
            if p.note:
                items.append(f"note = {_str(p.note)}")
            lines.append(f"{_key(p.name)} = {{ {', '.join(items)} }}")
        if self.physical:
            lines += ["", "[physical]"]
            for qname, q in self.physical.items():
                fields = f"value = {_num(q.value)}, unit = {_str(q.unit)}, source = {_str(q.source)}"
                lines.append(f"{_key(qname)} = {{ {fields} }}")
        return "\n".join(lines) + "\n"

    def write(self, path: str | Path) -> Path:
        """Write :meth:`to_toml` to ``path`` (suffix ``.toml``; any other raises :class:`ModelError`)."""
        path = Path(path)
        if path.suffix.lower() != ".toml":
            raise ModelError(f"cannot write a preset to {str(path)!r}: suffix {path.suffix!r}; expected .toml")

        return write_text(path, self.to_toml())


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _scalar(v: Any) -> str:
    """One TOML scalar written by ``tomli_w`` (strings escaped, control characters as ``\\uXXXX``)."""

    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float) and not isinstance(v, bool):
        v = float(v) if isinstance(v, float) else int(v)
    return tomli_w.dumps({"v": v}).removeprefix("v = ").rstrip("\n")


def _key(k: str) -> str:
    """A TOML key: bare when it is ASCII letters, digits, ``_`` and ``-``; else a quoted string."""
    return k if _BARE_KEY.fullmatch(k) else _scalar(str(k))


def _str(s: str) -> str:
    return _scalar(str(s))


def _num(x: float) -> str:
    return _scalar(float(x))


def _value(v: Any) -> str:
    if isinstance(v, str | bool | int | float):
        return _scalar(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(str(k))} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise ModelError(f"cannot write {v!r} of type {type(v).__name__} to TOML")


_CHAIN: contextvars.ContextVar[tuple[str, ...]] = contextvars.ContextVar("minirotor_preset_chain", default=())


def _load_parent(name: str, origin: str) -> Preset:
    """The ``parameters_from`` preset of ``origin``; a cycle (or a file naming itself) is an error."""
    target = _relative_to(name, origin)
    key = _identity(target)
    chain = _CHAIN.get() or ((_identity(origin),) if origin else ())
    if key in chain:
        names = " -> ".join([*chain, key])
        raise ModelError(f"parameters_from of {origin!r} names {name!r}, which leads back to itself: {names}; "
                         "expected a chain of presets that ends")
    token = _CHAIN.set((*chain, key))
    try:
        return load_preset(target)
    finally:
        _CHAIN.reset(token)


def _identity(name: str) -> str:
    """A preset's identity in a ``parameters_from`` chain: a file's resolved path, or a built-in name."""
    path = Path(name)
    return str(path.resolve()) if path.suffix == ".toml" or path.exists() else name


def _relative_to(name: str, origin: str) -> str:
    """A ``parameters_from`` path is relative to the file that names it; a built-in name stays as it is."""
    if origin and (name.endswith(".toml") or "/" in name):
        candidate = Path(origin).parent / name
        if candidate.exists():
            return str(candidate)
    return name


def _preset_dir() -> Path:
    return Path(str(resources.files("minirotor.model") / "presets"))


def list_presets() -> tuple[str, ...]:
    """Names of the built-in presets."""
    return tuple(sorted(p.stem for p in _preset_dir().glob("*.toml")))


def load_preset(name_or_path: str | Path) -> Preset:
    """Load a built-in preset by name, or a preset file by path.

    Raises
    ------
    ModelError
        For an unknown name that is not a file either.
    """
    path = Path(name_or_path)
    builtin = _preset_dir() / f"{name_or_path}.toml"
    bare = path.suffix != ".toml" and path.name == str(name_or_path) and builtin.exists()
    if bare:  # a built-in name is the built-in: a file of that name never replaces it silently
        if path.exists():
            warnings.warn(f"{str(name_or_path)!r} is the built-in preset; the file {str(name_or_path)!r} in this "
                          f"folder is not read (give ./{name_or_path} to read it)", NameShadowWarning, stacklevel=2)
        return Preset.from_file(builtin)
    if path.suffix == ".toml" or path.exists():
        return Preset.from_file(path)
    raise ModelError(f"no preset or model file {str(name_or_path)!r}; built-in presets: {list(list_presets())}")
