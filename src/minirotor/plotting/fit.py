"""Plots of identification results: Bode overlays with coherence, CR/I bars, verification histories.

Presentation units only here: dB, and SI with angles in degrees (:func:`minirotor.units.display`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .. import units  # noqa: E402
from .._typing import ComplexArray, FloatArray  # noqa: E402
from ..flight.record import CANONICAL_UNITS  # noqa: E402
from ..ident.response import align_phase, anchored_phase  # noqa: E402

__all__ = ["fit_bode_plot", "accuracy_plot", "verification_plot"]

_DATA = "#1f4e79"
_MODEL = "#c0392b"
_POINTS = "#e6a817"


def _axes(ax: Any, n: int, figsize: tuple[float, float], heights: Sequence[float] | None = None) -> list[Any]:
    if ax is None:
        # a Figure outside pyplot's registry: reports draw many, nothing accumulates
        fig = Figure(figsize=figsize)
        grid = fig.subplots(
            n, 1, sharex=True, squeeze=False, gridspec_kw={"height_ratios": list(heights)} if heights else None
        )
        return list(grid[:, 0])
    axs = list(np.ravel(ax)) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
    if len(axs) != n:
        raise ValueError(f"this plot needs {n} axes, got {len(axs)}")
    return axs


def fit_bode_plot(fit: Any, *, output: str | None = None, input: str | None = None, ax: Any = None) -> Any:
    """Data against identified model for one pair: magnitude, phase and coherence.

    Parameters
    ----------
    fit : FitResult
    output, input : str, optional
        The pair (default: the first fitted pair).
    ax : sequence of 3 Axes, optional
        Axes for magnitude [dB], phase [deg] and coherence γ².

    Returns
    -------
    matplotlib.figure.Figure
    """
    pair = fit.data.pairs[0] if output is None and input is None else fit.data.pair(output, input)
    mag_ax, ph_ax, coh_ax = _axes(ax, 3, (7.0, 6.5), (3, 3, 1.4))
    data: tuple[FloatArray, ComplexArray, FloatArray, FloatArray] | None = None  # ω, H, γ², phase of the estimate
    for fr in fit.responses:
        if pair.output in fr.outputs and pair.input in fr.inputs:
            h, g2 = fr.pair(pair.output, pair.input)
            data = (np.asarray(fr.omega), h, g2, anchored_phase(h, g2, omega=fr.omega))
            break
    lo, hi = pair.band
    if data is not None:
        lo, hi = float(data[0][0]), float(data[0][-1])
    omega = np.geomspace(lo, hi, 400)
    model = fit.model
    t = model.frequency_response(omega, outputs=[pair.output], inputs=[pair.input])[0, 0]
    # phase: the data's one phase (FrequencyResponse.phase: continuous along coherent runs, anchored at the
    # most coherent point), the model and the fitted points on its branch (the cost compares them modulo
    # 360°, so this is what the fit compared); noisy stretches are drawn light and do not set the limits
    ph_points = np.asarray(pair.phase_deg, dtype=float)
    if data is not None:
        omega_data, h_data, g2_data, phase_data = data
        ph_data = units.deg(phase_data)
        ph_model = units.deg(align_phase(t, omega, phase_data, omega_data, g2_data))
        ref = np.interp(np.log(pair.omega), np.log(omega_data), ph_data)
        ph_points = ph_points + 360.0 * np.round((ref - ph_points) / 360.0)
    else:
        ph_model = units.deg(np.unwrap(np.angle(t)))
        ph_model += 360.0 * np.round((ph_points[0] - np.interp(np.log(pair.omega[0]), np.log(omega), ph_model)) / 360.0)
    if data is not None:
        good = np.asarray(g2_data) >= fit.options.coherence_min
        mag_ax.semilogx(omega_data, units.db(h_data), color=_DATA, lw=0.8, alpha=0.35)
        ph_ax.semilogx(omega_data, ph_data, ".", color=_DATA, ms=2.5, alpha=0.35)
        mag_ax.semilogx(omega_data, np.where(good, units.db(h_data), np.nan), color=_DATA, lw=1.2,
                        label="flight data")
        ph_ax.semilogx(omega_data, np.where(good, ph_data, np.nan), color=_DATA, lw=1.2)
        coh_ax.semilogx(omega_data, g2_data, color=_DATA, lw=1.2)
    mag_ax.semilogx(omega, units.db(t), color=_MODEL, lw=1.4, ls="--", label="identified model")
    ph_ax.semilogx(omega, ph_model, color=_MODEL, lw=1.4, ls="--")
    mag_ax.plot(pair.omega, pair.magnitude_db, "o", ms=4, color=_POINTS, label="fitted points")
    ph_ax.plot(pair.omega, ph_points, "o", ms=4, color=_POINTS)
    coh_ax.plot(pair.omega, pair.coherence, "o", ms=3, color=_POINTS)
    coh_ax.axhline(fit.options.coherence_min, color="0.5", lw=0.8, ls=":")
    for a, values in ((mag_ax, np.concatenate([units.db(t), pair.magnitude_db])),
                      (ph_ax, np.concatenate([ph_model, ph_points]))):
        lo_v, hi_v = float(np.min(values)), float(np.max(values))
        margin = max(0.25 * (hi_v - lo_v), 10.0 if a is mag_ax else 45.0)
        a.set_ylim(lo_v - margin, hi_v + margin)
    j = float(fit.pair_costs[fit.pair_labels.index(pair.label)])
    out_unit = CANONICAL_UNITS.get(pair.output, "SI")
    mag_ax.set_title(f"{pair.output} / {pair.input}  [{out_unit} per full deflection]    J = {j:.3g}",
                     fontsize=10)
    mag_ax.set_ylabel("magnitude [dB]")
    ph_ax.set_ylabel("phase [deg]")
    coh_ax.set_ylabel("coherence γ²")
    coh_ax.set_ylim(0, 1.05)
    coh_ax.set_xlabel("frequency [rad/s]")
    for a in (mag_ax, ph_ax, coh_ax):
        a.grid(True, which="both", lw=0.4, alpha=0.5)
    mag_ax.legend(loc="best", fontsize=8)
    fig = mag_ax.figure
    fig.tight_layout()
    return fig


ACCURACY_AXIS_MAX = 1e4
"""Right end of the accuracy chart [%]: larger bounds are drawn to it and labelled with their value."""


def accuracy_plot(fit: Any, *, ax: Any = None) -> Any:
    """Cramér–Rao bounds and insensitivities [%] of the free parameters, with the guidelines.

    Parameters
    ----------
    fit : FitResult
    ax : Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    acc = fit.accuracy
    n = len(acc.names)
    if ax is None:
        ax = Figure(figsize=(7.0, 1.4 + 0.26 * n)).subplots()
    y = np.arange(n)
    cr_all = np.asarray(acc.cramer_rao_percent, dtype=float)
    ins_all = np.asarray(acc.insensitivity_percent, dtype=float)
    finite = np.concatenate([cr_all[np.isfinite(cr_all)], ins_all[np.isfinite(ins_all)]])
    positive = finite[finite > 0]
    lo = 0.5 * min(0.5, float(np.min(positive, initial=0.5)))
    hi = min(ACCURACY_AXIS_MAX, 2.0 * max(100.0, float(np.max(positive, initial=100.0))))
    # a bound beyond the axis (infinite: not identifiable) is drawn to the axis end and labelled with its
    # value, never clipped silently
    cr = np.minimum(cr_all, hi)
    ins = np.minimum(ins_all, hi)
    ax.barh(y - 0.2, cr, height=0.38, color="#5b8cc0", label="Cramér–Rao bound [%]")
    ax.barh(y + 0.2, ins, height=0.38, color="#e39b3b", label="insensitivity [%]")
    for values, dy in ((cr_all, -0.2), (ins_all, 0.2)):
        for k in np.flatnonzero(values > hi):
            text = "∞: not identifiable" if np.isinf(values[k]) else f"{values[k]:.2g} %"
            ax.text(hi / 1.15, y[k] + dy, text, ha="right", va="center", fontsize=7, color="white")
    ax.axvline(20.0, color="#5b8cc0", ls="--", lw=1, label="CR guideline 20 %")
    ax.axvline(10.0, color="#e39b3b", ls="--", lw=1, label="I guideline 10 %")
    ax.set_yticks(y, acc.names)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("percent of the estimate")
    ax.set_title(f"Parameter accuracy ({acc.convention} Hessian)")
    ax.grid(True, axis="x", which="both", lw=0.4, alpha=0.5)
    # the legend goes below the axes, where no bar can hide under it
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.5 / (1.4 + 0.26 * n) - 0.12), ncol=4, fontsize=7,
              frameon=False)
    fig = ax.figure
    fig.tight_layout()
    return fig


