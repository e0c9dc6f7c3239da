"""Actuators (servos) as part of the model: states between an input command and the plant.

CIFER derivative models carry an actuator model for each input, its parameters measured on the bench
and fixed (Tischler & Remple, ch. 2 and 11), or fitted; the pure delay of each input (``delays``)
then holds only the transport delay.  An actuated input ``u`` drives the plant through the actuator's
output ``act_u`` instead of directly: every ``G[x, u]`` of the plant becomes ``F[x, act_u]``, and the
actuator's own rows are entries like any other, so frequency responses, fits, sensitivities,
simulation and Cramér–Rao bounds see the actuator without special cases:

* first order (``Actuator(tau="tau_act_lat")``), state ``act_lat``::

      τ ẋ_act = −x_act + u          M[act_lat,act_lat] = tau_act_lat, F[act_lat,act_lat] = -1, G[act_lat,lat] = 1

  (a lag 1/(τs + 1); linear in τ, like the seed's flapping rows, Eq. 2);
* second order (``Actuator(omega="omega_act", zeta="zeta_act")``), states ``act_lat`` and
  ``act_lat_rate`` (the servo's rate)::

      ẋ_act = x_rate,  ẋ_rate = −ω² x_act − 2ζω x_rate + ω² u      (ω²/(s² + 2ζωs + ω²))

  whose entries are products of two parameters (``"F[act_lat_rate,act_lat] = -omega_act*omega_act"``).

A structure's ``actuators`` maps each actuated input to its :class:`Actuator`; in a preset's TOML::

    [structure]
    base = "hover"
    actuators = { lat = { tau = "tau_act_lat" }, lon = { tau = "tau_act_lon" } }

Parameters are ordinary ones (fixed for bench data, free, bounded, or tied across inputs with ``tie``):
:func:`with_actuators` adds both at once.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..errors import ModelError
from .entries import Entry
from .parameters import Parameter, ParameterSet

__all__ = ["Actuator", "actuator_from_spec", "expand", "collapse", "actuator_state", "actuator_parameters",
           "ACTUATOR_PREFIX"]

ACTUATOR_PREFIX = "act_"
"""Actuator states are named ``act_<input>`` (and ``act_<input>_rate`` for a second-order one)."""


def actuator_state(inp: str) -> str:
    """The name of the actuator state (its output, the position the plant sees) of input ``inp``."""
    return f"{ACTUATOR_PREFIX}{inp}"


@dataclass(frozen=True, slots=True)
class Actuator:
    """The actuator of one input: first order (``tau``) or second order (``omega`` and ``zeta``).

    Each field names a parameter (time constant [s], natural frequency [rad/s], damping ratio [1]).

    Raises
    ------
    ModelError
        Unless exactly ``tau``, or exactly ``omega`` and ``zeta``, are given as parameter names.
    """

    tau: str | None = None
    omega: str | None = None
    zeta: str | None = None

    def __post_init__(self) -> None:
        names = {k: v for k, v in (("tau", self.tau), ("omega", self.omega), ("zeta", self.zeta)) if v is not None}
        if set(names) not in ({"tau"}, {"omega", "zeta"}):
            raise ModelError(f"actuator {names}: expected a first order (tau = parameter name) or a second order "
                             "(omega and zeta = parameter names)")
        for k, v in names.items():
            if not isinstance(v, str) or not v.isidentifier():
                raise ModelError(f"actuator {k} = {v!r}: expected a parameter name")

    @property
    def order(self) -> int:
        """1 or 2."""
        return 1 if self.tau is not None else 2

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The parameters of the actuator (``(tau,)`` or ``(omega, zeta)``)."""
        return (self.tau,) if self.tau is not None else (str(self.omega), str(self.zeta))

    def states(self, inp: str) -> tuple[str, ...]:
        """Its states for input ``inp``: ``act_<inp>`` (and ``act_<inp>_rate`` for second order)."""
        a = actuator_state(inp)
        return (a,) if self.order == 1 else (a, f"{a}_rate")

    def entries(self, inp: str) -> tuple[Entry, ...]:
        """Its rows of M, F and G for input ``inp`` (module docstring)."""
        if self.tau is not None:
            a = actuator_state(inp)
            return (Entry("M", a, a, 1.0, self.tau), Entry("F", a, a, -1.0), Entry("G", a, inp, 1.0))
        a, r = self.states(inp)
        w, z = str(self.omega), str(self.zeta)
        return (Entry("F", a, r, 1.0), Entry("F", r, a, -1.0, w, w), Entry("F", r, r, -2.0, z, w),
                Entry("G", r, inp, 1.0, w, w))

    def to_spec(self) -> dict[str, str]:
        """The TOML form, ``{"tau": name}`` or ``{"omega": name, "zeta": name}``."""
        return {"tau": str(self.tau)} if self.tau is not None else {"omega": str(self.omega), "zeta": str(self.zeta)}


