"""VERIFY's nuisance estimates with their bounds, and where an unstable model's simulation diverges.

**Bias and reference shift, jointly** (docs/method.md §6).  The prediction is linear in the output
biases b_j and the input reference shifts u₀_k, ŷ_j = y_sim,j + b_j + Σ_k u₀_k s_jk(t), so one weighted
least-squares solve gives all of them, and its covariance gives their bounds:

    Cov = σ² κ (DᵀWD)⁻¹,   σ² = RSS / (N − p),   κ = (1 + ρ₁)/(1 − ρ₁) ≥ 1,

with D the design (a column per bias, one per shift), N the samples of every output, p the estimates
and ρ₁ the lag-one autocorrelation of the weighted residuals: the residual of a time history is not
white, and κ (an AR(1) equivalent number of independent samples, N (1 − ρ₁)/(1 + ρ₁)) widens the
white-noise bound accordingly.  A step response that settles to a constant is nearly a bias column,
so a bias and a shift can trade against each other; their correlation says so.

An estimate is **implausible**, and named instead of reported, when a bias exceeds the range of the
measured output itself (max − min over the record: a constant offset larger than everything the
signal did) or a shift exceeds full deflection (|u₀| > 1).  On the real PX4 S250 log the joint solve
gave a roll-rate bias of −96.7 deg/s cancelled by a lateral shift of +1.68 (issue 18): both are
outside what a trim mismatch can be.

**Divergence.**  The simulation of an unstable model grows without bound (the real TradHeli example
of issue 18, L_p = +1.74 1/s over a 107 s chirp: J_rms 1.3e+65).  :func:`divergence_index` finds the
first sample where a simulated output (from trim, 0) leaves :data:`DIVERGENCE_FACTOR` times the
record's largest measured excursion (in the J_rms weights); verify compares up to there and says where it stopped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray
from ..errors import IdentificationError
from ..units import display

__all__ = ["DIVERGENCE_FACTOR", "SHIFT_MAX", "OffsetFit", "fit_offsets", "divergence_index", "noise_floor",
           "model_tic"]

DIVERGENCE_FACTOR = 10.0
"""A simulated output beyond this many times the record's largest measured excursion (weighted, see
:func:`divergence_index`) has left the data: the comparison stops there.  Ten times the largest motion
the vehicle showed is no model error but a divergence."""
SHIFT_MAX = 1.0
"""A reference shift beyond full deflection (inputs are fractions of full deflection) is no trim mismatch."""


@dataclass(frozen=True, slots=True)
class OffsetFit:
    """Biases and shifts of one record, their standard deviations and the names of implausible ones."""

    bias: FloatArray  # (n_o,) [output units]
    shift: FloatArray  # (n_u,) [fraction of full deflection]
    predicted: FloatArray  # (n_o, n_t)
    bias_sd: FloatArray  # (n_o,) one standard deviation; NaN where not estimated
    shift_sd: FloatArray  # (n_u,)
    implausible: tuple[str, ...]  # one sentence per implausible estimate


def fit_offsets(
    measured: FloatArray,
    simulated: FloatArray,
    step_responses: FloatArray | None,
    *,
    weights: FloatArray | None = None,
    estimate_bias: bool = True,
    outputs: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
) -> OffsetFit:
    """Biases and shifts by one weighted least-squares solve, with their bounds (module docstring).

    ``measured``, ``simulated``: (n_o, n_t); ``step_responses``: s_jk, (n_u, n_o, n_t) or None;
    ``weights``: the diagonal of W.  ``outputs``, ``inputs`` and ``units`` name them in the sentences
    of :attr:`OffsetFit.implausible` (SI units, printed with angles in degrees).
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    ys = np.atleast_2d(np.asarray(simulated, dtype=float))
    if y.shape != ys.shape:
        raise IdentificationError(f"measured shape {y.shape} and simulated shape {ys.shape} differ")
    n_o, n_t = y.shape
    s = np.zeros((0, n_o, n_t)) if step_responses is None else np.asarray(step_responses, dtype=float)
    if s.shape[1:] != (n_o, n_t):
        raise IdentificationError(f"step_responses has shape {s.shape}, expected (n_inputs, {n_o}, {n_t})")
    n_u = s.shape[0]
    w = np.ones(n_o) if weights is None else np.asarray(weights, dtype=float)
    sw = np.sqrt(w)[:, None]
    columns = []
    if estimate_bias:
        for j in range(n_o):
            col = np.zeros((n_o, n_t))
            col[j] = 1.0
            columns.append(col)
    columns.extend(s[k] for k in range(n_u))
    bias, shift = np.zeros(n_o), np.zeros(n_u)
    bias_sd, shift_sd = np.full(n_o, math.nan), np.full(n_u, math.nan)
    corr = np.zeros((0, 0))
    if columns:
        design = np.stack([(sw * c).ravel() for c in columns], axis=1)
        target = (sw * (y - ys)).ravel()
        coef, *_ = np.linalg.lstsq(design, target, rcond=None)
        e = (target - design @ coef).reshape(n_o, n_t)
        p = design.shape[1]
        dof = max(e.size - p, 1)
        sigma2 = float(np.sum(e**2)) / dof
        denominator = float(np.sum(e[:, :-1] ** 2))
        rho = float(np.sum(e[:, 1:] * e[:, :-1])) / denominator if denominator > 0 else 0.0
        kappa = float(np.clip((1 + rho) / (1 - rho), 1.0, e.size)) if rho < 1 else float(e.size)
        cov = sigma2 * kappa * np.linalg.pinv(design.T @ design)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(sd, sd)
        if estimate_bias:
            bias, shift, bias_sd, shift_sd = coef[:n_o], coef[n_o:], sd[:n_o], sd[n_o:]
        else:
            shift, shift_sd = coef, sd
    predicted = ys + bias[:, None] + np.tensordot(shift, s, axes=(0, 0))
    names = list(outputs) if outputs is not None else [f"output {j}" for j in range(n_o)]
    labels = list(inputs) if inputs is not None else [f"input {k}" for k in range(n_u)]
    si = list(units) if units is not None else ["1"] * n_o
    estimates = ([f"the bias of {n}" for n in names] if estimate_bias else []) + [f"the {n} shift" for n in labels]
    implausible = []
    spans = np.ptp(y, axis=1)
    for j in range(n_o if estimate_bias else 0):
        if abs(bias[j]) > spans[j]:
            b, unit = display(float(bias[j]), si[j])
            r, _ = display(float(spans[j]), si[j])
            implausible.append(f"the bias of {names[j]} ({float(b):+.4g} {unit}) exceeds the measured range of "
                               f"{names[j]} ({float(r):.4g} {unit}): it is no bias"
                               + _partner(corr, j, estimates))
    for k in range(n_u):
        if abs(shift[k]) > SHIFT_MAX:
            implausible.append(f"the {labels[k]} reference shift ({shift[k]:+.4g}) exceeds full deflection: it is "
                               "no trim mismatch" + _partner(corr, (n_o if estimate_bias else 0) + k, estimates))
    return OffsetFit(bias, shift, predicted, bias_sd, shift_sd, tuple(implausible))


