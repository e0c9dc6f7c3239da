"""Margins from measured responses beside the model's, with what is extrapolated stated (docs/control.md §10).

With flight data, the bare-airframe rate response of an axis ``G(jω)`` (input → rate, e.g. RATE.ROut →
SIDD.Gx of a SystemID mixer chirp) is measured with its coherence.  The broken loop of the designed
controller around the *measured* plant is ``L(ω) = −k (K_rate(e^{jωT}) G + K_att(e^{jωT}) G/(jω))`` (the
attitude as the integral of the measured rate; ``k`` the mixer gain); the data carry their own hold and
delays, so none is added.  The model's loop is the same single-axis loop on the sampled model.  Margins
from the data are computed only inside the widest run of coherence ≥ 0.6; each margin's frequency is
then said to lie inside that band (measured) or outside it (the model's value, extrapolated).  The
frequency where the phase reaches −161° (ArduPilot heli AutoTune's max-P rule,
libraries/AC_AutoTune/AC_AutoTune_Heli.cpp) is located on data and model and placed against the band,
both seen as AutoTune sees them: through the INS_GYRO_FILTER low-pass (AutoTune reads the filtered gyro;
SIDD.Gx is logged before that filter, so the measured response lacks it and the filter, known exactly,
is applied to it), the same view as :func:`minirotor.control.autotune.autotune_limits`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._threads import single_threaded
from .._typing import FloatArray
from ..errors import ArgumentError
from ..ident.response import FrequencyResponse
from .discrete import biquad_lowpass, z_of
from .margins import LoopMargins, loop_margins
from .plant import DiscretePlant
from .targets import ControllerSet, axis_named

__all__ = ["FlightComparison", "flight_margins", "COHERENCE_MIN", "AUTOTUNE_PHASE"]

COHERENCE_MIN = 0.6
"""γ² from which a measured point counts (the selection guideline of minirotor.ident.selection)."""
AUTOTUNE_PHASE = -161.0
"""Degrees of phase lag (plant through the gyro filter) where ArduPilot's heli AutoTune takes its max P."""


def _coherent_run(omega: FloatArray, g2: FloatArray, level: float) -> tuple[int, int] | None:
    good = g2 >= level
    best, start = None, None
    for i, ok in enumerate([*good, False]):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            if best is None or (omega[i - 1] / omega[start]) > (omega[best[1]] / omega[best[0]]):
                best = (start, i - 1)
            start = None
    return best


def _phase_crossing(omega: FloatArray, H: np.ndarray, degrees: float) -> float:
    """The first frequency above the phase's maximum where the phase reaches ``degrees`` (the rotor's lag;
    the phase near −180° at low frequency of an unstable or velocity-coupled response is left out)."""
    ph = np.degrees(np.unwrap(np.angle(H)))
    top = int(np.argmax(ph))
    ph -= 360.0 * np.round(ph[top] / 360.0)  # the peak between -180 and +180 deg
    below = top + np.flatnonzero(ph[top:] <= degrees)
    if below.size == 0:
        return math.nan
    i = int(below[0])
    if i == 0:
        return float(omega[0])
    t = (degrees - ph[i - 1]) / (ph[i] - ph[i - 1])
    return float(np.exp(np.log(omega[i - 1]) + t * np.log(omega[i] / omega[i - 1])))


@dataclass(frozen=True)
class FlightComparison:
    """One axis: the coherent band, margins from data and from the model, and the statements."""

    axis: str
    band: tuple[float, float]
    data: LoopMargins | None
    model: LoopMargins
    omega_161_data: float
    omega_161_model: float
    statements: tuple[str, ...]
    omega: FloatArray
    loop_data: np.ndarray
    loop_model: np.ndarray

    def to_dict(self) -> dict[str, object]:
        return {"axis": self.axis, "coherent_band_rad_s": list(self.band),
                "from_data": None if self.data is None else self.data.to_dict(), "from_model": self.model.to_dict(),
                "omega_161_data_rad_s": self.omega_161_data, "omega_161_model_rad_s": self.omega_161_model,
                "statements": list(self.statements)}


def _inside(w: float, band: tuple[float, float]) -> bool:
    return math.isfinite(w) and band[0] <= w <= band[1]