def actuator_from_spec(inp: str, spec: object) -> Actuator:
    """An :class:`Actuator` from its TOML form (a table naming ``tau``, or ``omega`` and ``zeta``)."""
    if isinstance(spec, Actuator):
        return spec
    if not isinstance(spec, Mapping):
        raise ModelError(f"actuator of input {inp!r} = {spec!r}; expected a table like {{ tau = \"tau_act\" }} "
                         "or { omega = \"omega_act\", zeta = \"zeta_act\" }")
    unknown = sorted(set(spec) - {"tau", "omega", "zeta"})
    if unknown:
        raise ModelError(f"actuator of input {inp!r} has unknown keys {unknown}; known: tau, omega, zeta")
    try:
        return Actuator(spec.get("tau"), spec.get("omega"), spec.get("zeta"))
    except ModelError as exc:
        raise ModelError(f"actuator of input {inp!r}: {exc}") from None


def expand(states: Sequence[str], inputs: Sequence[str], entries: Iterable[Entry],
           actuators: Mapping[str, Actuator]) -> tuple[tuple[str, ...], tuple[Entry, ...]]:
    """The states and entries of a plant with ``actuators`` in front of its inputs.

    Every plant ``G[x, u]`` of an actuated input becomes ``F[x, act_u]``; the actuator states and rows
    are appended.

    Raises
    ------
    ModelError
        For an actuator on an input the plant does not have, or an actuator state that already exists.
    """
    states, entries = tuple(states), tuple(entries)
    new_states: list[str] = []
    for u, act in actuators.items():
        if u not in inputs:
            raise ModelError(f"actuator given for {u!r}, which is not an input of {tuple(inputs)}")
        clash = [x for x in act.states(u) if x in states]
        if clash:
            raise ModelError(f"actuator of input {u!r}: states {clash} already exist (is the actuator given twice?)")
        new_states += act.states(u)
    out = []
    for e in entries:
        if e.matrix == "G" and e.col in actuators:
            out.append(Entry("F", e.row, actuator_state(e.col), e.coefficient, e.parameter, e.factor))
        else:
            out.append(e)
    for u, act in actuators.items():
        out += act.entries(u)
    return (*states, *new_states), tuple(out)


def collapse(states: Sequence[str], entries: Iterable[Entry],
             actuators: Mapping[str, Actuator]) -> tuple[tuple[str, ...], tuple[Entry, ...]]:
    """The inverse of :func:`expand`: the plant's states and entries without the actuators."""
    act_states = {x: u for u, a in actuators.items() for x in a.states(u)}
    plant = tuple(x for x in states if x not in act_states)
    out = []
    for e in entries:
        if e.matrix in ("M", "F", "G") and e.row in act_states:
            continue  # the actuator's own rows
        if e.matrix == "F" and e.col in act_states:
            out.append(Entry("G", e.row, act_states[e.col], e.coefficient, e.parameter, e.factor))
        else:
            out.append(e)
    return plant, tuple(out)


def actuator_parameters(actuators: Mapping[str, Actuator], *, tau: float | None = None,
                        omega: float | None = None, zeta: float | None = None, free: bool = False,
                        tie: bool = True, lower: float | None = None, upper: float | None = None,
                        source: str = "") -> list[Parameter]:
    """Parameters for ``actuators`` (one value for every input): fixed (bench data) unless ``free``.

    With ``tie`` every input's parameter after the first is tied to the first input's (one servo type on
    every input).  Bounds default to τ in [0.001, 0.5] s, ω in [1, 1000] rad/s, ζ in [0.05, 5].

    Raises
    ------
    ModelError
        When a value the actuators need is not given.
    """
    spec = {"tau": (tau, "s", 0.001, 0.5), "omega": (omega, "1/s", 1.0, 1000.0), "zeta": (zeta, "1", 0.05, 5.0)}
    first: dict[str, str] = {}
    out: list[Parameter] = []
    seen: set[str] = set()
    for u, act in actuators.items():
        for kind in ("tau", "omega", "zeta"):
            name = getattr(act, kind)
            if name is None or name in seen:
                continue
            seen.add(name)
            value, unit, lo, hi = spec[kind]
            if value is None or not math.isfinite(value):
                raise ModelError(f"actuator of input {u!r} needs {kind} = a number; got {value!r}")
            lo = lo if lower is None or kind != "tau" else lower
            hi = hi if upper is None or kind != "tau" else upper
            tied = first.get(kind) if tie else None
            out.append(Parameter(name, float(value), unit, free, lo, hi, tied, source or "actuator",
                                 f"{kind} of the {u} actuator" + (f", tied to {tied}" if tied else "")))
            first.setdefault(kind, name)
    return out


def add_actuator_parameters(parameters: ParameterSet, new: Sequence[Parameter]) -> ParameterSet:
    """``parameters`` with ``new`` added, each replacing one of the same name."""
    names = {p.name for p in new}
    return ParameterSet([*(p for _, p in parameters.items() if p.name not in names), *new])
