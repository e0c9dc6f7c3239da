"""Model structure as data: which parameter or constant sits where in M, F, G (Fig. 4).

The parameterised model of the seed (Eq. 1, Fig. 4) is

    M ẋ = F x + G u(t − τ),        y = H0 x + H1 ẋ

Every matrix entry is a constant or a constant times *one* parameter, so each matrix is linear in
the parameters: ``F(θ) = F0 + Σ θ_k ∂F/∂θ_k`` with constant ``∂F/∂θ_k``.  That is what makes the
frequency-response Jacobian of identification exact and cheap (:meth:`ModelStructure.sensitivity`).

Entries are written as text, e.g. ``"M[a,a] = tau_f"``, ``"F[a,q] = -tau_f"``, ``"F[u,theta] = -g"``,
``"F[phi,p] = 1"``, ``"G[b,lat] = Blat"``, ``"H0[ax,theta] = g"``, ``"F[u,v] = 0.5*Xv"``.
Conventions:

* ``M`` starts as the identity; an entry on the diagonal *replaces* the 1 of its row (Fig. 4's
  ``τ_f ȧ``), off-diagonal entries add.  Entries at one position add up.
* An output named like a state, with no ``H0``/``H1`` entries of its own, measures that state.
* Per-input time delays are parameters too (``delays={"lat": "tau_lat"}``).
* A term may be the product of two parameters (``"F[act_lat_rate,act_lat] = -omega_act*omega_act"``,
  the second-order actuators of :mod:`minirotor.model.actuators`); its sensitivity then depends on the
  values (:meth:`ModelStructure.sensitivity` takes them).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TypedDict, Unpack

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import ModelError
from .actuators import Actuator, actuator_from_spec, collapse, expand
from .entries import MATRICES as _MATRICES
from .entries import Entry, MatrixName

__all__ = ["Entry", "ModelStructure", "SystemMatrices", "MatrixName"]


@dataclass(frozen=True, slots=True)
class SystemMatrices:
    """The matrices of ``M ẋ = F x + G u``, ``y = H0 x + H1 ẋ`` (read-only arrays)."""

    M: FloatArray
    F: FloatArray
    G: FloatArray
    H0: FloatArray
    H1: FloatArray


def _as_entries(entries: Iterable[Entry | str]) -> tuple[Entry, ...]:
    return tuple(e if isinstance(e, Entry) else Entry.parse(e) for e in entries)


class _StructureChanges(TypedDict, total=False):
    entries: tuple[Entry, ...]
    outputs: tuple[str, ...]
    delays: Mapping[str, str]
    name: str
    actuators: Mapping[str, Actuator]


@dataclass(frozen=True, slots=True)
class ModelStructure:
    """States, inputs, outputs and the entries of M, F, G, H0, H1, as data.

    Parameters
    ----------
    states, inputs : sequence of str
        Names of the state and input vectors, in order.
    entries : iterable of Entry or str
        Matrix terms; strings are parsed by :meth:`Entry.parse`.
    outputs : sequence of str, optional
        Measured outputs; default: the states.
    delays : mapping of input name to parameter name
        Pure time delay [s] on each input that has one.
    name : str
        A label.
    actuators : mapping of input name to Actuator
        The actuators whose states and rows ``states`` and ``entries`` already hold (build them with
        :meth:`with_actuators`; :mod:`minirotor.model.actuators`).

    Raises
    ------
    ModelError
        When an entry names an unknown state, input or output, or a name is duplicated.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    entries: tuple[Entry, ...]
    outputs: tuple[str, ...] = ()
    delays: Mapping[str, str] = field(default_factory=dict)
    name: str = ""
    actuators: Mapping[str, Actuator] = field(default_factory=dict)
    _index: Mapping[str, tuple[np.ndarray, ...]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        states, inputs = tuple(self.states), tuple(self.inputs)
        outputs = tuple(self.outputs) or states
        for label, names in (("state", states), ("input", inputs), ("output", outputs)):
            if len(set(names)) != len(names):
                dup = sorted({n for n in names if names.count(n) > 1})
                raise ModelError(f"{label} names are duplicated: {dup}")
        if not states:
            raise ModelError("a model structure needs at least one state")
        entries = _as_entries(self.entries)
        rows = {"M": states, "F": states, "G": states, "H0": outputs, "H1": outputs}
        cols = {"M": states, "F": states, "G": inputs, "H0": states, "H1": states}
        for e in entries:
            if e.row not in rows[e.matrix]:
                kind = "output" if e.matrix.startswith("H") else "state"
                raise ModelError(f"entry '{e}' names row {e.row!r}, which is not a {kind} of {rows[e.matrix]}")
            if e.col not in cols[e.matrix]:
                kind = "input" if e.matrix == "G" else "state"
                raise ModelError(f"entry '{e}' names column {e.col!r}, which is not a {kind} of {cols[e.matrix]}")
        delays = dict(self.delays)
        for u, p in delays.items():
            if u not in inputs:
                raise ModelError(f"delay given for {u!r}, which is not an input of {inputs}")
            if not str(p).isidentifier():
                raise ModelError(f"delay of input {u!r} must name a parameter, got {p!r}")
        actuators = {u: actuator_from_spec(u, a) for u, a in dict(self.actuators).items()}
        for u, act in actuators.items():
            missing = [x for x in act.states(u) if x not in states] if u in inputs else [u]
            if missing:
                raise ModelError(f"actuator of input {u!r} ({act.to_spec()}): {missing} not among the states "
                                 f"{states} and inputs {inputs}; build it with ModelStructure.with_actuators")
        for out in outputs:
            has_rows = any(e.matrix in ("H0", "H1") and e.row == out for e in entries)
            if not has_rows and out not in states:
                raise ModelError(f"output {out!r} is not a state and has no H0/H1 entries defining it")
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "entries", entries)
        object.__setattr__(self, "delays", MappingProxyType(delays))
        object.__setattr__(self, "actuators", MappingProxyType(actuators))
        object.__setattr__(self, "_index", MappingProxyType(self._build_index()))

    # --------------------------------------------------------------------------------- evaluation
    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Every parameter the entries and delays use, in order of first use."""
        seen: dict[str, None] = {}
        for e in self.entries:
            for n in e.names:
                seen.setdefault(n, None)
        for p in self.delays.values():
            seen.setdefault(p, None)
        return tuple(seen)

    def _shape(self, matrix: str) -> tuple[int, int]:
        nx, nu, ny = len(self.states), len(self.inputs), len(self.outputs)
        return {"M": (nx, nx), "F": (nx, nx), "G": (nx, nu), "H0": (ny, nx), "H1": (ny, nx)}[matrix]

    def _build_index(self) -> dict[str, tuple[np.ndarray, ...]]:
        """Per matrix: row and column indices, coefficients, parameter and factor indices (−1 = 1)."""
        s_idx = {n: i for i, n in enumerate(self.states)}
        u_idx = {n: i for i, n in enumerate(self.inputs)}
        y_idx = {n: i for i, n in enumerate(self.outputs)}
        p_idx = {n: i for i, n in enumerate(self.parameter_names)}
        rows = {"M": s_idx, "F": s_idx, "G": s_idx, "H0": y_idx, "H1": y_idx}
        cols = {"M": s_idx, "F": s_idx, "G": u_idx, "H0": s_idx, "H1": s_idx}
        index: dict[str, tuple[np.ndarray, ...]] = {}
        for m in _MATRICES:
            es = [e for e in self.entries if e.matrix == m]
            index[m] = (
                np.array([rows[m][e.row] for e in es], dtype=int),
                np.array([cols[m][e.col] for e in es], dtype=int),
                np.array([e.coefficient for e in es], dtype=float),
                np.array([p_idx[e.parameter] if e.parameter else -1 for e in es], dtype=int),
                np.array([p_idx[e.factor] if e.factor else -1 for e in es], dtype=int),
            )
        return index

    def product_entries(self, names: Sequence[str]) -> dict[str, tuple[np.ndarray, ...]]:
        """Per matrix: rows, columns, coefficients and the indices into ``names`` of the two parameters
        of each product entry (:attr:`is_linear` False); empty arrays for a linear structure."""
        r_idx = {m: {n: i for i, n in enumerate(self.outputs if m.startswith("H") else self.states)}
                 for m in _MATRICES}
        c_idx = {m: {n: i for i, n in enumerate(self.inputs if m == "G" else self.states)} for m in _MATRICES}
        names = list(names)
        out: dict[str, tuple[np.ndarray, ...]] = {}
        for m in _MATRICES:
            es = [e for e in self.entries if e.matrix == m and e.factor is not None]
            out[m] = (np.array([r_idx[m][e.row] for e in es], dtype=int),
                      np.array([c_idx[m][e.col] for e in es], dtype=int),
                      np.array([e.coefficient for e in es], dtype=float),
                      np.array([names.index(str(e.parameter)) for e in es], dtype=int),
                      np.array([names.index(str(e.factor)) for e in es], dtype=int))
        return out

    def linear_part(self) -> ModelStructure:
        """The structure without its product entries (itself when it has none): the part whose
        sensitivities are constant."""
        if self.is_linear:
            return self
        return self._copy(entries=tuple(e for e in self.entries if e.factor is None))

    @property
    def is_linear(self) -> bool:
        """True when every entry is linear in one parameter (no products): constant sensitivities."""
        return all(e.factor is None for e in self.entries)

    def _base(self, matrix: str) -> np.ndarray:
        base = np.zeros(self._shape(matrix))
        if matrix == "M":
            diag = np.ones(len(self.states))
            r, c = self._index["M"][:2]
            diag[r[r == c]] = 0.0  # a diagonal M entry replaces the 1 of its row
            base[np.diag_indices_from(base)] = diag
        elif matrix == "H0":
            defined = {e.row for e in self.entries if e.matrix in ("H0", "H1")}
            for i, out in enumerate(self.outputs):
                if out not in defined:
                    base[i, self.states.index(out)] = 1.0
        return base

    def _vector(self, values: Mapping[str, float]) -> np.ndarray:
        names = self.parameter_names
        missing = [n for n in names if n not in values]
        if missing:
            raise ModelError(f"no value for parameters {missing} used by structure {self.name or '(unnamed)'}")
        return np.array([float(values[n]) for n in names], dtype=float)

    def matrices(self, values: Mapping[str, float]) -> SystemMatrices:
        """Evaluate M, F, G, H0, H1 at parameter ``values`` (a mapping name -> value [SI])."""
        theta = np.append(self._vector(values), 1.0)  # index −1 picks the constant 1
        out = {}
        for m in _MATRICES:
            r, c, coef, p, q = self._index[m]
            mat = self._base(m)
            np.add.at(mat, (r, c), coef * theta[p] * theta[q])
            out[m] = readonly(mat)
        return SystemMatrices(**out)

    def sensitivity(self, parameter: str, values: Mapping[str, float] | None = None) -> SystemMatrices:
        """∂(M, F, G, H0, H1)/∂parameter: constant where every entry is linear in one parameter; an entry
        that is a product of two parameters contributes the other's value (``values`` needed then).

        Raises
        ------
        ModelError
            For a parameter the structure does not use, or a product entry of it without ``values``.
        """
        names = self.parameter_names
        if parameter not in names:
            raise ModelError(f"parameter {parameter!r} does not appear in the structure; it uses {names}")
        k = names.index(parameter)
        products = [e for e in self.entries if e.factor is not None and parameter in e.names]
        if products and values is None:
            raise ModelError(f"the sensitivity to {parameter!r} depends on the values: it enters the products "
                             f"{[str(e) for e in products]}; give the values")
        theta = np.append(self._vector(values), 1.0) if products and values is not None else np.ones(len(names) + 1)
        out = {}
        for m in _MATRICES:
            r, c, coef, p, q = self._index[m]
            mat = np.zeros(self._shape(m))
            d = coef * ((p == k) * theta[q] + (q == k) * theta[p])  # ∂(θ_p θ_q)/∂θ_k, θ_−1 = 1
            sel = (p == k) | (q == k)
            np.add.at(mat, (r[sel], c[sel]), d[sel])
            out[m] = readonly(mat)
        return SystemMatrices(**out)

    # ------------------------------------------------------------------------------------ changes
    def with_entries(
        self, *, add: Iterable[Entry | str] = (), remove: Iterable[str | tuple[str, str, str]] = ()
    ) -> ModelStructure:
        """Return a structure with entries removed (by position, ``"F[p,w]"``) and added.

        Raises
        ------
        ModelError
            When a position to remove holds no entry.
        """
        positions = set()
        for r in remove:
            if isinstance(r, str):
                m = re.match(r"^\s*(M|F|G|H0|H1)\s*\[\s*(\w+)\s*,\s*(\w+)\s*\]\s*$", r)
                if m is None:
                    raise ModelError(f"cannot parse position {r!r}; expected e.g. 'F[p,w]'")
                r = (m[1], m[2], m[3])
            if not any(e.position == tuple(r) for e in self.entries):
                raise ModelError(f"no entry at {r[0]}[{r[1]},{r[2]}] to remove")
            positions.add(tuple(r))
        kept = [e for e in self.entries if e.position not in positions]
        return self._copy(entries=(*kept, *_as_entries(add)))

    def without_parameter(self, parameter: str) -> ModelStructure:
        """Return a structure with every entry that uses ``parameter`` removed (the parameter is zero)."""
        if parameter not in self.parameter_names:
            raise ModelError(f"parameter {parameter!r} does not appear in the structure")
        acts = {u: a for u, a in self.actuators.items() if parameter in a.parameter_names}
        if acts:  # an actuator's parameter at zero: no actuator (τ = 0 is no lag)
            if any(a.order == 2 for a in acts.values()):
                raise ModelError(f"{parameter!r} is a parameter of a second-order actuator, which has no zero "
                                 "value meaning 'no actuator'; remove the actuator with without_actuators")
            return self.without_actuators(*acts)
        delays = {u: p for u, p in self.delays.items() if p != parameter}
        return self._copy(entries=tuple(e for e in self.entries if parameter not in e.names), delays=delays)

    def with_actuators(self, actuators: Mapping[str, Actuator | Mapping[str, str]]) -> ModelStructure:
        """Return the structure with an actuator in front of each named input (:mod:`minirotor.model.actuators`):
        states ``act_<input>`` (and ``act_<input>_rate``) and their rows added, the plant's ``G[x, input]``
        moved to ``F[x, act_<input>]``.

        Raises
        ------
        ModelError
            For an unknown input, an input that already has an actuator, or a malformed actuator.
        """
        new = {u: actuator_from_spec(u, a) for u, a in actuators.items()}
        again = sorted(set(new) & set(self.actuators))
        if again:
            raise ModelError(f"inputs {again} already have actuators {[self.actuators[u].to_spec() for u in again]}")
        states, entries = expand(self.states, self.inputs, self.entries, new)
        return ModelStructure(states, self.inputs, entries, self.outputs, dict(self.delays), self.name,
                              {**self.actuators, **new})  # the actuator states are not measured

    def without_actuators(self, *inputs: str) -> ModelStructure:
        """Return the structure without the actuators of ``inputs`` (default: every one): the plant driven directly."""
        names = inputs or tuple(self.actuators)
        unknown = [u for u in names if u not in self.actuators]
        if unknown:
            raise ModelError(f"inputs {unknown} have no actuator; actuated inputs: {list(self.actuators)}")
        gone = {u: self.actuators[u] for u in names}
        states, entries = collapse(self.states, self.entries, gone)
        outputs = tuple(o for o in self.outputs if o in states or o not in self.states)
        return ModelStructure(states, self.inputs, entries, outputs, dict(self.delays), self.name,
                              {u: a for u, a in self.actuators.items() if u not in gone})

    def reduced(
        self, *, states: Sequence[str], inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None
    ) -> ModelStructure:
        """Return the sub-structure on ``states`` (and ``inputs``/``outputs``); other entries are dropped."""
        for s in states:
            if s not in self.states:
                raise ModelError(f"state {s!r} is not in the structure's states {self.states}")
        inputs = tuple(inputs) if inputs is not None else self.inputs
        actuators = {u: a for u, a in self.actuators.items() if u in inputs}
        keep_s, keep_u = set(states) | {x for u, a in actuators.items() for x in a.states(u)}, set(inputs)
        if outputs is None:
            # keep the kept states, and each derived output whose every H entry stays defined
            def defined(o: str) -> bool:
                cols = [e.col for e in self.entries if e.matrix in ("H0", "H1") and e.row == o]
                return bool(cols) and set(cols) <= keep_s

            outputs = tuple(o for o in self.outputs if (o in keep_s) or (o not in self.states and defined(o)))
        outputs = tuple(outputs)
        keep_y = set(outputs)
        entries = []
        for e in self.entries:
            row_ok = e.row in (keep_y if e.matrix.startswith("H") else keep_s)
            col_ok = e.col in (keep_u if e.matrix == "G" else keep_s)
            if row_ok and col_ok:
                entries.append(e)
        ordered = tuple(s for s in self.states if s in keep_s)
        delays = {u: p for u, p in self.delays.items() if u in keep_u}
        return ModelStructure(ordered, inputs, tuple(entries), outputs, delays, self.name, actuators)

    def _copy(self, **changes: Unpack[_StructureChanges]) -> ModelStructure:
        return dataclasses.replace(self, **({"delays": dict(self.delays)} | changes))

    # --------------------------------------------------------------------------------------- text
    def to_dict(self) -> dict[str, object]:
        """Plain-data form (the ``[structure]`` table of a preset file; actuators as their specs, the
        states and entries those of the plant without them, as :meth:`from_dict` reads them)."""
        states, entries = collapse(self.states, self.entries, self.actuators)
        out: dict[str, object] = {
            "name": self.name,
            "states": list(states),
            "inputs": list(self.inputs),
            "outputs": [o for o in self.outputs if o in states or o not in self.states],
            "entries": [str(e) for e in entries],
            "delays": dict(self.delays),
        }
        if self.actuators:
            out["actuators"] = {u: a.to_spec() for u, a in self.actuators.items()}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, object], *, base: ModelStructure | None = None) -> ModelStructure:
        """Build a structure from plain data (see :func:`minirotor.model.presets.structure_from_table`)."""
        known = {"name", "states", "inputs", "outputs", "entries", "delays", "base", "add", "remove",
                 "keep_states", "keep_inputs", "keep_outputs", "actuators"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ModelError(f"unknown keys in structure table: {unknown}; known keys are {sorted(known)}")
        if base is None:
            for key in ("states", "inputs", "entries"):
                if key not in data:
                    raise ModelError(f"structure table needs {key!r} (or 'base')")
            s = cls(
                tuple(data["states"]),  # type: ignore[arg-type]
                tuple(data["inputs"]),  # type: ignore[arg-type]
                _as_entries(data["entries"]),  # type: ignore[arg-type]
                tuple(data.get("outputs", ())),  # type: ignore[arg-type]
                dict(data.get("delays", {})),  # type: ignore[call-overload]
                str(data.get("name", "")),
            )
        else:
            s = base
            if "outputs" in data:
                s = s._copy(outputs=tuple(data["outputs"]))  # type: ignore[arg-type]
            if "delays" in data:
                s = s._copy(delays=dict(data["delays"]))  # type: ignore[call-overload]
            if "name" in data:
                s = s._copy(name=str(data["name"]))
        if "keep_states" in data or "keep_inputs" in data or "keep_outputs" in data:
            s = s.reduced(
                states=tuple(data.get("keep_states", s.states)),  # type: ignore[arg-type]
                inputs=tuple(data["keep_inputs"]) if "keep_inputs" in data else None,  # type: ignore[arg-type]
                outputs=tuple(data["keep_outputs"]) if "keep_outputs" in data else None,  # type: ignore[arg-type]
            )
        if "add" in data or "remove" in data:
            s = s.with_entries(add=data.get("add", ()), remove=data.get("remove", ()))  # type: ignore[arg-type]
        if "actuators" in data:  # last: the plant's G entries of the actuated inputs, added ones too, move
            acts = data["actuators"]
            if not isinstance(acts, Mapping):
                raise ModelError(f"structure actuators = {acts!r}; expected a table input -> {{ tau = \"name\" }}")
            s = s.with_actuators(acts)
        return s
