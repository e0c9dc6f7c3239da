"""Parameters of a linear model: value, unit, free/fixed, bounds, ties and provenance.

A :class:`ParameterSet` is an immutable ordered mapping ``name -> Parameter``.  Every change returns
a new set (``with_values``, ``fix``, ``free``, ``tie``, ``bound``, ``add``, ``remove``).  The optimiser
works on the vector of *free* parameters (:attr:`ParameterSet.free_names`): untied parameters with
``free=True``.  A tied parameter always takes the value of the parameter it is tied to (Tischler &
Remple's "*" parameters, e.g. one τ_f shared by pitch and roll flapping).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import TypedDict, Unpack

import numpy as np

from .._typing import FloatArray
from ..errors import ArgumentError, ParameterError

__all__ = ["Parameter", "ParameterSet", "PARAMETER_UNITS", "dimension", "fix_and_free"]

PARAMETER_UNITS: Mapping[str, tuple[int, int]] = MappingProxyType(
    {
        "1": (0, 0),
        "rad": (0, 0),
        "s": (0, 1),
        "1/s": (0, -1),
        "1/s^2": (0, -2),
        "m": (1, 0),
        "m/s": (1, -1),
        "m/s^2": (1, -2),
        "rad/(m*s)": (-1, -1),
        "rad/m": (-1, 0),
        "1/m": (-1, 0),
        "kg": (0, 0),  # mass is not a length/time dimension; listed for physical data only
    }
)
"""Unit strings a parameter may carry, with their (length exponent, time exponent).

