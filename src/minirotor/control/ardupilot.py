"""ArduPilot's helicopter rate and attitude controllers, as transfer functions of z and step by step.

The structure follows the firmware (docs/control.md §2, §3):

* libraries/AC_PID/AC_PID.cpp, ``AC_PID::update_all``: the target through the FLTT low-pass, the error
  (filtered target − measurement) through FLTE, the derivative of the *filtered error* through FLTD,
  the integrator ``I += I·e·T`` updated before the output (so ``I T z/(z − 1)``), clamped to ±IMAX and
  frozen while the output is limited and the error would grow it; ``P·e + I + D·ė`` with PDMX clamping
  |P + D|; ``AC_PID::get_ff``: ``FF·target_f + D_FF·(target_f − target_f,prev)/T``;
* libraries/AC_PID/AC_HELI_PID.cpp, ``update_leaky_i``: beyond ±ILMI the integrator moves toward ±ILMI by
  the leak rate each call; libraries/AC_AttitudeControl/AC_AttitudeControl_Heli.cpp,
  ``rate_bf_to_motor_roll_pitch`` calls it with ``AC_ATTITUDE_HELI_RATE_INTEGRATOR_LEAK_RATE`` = 0.02
  before ``update_all``, adds ``get_ff()`` and clamps the sum to ±1;
* libraries/AC_AttitudeControl/AC_AttitudeControl.cpp: the rate target is ``ANG_P`` times the attitude
  error through ``sqrt_controller`` (libraries/AP_Math/control.cpp) with the ACCEL limit, the pilot's
  input through ``input_shaping_angle`` with time constant INPUT_TC (linearised as a first-order lag
  1/(TC s + 1), discretised as the FLTx low-pass at 1/(2π TC) Hz);
* the gyro on the feedback path through the INS_GYRO_FILTER biquad (libraries/Filter/LowPassFilter2p.cpp).

Units: rate error in rad/s, output normalised (±1), so P [1/(rad/s)], I [1/rad], D [1/(rad/s²)],
FF [1/(rad/s)], ANG_P [1/s]; filters in Hz (as the parameters are).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError
from .discrete import DiscreteTF, biquad_coefficients, constant, difference, integrator, lowpass, lowpass_alpha

__all__ = ["HELI_LEAK_RATE", "ACPIDGains", "ACPIDEmulator", "Biquad", "sqrt_controller", "HELI_RANGES",
           "HELI_DEFAULTS", "HELI_YAW_DEFAULTS"]

HELI_LEAK_RATE = 0.02
"""``AC_ATTITUDE_HELI_RATE_INTEGRATOR_LEAK_RATE``: fraction of the integrator beyond ILMI removed per call."""

HELI_RANGES: dict[str, tuple[float, float]] = {
    "P": (0.0, 0.35), "I": (0.0, 0.6), "D": (0.0, 0.03), "FF": (0.05, 0.5), "IMAX": (0.0, 1.0),
    "ILMI": (0.0, 1.0), "ANG_P": (3.0, 12.0), "INPUT_TC": (0.0, 1.0),
}
"""The ``@Range`` metadata of the heli rate and attitude parameters (AC_AttitudeControl_Heli.cpp,
AC_AttitudeControl.cpp); designed gains stay inside them."""


@dataclass(frozen=True)
class ACPIDGains:
    """The gains of one AC_PID rate controller plus its attitude loop (SI units as the firmware's).

    Attributes follow the parameter names ``ATC_RAT_RLL_<name>`` and ``ATC_ANG_RLL_P`` (ANG_P).
    ``FLTT``, ``FLTE``, ``FLTD`` are cut-offs in Hz (0 = no filter).  ``PDMX`` 0 = no clamp.
    """

    P: float = 0.024
    I: float = 0.15  # noqa: E741 (the firmware's name)
    D: float = 0.001
    FF: float = 0.15
    D_FF: float = 0.0
    IMAX: float = 0.4
    ILMI: float = 0.05
    FLTT: float = 20.0
    FLTE: float = 0.0
    FLTD: float = 20.0
    PDMX: float = 0.0
    ANG_P: float = 4.5

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ArgumentError(f"AC_PID gain {f.name} = {v!r}; expected a finite value >= 0")

    def with_values(self, **values: float) -> ACPIDGains:
        """A copy with some gains changed."""
        unknown = sorted(set(values) - {f.name for f in fields(self)})
        if unknown:
            raise ArgumentError(f"unknown AC_PID gains {unknown}; known: {[f.name for f in fields(self)]}")
        return replace(self, **values)

    def to_dict(self) -> dict[str, float]:
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}

    # ----------------------------------------------------------------------- transfer functions
    def pid(self, dt: float) -> DiscreteTF:
        """``P + I T z/(z − 1) + D F_D(z) (1 − z⁻¹)/T``: filtered error → P + I + D output (linear)."""
        return (constant(self.P, dt) + integrator(dt) * self.I + lowpass(self.FLTD, dt) * difference(dt) * self.D)

    def feedback(self, dt: float) -> DiscreteTF:
        """``C_fb = F_E(z)·PID(z)``: from the error (filtered target − measurement) to the output."""
        return lowpass(self.FLTE, dt) * self.pid(dt)

    def feedforward(self, dt: float) -> DiscreteTF:
        """``FF + D_FF (1 − z⁻¹)/T``, acting on the filtered target."""
        return constant(self.FF, dt) + difference(dt) * self.D_FF

    def target_filter(self, dt: float) -> DiscreteTF:
        """``F_T(z)``, the FLTT low-pass on the rate target."""
        return lowpass(self.FLTT, dt)

    def from_target(self, dt: float) -> DiscreteTF:
        """Output per rate target (measurement held at 0): ``F_T (C_fb + C_ff)``."""
        return self.target_filter(dt) * (self.feedback(dt) + self.feedforward(dt))

    def from_measurement(self, dt: float, gyro: DiscreteTF | None = None) -> DiscreteTF:
        """Output per measured rate (target 0), the gyro filter included: ``−C_fb·H_g``."""
        fb = self.feedback(dt)
        return -(fb * gyro if gyro is not None else fb)

    def from_attitude(self, dt: float) -> DiscreteTF:
        """Output per measured attitude (attitude target 0, linear P): ``−ANG_P F_T (C_fb + C_ff)``."""
        return self.from_target(dt) * (-self.ANG_P)

    def responses(self, z: ComplexArray, dt: float, gyro_hz: float) -> tuple[ComplexArray, ComplexArray]:
        """``(from_measurement, from_attitude)`` at ``z`` in closed form (the design search's fast path;
        equal to the transfer functions to rounding, tests/control/test_controllers.py)."""
        zi = 1.0 / z
        diff = (1.0 - zi) / dt
        fb = _lp(self.FLTE, dt, zi) * (self.P + self.I * dt / (1.0 - zi) + self.D * _lp(self.FLTD, dt, zi) * diff)
        ff = self.FF + self.D_FF * diff
        b, a = biquad_coefficients(gyro_hz, dt)
        gyro = (b[0] + b[1] * zi + b[2] * zi * zi) / (a[0] + a[1] * zi + a[2] * zi * zi)
        return -fb * gyro, -self.ANG_P * _lp(self.FLTT, dt, zi) * (fb + ff)


def _lp(cutoff_hz: float, dt: float, zi: ComplexArray) -> ComplexArray:
    """The first-order low-pass ``α/(1 − (1 − α) z⁻¹)`` at ``z⁻¹ = zi``."""
    alpha = lowpass_alpha(dt, cutoff_hz)
    return alpha / (1.0 - (1.0 - alpha) * zi)


class Biquad:
    """LowPassFilter2p stepped as the firmware does (direct form II, started at the first sample)."""

    def __init__(self, cutoff_hz: float, dt: float) -> None:
        (self.b0, self.b1, self.b2), (_, self.a1, self.a2) = biquad_coefficients(cutoff_hz, dt)
        self.enabled = not (self.b0 == 1.0 and self.b1 == 0.0)
        self.d1 = self.d2 = 0.0

    def reset(self, value: float = 0.0) -> None:
        """Start at the steady state of ``value`` (the firmware's reset on the first sample)."""
        self.d1 = self.d2 = value / (1.0 + self.a1 + self.a2) if self.enabled else 0.0

    def apply(self, x: float) -> float:
        if not self.enabled:
            return x
        d0 = x - self.d1 * self.a1 - self.d2 * self.a2
        y = d0 * self.b0 + self.d1 * self.b1 + self.d2 * self.b2
        self.d2, self.d1 = self.d1, d0
        return y


class ACPIDEmulator:
    """One heli rate axis of ArduPilot, stepped at the loop rate: AC_PID + leaky I + FF + clamp.

    :meth:`step` takes the rate target and the raw gyro rate [rad/s] of this loop and returns the
    normalised output (±1).  ``leaky_i`` is ``_flags_heli.leaky_i`` (ArduCopter sets it while not in
    dynamic flight, i.e. in hover); ``limit`` is the motors' saturation flag of the previous call.
    ``gyro_filter_hz`` is INS_GYRO_FILTER, applied at the loop rate.
    """

    def __init__(self, gains: ACPIDGains, dt: float, *, gyro_filter_hz: float = 0.0, leaky_i: bool = True,
                 leak_rate: float = HELI_LEAK_RATE, output_max: float = 1.0) -> None:
        self.g = gains
        self.dt = dt
        self.leaky_i = leaky_i
        self.leak_rate = leak_rate
        self.output_max = output_max
        self.alpha_t = lowpass_alpha(dt, gains.FLTT)
        self.alpha_e = lowpass_alpha(dt, gains.FLTE)
        self.alpha_d = lowpass_alpha(dt, gains.FLTD)
        self.gyro = Biquad(gyro_filter_hz, dt)
        self.target = self.error = self.derivative = self.integrator = 0.0
        self.target_last = 0.0
        self.limited = False
        self.started = False
        self.last: dict[str, float] = {}

    def _leak(self) -> None:  # AC_HELI_PID::update_leaky_i
        g = self.g
        if g.I == 0.0:
            return
        if self.integrator > g.ILMI:
            self.integrator -= (self.integrator - g.ILMI) * self.leak_rate
        elif self.integrator < -g.ILMI:
            self.integrator -= (self.integrator + g.ILMI) * self.leak_rate

    def step(self, target: float, gyro: float, *, limit: bool | None = None) -> float:
        """One call of the rate loop; returns the clamped normalised output."""
        g, dt = self.g, self.dt
        limit = self.limited if limit is None else limit
        if not self.started:  # the firmware's reset on the first call: no derivative kick
            self.gyro.reset(gyro)
        measured = self.gyro.apply(gyro)
        if self.leaky_i:
            self._leak()
        if not self.started:
            self.target = target
            self.error = target - measured
            self.derivative = 0.0
            self.target_last = self.target
            self.started = True
        else:
            self.target_last = self.target
            self.target += self.alpha_t * (target - self.target)
            error_last = self.error
            self.error += self.alpha_e * ((self.target - measured) - self.error)
            self.derivative += self.alpha_d * ((self.error - error_last) / dt - self.derivative)
        if g.I != 0.0:  # AC_PID::update_i: frozen while limited unless the error shrinks the integrator
            if not limit or (self.integrator > 0 > self.error) or (self.integrator < 0 < self.error):
                self.integrator = min(max(self.integrator + self.error * g.I * dt, -g.IMAX), g.IMAX)
        else:
            self.integrator = 0.0
        p_out, d_out = g.P * self.error, g.D * self.derivative
        if g.PDMX > 0.0 and abs(p_out + d_out) > g.PDMX:
            scale = g.PDMX / abs(p_out + d_out)
            p_out, d_out = p_out * scale, d_out * scale
        ff = g.FF * self.target + g.D_FF * (self.target - self.target_last) / dt
        raw = p_out + self.integrator + d_out + ff
        out = min(max(raw, -self.output_max), self.output_max)
        self.limited = abs(raw) >= self.output_max
        self.last = {"P": p_out, "I": self.integrator, "D": d_out, "FF": ff, "raw": raw}
        return out

    def run(self, targets: FloatArray, gyros: FloatArray) -> FloatArray:
        """Step through sequences of targets and measurements (open loop); the outputs."""
        return np.array([self.step(float(t), float(m)) for t, m in zip(targets, gyros, strict=True)])


def sqrt_controller(error: float, p: float, second_order_limit: float, dt: float) -> float:
    """libraries/AP_Math/control.cpp ``sqrt_controller``: linear ``p·error`` near zero, a square root
    beyond ``second_order_limit/p²`` (the acceleration limit), never overshooting in one step."""
    if second_order_limit <= 0.0:
        rate = error * p
    elif p == 0.0:
        rate = math.copysign(math.sqrt(2.0 * second_order_limit * abs(error)), error) if error else 0.0
    else:
        linear = second_order_limit / (p * p)
        if error > linear:
            rate = math.sqrt(2.0 * second_order_limit * (error - linear / 2.0))
        elif error < -linear:
            rate = -math.sqrt(2.0 * second_order_limit * (-error - linear / 2.0))
        else:
            rate = error * p
    if dt > 0.0:
        return min(max(rate, -abs(error) / dt), abs(error) / dt)
    return rate


HELI_DEFAULTS = ACPIDGains()
"""Roll/pitch defaults of AC_AttitudeControl_Heli.h: P 0.024, I 0.15, D 0.001, IMAX 0.4, FF 0.15,
filters 20 Hz, ILMI 0.05; ANG_P 4.5 (AC_ATTITUDE_CONTROL_ANGLE_P)."""
HELI_YAW_DEFAULTS = ACPIDGains(P=0.18, I=0.12, D=0.003, FF=0.024, IMAX=0.4, ILMI=0.0, FLTT=20.0, FLTE=2.5,
                               FLTD=20.0)
"""Yaw defaults of AC_AttitudeControl_Heli.h (P 0.18, I 0.12, D 0.003, IMAX 0.4, FF 0.024)."""