def _partner(corr: FloatArray, i: int, names: list[str]) -> str:
    """``; it trades against X (correlation ρ)`` for the estimate most correlated with estimate ``i``."""
    if corr.shape[0] < 2:
        return ""
    row = np.where(np.arange(corr.shape[0]) == i, 0.0, np.nan_to_num(corr[i]))
    k = int(np.argmax(np.abs(row)))
    return f"; it trades against {names[k]} (correlation {row[k]:+.3f})" if abs(row[k]) >= 0.5 else ""


def divergence_index(measured: FloatArray, simulated: FloatArray, weights: FloatArray | None = None) -> int | None:
    """First sample where a simulated output (a perturbation from trim, starting at 0) leaves
    :data:`DIVERGENCE_FACTOR` × the largest excursion of the record (or is not finite); None when the
    simulation stays near the data.

    ``measured`` and ``simulated`` have shape (n_o, n_t); ``weights`` (the diagonal of W, default 1)
    makes the outputs comparable: the excursion is the largest, over the outputs, of
    sqrt(W_jj)·max|y_j − mean y_j|, as :data:`~minirotor.ident.verify.EXCITATION_MIN` compares the
    outputs with the most-moved one.  Per output it would call a wrong prediction of an output the
    manoeuvre hardly moves a divergence (the guide's reduced R-50 without Z_b predicts a heave speed
    of a few times 0.05 m/s on a longitudinal 3-2-1-1, where the measured w hardly moves).
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    ys = np.atleast_2d(np.asarray(simulated, dtype=float))
    root = np.sqrt(np.ones(y.shape[0]) if weights is None else np.asarray(weights, dtype=float))[:, None]
    top = float(np.max(root * np.abs(y - y.mean(axis=1, keepdims=True)), initial=0.0))
    if top == 0:
        return None
    with np.errstate(invalid="ignore", over="ignore"):  # the simulation is a perturbation from trim: from 0
        out = ~np.isfinite(ys) | (root * np.abs(ys) > DIVERGENCE_FACTOR * top)
    hits = np.flatnonzero(np.any(out, axis=0))
    return int(hits[0]) if hits.size else None


def noise_floor(measured: FloatArray) -> FloatArray:
    """Standard deviation of each output's white measurement noise (n_o,), from its second differences.

    ``1.4826 median|Δ²y| / √6``: the second difference of white noise of deviation σ has deviation
    √6 σ, that of a smooth response at 100 Hz is far smaller, and the median ignores the few samples
    where a step input makes the response jump.
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    if y.shape[1] < 3:
        return np.zeros(y.shape[0])
    return 1.4826 * np.median(np.abs(np.diff(y, n=2, axis=1)), axis=1) / math.sqrt(6.0)


def model_tic(measured: FloatArray, predicted: FloatArray, noise: FloatArray) -> FloatArray:
    """Theil's inequality of the model error alone: the measurement noise taken out of the residual.

    ``sqrt(max(mean(e²) − σ², 0)) / (rms(y) + rms(ŷ))`` per output, σ from :func:`noise_floor`.  TIC
    itself cannot be small for an output that moves about as much as its sensor noise: a perfect
    model then has TIC = σ/(sqrt(s² + σ²) + s), 0.41 when the motion s equals σ, above the 0.25–0.30
    guideline (issue 19: the right model's a_z at 0.36–0.44 on cyclic and pedal 3-2-1-1s, where a_z
    moves by coupling only).  This one is near 0 for the right model whatever the noise, and keeps
    what a wrong model adds.
    """
    y = np.atleast_2d(np.asarray(measured, dtype=float))
    yh = np.atleast_2d(np.asarray(predicted, dtype=float))
    mse = np.mean((y - yh) ** 2, axis=-1)
    den = np.sqrt(np.mean(y**2, axis=-1)) + np.sqrt(np.mean(yh**2, axis=-1))
    err = np.sqrt(np.clip(mse - np.asarray(noise, dtype=float) ** 2, 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, err / np.where(den > 0, den, 1.0), 0.0)
