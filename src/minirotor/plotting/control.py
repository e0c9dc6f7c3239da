"""Figures of a control design (docs/control.md): broken-loop Bode with the margins, sensitivity, the
emulator's closed-loop responses, the robust spread, and measured against model loops."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from ..control.api import ControllerDesign
from ..control.evaluate import PlantResponses, controller_matrix, design_grid
from ..control.flight import FlightComparison
from ..control.loops import loop_at_a_time
from ..control.plant import AXES
from ..control.simulate import StepResponse
from ..units import db, deg

__all__ = ["loop_bode_plot", "sensitivity_plot", "response_plot", "robust_plot", "flight_loop_plot"]


def _loops(design: ControllerDesign, omega: np.ndarray) -> tuple[list[str], np.ndarray, np.ndarray]:
    c = design.controller
    axes = [a for a in AXES if a.name in c.gains]
    responses = PlantResponses(design.plant, omega, [a.rate for a in axes] + [a.attitude for a in axes],
                               [a.input for a in axes])
    K = controller_matrix(c, responses, omega)
    L = -np.einsum("isw,sjw->ijw", K, responses.G)
    coupled = np.array([loop_at_a_time(L, j) for j in range(len(axes))])
    rate = np.array([-K[j, responses.signals.index(a.rate)] * responses.G[responses.signals.index(a.rate), j]
                     for j, a in enumerate(axes)])
    return [a.name for a in axes], coupled, rate


def loop_bode_plot(design: ControllerDesign, axis: str) -> Figure:
    """Magnitude and phase of the loop broken at ``axis``'s actuator (all closed) and of the rate loop alone,
    the crossover and phase-crossing frequencies marked with their margins."""
    omega = design_grid(design.plant.dt, 800)
    names, coupled, rate = _loops(design, omega)
    j = names.index(axis)
    m = design.coupled.evaluation.axes[axis].coupled
    fig = Figure(figsize=(7.5, 6.0))
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for L, label, style in ((coupled[j], "all loops closed (loop at a time)", "-"), (rate[j], "rate loop alone", "--")):
        ax_m.semilogx(omega, db(L), style, label=label)
        ph = deg(np.unwrap(np.angle(L)))
        ph -= 360.0 * np.round(ph[np.argmin(np.abs(np.log(omega / max(m.crossover, omega[0]))))] / 360.0 + 0.5)
        ax_p.semilogx(omega, ph, style, label=label)
    ax_m.axhline(0.0, color="k", lw=0.6)
    ax_p.axhline(-180.0, color="k", lw=0.6)
    if math.isfinite(m.crossover):
        ax_m.axvline(m.crossover, color="C2", lw=0.8)
        ax_p.annotate(f"PM {math.degrees(m.phase_margin):.1f} deg at {m.crossover:.3g} rad/s", (m.crossover, -180),
                      xytext=(5, 20), textcoords="offset points", color="C2")
    if math.isfinite(m.gain_margin_frequency):
        ax_m.axvline(m.gain_margin_frequency, color="C3", lw=0.8)
        ax_m.annotate(f"GM {m.gain_margin_db:.1f} dB at {m.gain_margin_frequency:.3g} rad/s",
                      (m.gain_margin_frequency, 0), xytext=(5, 10), textcoords="offset points", color="C3")
    ax_m.set_ylabel("|L| [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [rad/s]")
    ax_m.legend(fontsize=8)
    ax_m.set_title(f"{axis}: loop broken at the actuator ({design.controller.target}, {design.controller.loop_rate_hz:g} Hz)")
    fig.tight_layout()
    return fig


def sensitivity_plot(design: ControllerDesign) -> Figure:
    """|S| = |1/(1 + L)| of each axis's loop (all closed) with the specification's bound."""
    omega = design_grid(design.plant.dt, 800)
    names, coupled, _ = _loops(design, omega)
    fig = Figure(figsize=(7.5, 4.0))
    ax = fig.subplots()
    for j, name in enumerate(names):
        ax.semilogx(omega, db(1.0 / (1.0 + coupled[j])), label=name)
    ax.axhline(design.spec.sensitivity_peak_db, color="k", ls="--", lw=0.8,
               label=f"bound {design.spec.sensitivity_peak_db:g} dB")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("|S| [dB]")
    ax.set_title("sensitivity at each actuator, every loop closed")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def response_plot(responses: Sequence[StepResponse]) -> Figure:
    """The emulator's closed-loop responses: the controlled signal and every axis's normalised output."""
    fig = Figure(figsize=(7.5, 2.6 * len(responses)))
    axes = fig.subplots(len(responses), 2, squeeze=False)
    for row, r in zip(axes, responses, strict=True):
        y = r.response
        row[0].plot(r.time, deg(y), label=f"{r.axis} {'rate [deg/s]' if r.scenario == 'rate' else 'attitude [deg]'}")
        if r.scenario != "disturbance":
            row[0].axhline(deg(r.amplitude), color="k", ls="--", lw=0.6)
        row[0].set_title(f"{r.scenario} step ({r.axis})", fontsize=9)
        row[0].legend(fontsize=7)
        for name, u in r.output.items():
            row[1].plot(r.time, u, label=name)
        row[1].axhline(1.0, color="k", lw=0.5)
        row[1].axhline(-1.0, color="k", lw=0.5)
        row[1].set_title("normalised outputs", fontsize=9)
        row[1].legend(fontsize=7)
    axes[-1][0].set_xlabel("time [s]")
    axes[-1][1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def robust_plot(design: ControllerDesign) -> Figure:
    """Histograms of the phase and gain margins over the robust draws, with the requirements."""
    r = design.robust
    fig = Figure(figsize=(7.5, 3.2))
    a_pm, a_gm = fig.subplots(1, 2)
    if r is not None:
        for name, values in r.values.items():
            a_pm.hist(values["phase_margin_deg"], bins=30, alpha=0.6, label=name)
            a_gm.hist(values["gain_margin_db"], bins=30, alpha=0.6, label=name)
        a_pm.axvline(design.spec.robust_phase_margin_deg, color="k", ls="--")
        a_gm.axvline(design.spec.robust_gain_margin_db, color="k", ls="--")
        a_pm.legend(fontsize=7)
        fig.suptitle(f"robust spread over {r.draws} draws (seed {r.seed})", fontsize=9)
    a_pm.set_xlabel("phase margin [deg]")
    a_gm.set_xlabel("|gain margin| [dB]")
    fig.tight_layout()
    return fig


def flight_loop_plot(comparison: FlightComparison) -> Figure:
    """The designed loop on the measured response against the model's; the coherent band shaded."""
    f = comparison
    fig = Figure(figsize=(7.5, 5.5))
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for L, label in ((f.loop_model, "model"), (f.loop_data, "flight data")):
        ax_m.semilogx(f.omega, db(L), label=label)
        ax_p.semilogx(f.omega, deg(np.unwrap(np.angle(L))), label=label)
    for a in (ax_m, ax_p):
        a.axvspan(*f.band, color="0.9", zorder=0)
    ax_m.axhline(0.0, color="k", lw=0.6)
    ax_m.set_ylabel("|L| [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [rad/s] (shaded: coherent band)")
    ax_m.legend(fontsize=8)
    ax_m.set_title(f"{f.axis}: designed loop on the measured response and on the model")
    fig.tight_layout()
    return fig
