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
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal, TypedDict, Unpack

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import ModelError

__all__ = ["Entry", "ModelStructure", "SystemMatrices", "MatrixName"]

MatrixName = Literal["M", "F", "G", "H0", "H1"]
_MATRICES: tuple[str, ...] = ("M", "F", "G", "H0", "H1")
_ENTRY_RE = re.compile(
    r"^\s*(?P<m>M|F|G|H0|H1)\s*\[\s*(?P<row>\w+)\s*,\s*(?P<col>\w+)\s*\]\s*=\s*(?P<term>.+?)\s*$"
)
_TERM_RE = re.compile(
    r"^(?P<sign>[+-])?\s*(?:(?P<coef>\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)\s*(?P<star>\*)?)?\s*"
    r"(?P<name>[A-Za-z_]\w*)?$"
)


@dataclass(frozen=True, slots=True)
class Entry:
    """One term of a system matrix: ``matrix[row, col] += coefficient * parameter``.

    ``parameter=None`` makes the entry the constant ``coefficient``.
    """

    matrix: MatrixName
    row: str
    col: str
    coefficient: float = 1.0
    parameter: str | None = None

    def __post_init__(self) -> None:
        if self.matrix not in _MATRICES:
            raise ModelError(f"entry matrix {self.matrix!r} is not one of {_MATRICES}")
        object.__setattr__(self, "coefficient", float(self.coefficient))

    @property
    def position(self) -> tuple[str, str, str]:
        """``(matrix, row, col)``."""
        return (self.matrix, self.row, self.col)

    @classmethod
    def parse(cls, text: str) -> Entry:
        """Parse ``"F[a,q] = -tau_f"`` (see the module docstring for the grammar)."""
        m = _ENTRY_RE.match(text)
        if m is None:
            raise ModelError(f"cannot parse entry {text!r}; expected e.g. 'F[p,b] = Lb' or 'F[a,q] = -tau_f'")
        t = _TERM_RE.match(m["term"])
        if t is None or (t["coef"] is None and t["name"] is None) or (t["star"] and not t["name"]):
            raise ModelError(
                f"cannot parse the term {m['term']!r} of entry {text!r}; expected a number, a parameter name, "
                "or number*name, with an optional sign"
            )
        coef = float(t["coef"]) if t["coef"] is not None else 1.0
        if t["sign"] == "-":
            coef = -coef
        return cls(m["m"], m["row"], m["col"], coef, t["name"])  # type: ignore[arg-type]

    def __str__(self) -> str:
        if self.parameter is None:
            term = f"{self.coefficient:g}"
        elif self.coefficient == 1.0:
            term = self.parameter
        elif self.coefficient == -1.0:
            term = f"-{self.parameter}"
        else:
            term = f"{self.coefficient:g}*{self.parameter}"
        return f"{self.matrix}[{self.row},{self.col}] = {term}"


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
        for out in outputs:
            has_rows = any(e.matrix in ("H0", "H1") and e.row == out for e in entries)
            if not has_rows and out not in states:
                raise ModelError(f"output {out!r} is not a state and has no H0/H1 entries defining it")
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "entries", entries)
        object.__setattr__(self, "delays", MappingProxyType(delays))
        object.__setattr__(self, "_index", MappingProxyType(self._build_index()))

    # --------------------------------------------------------------------------------- evaluation
    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Every parameter the entries and delays use, in order of first use."""
        seen: dict[str, None] = {}
        for e in self.entries:
            if e.parameter is not None:
                seen.setdefault(e.parameter, None)
        for p in self.delays.values():
            seen.setdefault(p, None)
        return tuple(seen)

    def _shape(self, matrix: str) -> tuple[int, int]:
        nx, nu, ny = len(self.states), len(self.inputs), len(self.outputs)
        return {"M": (nx, nx), "F": (nx, nx), "G": (nx, nu), "H0": (ny, nx), "H1": (ny, nx)}[matrix]

    def _build_index(self) -> dict[str, tuple[np.ndarray, ...]]:
        """Per matrix: row and column indices, coefficients and parameter indices (−1 = constant)."""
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
            )
        return index

    def _base(self, matrix: str) -> np.ndarray:
        base = np.zeros(self._shape(matrix))
        if matrix == "M":
            diag = np.ones(len(self.states))
            r, c, _, _ = self._index["M"]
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
            r, c, coef, p = self._index[m]
            mat = self._base(m)
            np.add.at(mat, (r, c), coef * theta[p])
            out[m] = readonly(mat)
        return SystemMatrices(**out)

    def sensitivity(self, parameter: str) -> SystemMatrices:
        """∂(M, F, G, H0, H1)/∂parameter: constant, since every entry is linear in one parameter."""
        names = self.parameter_names
        if parameter not in names:
            raise ModelError(f"parameter {parameter!r} does not appear in the structure; it uses {names}")
        k = names.index(parameter)
        out = {}
        for m in _MATRICES:
            r, c, coef, p = self._index[m]
            mat = np.zeros(self._shape(m))
            sel = p == k
            np.add.at(mat, (r[sel], c[sel]), coef[sel])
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
        delays = {u: p for u, p in self.delays.items() if p != parameter}
        return self._copy(entries=tuple(e for e in self.entries if e.parameter != parameter), delays=delays)

    def reduced(
        self, *, states: Sequence[str], inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None
    ) -> ModelStructure:
        """Return the sub-structure on ``states`` (and ``inputs``/``outputs``); other entries are dropped."""
        for s in states:
            if s not in self.states:
                raise ModelError(f"state {s!r} is not in the structure's states {self.states}")
        inputs = tuple(inputs) if inputs is not None else self.inputs
        keep_s, keep_u = set(states), set(inputs)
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
        return ModelStructure(ordered, inputs, tuple(entries), outputs, delays, self.name)

    def _copy(self, **changes: Unpack[_StructureChanges]) -> ModelStructure:
        return dataclasses.replace(self, **({"delays": dict(self.delays)} | changes))

    # --------------------------------------------------------------------------------------- text
    def to_dict(self) -> dict[str, object]:
        """Plain-data form (the ``[structure]`` table of a preset file)."""
        return {
            "name": self.name,
            "states": list(self.states),
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "entries": [str(e) for e in self.entries],
            "delays": dict(self.delays),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, object], *, base: ModelStructure | None = None) -> ModelStructure:
        """Build a structure from plain data (see :func:`minirotor.model.presets.structure_from_table`)."""
        known = {"name", "states", "inputs", "outputs", "entries", "delays", "base", "add", "remove",
                 "keep_states", "keep_inputs", "keep_outputs"}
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
        return s
