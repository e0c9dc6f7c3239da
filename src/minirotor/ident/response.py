"""FrequencyResponse: complex responses with coherence and random error, and how they were made.

The contract is fixed in ``docs/architecture.md``: ``H`` has shape (n_outputs, n_inputs, n_ω) as in
python-control's ``frdata``; ``coherence`` is γ² (partial coherence when conditioned); ``random_error``
is the normalised random error ε_r (a fraction of |H|, and radians of phase); ``biased`` flags the
points whose estimate is known or suspected to carry a bias larger than its random error.

Phase convention (:func:`anchored_phase`, docs/conventions.md): one phase per pair, continuous along
each run of coherent points (γ² ≥ 0.6), anchored at the most coherent point (its wrapped value in
(−180°, 180°]), each further run joined to its neighbours across the gap by the turn the end slopes
predict; points of low coherence stay within 180° of the line through the coherent data.  The CSV,
the Bode plots, the fit plots and the reports all draw this phase, and models drawn beside data are
put on its branch (:func:`align_phase`).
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

from .._files import open_atomic
from .._json import jsonable
from .._typing import ComplexArray, FloatArray, readonly
from ..errors import EstimationError
from ..units import db, deg
from .phase import PHASE_COHERENCE, align_phase, anchored_phase

__all__ = ["FrequencyResponse", "ResponsePair", "anchored_phase", "align_phase", "PHASE_COHERENCE"]

_CSV_MAGIC = "# minirotor FrequencyResponse"
_CSV_BASE = ("output", "input", "omega", "H_real", "H_imag", "coherence", "random_error",
             "magnitude_db", "phase_deg")
_CSV_COLUMNS = _CSV_BASE + ("biased",)
_CSV_UNITS = ("# units: output -, input -, omega rad/s, H_real H_imag output unit per input unit (signal units "
              "below), coherence 1 (gamma^2), random_error 1 (fraction of |H|; rad of phase), magnitude_db dB "
              "(of output unit per input unit), phase_deg deg, biased 0/1")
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
    biased : numpy.ndarray
        Bias flag (n_ω,) bool (:class:`FrequencyResponse`); all False when not given.
    """

    output: str
    input: str
    omega: FloatArray
    H: ComplexArray
    coherence: FloatArray
    random_error: FloatArray
    biased: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.biased is None:
            object.__setattr__(self, "biased", readonly(np.zeros(np.shape(self.H), dtype=bool)))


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
    biased : numpy.ndarray, optional
        Bool, same shape as H: True where the point is flagged as biased or untrustworthy beyond its
        random error; all False when not given (e.g. exact model responses).  The composite of
        :func:`~minirotor.ident.frespid.estimate_frequency_responses` sets it
        (:func:`~minirotor.ident.composite.bias_flags`, docs/conventions.md) where
        (a) the point lies below the lowest usable frequency (2 cycles) of every window,
        (b) two windows of comparable accuracy disagree by more than their random errors allow
        (more than :data:`~minirotor.ident.composite.BIAS_SIGMAS` combined random errors and more than
        :data:`~minirotor.ident.composite.BIAS_TOLERANCE` in |ln(H_a/H_b)|: 0.5 dB or 3.3°), or
        (c) the last term of the leakage correction of the windows that make the point changed them by
        more than :data:`~minirotor.ident.composite.BIAS_TOLERANCE` and 2 random errors: the
        correction has not converged there, so its remainder cannot be bounded.
    """

    omega: FloatArray
    H: ComplexArray
    coherence: FloatArray
    random_error: FloatArray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    method: str = ""
    provenance: Mapping[str, Any] = field(default_factory=dict)
    biased: np.ndarray | None = None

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
        biased = np.zeros(shape, dtype=bool) if self.biased is None else np.asarray(self.biased)
        if biased.shape != shape or biased.dtype != bool:
            raise EstimationError(f"biased must be a bool array of shape {shape}; got {biased.dtype} {biased.shape}")
        object.__setattr__(self, "biased", readonly(biased))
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
    def _flags(self) -> np.ndarray:
        """The bias flags ``biased``; never None once built (``__post_init__`` fills all-False)."""
        assert self.biased is not None, "FrequencyResponse.__post_init__ always sets biased"
        return self.biased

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
        each point, and ``biased``, its bias flag.
        """
        j, i = self._index(output, input)
        return ResponsePair(output, input, self.omega, self.H[j, i], self.coherence[j, i], self.random_error[j, i],
                            self._flags()[j, i])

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
                                 outputs, inputs, self.method, self.provenance, self._flags()[ix])

    def phase(self) -> FloatArray:
        """Phase of H [rad] (n_outputs, n_inputs, n_ω): the one phase of every CSV, plot and report.

        Continuous along each coherent run (γ² ≥ 0.6), anchored at the most coherent point (its
        wrapped value in (−π, π]), runs joined across gaps by their end slopes, incoherent points
        within π of the coherent data (:func:`anchored_phase`, docs/conventions.md).
        """
        return anchored_phase(self.H, self.coherence, omega=self.omega)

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

    @classmethod
    def from_control(cls, frd: Any, *, coherence: FloatArray | float | None = None,
                     random_error: FloatArray | float | None = None, outputs: Sequence[str] | None = None,
                     inputs: Sequence[str] | None = None) -> FrequencyResponse:
        """A response from a python-control ``FrequencyResponseData`` (or any system with ``frequency_response``
        and an ``omega``): ω [rad/s], H and the signal labels.

        An FRD carries no coherence or random error: without ``coherence`` the points are taken as exact
        (γ² = 1, ε_r = 0, method ``"control-frd"``), as for a model's response; give the measured γ²
        (scalar or shaped like H) and ε_r when the FRD is an estimate, or the fit weights every point
        as perfectly coherent.

        Raises
        ------
        EstimationError
            Not an FRD-like object, or arrays of the wrong shape.
        """
        omega = getattr(frd, "omega", None)
        if omega is None or not hasattr(frd, "frequency_response"):
            raise EstimationError(f"expected a python-control FrequencyResponseData, got {type(frd).__name__}")
        omega = np.asarray(omega, dtype=float)
        data = getattr(frd, "frdata", None)  # python-control >= 0.10.1; "fresp" before
        H = np.asarray(data if data is not None else frd.fresp, dtype=complex)
        if H.ndim == 1:
            H = H[None, None]
        n_out, n_in = H.shape[:2]
        outs = tuple(outputs) if outputs is not None else tuple(getattr(frd, "output_labels", None) or
                                                               [f"y{k}" for k in range(n_out)])
        ins = tuple(inputs) if inputs is not None else tuple(getattr(frd, "input_labels", None) or
                                                           [f"u{k}" for k in range(n_in)])
        g2 = np.broadcast_to(np.asarray(1.0 if coherence is None else coherence, dtype=float), H.shape).copy()
        err = np.broadcast_to(np.asarray(0.0 if random_error is None else random_error, dtype=float), H.shape).copy()
        method = "control-frd" if coherence is None else "control-frd-with-coherence"
        return cls(omega, H, g2, err, outs, ins, method, {"source": getattr(frd, "name", "") or "python-control FRD"})

    # ------------------------------------------------------------------------------------ export
    def to_csv(self, path: str | Path, *, units: Mapping[str, str] | None = None) -> Path:
        """Write one row per (output, input, ω) with H, γ², ε_r, dB/deg (for reading by eye) and the bias flag.

        ``phase_deg`` follows :meth:`phase` (the one anchored phase); ``biased`` is 0 or 1.  Above the
        header row a ``# units:`` line gives every column's unit and a ``# signal units:`` line (JSON)
        the unit of each output and input, from ``units`` (signal name -> SI unit string) or else
        ``provenance["signal_units"]``; H is in output unit per input unit.  Both are comment lines, so
        readers of the earlier files read these too.
        """
        path = Path(path)
        mag = db(self.H)
        ph = deg(self.phase())
        flags = self._flags()
        known = dict(units if units is not None else self.provenance.get("signal_units", {}) or {})
        signal_units = {name: str(known[name]) for name in self.outputs + self.inputs if name in known}

        with open_atomic(path, "w", newline="") as f:
            f.write(f"{_CSV_MAGIC}\n# method: {self.method}\n")
            provenance = json.dumps(jsonable(self.provenance, nonfinite="keep"))
            f.write(f"# provenance: {provenance}\n")
            f.write(f"{_CSV_UNITS}\n# signal units: {json.dumps(signal_units, ensure_ascii=False)}\n")
            w = csv.writer(f)
            w.writerow(_CSV_COLUMNS)
            # one row per (output, input, ω) in that order; the columns as Python floats, formatted as
            # a row at a time did (repr: exact round trip), without indexing numpy per value
            n_pairs, n_w = len(self.outputs) * len(self.inputs), self.omega.size
            pairs = [(o, name) for o in self.outputs for name in self.inputs]
            columns = [np.asarray(x, dtype=float).ravel().tolist()
                       for x in (self.H.real, self.H.imag, self.coherence, self.random_error, mag, ph)]
            re, im, g2, err, mag_db, ph_deg = columns
            w.writerows(zip([o for o, _ in pairs for _ in range(n_w)], [i for _, i in pairs for _ in range(n_w)],
                            map(repr, self.omega.tolist() * n_pairs), map(repr, re), map(repr, im), map(repr, g2),
                            map(repr, err), (format(x, ".6g") for x in mag_db), (format(x, ".6g") for x in ph_deg),
                            np.asarray(flags, dtype=int).ravel().tolist(), strict=True))
        return path

    @classmethod
    def from_csv(cls, path: str | Path) -> FrequencyResponse:
        """Read a file written by :meth:`to_csv` (exact round trip of ω, H, γ², ε_r, bias flags, labels).

        Files written before the ``biased`` column existed are read with every flag False.  The signal
        units of a ``# signal units:`` line (files since issue 21) are kept in
        ``provenance["signal_units"]``; earlier files have none.  Every
        pair's own ω column is read and must equal the first pair's (one grid per response).
        """
        path = Path(path)
        with path.open(newline="", encoding="utf-8-sig") as f:  # a byte-order mark is dropped
            lines = f.read().splitlines()
        if not lines or lines[0] != _CSV_MAGIC:
            raise EstimationError(f"{path} is not a minirotor FrequencyResponse CSV (first line {lines[:1]})")
        method, provenance, body = "", {}, []
        signal_units: dict[str, str] = {}
        for line in lines[1:]:
            if line.startswith("# method:"):
                method = line.split(":", 1)[1].strip()
            elif line.startswith("# signal units:"):
                try:
                    signal_units = json.loads(line.split(":", 1)[1])
                except (json.JSONDecodeError, RecursionError) as exc:
                    raise EstimationError(f"{path}: the '# signal units:' line is not JSON ({exc})") from None
                if not isinstance(signal_units, dict) or not all(isinstance(v, str) for v in signal_units.values()):
                    raise EstimationError(f"{path}: the '# signal units:' line must map signal names to unit strings, "
                                          f"got {str(signal_units)[:60]!r}")
            elif line.startswith("# provenance:"):
                try:
                    provenance = json.loads(line.split(":", 1)[1])
                except (json.JSONDecodeError, RecursionError) as exc:
                    raise EstimationError(f"{path}: the '# provenance:' line is not JSON ({exc})") from None
            elif not line.startswith("#"):
                body.append(line)
        rows = list(csv.reader(body))
        if not rows or tuple(rows[0][: len(_CSV_BASE)]) != _CSV_BASE:
            raise EstimationError(f"{path}: header must be {','.join(_CSV_COLUMNS)}")
        has_flag = len(rows[0]) > len(_CSV_BASE) and rows[0][len(_CSV_BASE)] == "biased"
        rows = rows[1:]
        outputs = tuple(dict.fromkeys(r[0] for r in rows))
        inputs = tuple(dict.fromkeys(r[1] for r in rows))
        n_w = len(rows) // max(1, len(outputs) * len(inputs))
        if n_w * len(outputs) * len(inputs) != len(rows) or n_w == 0:
            raise EstimationError(f"{path}: {len(rows)} rows do not form a full outputs × inputs × omega grid")
        columns = _CSV_COLUMNS if has_flag else _CSV_BASE
        num: FloatArray = np.empty((len(rows), 5))
        for k, r in enumerate(rows):  # data row k + 1 (after the header)
            try:
                if len(r) < len(columns):
                    raise ValueError(f"{len(r)} fields")
                num[k] = [float(v) for v in r[2:7]]
            except ValueError as exc:
                raise EstimationError(f"{path}: data row {k + 1} ({','.join(r)[:60]!r}): {exc}; expected "
                                      f"{len(columns)} fields {','.join(columns)}") from None
            j, i = divmod(k // n_w, len(inputs))
            if (r[0], r[1]) != (outputs[j], inputs[i]):
                raise EstimationError(f"{path}: data row {k + 1} is {r[0]}/{r[1]} where {outputs[j]}/{inputs[i]} "
                                      "was expected; rows must be grouped by output, input, then omega")
        bad = ~np.isfinite(num[:, :4])  # omega, H, coherence; a random error is inf where γ² = 0
        if bad.any():
            k, c = (int(x) for x in np.argwhere(bad)[0])
            raise EstimationError(f"{path}: data row {k + 1} (pair {rows[k][0]}/{rows[k][1]}, omega {rows[k][2]}): "
                                  f"{columns[2 + c]} is {rows[k][2 + c]!r}; expected a finite number")
        num = num.reshape(len(outputs), len(inputs), n_w, 5)
        flags = np.array([r[len(_CSV_BASE)] for r in rows] if has_flag else ["0"] * len(rows))
        if not np.all(np.isin(flags, ("0", "1"))):
            raise EstimationError(f"{path}: the biased column must hold 0 or 1, got {sorted(set(flags) - {'0', '1'})}")
        omega_pairs = num[..., 0]
        omega = omega_pairs[0, 0]
        if not np.array_equal(omega_pairs, np.broadcast_to(omega, omega_pairs.shape)):
            j, i = np.argwhere(np.any(omega_pairs != omega, axis=-1))[0]
            raise EstimationError(f"{path}: pair {outputs[j]}/{inputs[i]} has its own omega grid, different from "
                                  f"{outputs[0]}/{inputs[0]}'s; a FrequencyResponse holds one grid")
        if signal_units and isinstance(provenance, dict):
            provenance = {**provenance, "signal_units": signal_units}
        return cls(omega, num[..., 1] + 1j * num[..., 2], num[..., 3], num[..., 4], outputs, inputs,
                   method, provenance, (flags == "1").reshape(len(outputs), len(inputs), n_w))

    def to_control(self) -> Any:
        """python-control ``FrequencyResponseData`` with the same ω and H and named signals."""
        import control

        return control.FrequencyResponseData(np.array(self.H), np.array(self.omega),
                                             inputs=list(self.inputs), outputs=list(self.outputs))

    def plot(self, **kwargs: Any) -> Any:
        """Bode plot with coherence panel (delegates to :func:`minirotor.plotting.bode.bode_plot`)."""
        from ..plotting.bode import bode_plot

        return bode_plot(self, **kwargs)
