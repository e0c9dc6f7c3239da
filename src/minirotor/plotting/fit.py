"""Plots of identification results: Bode overlays with coherence, CR/I bars, verification histories.

Presentation units only here: dB, and SI with angles in degrees (:func:`minirotor.units.display`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from .. import units  # noqa: E402
from .._typing import ComplexArray, FloatArray  # noqa: E402
from ..flight.record import CANONICAL_UNITS  # noqa: E402
from ..ident.response import align_phase, anchored_phase  # noqa: E402

__all__ = ["fit_bode_plot", "accuracy_plot", "verification_plot"]

_DATA = "#1f4e79"
_MODEL = "#c0392b"
_POINTS = "#e6a817"
_INPUT_COLOURS = ("#6a3d9a", "#33a02c", "#ff7f00", "#8c564b")


def _axes(ax: Any, n: int, figsize: tuple[float, float], heights: Sequence[float] | None = None) -> list[Any]:
    if ax is None:
        # a Figure outside pyplot's registry: reports draw many, nothing accumulates; the constrained
        # layout keeps every title, label and legend inside the canvas
        fig = Figure(figsize=figsize, layout="constrained")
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
    # 4.0 x 4.0 in: 400 px at the report's 100 dpi, three side by side on a 1280 px screen
    mag_ax, ph_ax, coh_ax = _axes(ax, 3, (4.0, 4.0), (3, 3, 1.5))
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
    mag_ax.set_title(f"{pair.output}/{pair.input} [{out_unit} per full deflection], J = {j:.3g}", fontsize=9)
    mag_ax.set_ylabel("magnitude [dB]", fontsize=8)
    ph_ax.set_ylabel("phase [deg]", fontsize=8)
    coh_ax.set_ylabel("γ²", fontsize=8)
    coh_ax.set_ylim(0, 1.05)
    coh_ax.set_yticks([0.0, 0.5, 1.0])
    coh_ax.set_xlabel("frequency [rad/s]", fontsize=8)
    for a in (mag_ax, ph_ax, coh_ax):
        a.grid(True, which="both", lw=0.4, alpha=0.5)
        a.tick_params(labelsize=7.5)
    fig = mag_ax.figure
    if ax is None:
        # one row under the title, outside the axes: it hides no data and stays beside them
        fig.legend(*mag_ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=7,
                   frameon=False, handlelength=1.6, columnspacing=1.0)
    else:
        mag_ax.legend(loc="best", fontsize=7)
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
    own = ax is None
    if ax is None:
        # 5.6 in: 560 px at the report's 100 dpi; 0.17 in a parameter, two bars each
        ax = Figure(figsize=(5.6, 1.3 + 0.17 * n), layout="constrained").subplots()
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
    ax.set_yticks(y, acc.names, fontsize=7.5)
    ax.set_ylim(n - 0.5, -0.5)  # the first parameter on top, no empty rows
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("percent of the estimate", fontsize=8)
    ax.tick_params(axis="x", labelsize=7.5)
    ax.set_title(f"Parameter accuracy ({acc.convention} Hessian)", fontsize=9)
    ax.grid(True, axis="x", which="both", lw=0.4, alpha=0.5)
    fig = ax.figure
    # the legend sits in a row of its own right under the axes, where no bar can hide under it
    if own:
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=7,
                   frameon=False)
    else:
        ax.legend(loc="lower right", fontsize=7)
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
    t = result.time - result.time[0]
    if ax is None:
        # small multiples, three strips a row, 5.6 in wide (560 px at the report's 100 dpi: two
        # manoeuvres side by side on a 1280 px screen); each strip 1.25 in tall
        rows = -(-(n + extra) // _STRIP_COLUMNS)
        fig = Figure(figsize=(5.6, 0.55 + 1.25 * rows), layout="constrained")
        grid = fig.subplots(rows, _STRIP_COLUMNS, sharex=True, squeeze=False)
        axs = list(grid.ravel())
        for a in axs[n + extra:]:
            a.set_visible(False)
        axs = axs[:n + extra]
        bottom = {k for k in range(n + extra) if k + _STRIP_COLUMNS >= n + extra}  # the last strip of a column
    else:
        axs = _axes(ax, n + extra, (5.6, 2.0))
        bottom = {n + extra - 1}
    fig = axs[0].figure
    if inputs is not None:
        a = axs[0]
        for k, (name, u) in enumerate(zip(result.inputs, inputs, strict=True)):
            if np.any(u != 0):  # colours of their own: not those of the measured and predicted outputs
                a.plot(t, u, lw=1.0, label=name, color=_INPUT_COLOURS[k % len(_INPUT_COLOURS)])
        a.set_ylabel("input [fraction]", fontsize=7)
    excited = getattr(result, "excited", None) or (True,) * n
    for k, (a, name, unit) in enumerate(zip(axs[extra:], result.outputs, result.units, strict=True)):
        measured, shown = units.display(result.measured[k], unit)
        predicted, _ = units.display(result.predicted[k], unit)
        a.plot(t, measured, color=_DATA, lw=1.0, label="measured")
        a.plot(t, predicted, color=_MODEL, lw=1.0, ls="--", label="predicted")
        a.set_ylabel(f"{name} [{shown}]", fontsize=7)
        a.set_title(f"TIC {result.tic[k]:.3f}" + ("" if excited[k] else ", not excited"), fontsize=7, loc="left")
    for k, a in enumerate(axs):
        a.grid(True, lw=0.4, alpha=0.5)
        a.tick_params(labelsize=6.5)
        a.yaxis.set_major_locator(MaxNLocator(4))
        if k in bottom:
            a.set_xlabel("time [s]", fontsize=7)
    title = f"Verification: {result.name or 'record'}, J_rms = {result.j_rms:.3g}"
    if ax is None:
        fig.suptitle(title, fontsize=9)
        # one legend row under the strips (outputs, then the inputs that move): it hides no data
        lines, labels = axs[extra].get_legend_handles_labels()
        if inputs is not None:
            more = axs[0].get_legend_handles_labels()
            lines, labels = [*lines, *more[0]], [*labels, *(f"input {x}" for x in more[1])]
        fig.legend(lines, labels, loc="outside lower center", ncol=min(len(lines), 6), fontsize=7, frameon=False,
                   handlelength=1.6, columnspacing=1.0)
    else:
        axs[0].set_title(title, fontsize=9)
        axs[extra].legend(loc="lower right", fontsize=7)
        if inputs is not None:
            axs[0].legend(loc="upper right", fontsize=6, ncol=2)
    return fig


_STRIP_COLUMNS = 3
"""Strips a row in :func:`verification_plot`."""
