"""FrequencyResponse: complex responses with coherence and random error, and how they were made.

The contract is fixed in ``docs/architecture.md``: ``H`` has shape (n_outputs, n_inputs, n_ω) as in
python-control's ``frdata``; ``coherence`` is γ² (partial coherence when conditioned); ``random_error``
is the normalised random error ε_r (a fraction of |H|, and radians of phase).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from .._json import jsonable
from .._typing import ComplexArray, FloatArray, readonly
from ..errors import EstimationError
from ..units import db, deg

__all__ = ["FrequencyResponse", "ResponsePair"]

_CSV_MAGIC = "# minirotor FrequencyResponse"
_CSV_COLUMNS = ("output", "input", "omega", "H_real", "H_imag", "coherence", "random_error",
                "magnitude_db", "phase_deg")


@dataclass(frozen=True, slots=True)
class ResponsePair:
    """One output-to-input response of a :class:`FrequencyResponse`, with its accuracy (read-only views).

    Attributes
    ----------
    output, input : str
        Signal names.
    omega : FloatArray
        Frequencies (n_ω,) [rad/s].
    H : ComplexArray
        Response (n_ω,) [output unit / input unit].
    coherence : FloatArray
        γ² (n_ω,) in [0, 1] (partial coherence when conditioned).
    random_error : FloatArray
        Normalised random error ε_r (n_ω,) [fraction of |H|; rad of phase].
    """

    output: str
    input: str
    omega: FloatArray
    H: ComplexArray
    coherence: FloatArray
    random_error: FloatArray


@dataclass(frozen=True, slots=True)
class FrequencyResponse:
    """Frequency responses of several outputs to several inputs.

    Parameters
    ----------
    omega : FloatArray
        Frequencies (n_ω,) [rad/s], strictly increasing.
    H : ComplexArray
        Responses (n_outputs, n_inputs, n_ω) [output unit / input unit].
    coherence : FloatArray
        γ² in [0, 1], same shape (partial coherence for conditioned responses).
    random_error : FloatArray
        Normalised random error ε_r, same shape [fraction of |H|; rad of phase].
    outputs, inputs : tuple[str, ...]
        Signal names along the first two axes.
    method : str
        How the responses were estimated, e.g. ``"composite-conditioned"``, ``"window-siso"``,
        ``"model"``.
    provenance : Mapping[str, Any]
        JSON-serialisable details: windows [s], overlap, C_ε, segments, records, bookkeeping counts.
    """

    omega: FloatArray
    H: ComplexArray
    coherence: FloatArray
    random_error: FloatArray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    method: str = ""
    provenance: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        omega = np.asarray(self.omega, dtype=float)
        H = np.asarray(self.H, dtype=complex)
        outputs, inputs = tuple(self.outputs), tuple(self.inputs)
        shape = (len(outputs), len(inputs), omega.size)
        if omega.ndim != 1 or omega.size == 0 or np.any(np.diff(omega) <= 0) or omega[0] <= 0:
            raise EstimationError("omega must be a non-empty, positive, strictly increasing 1-D array [rad/s]")
        if H.shape != shape:
            raise EstimationError(f"H has shape {H.shape}; expected (n_outputs, n_inputs, n_omega) = {shape}")
        arrays = {}
        for name in ("coherence", "random_error"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != shape:
                raise EstimationError(f"{name} has shape {a.shape}; expected {shape}")
            arrays[name] = a
        g2 = arrays["coherence"]
        if np.any((g2 < 0) | (g2 > 1)):
            raise EstimationError("coherence (γ²) must lie in [0, 1]")
        if len(set(outputs)) != len(outputs) or len(set(inputs)) != len(inputs):
            raise EstimationError(f"duplicate labels in outputs {outputs} or inputs {inputs}")
        object.__setattr__(self, "omega", readonly(omega))
        object.__setattr__(self, "H", readonly(H))
        object.__setattr__(self, "coherence", readonly(g2))
        object.__setattr__(self, "random_error", readonly(arrays["random_error"]))
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "provenance", MappingProxyType(dict(self.provenance)))

    # ------------------------------------------------------------------------------------- access
    def _index(self, output: str, input: str) -> tuple[int, int]:
        if output not in self.outputs:
            raise EstimationError(f"output {output!r} is not in the response; outputs are {list(self.outputs)}")
        if input not in self.inputs:
            raise EstimationError(f"input {input!r} is not in the response; inputs are {list(self.inputs)}")
        return self.outputs.index(output), self.inputs.index(input)

    def pair(self, output: str, input: str) -> tuple[ComplexArray, FloatArray]:
        """The response and coherence of one output to one input, each (n_ω,)."""
        j, i = self._index(output, input)
        return self.H[j, i], self.coherence[j, i]

    def pair_data(self, output: str, input: str) -> ResponsePair:
        """Response, coherence and random error of one output to one input (:class:`ResponsePair`).

        Same arrays as :meth:`pair` (which stays a 2-tuple) plus ``random_error`` (ε_r), the accuracy of
        each point.
        """
        j, i = self._index(output, input)
        return ResponsePair(output, input, self.omega, self.H[j, i], self.coherence[j, i], self.random_error[j, i])

    def random_error_of(self, output: str, input: str) -> FloatArray:
        """Normalised random error ε_r of one output to one input (n_ω,) [fraction of |H|; rad of phase]."""
        j, i = self._index(output, input)
        return self.random_error[j, i]

    def select(self, outputs: Sequence[str] | None = None, inputs: Sequence[str] | None = None) -> FrequencyResponse:
        """A response restricted to (and ordered by) the given outputs and inputs."""
        outputs = tuple(self.outputs if outputs is None else outputs)
        inputs = tuple(self.inputs if inputs is None else inputs)
        jj = [self._index(o, self.inputs[0])[0] for o in outputs]
        ii = [self._index(self.outputs[0], i)[1] for i in inputs]
        ix = np.ix_(jj, ii)
        return FrequencyResponse(self.omega, self.H[ix], self.coherence[ix], self.random_error[ix],
                                 outputs, inputs, self.method, self.provenance)

    def phase(self) -> FloatArray:
        """Phase of H [rad], unwrapped along frequency (n_outputs, n_inputs, n_ω)."""
        return np.unwrap(np.angle(self.H), axis=-1)

    # --------------------------------------------------------------------------- constructors
    @classmethod
    def from_model(cls, model: Any, omega: FloatArray, outputs: Sequence[str] | None = None,
                   inputs: Sequence[str] | None = None) -> FrequencyResponse:
        """Exact responses of a :class:`~minirotor.model.LinearModel` (coherence 1, error 0)."""
        omega = np.asarray(omega, dtype=float)
        outputs = tuple(model.outputs if outputs is None else outputs)
        inputs = tuple(model.inputs if inputs is None else inputs)
        H = model.frequency_response(omega, outputs=outputs, inputs=inputs)
        ones = np.ones(H.shape)
        return cls(omega, H, ones, np.zeros(H.shape), outputs, inputs, "model",
                   {"model": getattr(model, "name", "") or type(model).__name__})

    # ------------------------------------------------------------------------------------ export
    def to_csv(self, path: str | Path) -> Path:
        """Write one row per (output, input, ω) with H, γ², ε_r (and dB/deg for reading by eye)."""
        path = Path(path)
        mag = db(self.H)
        ph = deg(self.phase())
        from .._files import open_atomic

        with open_atomic(path, "w", newline="") as f:
            f.write(f"{_CSV_MAGIC}\n# method: {self.method}\n")
            provenance = json.dumps(jsonable(self.provenance, nonfinite="keep"))
            f.write(f"# provenance: {provenance}\n")
            w = csv.writer(f)
            w.writerow(_CSV_COLUMNS)
            for j, o in enumerate(self.outputs):
                for i, name in enumerate(self.inputs):
                    for k, om in enumerate(self.omega):
                        h = self.H[j, i, k]
                        w.writerow([o, name, repr(float(om)), repr(float(h.real)), repr(float(h.imag)),
                                    repr(float(self.coherence[j, i, k])), repr(float(self.random_error[j, i, k])),
                                    f"{mag[j, i, k]:.6g}", f"{ph[j, i, k]:.6g}"])
        return path

    @classmethod
    def from_csv(cls, path: str | Path) -> FrequencyResponse:
        """Read a file written by :meth:`to_csv` (exact round trip of ω, H, γ², ε_r, labels)."""
        path = Path(path)
        with path.open(newline="", encoding="utf-8-sig") as f:  # a byte-order mark is dropped
            lines = f.read().splitlines()
        if not lines or lines[0] != _CSV_MAGIC:
            raise EstimationError(f"{path} is not a minirotor FrequencyResponse CSV (first line {lines[:1]})")
        method, provenance, body = "", {}, []
        for line in lines[1:]:
            if line.startswith("# method:"):
                method = line.split(":", 1)[1].strip()
            elif line.startswith("# provenance:"):
                try:
                    provenance = json.loads(line.split(":", 1)[1])
                except (json.JSONDecodeError, RecursionError) as exc:
                    raise EstimationError(f"{path}: the '# provenance:' line is not JSON ({exc})") from None
            elif not line.startswith("#"):
                body.append(line)
        rows = list(csv.reader(body))
        if not rows or tuple(rows[0][: len(_CSV_COLUMNS)]) != _CSV_COLUMNS:
            raise EstimationError(f"{path}: header must be {','.join(_CSV_COLUMNS)}")
        rows = rows[1:]
        outputs = tuple(dict.fromkeys(r[0] for r in rows))
        inputs = tuple(dict.fromkeys(r[1] for r in rows))
        n_w = len(rows) // max(1, len(outputs) * len(inputs))
        if n_w * len(outputs) * len(inputs) != len(rows) or n_w == 0:
            raise EstimationError(f"{path}: {len(rows)} rows do not form a full outputs × inputs × omega grid")
        num = np.empty((len(rows), 5))
        for k, r in enumerate(rows):  # row k + 2 of the table (after the header)
            try:
                num[k] = [float(v) for v in r[2:7]]
                if len(r) < 7:
                    raise ValueError(f"{len(r)} fields")
            except ValueError as exc:
                raise EstimationError(f"{path}: data row {k + 1} ({','.join(r)[:60]!r}): {exc}; expected "
                                      f"{len(_CSV_COLUMNS)} fields {','.join(_CSV_COLUMNS)}") from None
            j, i = divmod(k // n_w, len(inputs))
            if (r[0], r[1]) != (outputs[j], inputs[i]):
                raise EstimationError(f"{path}: data row {k + 1} is {r[0]}/{r[1]} where {outputs[j]}/{inputs[i]} "
                                      "was expected; rows must be grouped by output, input, then omega")
        num = num.reshape(len(outputs), len(inputs), n_w, 5)
        omega = num[0, 0, :, 0]
        differs = np.argwhere(np.any(num[..., 0] != omega, axis=-1))
        if differs.size:
            j, i = differs[0]
            raise EstimationError(f"{path}: the pair {outputs[j]}/{inputs[i]} has other frequencies than "
                                  f"{outputs[0]}/{inputs[0]}; expected one omega grid for every pair")
        return cls(omega, num[..., 1] + 1j * num[..., 2], num[..., 3], num[..., 4], outputs, inputs,
                   method, provenance)

    def to_control(self) -> Any:
        """python-control ``FrequencyResponseData`` with the same ω and H and named signals."""
        import control

        return control.FrequencyResponseData(np.array(self.H), np.array(self.omega),
                                             inputs=list(self.inputs), outputs=list(self.outputs))

    def plot(self, **kwargs: Any) -> Any:
        """Bode plot with coherence panel (delegates to :func:`minirotor.plotting.bode.bode_plot`)."""
        from ..plotting.bode import bode_plot

        return bode_plot(self, **kwargs)
