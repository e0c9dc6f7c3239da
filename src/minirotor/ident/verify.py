"""VERIFY: time-domain check of an identified model on dissimilar manoeuvres (docs/method.md §6).

The identified model is simulated with the measured inputs of manoeuvres it was not fitted to
(doublets, 3-2-1-1, pulses).  Its derivatives and time delays stay frozen; only nuisance parameters
are estimated:

* a constant bias b_j per output, and
* a constant reference shift u₀_k per input (trim mismatch).

The prediction is linear in them, ŷ_j(t) = y_j(t) + b_j + Σ_k u₀_k s_jk(t), where s_jk is the response
of output j to a unit step on input k, so they follow from one weighted linear least-squares solve.

The fit is judged by

    J_rms = sqrt( (1/(n_t n_o)) Σ_i (y(t_i) − ŷ(t_i))ᵀ W (y(t_i) − ŷ(t_i)) )       (guideline ≤ 1–2)

with W diagonal and unity in the units deg, deg/s, ft/s, ft/s² (:data:`VERIFY_UNITS`, the book's
weighting, so that its guideline applies), and per output by Theil's inequality coefficient
TIC = rms(y − ŷ) / (rms(y) + rms(ŷ)) (guideline ≤ 0.25–0.30).  Results are kept in SI and printed and
plotted in SI with angles in degrees (:func:`minirotor.units.display`), as by every other verb.

An output the manoeuvre hardly moves (rms about its mean, in the weight units, below
:data:`EXCITATION_MIN` of the record's most-moved output) is flagged *not excited*: its TIC is near 1
even for the true model, because it measures the fitted nuisance shifts rather than the model, so it is
left out of :attr:`VerificationResult.is_acceptable` and of :attr:`~VerificationResult.largest_excited_tic`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from .._threads import single_threaded
from .._typing import FloatArray, readonly
from ..errors import IdentificationError, RecordError
from ..units import DEG, FOOT, display
from .offsets import DIVERGENCE_FACTOR, divergence_index, fit_offsets, model_tic, noise_floor

__all__ = [
    "VERIFY_UNITS",
    "EXCITATION_MIN",
    "J_RMS_MAX",
    "TIC_MAX",
    "VerificationResult",
    "estimate_offsets",
    "excited_outputs",
    "rms_cost",
    "theil_inequality",
    "unit_weights",
    "verify",
]

VERIFY_UNITS: Mapping[str, tuple[str, float]] = MappingProxyType(
    {
        "rad": ("deg", DEG),
        "rad/s": ("deg/s", DEG),
        "m/s": ("ft/s", FOOT),
        "m/s^2": ("ft/s^2", FOOT),
    }
)
"""SI unit -> (unit in which J_rms weights an output by 1, its size in SI) (docs/method.md §6)."""
EXCITATION_MIN = 1e-3
"""An output is *excited* when its rms motion (about the mean, in the J_rms weight units) is at least this
fraction of the record's most-moved output.  On the R-50's doublets and 3-2-1-1s the outputs a manoeuvre
drives move ≥ 8·10⁻³ of the largest, those it does not ≤ 5·10⁻⁵ (a pedal doublet's u, v, p, q, φ, θ,
ax, ay: the pilot's corrections only), so the threshold sits a decade inside the gap
(tests/ident/test_verify.py)."""
J_RMS_MAX = 2.0
"""Upper end of the J_rms guideline 1.0–2.0 (docs/method.md §6)."""
TIC_MAX = 0.3
"""Upper end of the TIC guideline 0.25–0.30 (Jategaonkar, via docs/method.md §6)."""


def excited_outputs(measured: FloatArray, weights: FloatArray) -> tuple[bool, ...]:
    """Which outputs a manoeuvre excites: rms motion (about the mean, weighted) ≥ :data:`EXCITATION_MIN`
    of the largest.  ``measured`` has shape (n_o, n_t); ``weights`` is the diagonal of W."""
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    motion = np.sqrt(np.asarray(weights, dtype=float) * np.mean((y - y.mean(axis=1, keepdims=True)) ** 2, axis=1))
    top = float(np.max(motion, initial=0.0))
    return tuple(bool(top > 0 and m >= EXCITATION_MIN * top) for m in motion)


def unit_weights(units: Sequence[str]) -> FloatArray:
    """Diagonal of W for outputs in SI ``units``: 1 per (deg, deg/s, ft/s, ft/s²)², 1 otherwise."""
    return np.array([1.0 / VERIFY_UNITS[u][1] ** 2 if u in VERIFY_UNITS else 1.0 for u in units])


def rms_cost(measured: FloatArray, predicted: FloatArray, weights: FloatArray | None = None) -> float:
    """J_rms of outputs ``measured`` and ``predicted`` of shape (n_o, n_t) (docs/method.md §6).

    Parameters
    ----------
    measured, predicted : FloatArray
        Shape (n_outputs, n_time), in SI.
    weights : FloatArray, optional
        Diagonal of W, shape (n_outputs,) (default ones).
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    yh = np.atleast_2d(np.asarray(predicted, dtype=float))
    if y.shape != yh.shape:
        raise IdentificationError(f"measured shape {y.shape} and predicted shape {yh.shape} differ")
    w = np.ones(y.shape[0]) if weights is None else np.asarray(weights, dtype=float)
    e = y - yh
    return float(np.sqrt(np.sum(w[:, None] * e**2) / e.size))


def theil_inequality(measured: FloatArray, predicted: FloatArray) -> FloatArray:
    """Theil's inequality coefficient per output (0 perfect, 1 worst) (docs/method.md §6).

    TIC = sqrt(mean((y − ŷ)²)) / (sqrt(mean(y²)) + sqrt(mean(ŷ²))), along the last axis.
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    yh = np.atleast_2d(np.asarray(predicted, dtype=float))
    if y.shape != yh.shape:
        raise IdentificationError(f"measured shape {y.shape} and predicted shape {yh.shape} differ")
    rms = lambda x: np.sqrt(np.mean(x**2, axis=-1))  # noqa: E731
    den = rms(y) + rms(yh)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, rms(y - yh) / np.where(den > 0, den, 1.0), 0.0)


def estimate_offsets(
    measured: FloatArray,
    simulated: FloatArray,
    step_responses: FloatArray | None,
    *,
    weights: FloatArray | None = None,
    estimate_bias: bool = True,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Output biases and input reference shifts by weighted linear least squares (docs/method.md §6).

    Parameters
    ----------
    measured : FloatArray
        y, shape (n_o, n_t).
    simulated : FloatArray
        Model outputs for the measured inputs, shape (n_o, n_t).
    step_responses : FloatArray or None
        s_jk(t), the response of output j to a unit step on input k, shape (n_u, n_o, n_t); ``None``
        (or n_u = 0) estimates no shift.
    weights : FloatArray, optional
        Diagonal of W, shape (n_o,).
    estimate_bias : bool
        Estimate the output biases (default) or hold them at 0.

    Returns
    -------
    bias : FloatArray
        b_j, shape (n_o,) [output units].
    shift : FloatArray
        u₀_k, shape (n_u,) [input units].
    predicted : FloatArray
        ŷ = y_sim + b + Σ_k u₀_k s_k, shape (n_o, n_t).
    """
    fit = fit_offsets(measured, simulated, step_responses, weights=weights, estimate_bias=estimate_bias)
    return fit.bias, fit.shift, fit.predicted


@dataclass(frozen=True, slots=True)
class VerificationResult:
    """Measured against predicted outputs of one manoeuvre, with nuisance estimates and costs (§6).

    Parameters
    ----------
    name : str
        The manoeuvre (record name).
    time : FloatArray
        Sample times [s].
    outputs, inputs : tuple[str, ...]
        Compared outputs and the model's inputs.
    units : tuple[str, ...]
        SI unit of each output.
    measured, predicted : FloatArray
        Shape (n_o, n_t), SI; ``predicted`` includes bias and shift.
    bias : FloatArray
        Output biases, shape (n_o,) [SI].
    shift : FloatArray
        Input reference shifts, shape (n_u,) [fraction of full deflection].
    weights : FloatArray
        Diagonal of W used in J_rms.
    j_rms : float
        J_rms.
    tic : FloatArray
        Theil's inequality coefficient per output.
    excited : tuple[bool, ...]
        Whether the manoeuvre excites each output (:data:`EXCITATION_MIN`); computed from ``measured``
        and ``weights`` when not given.
    input_signals : FloatArray, optional
        The model inputs of the record, shape (n_u, n_t) [fraction of full deflection].
    bias_sd, shift_sd : FloatArray, optional
        One standard deviation of each bias and shift (:func:`~minirotor.ident.offsets.fit_offsets`).
    implausible : tuple[str, ...]
        A sentence per implausible bias or shift (larger than the output's range, beyond full
        deflection): those values are named, not reported as estimates.
    diverged_at : float, optional
        Time [s from the record's start] where the simulation left the data
        (:func:`~minirotor.ident.offsets.divergence_index`): the arrays stop there.
    duration : float, optional
        The whole record's duration [s] (when the comparison stopped early).
    model_tic : FloatArray, optional
        TIC of the model error alone, each output's sensor noise taken out
        (:func:`~minirotor.ident.offsets.model_tic`): what the guideline judges.
    """

    name: str
    time: FloatArray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    units: tuple[str, ...]
    measured: FloatArray
    predicted: FloatArray
    bias: FloatArray
    shift: FloatArray
    weights: FloatArray
    j_rms: float
    tic: FloatArray
    excited: tuple[bool, ...] | None = None
    input_signals: FloatArray | None = None
    bias_sd: FloatArray | None = None
    shift_sd: FloatArray | None = None
    implausible: tuple[str, ...] = ()
    diverged_at: float | None = None
    duration: float | None = None
    model_tic: FloatArray | None = None

    def __post_init__(self) -> None:
        for f in ("time", "measured", "predicted", "bias", "shift", "weights", "tic"):
            object.__setattr__(self, f, readonly(np.asarray(getattr(self, f), dtype=float)))
        if self.input_signals is not None:
            object.__setattr__(self, "input_signals", readonly(np.asarray(self.input_signals, dtype=float)))
        if self.excited is None:
            object.__setattr__(self, "excited", excited_outputs(self.measured, self.weights))
        else:
            object.__setattr__(self, "excited", tuple(bool(x) for x in self.excited))

    @property
    def excited_flags(self) -> tuple[bool, ...]:
        """:attr:`excited` as filled in by ``__post_init__`` (one flag per output, never None)."""
        if self.excited is None:  # pragma: no cover - __post_init__ always sets it
            raise AssertionError("VerificationResult.excited was not set by __post_init__")
        return self.excited

    @property
    def largest_excited_tic(self) -> float:
        """The largest TIC of an excited output (NaN when none is excited)."""
        tics = [t for t, e in zip(self.tic, self.excited_flags, strict=True) if e]
        return float(max(tics)) if tics else math.nan

    @property
    def largest_model_tic(self) -> float:
        """The largest TIC of the model error alone (sensor noise out) of an excited output; the
        plain TIC's when :attr:`model_tic` is not set."""
        source = self.tic if self.model_tic is None else self.model_tic
        tics = [t for t, e in zip(source, self.excited_flags, strict=True) if e]
        return float(max(tics)) if tics else math.nan

    @property
    def is_acceptable(self) -> bool:
        """J_rms ≤ :data:`J_RMS_MAX` and the TIC of the model error of every excited output ≤
        :data:`TIC_MAX` (:attr:`largest_model_tic`: the sensor noise is no model error), over a
        simulation that did not diverge."""
        tic = self.largest_model_tic
        return bool(self.diverged_at is None and self.j_rms <= J_RMS_MAX and (math.isnan(tic) or tic <= TIC_MAX))

    @property
    def divergence(self) -> str | None:
        """One line saying where the simulation diverged (None when it did not)."""
        if self.diverged_at is None:
            return None
        whole = f" of {self.duration:.4g} s" if self.duration is not None else ""
        return (f"the model diverges: its simulation leaves {DIVERGENCE_FACTOR:g}x the measured range at "
                f"t = {self.diverged_at:.3g} s{whole}; compared up to there only (an unstable model)")

    def to_dict(self) -> dict[str, Any]:
        """Plain summary (costs and nuisance estimates) for JSON output."""
        return {
            "name": self.name,
            "j_rms": self.j_rms,
            "tic": dict(zip(self.outputs, self.tic.tolist(), strict=True)),
            "bias": dict(zip(self.outputs, self.bias.tolist(), strict=True)),
            "shift": dict(zip(self.inputs, self.shift.tolist(), strict=True)),
            "units": dict(zip(self.outputs, self.units, strict=True)),
            "excited": dict(zip(self.outputs, self.excited_flags, strict=True)),
            "largest_excited_tic": self.largest_excited_tic,
            "bias_sd": None if self.bias_sd is None else dict(zip(self.outputs, self.bias_sd.tolist(), strict=True)),
            "shift_sd": None if self.shift_sd is None else dict(zip(self.inputs, self.shift_sd.tolist(), strict=True)),
            "implausible": list(self.implausible),
            "diverged_at_s": self.diverged_at,
            "model_tic": (None if self.model_tic is None
                          else dict(zip(self.outputs, self.model_tic.tolist(), strict=True))),
            "largest_model_tic": self.largest_model_tic,
        }

    def summary(self) -> str:
        """Fixed-format text: J_rms, then TIC and bias per output (SI, angles in deg), shift per input."""
        lines = [
            f"[[Verification: {self.name or 'record'}]]",
            f"    J_rms = {self.j_rms:.4g}   (guideline <= {J_RMS_MAX:g}; "
            "unit weights per deg, deg/s, ft/s, ft/s^2, the book's units)",
        ]
        if self.divergence is not None:
            lines.append(f"    {self.divergence}")
        named = " ".join(self.implausible)
        bias_sd = np.full(len(self.outputs), np.nan) if self.bias_sd is None else self.bias_sd
        shift_sd = np.full(len(self.inputs), np.nan) if self.shift_sd is None else self.shift_sd
        for o, u, t, b, sd, e in zip(self.outputs, self.units, self.tic, self.bias, bias_sd, self.excited_flags,
                                     strict=True):
            value, shown = display(b, u)
            flag = "" if e else "   not excited: TIC not meaningful"
            bound = f" (2σ {float(display(2 * sd, u)[0]):.2g})" if np.isfinite(sd) else ""
            est = (f"bias = implausible{flag}" if f"the bias of {o} (" in named
                   else f"bias = {float(value):+.4g} {shown}{flag}{bound}")
            lines.append(f"    {o:<8s} TIC = {t:6.3f}   {est}")
        for i, s, sd in zip(self.inputs, self.shift, shift_sd, strict=True):
            bound = f" (2σ {2 * sd:.2g})" if np.isfinite(sd) else ""
            lines.append(f"    {i:<8s} reference shift = " + ("implausible" if f"the {i} reference shift (" in named
                                                                 else f"{s:+.4g}{bound}"))
        lines.extend(f"    implausible: {x}" for x in self.implausible)
        return "\n".join(lines)

    def plot(self, ax: Any = None) -> Any:
        """Measured against predicted time histories (delegates to :mod:`minirotor.plotting.fit`)."""
        from ..plotting.fit import verification_plot

        return verification_plot(self, ax=ax)


@single_threaded
def verify(
    model: Any,
    record: Any,
    *,
    outputs: Sequence[str] | None = None,
    estimate_bias: bool = True,
    estimate_shift: bool = True,
    weights: Mapping[str, float] | None = None,
) -> VerificationResult:
    """Simulate ``model`` with the inputs of ``record`` and compare with its outputs (docs/method.md §6).

    Parameters
    ----------
    model : LinearModel
        The identified model; its derivatives and delays are not changed.
    record : FlightRecord
        A manoeuvre not used in the fit; it must hold every model input.
    outputs : sequence of str, optional
        Outputs to compare (default: every model output the record holds).
    estimate_bias, estimate_shift : bool
        Estimate the output biases and input reference shifts (both by default).
    weights : mapping output -> W_jj, optional
        Override the default unit weights of :func:`unit_weights`.

    Returns
    -------
    VerificationResult

    Raises
    ------
    RecordError
        If the record lacks a model input or holds none of the requested outputs.
    """
    missing = [u for u in model.inputs if u not in record.signals]
    if missing:
        raise RecordError(
            f"record {record.name!r} lacks the model inputs {missing}; it holds {sorted(record.signals)}"
        )
    if outputs is None:
        outputs = [y for y in model.outputs if y in record.signals]
        if not outputs:
            raise RecordError(
                f"record {record.name!r} holds none of the model outputs {list(model.outputs)}"
            )
    else:
        bad = [y for y in outputs if y not in model.outputs or y not in record.signals]
        if bad:
            raise RecordError(
                f"outputs {bad} are not both model outputs and signals of record {record.name!r}"
            )
    outputs = tuple(outputs)
    idx = [list(model.outputs).index(y) for y in outputs]
    time = np.asarray(record.time, dtype=float)
    t0 = time - time[0]
    u = np.stack([np.asarray(record.signals[k], dtype=float) for k in model.inputs])
    measured = np.stack([np.asarray(record.signals[y], dtype=float) for y in outputs])
    simulated = np.asarray(model.simulate(t0, u).outputs)[idx]
    steps = None
    if estimate_shift:
        steps = np.stack(
            [np.asarray(model.simulate(t0, np.eye(len(model.inputs))[:, [k]] * np.ones_like(t0)).outputs)[idx]
             for k in range(len(model.inputs))]
        )
    units = tuple(record.units[y] for y in outputs)
    w = unit_weights(units)
    for name, value in (weights or {}).items():
        if name not in outputs:
            raise IdentificationError(
                f"a weight is given for {name!r}, which is not among the outputs {list(outputs)}"
            )
        w[outputs.index(name)] = float(value)
    stop = divergence_index(measured, simulated, w)
    diverged_at = None
    if stop is not None:  # an unstable model: compare up to where its simulation leaves the data
        stop = max(stop, 2)
        diverged_at = float(t0[min(stop, t0.size - 1)])
        time, u, measured, simulated = time[:stop], u[:, :stop], measured[:, :stop], simulated[:, :stop]
        steps = None if steps is None else steps[..., :stop]
    if steps is not None and not np.all(np.isfinite(steps)):
        raise IdentificationError(
            f"the step responses of record {record.name!r} overflow ({record.duration:.3g} s): the model is "
            "unstable; verify on shorter records (about 10–20 s) or with --no-shift"
        )
    fit = fit_offsets(measured, simulated, steps, weights=w, estimate_bias=estimate_bias, outputs=outputs,
                      inputs=tuple(model.inputs) if estimate_shift else (), units=units)
    bias, shift, predicted, shift_sd = fit.bias, fit.shift, fit.predicted, fit.shift_sd
    if not estimate_shift:
        shift, shift_sd = np.zeros(len(model.inputs)), np.full(len(model.inputs), np.nan)
    return VerificationResult(
        name=record.name,
        time=time,
        outputs=outputs,
        inputs=tuple(model.inputs),
        units=units,
        measured=measured,
        predicted=predicted,
        bias=bias,
        shift=shift,
        weights=w,
        j_rms=rms_cost(measured, predicted, w),
        tic=theil_inequality(measured, predicted),
        input_signals=u,
        bias_sd=fit.bias_sd,
        shift_sd=shift_sd,
        implausible=fit.implausible,
        diverged_at=diverged_at,
        duration=float(record.duration),
        model_tic=model_tic(measured, predicted, noise_floor(measured)),
    )
