"""ArduPilot helicopter AutoTune's gain limits, from the model instead of a dwell in flight (issue 20).

AC_AutoTune_Heli.cpp (``updating_max_gains``): on the response from the motor output to the measured
rate, where the phase lag first reaches **161°** the largest rate P is ``max_P = 10^(−(20 log10|G| +
2.42)/20)``, where it reaches **251°** the largest rate D is ``max_D = 10^(−(20 log10(ω|G|) + 2.42)/20)``;
the tuned rate P and D are then capped at **0.6 × max** (2.42 dB plus 20 log10(1/0.6) ≈ 6.9 dB of gain
margin on that crossing).  Here ``G`` is the sampled plant as the firmware sees it: the model with its
delays and the zero-order hold (:mod:`.plant`) times the INS_GYRO_FILTER low-pass on the measurement
(AutoTune reads the filtered gyro).  The phase is unwrapped from its peak, as for the crossover target
(an unstable or velocity-coupled response starts near −180° at low frequency).  A crossing is looked for
between AUTOTUNE_FRQ_MIN (10 rad/s) and the Nyquist frequency; AUTOTUNE_FRQ_MAX (70 rad/s) bounds the
dwell in flight, and a crossing beyond it is reported as outside what AutoTune would test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .discrete import biquad_lowpass, z_of
from .evaluate import design_grid
from .plant import DiscretePlant
from .targets import ControllerSet, axis_named

__all__ = ["AutoTuneLimits", "autotune_limits", "FRQ_MIN", "FRQ_MAX", "MARGIN_DB", "CAP"]

FRQ_MIN, FRQ_MAX = 10.0, 70.0
"""AUTOTUNE_FRQ_MIN and AUTOTUNE_FRQ_MAX defaults [rad/s]."""
MARGIN_DB = 2.42
"""The factor in AutoTune's max-gain formulas [dB]."""
CAP = 0.6
"""Rate P and D are capped at this fraction of their max."""


@dataclass(frozen=True)
class AutoTuneLimits:
    """One axis: the 161° and 251° frequencies [rad/s], max P and max D (nan without a crossing), the caps,
    and the designed P and D beside them."""

    axis: str
    omega_161: float
    omega_251: float
    max_p: float
    max_d: float
    designed_p: float
    designed_d: float
    gyro_filter: bool = True

    @property
    def seen(self) -> str:
        return " (through the gyro filter, as AutoTune reads it)" if self.gyro_filter else " (bare airframe)"

    @property
    def cap_p(self) -> float:
        return CAP * self.max_p

    @property
    def cap_d(self) -> float:
        return CAP * self.max_d

    def statements(self) -> list[str]:
        out = []
        for name, w, lag, cap, designed in (("P", self.omega_161, 161, self.cap_p, self.designed_p),
                                            ("D", self.omega_251, 251, self.cap_d, self.designed_d)):
            if not math.isfinite(w):
                out.append(f"{self.axis}: the phase lag never reaches {lag} deg between {FRQ_MIN:g} rad/s and the "
                           f"Nyquist frequency: AutoTune would find no max {name}")
                continue
            where = "" if w <= FRQ_MAX else \
                f" (beyond AUTOTUNE_FRQ_MAX {FRQ_MAX:g} rad/s: AutoTune would not dwell there)"
            verdict = "within" if designed <= cap * (1 + 1e-12) else "ABOVE"
            out.append(f"{self.axis}: {lag} deg lag{self.seen} at {w:.3g} rad/s{where}: AutoTune max {name} "
                       f"{cap / CAP:.4g}, cap {CAP:g} x max = {cap:.4g}; designed {name} {designed:.4g} is {verdict} it")
        return out

    def to_dict(self) -> dict[str, object]:
        return {"axis": self.axis, "omega_161_rad_s": self.omega_161, "omega_251_rad_s": self.omega_251,
                "max_p": self.max_p, "max_d": self.max_d, "cap_p": self.cap_p, "cap_d": self.cap_d,
                "designed_p": self.designed_p, "designed_d": self.designed_d, "statements": self.statements()}


def _first_lag(omega: np.ndarray, phase: np.ndarray, lag_deg: float) -> float:
    """The first frequency at or above FRQ_MIN where the lag reaches ``lag_deg``, interpolated linearly."""
    target = -math.radians(lag_deg)
    idx = np.flatnonzero((phase[1:] <= target) & (phase[:-1] > target) & (omega[1:] >= FRQ_MIN))
    if not idx.size:
        return math.nan
    i = int(idx[0])
    t = (target - phase[i]) / (phase[i + 1] - phase[i])
    return float(math.exp(math.log(omega[i]) + t * (math.log(omega[i + 1]) - math.log(omega[i]))))


def autotune_limits(plant: DiscretePlant, controller: ControllerSet, axis: str, *,
                    gyro_filter: bool = True, n: int = 4000) -> AutoTuneLimits:
    """AutoTune's max P and max D of ``axis`` on ``plant`` (module notes), beside ``controller``'s P and D."""
    ax = axis_named(axis)
    omega = design_grid(plant.dt, n, 0.5)
    G = plant.response(omega, [ax.rate], [ax.input])[0, 0] * np.sign(plant.mixer_gain[plant.inputs.index(ax.input)])
    if gyro_filter:
        G = G * biquad_lowpass(controller.gyro_filter_hz, plant.dt)(z_of(omega, plant.dt))
    ph = np.unwrap(np.angle(G))
    top = int(np.argmax(ph))
    ph = ph - 2 * math.pi * np.round(ph[top] / (2 * math.pi))
    ph[:top] = ph[top]  # the lag counts from the phase's peak
    mag = np.abs(G)
    w161, w251 = _first_lag(omega, ph, 161.0), _first_lag(omega, ph, 251.0)
    factor = 10.0 ** (MARGIN_DB / 20.0)

    def at(w: float) -> float:
        return float(np.exp(np.interp(math.log(w), np.log(omega), np.log(mag))))

    max_p = 1.0 / (at(w161) * factor) if math.isfinite(w161) else math.nan
    max_d = 1.0 / (w251 * at(w251) * factor) if math.isfinite(w251) else math.nan
    g = controller.gains[axis].to_dict()
    return AutoTuneLimits(axis, w161, w251, max_p, max_d, float(g["P"]), float(g["D"]), gyro_filter)
