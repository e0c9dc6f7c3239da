"""Shared internals: parameter values from a mapping, ParameterSet, Preset or fit result."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Protocol

from ..errors import ParameterError
from ..model import ParameterSet, Preset

__all__ = ["HasParameters", "ParameterSource", "parameter_values", "physical_values", "require"]


class HasParameters(Protocol):
    """A result carrying its parameter set (e.g. ``FitResult``)."""

    @property
    def parameters(self) -> ParameterSet: ...


ParameterSource = Mapping[str, object] | ParameterSet | Preset | HasParameters
"""What the qualities functions accept as parameters: a mapping of numbers (or of objects with a
``.value``), a ParameterSet, a Preset (with its physical data and name), or a result with ``parameters``."""


def _float_mapping(mapping: Mapping[str, object], what: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for key, raw in mapping.items():
        value = getattr(raw, "value", raw)  # a Parameter carries .value; plain numbers pass through
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ParameterError(f"{what} {key!r} = {raw!r} is not a number") from None
        if not math.isfinite(number):
            raise ParameterError(f"{what} {key!r} = {number!r} is not finite")
        out[str(key)] = number
    return out


def parameter_values(source: ParameterSource) -> tuple[dict[str, float], Mapping[str, object] | None, str]:
    """Return ``(values, physical, name)`` of a parameter source.

    ``source`` is a mapping of numbers, a ParameterSet (ties resolved by its ``values()``), a Preset
    (its parameters, physical data and name) or any result carrying a ``parameters`` ParameterSet
    (an identification result).
    """
    physical: Mapping[str, object] | None = None
    name = ""
    if isinstance(source, Preset):
        physical = source.physical
        name = source.name
        source = source.parameters
    if isinstance(source, ParameterSet):
        return _float_mapping(source.values(), "parameter"), physical, name
    if isinstance(source, Mapping):
        return _float_mapping(source, "parameter"), physical, name
    inner = getattr(source, "parameters", None)  # e.g. FitResult.parameters
    if isinstance(inner, ParameterSet):
        return _float_mapping(inner.values(), "parameter"), physical, name
    raise TypeError(
        f"parameters of type {type(source).__name__} are not a mapping, ParameterSet, Preset "
        "or a result with a ParameterSet 'parameters'"
    )


def physical_values(physical: Mapping[str, object] | None) -> dict[str, float] | None:
    """Validate a mapping of physical data: numbers, or PhysicalQuantity objects carrying ``.value``."""
    if physical is None:
        return None
    return _float_mapping(physical, "physical value")


def require(values: Mapping[str, float], names: Iterable[str], *, what: str = "") -> list[float]:
    """The values of ``names``, or a ParameterError naming every missing one."""
    names = list(names)
    missing = [n for n in names if n not in values]
    if missing:
        purpose = f" for {what}" if what else ""
        raise ParameterError(f"parameters {missing} are needed{purpose}; given: {sorted(values)}")
    return [float(values[n]) for n in names]
