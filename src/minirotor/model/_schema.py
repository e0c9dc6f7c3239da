"""The TOML types of a preset file, checked before anything is built from them. (docs/bad-inputs.md rows 82-83)

TOML values are dynamically typed: a list where a string belongs (``name = ["x"]``), a string where a
table belongs (``preset = "abc"``), an array of tables (``[[parameters]]``) or ``states = "abc"`` (which
``tuple()`` would split into letters) would otherwise become a wrong model or an internal error.
:func:`check_preset_types` names the key, its value and the expected type, as a
:class:`~minirotor.errors.ModelError` (a :class:`~minirotor.errors.ParameterError` inside
``[parameters]``).  :func:`check_bounds_and_ties` checks what the built parameter set means: a free
parameter needs ``lower < upper``, and a tied parameter's bounds must hold the value it is tied to.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..errors import ModelError, ParameterError
from .parameters import ParameterSet

__all__ = ["check_preset_types", "check_bounds_and_ties"]

_STRING_KEYS = {"preset": ("name", "title", "notes", "parameters_from"),
                "structure": ("base", "name")}
_LIST_KEYS = ("states", "inputs", "outputs", "keep_states", "keep_inputs", "keep_outputs", "add", "remove",
              "entries")
_FROM_SCRATCH = ("states", "inputs", "entries")
_PARAMETER_TYPES: dict[str, tuple[type, ...]] = {"unit": (str,), "tie": (str,), "source": (str,), "note": (str,),
                                                 "free": (bool,)}
_PHYSICAL_TYPES: dict[str, tuple[type, ...]] = {"unit": (str,), "source": (str,)}
_MAY_BE_ZERO = frozenset({"k_beta", "h"})
"""Physical quantities that may be 0: the flapping spring of a teetering rotor, a hub at the centre of gravity."""


def _type_name(value: object) -> str:
    return {bool: "a boolean", str: "a string", list: "a list", dict: "a table", int: "an integer",
            float: "a number"}.get(type(value), type(value).__name__)


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def check_preset_types(data: Mapping[str, Any], where: str = "") -> None:
    """Raise naming the key when a value of a parsed preset file has the wrong TOML type.

    ``where`` is `` in 'file.toml'`` (or empty) for the messages.
    """
    for table in ("preset", "structure", "parameters", "physical"):
        value = data.get(table)
        if value is None or isinstance(value, Mapping):
            continue
        if isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            raise ModelError(f"[[{table}]]{where} is an array of tables; expected one [{table}] table"
                             + (" of NAME = { value = ... } entries" if table in ("parameters", "physical") else ""))
        raise ModelError(f"{table} = {value!r}{where} is {_type_name(value)}; expected a [{table}] table")
    for table, keys in _STRING_KEYS.items():
        for key in keys:
            value = dict(data.get(table, {})).get(key)
            if value is not None and not isinstance(value, str):
                raise ModelError(f"[{table}] {key} = {value!r}{where} is {_type_name(value)}; expected a string")
    structure = dict(data.get("structure", {}))
    for key in _LIST_KEYS:
        value = structure.get(key)
        if value is not None and (not isinstance(value, list) or not all(isinstance(v, str) for v in value)):
            raise ModelError(f"[structure] {key} = {value!r}{where}; expected a list of strings, e.g. "
                             + ('["F[p,v]"]' if key in ("add", "remove", "entries") else '["v", "p", "phi"]'))
    delays = structure.get("delays")
    if delays is not None and (not isinstance(delays, Mapping)
                               or not all(isinstance(v, str) for v in delays.values())):
        raise ModelError(f"[structure] delays = {delays!r}{where}; expected a table INPUT = \"PARAMETER\"")
    if "base" in structure:
        ignored = [k for k in _FROM_SCRATCH if k in structure]
        if ignored:
            raise ModelError(f"[structure] {', '.join(ignored)}{where} would be ignored with base = "
                             f"{structure['base']!r}: a base brings its own; keep_states, keep_inputs, add and "
                             "remove change it (or drop base to build from scratch)")
    for name, spec in dict(data.get("parameters", {})).items():
        if not isinstance(spec, Mapping):
            if not _number(spec):
                raise ParameterError(f"parameter {name!r}{where} = {spec!r} is {_type_name(spec)}; expected a number "
                                     "or a table { value = ..., unit = ... }")
            continue
        for key, types in _PARAMETER_TYPES.items():
            if key in spec and not isinstance(spec[key], types):
                raise ParameterError(f"parameter {name!r}{where}: {key} = {spec[key]!r} is {_type_name(spec[key])}; "
                                     f"expected {'true or false' if types == (bool,) else 'a string'}")
        for key in ("value", "lower", "upper"):
            if key in spec and not _number(spec[key]):
                raise ParameterError(f"parameter {name!r}{where}: {key} = {spec[key]!r} is "
                                     f"{_type_name(spec[key])}; expected a number")
    for name, spec in dict(data.get("physical", {})).items():
        if not isinstance(spec, Mapping):
            raise ModelError(f"physical quantity {name!r}{where} = {spec!r} is {_type_name(spec)}; expected a "
                             "table { value = ..., unit = ..., source = ... }")
        for key, types in _PHYSICAL_TYPES.items():
            if key in spec and not isinstance(spec[key], types):
                raise ModelError(f"physical quantity {name!r}{where}: {key} = {spec[key]!r} is "
                                 f"{_type_name(spec[key])}; expected a string")
        if "value" in spec and not _number(spec["value"]):
            raise ModelError(f"physical quantity {name!r}{where}: value = {spec['value']!r} is "
                             f"{_type_name(spec['value'])}; expected a number")
        if "value" in spec:
            value, zero_ok = spec["value"], name in _MAY_BE_ZERO
            if not (math.isfinite(value) and (value >= 0 if zero_ok else value > 0)):
                expected = "a non-negative" if zero_ok else "a positive"
                raise ModelError(f"physical quantity {name!r}{where}: value = {value!r}; expected {expected} finite "
                                 "number (a mass, length, inertia, stiffness or rate of the vehicle)")


def check_bounds_and_ties(parameters: ParameterSet, where: str = "") -> None:
    """A free parameter needs ``lower < upper`` (``lower == upper`` is a fixed value: say ``free = false``);
    a tied parameter's own bounds must hold the value of the parameter it is tied to."""
    for _, p in parameters.items():
        if p.tie is None and p.free and p.lower >= p.upper:
            raise ParameterError(f"parameter {p.name!r}{where} is free with lower = upper = {p.lower:g}; expected "
                                 "lower < upper, or free = false to fix it at that value")
        if p.tie is not None:
            value = parameters.value(p.name)
            if not p.lower <= value <= p.upper:
                raise ParameterError(f"parameter {p.name!r}{where} is tied to {p.tie!r} = {value:g}, outside its own "
                                     f"bounds [{p.lower:g}, {p.upper:g}]; expected bounds that hold the tied value "
                                     "(or no bounds on a tied parameter)")
