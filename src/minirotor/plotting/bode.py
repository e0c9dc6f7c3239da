"""Bode plots of frequency responses with a coherence panel and an optional model overlay.

Magnitude in dB, phase in degrees (``FrequencyResponse.phase``: continuous along the coherent runs,
anchored at the most coherent point; a model overlay on the same branch, ``align_phase``),
coherence γ² with the 0.6 guideline line, frequency in rad/s on a log axis (docs/method.md §2 step 6,
§5.2).  Points flagged as biased (``FrequencyResponse.biased``) are marked with crosses on the
magnitude and phase panels and shaded on the coherence panel.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..errors import EstimationError  # noqa: E402
from ..ident.response import align_phase  # noqa: E402
from ..units import db, deg  # noqa: E402

__all__ = ["bode_plot", "tf_fit_plot", "COHERENCE_GUIDELINE"]

COHERENCE_GUIDELINE = 0.6
"""γ² below which data are not used for fitting (docs/method.md §5.2, Tischler Eq. 7.54)."""

_UNIT_LABELS = {"rad/s": "rad/s", "rad": "rad", "m/s": "m/s", "m/s^2": "m/s²", "1": "-"}


def bode_plot(
    response: Any,
    output: str | None = None,
    input: str | None = None,
    *,
    model: Any = None,
    ax: Sequence[Any] | None = None,
    title: str | None = None,
    units: tuple[str, str] | None = None,
) -> Any:
    """Draw magnitude, phase and coherence of one output/input pair; return the figure.

    Parameters
    ----------
    response : FrequencyResponse
        Estimated (or model) responses.
    output, input : str, optional
        The pair to draw (default: the first output and input).
    model : FrequencyResponse or LinearModel, optional
        Overlaid as a dashed line on the magnitude and phase panels (evaluated on ``response.omega``).
    ax : sequence of three matplotlib Axes, optional
        Magnitude, phase and coherence axes to draw into (default: a new figure).
    title : str, optional
        Figure title (default ``"output / input"`` with the method).
    units : (output_unit, input_unit), optional
        Shown in the magnitude label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    output = output or response.outputs[0]
    input = input or response.inputs[0]
    H, g2 = response.pair(output, input)
    omega = response.omega
    j, i = response.outputs.index(output), response.inputs.index(input)
    biased = np.asarray(getattr(response, "biased", np.zeros(response.H.shape, bool)))[j, i]
    if ax is None:
        # a Figure outside pyplot's registry: nothing accumulates when a script draws many pairs
        fig = Figure(figsize=(7.5, 7.5), layout="constrained")
        axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.6]})
    else:
        axes = list(ax)
        if len(axes) != 3:
            raise EstimationError(f"bode_plot needs three axes (magnitude, phase, coherence), got {len(axes)}")
        fig = axes[0].figure
    a_mag, a_ph, a_coh = axes
    good = g2 >= COHERENCE_GUIDELINE
    phase = deg(response.phase()[j, i])  # anchored at the most coherent point of each run
    mag = db(H)
    # the whole estimate faint, the part with γ² ≥ 0.6 solid
    a_mag.semilogx(omega, mag, color="C0", alpha=0.3, lw=1)
    a_mag.semilogx(omega, np.where(good, mag, np.nan), color="C0", lw=1.8, label=f"estimate ({response.method})")
    # points of low coherence as faint dots: their phase is known only to a turn (it keeps within 180° of the
    # coherent data, response.anchored_phase), and a line would draw those turns as jumps
    a_ph.semilogx(omega, phase, ".", color="C0", alpha=0.3, ms=2.5)
    a_ph.semilogx(omega, np.where(good, phase, np.nan), color="C0", lw=1.8)
    if biased.any():
        a_mag.semilogx(omega[biased], mag[biased], "x", color="C1", ms=4, label="flagged biased")
        a_ph.semilogx(omega[biased], phase[biased], "x", color="C1", ms=4)
        a_coh.fill_between(omega, 0, 1.05, where=biased, color="C1", alpha=0.15, lw=0)
    if model is not None:
        if hasattr(model, "pair"):
            Hm = np.interp(np.log(omega), np.log(model.omega), model.pair(output, input)[0].real) + 1j * np.interp(
                np.log(omega), np.log(model.omega), model.pair(output, input)[0].imag)
        else:
            Hm = model.frequency_response(omega, outputs=[output], inputs=[input])[0, 0]
        # the model on the estimate's branch at its anchor, the most coherent point
        ph_m = deg(align_phase(Hm, omega, response.phase()[j, i], omega, g2))
        a_mag.semilogx(omega, db(Hm), "--", color="C3", lw=1.5, label="model")
        a_ph.semilogx(omega, ph_m, "--", color="C3", lw=1.5)
    a_coh.semilogx(omega, g2, color="C2", lw=1.5)
    a_coh.axhline(COHERENCE_GUIDELINE, color="0.4", ls=":", lw=1)
    a_coh.text(omega[0], COHERENCE_GUIDELINE + 0.03, f"γ² = {COHERENCE_GUIDELINE}", fontsize=8, color="0.3")
    a_mag.set_ylabel(f"|{output}/{input}| [dB]")
    a_ph.set_ylabel("phase [deg]")
    a_coh.set_ylabel("coherence γ²")
    a_coh.set_ylim(0, 1.05)
    a_coh.set_xlabel("frequency ω [rad/s]")
    a_coh.set_xlim(omega[0], omega[-1])
    for a in axes:
        a.grid(True, which="both", alpha=0.3)
    a_mag.legend(loc="best", fontsize=9)
    if title is None:
        title = f"{output} / {input}"
        if units:
            out_unit, in_unit = (_UNIT_LABELS.get(u, u) for u in units)
            title = f"{output} [{out_unit}] / {input} [{in_unit}]"
    fig.suptitle(title)
    return fig