Angles and inputs (fractions of full deflection) are dimensionless; the yaw-damper state r_fb is in
pedal units (so ``N_rfb`` is [1/s²] like ``N_ped``, see the preset notes).  These exponents drive
Froude/Mach scaling of models (seed Table 4): a derivative of dimension L^a T^b scales as N^-a
times the time-scale factor to the power b.
"""


def dimension(unit: str) -> tuple[int, int]:
    """Return ``(length_exponent, time_exponent)`` of a parameter unit string.

    Examples
    --------
    >>> dimension("1/s^2")
    (0, -2)
    >>> dimension("rad/(m*s)")
    (-1, -1)
    """
    try:
        return PARAMETER_UNITS[unit]
    except KeyError:
        raise ParameterError(f"parameter unit {unit!r} is not one of {sorted(PARAMETER_UNITS)}") from None


def _number(name: str, what: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"parameter {name!r} has {what} {value!r}; expected a number")
    return float(value)


@dataclass(frozen=True, slots=True)
class Parameter:
    """One model parameter.

    Parameters
    ----------
    name : str
        Symbol as in the seed (``Lb``, ``tau_f``, ``Blat``, ...).
    value : float
        Value in SI units.
    unit : str
        One of :data:`PARAMETER_UNITS`.
    free : bool
        Whether identification may change it.
    lower, upper : float
        Bounds for identification [same unit as value].
    tie : str or None
        Name of the parameter whose value this one always takes.
    source : str
        Provenance of the value (e.g. ``"seed Table 1"``, ``"identified"``, ``"derived: ..."``).
    note : str
        Free text.
    """

    name: str
    value: float
    unit: str = "1"
    free: bool = True
    lower: float = -math.inf
    upper: float = math.inf
    tie: str | None = None
    source: str = ""
    note: str = ""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ParameterError(f"parameter name {self.name!r} is not an identifier")
        value, lower, upper = (_number(self.name, what, v) for what, v in
                               (("value", self.value), ("lower", self.lower), ("upper", self.upper)))
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        if not math.isfinite(value):
            raise ParameterError(f"parameter {self.name!r} has non-finite value {self.value!r}")
        object.__setattr__(self, "value", value)
        dimension(self.unit)
        if not self.lower <= self.upper:
            raise ParameterError(f"parameter {self.name!r}: lower bound {self.lower} exceeds upper {self.upper}")
        if self.tie is None and not self.lower <= value <= self.upper:
            raise ParameterError(
                f"parameter {self.name!r} = {value} lies outside its bounds [{self.lower}, {self.upper}]"
            )
        if self.tie == self.name:
            raise ParameterError(f"parameter {self.name!r} cannot be tied to itself")

    @property
    def is_free(self) -> bool:
        """True when identification adjusts this parameter (free and not tied)."""
        return self.free and self.tie is None


class _ParameterChanges(TypedDict, total=False):
    value: float
    free: bool
    tie: str | None
    lower: float
    upper: float


class ParameterSet(Mapping[str, Parameter]):
    """Immutable ordered mapping of parameter name to :class:`Parameter`.

    Raises
    ------
    ParameterError
        On duplicate names, or a tie to a parameter that is not in the set or is itself tied.
    """

    __slots__ = ("_params",)

    def __init__(self, parameters: Iterable[Parameter] = ()) -> None:
        params: dict[str, Parameter] = {}
        for p in parameters:
            if not isinstance(p, Parameter):
                raise TypeError(f"ParameterSet holds Parameter objects, got {type(p).__name__}")
            if p.name in params:
                raise ParameterError(f"parameter {p.name!r} is given twice")
            params[p.name] = p
        for p in params.values():
            if p.tie is not None:
                target = params.get(p.tie)
                if target is None:
                    raise ParameterError(f"parameter {p.name!r} is tied to {p.tie!r}, which is not in the set")
                if target.tie is not None:
                    raise ParameterError(f"parameter {p.name!r} is tied to {p.tie!r}, which is itself tied")
                if target.unit != p.unit:
                    raise ParameterError(
                        f"parameter {p.name!r} [{p.unit}] is tied to {p.tie!r} of another unit [{target.unit}]"
                    )
        self._params = MappingProxyType(params)

    # ------------------------------------------------------------------------------ mapping protocol
    def __getitem__(self, name: str) -> Parameter:
        try:
            return self._params[name]
        except KeyError:
            raise ParameterError(f"unknown parameter {name!r}; the set has {list(self._params)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._params)

    def __len__(self) -> int:
        return len(self._params)

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={self.value(k):.4g}" for k in self._params)
        return f"ParameterSet({inner})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ParameterSet) and dict(self._params) == dict(other._params)

    __hash__ = None  # type: ignore[assignment]

    # ----------------------------------------------------------------------------------------- values
    @property
    def names(self) -> tuple[str, ...]:
        """All parameter names, in order."""
        return tuple(self._params)

    @property
    def free_names(self) -> tuple[str, ...]:
        """Names of the free (and untied) parameters: the identification vector's order."""
        return tuple(k for k, p in self._params.items() if p.is_free)

    def value(self, name: str) -> float:
        """Value of ``name`` with ties resolved."""
        p = self[name]
        return self._params[p.tie].value if p.tie is not None else p.value

    def values(self) -> dict[str, float]:  # type: ignore[override]
        """All values with ties resolved, as a plain dict."""
        return {k: self.value(k) for k in self._params}

    def vector(self) -> FloatArray:
        """Values of :attr:`free_names`."""
        return np.array([self._params[k].value for k in self.free_names], dtype=float)

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """Lower and upper bounds of :attr:`free_names`."""
        free = [self._params[k] for k in self.free_names]
        return np.array([p.lower for p in free], dtype=float), np.array([p.upper for p in free], dtype=float)

    def tied_to(self, name: str) -> tuple[str, ...]:
        """Names of the parameters tied to ``name``."""
        return tuple(k for k, p in self._params.items() if p.tie == name)

    # ---------------------------------------------------------------------------------------- changes
    def _replace(self, name: str, **changes: Unpack[_ParameterChanges]) -> ParameterSet:
        self[name]
        return ParameterSet(replace(p, **changes) if k == name else p for k, p in self._params.items())

    def with_values(self, source: str | None = None, **values: float) -> ParameterSet:
        """Return a set with new values (tied parameters cannot be set directly).

        ``source`` (None keeps each parameter's) is best given by keyword when the values come as
        ``**mapping``: a type checker then knows the mapping cannot fill it.
        """
        params = dict(self._params)
        for k, v in values.items():
            p = self[k]
            if p.tie is not None:
                raise ParameterError(f"parameter {k!r} is tied to {p.tie!r}; set {p.tie!r} instead")
            params[k] = replace(p, value=float(v), source=p.source if source is None else source)
        return ParameterSet(params.values())

    def with_vector(self, theta: FloatArray, source: str | None = None) -> ParameterSet:
        """Return a set with the free parameters set from ``theta`` (order of :attr:`free_names`)."""
        theta = np.asarray(theta, dtype=float)
        names = self.free_names
        if theta.shape != (len(names),):
            raise ParameterError(f"theta has shape {theta.shape}, expected ({len(names)},) for {names}")
        return self.with_values(source=source, **dict(zip(names, theta.tolist(), strict=True)))

    def fix(self, *names: str) -> ParameterSet:
        """Return a set with ``names`` fixed at their current values."""
        out = self
        for n in names:
            out = out._replace(n, free=False)
        return out

    def free(self, *names: str) -> ParameterSet:
        """Return a set with ``names`` free (and untied)."""
        out = self
        for n in names:
            value = out.value(n)
            out = out._replace(n, free=True, tie=None, value=value)
        return out

    def tie(self, name: str, *, to: str) -> ParameterSet:
        """Return a set in which ``name`` always equals ``to``."""
        return self._replace(name, tie=to)

    def bound(self, name: str, *, lower: float = -math.inf, upper: float = math.inf) -> ParameterSet:
        """Return a set with new bounds on ``name``."""
        return self._replace(name, lower=float(lower), upper=float(upper))

    def add(self, *parameters: Parameter) -> ParameterSet:
        """Return a set with parameters appended."""
        return ParameterSet([*self._params.values(), *parameters])

    def remove(self, *names: str) -> ParameterSet:
        """Return a set without ``names`` (nothing may be tied to them)."""
        for n in names:
            self[n]
        return ParameterSet(p for k, p in self._params.items() if k not in names)


def fix_and_free(parameters: ParameterSet, fix: Iterable[str] = (), free: Iterable[str] = (), *,
                 option: str = "--fix") -> ParameterSet:
    """``parameters`` with each ``NAME`` or ``NAME=VALUE`` (SI) of ``fix`` fixed (at VALUE) and each name
    of ``free`` freed, as ``identify --fix/--free`` and a fleet entry's ``fix``/``free`` give them.

    A VALUE that is not a number is an :class:`~minirotor.errors.ArgumentError` naming ``option``
    and the item; an unknown name a :class:`~minirotor.errors.ParameterError`.
    """
    for item in fix:
        name, sep, value = item.partition("=")
        if sep:
            try:
                number = float(value)
            except ValueError:
                raise ArgumentError(f"{option} {item!r}: value {value!r} is not a number; expected NAME=VALUE in SI") \
                    from None
            parameters = parameters.with_values(None, **{name: number})
        parameters = parameters.fix(name)
    for name in free:
        parameters = parameters.free(name)
    return parameters