@single_threaded
def flight_margins(controller: ControllerSet, plant: DiscretePlant, response: FrequencyResponse, axis: str, *,
                   coherence_min: float = COHERENCE_MIN) -> FlightComparison:
    """Compare the designed loop of ``axis`` on the measured response with the same loop on the model."""
    ax = axis_named(axis)
    if ax.rate not in response.outputs or ax.input not in response.inputs:
        raise ArgumentError(f"the measured responses have no {ax.rate}/{ax.input} pair (outputs {response.outputs}, "
                            f"inputs {response.inputs}); the {axis} axis needs it")
    H, g2 = response.pair(ax.rate, ax.input)
    omega = np.asarray(response.omega, dtype=float)
    keep = omega < 0.999 * math.pi / controller.dt
    omega, H, g2 = omega[keep], H[keep], g2[keep]
    run = _coherent_run(omega, g2, coherence_min)
    if run is None or run[1] - run[0] < 3:
        raise ArgumentError(f"the measured {ax.rate}/{ax.input} response never holds coherence >= {coherence_min} over "
                            "4 points: no margin can be measured")
    a, b = run
    band = (float(omega[a]), float(omega[b]))
    k = plant.mixer_gain[plant.inputs.index(ax.input)]
    z = z_of(omega, controller.dt)
    kr, ka = controller.axis_responses(axis, z)
    L_data = -k * (kr * H + ka * H / (1j * omega))
    sub = slice(a, b + 1)

    def from_data(w: FloatArray) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        lw = np.log(omega[sub])
        mag = np.interp(np.log(w), lw, np.log(np.abs(L_data[sub])))
        ph = np.interp(np.log(w), lw, np.unwrap(np.angle(L_data[sub])))
        return np.exp(mag + 1j * ph)

    data = loop_margins(from_data, omega[sub]) if b - a >= 2 else None

    def from_model(w: FloatArray) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        G = plant.response(w, [ax.rate, ax.attitude], [ax.input])[:, 0, :]
        zr, za = controller.axis_responses(axis, z_of(w, controller.dt))
        return -(zr * G[0] + za * G[1])

    grid = np.geomspace(min(omega[0], 0.1), 0.999 * math.pi / controller.dt, 600)
    model = loop_margins(from_model, grid)
    gyro = biquad_lowpass(controller.gyro_filter_hz, controller.dt)  # AutoTune reads the filtered gyro
    G_model = plant.response(grid, [ax.rate], [ax.input])[0, 0] * gyro(z_of(grid, controller.dt))
    w161_model = _phase_crossing(grid, G_model, AUTOTUNE_PHASE)
    w161_data = _phase_crossing(omega[sub], H[sub] * gyro(z[sub]), AUTOTUNE_PHASE)
    seen = f"through the {controller.gyro_filter_hz:g} Hz gyro filter, as AutoTune reads it"
    says = [f"{axis}: coherent band (γ² >= {coherence_min:g}) {band[0]:.3g}-{band[1]:.3g} rad/s"]
    for label, wm, wd in (("crossover", model.crossover, None if data is None else data.crossover),
                          ("gain-margin frequency", model.gain_margin_frequency,
                           None if data is None else data.gain_margin_frequency),
                          ("disk-margin frequency", model.disk_margin_frequency, None)):
        if _inside(wm, band):
            says.append(f"{axis}: the model's {label} {wm:.3g} rad/s lies inside the coherent band: measured"
                        + (f" {wd:.3g} rad/s" if wd is not None and math.isfinite(wd) else ""))
        elif math.isfinite(wm):
            says.append(f"{axis}: the model's {label} {wm:.3g} rad/s lies outside the coherent band: that margin "
                        "is extrapolated from the model")
    for w in model.phase_crossings:  # every phase crossing: the lower and the upper gain margin
        gm = -20 * math.log10(abs(complex(from_model(np.array([w]))[0])))
        where = ("inside the coherent band: measured" if _inside(w, band) else
                 "outside the coherent band: extrapolated from the model")
        says.append(f"{axis}: phase crossing at {w:.3g} rad/s (gain margin {gm:+.3g} dB) {where}")
    if math.isfinite(w161_data):
        says.append(f"{axis}: the measured phase ({seen}) reaches -161 deg at {w161_data:.3g} rad/s, inside the "
                    f"coherent band (model: {w161_model:.3g} rad/s): AutoTune's max-P point is measured")
    elif not math.isfinite(w161_model) or w161_model > band[1]:
        says.append(f"{axis}: neither the data nor the model ({seen}) reach -161 deg in the coherent band (model: "
                    f"{w161_model:.3g} rad/s, above it): AutoTune's max-P point is extrapolated from the model")
    else:
        says.append(f"{axis}: the measured phase ({seen}) never reaches -161 deg in the coherent band (it ends at "
                    f"{band[1]:.3g} rad/s); the model reaches it at {w161_model:.3g} rad/s: AutoTune's max-P point "
                    "is the model's, not measured")
    return FlightComparison(axis, band, data, model, w161_data, w161_model, tuple(says), omega, L_data,
                            from_model(omega))