def verification_plot(result: Any, *, ax: Any = None) -> Any:
    """Measured against predicted time histories of a verification manoeuvre (docs/method.md §6).

    The top axes show the inputs (fraction of full deflection) when the result holds them; then one
    axes per compared output, in SI with angles in degrees, its TIC in the corner and "not excited"
    where the manoeuvre hardly moves it.

    Parameters
    ----------
    result : VerificationResult
    ax : sequence of Axes, optional
        One per compared output, plus one first for the inputs when ``result.input_signals`` is set.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(result.outputs)
    inputs = getattr(result, "input_signals", None)
    extra = 0 if inputs is None else 1
    axs = _axes(ax, n + extra, (7.0, 1.2 + 1.7 * (n + extra)))
    t = result.time - result.time[0]
    if inputs is not None:
        a = axs[0]
        for name, u in zip(result.inputs, inputs, strict=True):
            if np.any(u != 0):
                a.plot(t, u, lw=1.2, label=name)
        a.set_ylabel("input [fraction]")
        a.legend(loc="upper right", fontsize=7, ncol=4)
        a.grid(True, lw=0.4, alpha=0.5)
    excited = getattr(result, "excited", None) or (True,) * n
    for k, (a, name, unit) in enumerate(zip(axs[extra:], result.outputs, result.units, strict=True)):
        measured, shown = units.display(result.measured[k], unit)
        predicted, _ = units.display(result.predicted[k], unit)
        a.plot(t, measured, color=_DATA, lw=1.2, label="measured")
        a.plot(t, predicted, color=_MODEL, lw=1.2, ls="--", label="predicted")
        a.set_ylabel(f"{name} [{shown}]")
        note = f"TIC {result.tic[k]:.3f}" + ("" if excited[k] else " (not excited)")
        a.text(0.99, 0.95, note, transform=a.transAxes, ha="right", va="top", fontsize=8)
        a.grid(True, lw=0.4, alpha=0.5)
    axs[0].set_title(f"Verification: {result.name or 'record'}    J_rms = {result.j_rms:.3g}")
    axs[extra].legend(loc="lower right", fontsize=8)
    axs[-1].set_xlabel("time [s]")
    fig = axs[0].figure
    fig.tight_layout()
    return fig