def tf_fit_plot(fit: Any, *, ax: Sequence[Any] | None = None) -> Any:
    """A transfer-function fit (``TransferFunctionFit``) over its data: magnitude, phase, coherence.

    The data as :func:`bode_plot` draws them, the fitted function (with its exact delay) dashed on the
    data's phase branch (``align_phase``), the fitted points as dots on that branch, and the verdict
    line as the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    response = fit.response
    output, input = fit.data.output, fit.data.input
    fig = bode_plot(response, output, input, ax=ax, title=f"{output} / {input}: {fit.headline()}")
    a_mag, a_ph, a_coh = fig.axes[:3] if ax is None else list(ax)
    omega = np.geomspace(response.omega[0], response.omega[-1], 400)
    t = fit.frequency_response(omega)
    j, i = response.outputs.index(output), response.inputs.index(input)
    data_phase = response.phase()[j, i]
    g2 = response.coherence[j, i]
    ph = deg(align_phase(t, omega, data_phase, response.omega, g2))
    a_mag.semilogx(omega, db(t), "--", color="C3", lw=1.5, label=f"fit {fit.expression.text}"[:60])
    a_ph.semilogx(omega, ph, "--", color="C3", lw=1.5)
    points = np.asarray(fit.data.phase_deg, dtype=float)
    ref = np.interp(np.log(fit.data.omega), np.log(response.omega), deg(data_phase))
    points = points + 360.0 * np.round((ref - points) / 360.0)
    a_mag.plot(fit.data.omega, fit.data.magnitude_db, "o", ms=3, color="C1", label="fitted points")
    a_ph.plot(fit.data.omega, points, "o", ms=3, color="C1")
    for a in (a_mag, a_ph, a_coh):
        a.axvspan(*fit.data.band, color="0.85", alpha=0.25, lw=0)
    a_mag.legend(loc="best", fontsize=8)
    return fig
