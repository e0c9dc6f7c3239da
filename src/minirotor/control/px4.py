"""PX4's multicopter rate controller and attitude P, as transfer functions of z and step by step.

src/lib/rate_control/rate_control.cpp, ``RateControl::update``: with the rate error ``e = ω_sp − ω``,
``torque = P e + I_state − D ω̇_f + FF ω_sp``, then ``updateIntegral``: ``I_state += i_factor·I·e·T``
clamped to ±MC_RR_INT_LIM, with ``i_factor = max(0, 1 − (e/400°/s)²)`` and frozen in the direction
the allocator reports saturated.  The integrator is updated *after* the output, so it enters as
``I T/(z − 1)``.  src/modules/mc_rate_control/MulticopterRateControl.cpp multiplies P, I, D by
MC_ROLLRATE_K (FF is not).  ``ω̇_f`` is the backward difference of the gyro through the
IMU_DGYRO_CUTOFF biquad (src/modules/sensors/vehicle_angular_velocity/VehicleAngularVelocity.cpp);
the rate itself goes through the IMU_GYRO_CUTOFF biquad.  D acts on the measurement, not the error:
the loop is the same as a D-on-error loop, the set-point path is not (no derivative kick).
src/modules/mc_att_control/AttitudeControl.cpp: ``ω_sp = MC_ROLL_P·(attitude error)`` (linear about
hover), limited to MC_ROLLRATE_MAX.  Output normalised torque (±1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ..errors import ArgumentError
from .ardupilot import Biquad
from .._typing import ComplexArray
from .discrete import DiscreteTF, biquad_coefficients, biquad_lowpass, constant, difference, integrator

__all__ = ["PX4RateGains", "PX4RateEmulator", "PX4_RANGES", "PX4_DEFAULTS", "I_FACTOR_RATE"]

I_FACTOR_RATE = math.radians(400.0)
"""The rate error [rad/s] at which PX4's integrator gain factor ``1 − (e/400°/s)²`` reaches 0."""

PX4_RANGES: dict[str, tuple[float, float]] = {
    "P": (0.01, 0.6), "I": (0.0, 1.5), "D": (0.0, 0.25), "FF": (0.0, 1.0), "K": (0.01, 5.0), "INT_LIM": (0.0, 1.0),
    "ATT_P": (0.0, 12.0),
}
"""Ranges of mc_rate_control_params.yaml / mc_att_control_params.yaml (MC_ROLLRATE_P/I/D/FF/K,
MC_RR_INT_LIM, MC_ROLL_P)."""


@dataclass(frozen=True)
class PX4RateGains:
    """MC_ROLLRATE_P/I/D/FF/K, MC_RR_INT_LIM and MC_ROLL_P (ATT_P) of one axis."""

    P: float = 0.15
    I: float = 0.2  # noqa: E741
    D: float = 0.003
    FF: float = 0.0
    K: float = 1.0
    INT_LIM: float = 0.3
    ATT_P: float = 4.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ArgumentError(f"PX4 gain {f.name} = {v!r}; expected a finite value >= 0")

    def with_values(self, **values: float) -> PX4RateGains:
        unknown = sorted(set(values) - {f.name for f in fields(self)})
        if unknown:
            raise ArgumentError(f"unknown PX4 gains {unknown}; known: {[f.name for f in fields(self)]}")
        return replace(self, **values)

    def to_dict(self) -> dict[str, float]:
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}

    def error_path(self, dt: float) -> DiscreteTF:
        """``K (P + I T/(z − 1))`` from the rate error."""
        return (constant(self.P, dt) + integrator(dt, current=False) * self.I) * self.K

    def derivative_path(self, dt: float, dgyro_cutoff_hz: float) -> DiscreteTF:
        """``K D F_DG(z) (1 − z⁻¹)/T`` acting on the raw measured rate (subtracted)."""
        return biquad_lowpass(dgyro_cutoff_hz, dt) * difference(dt) * (self.K * self.D)

    def from_measurement(self, dt: float, gyro_cutoff_hz: float, dgyro_cutoff_hz: float) -> DiscreteTF:
        """Output per raw measured rate (set-point 0): ``−[K(P + I T/(z−1)) F_G + K D F_DG (1 − z⁻¹)/T]``."""
        return -(self.error_path(dt) * biquad_lowpass(gyro_cutoff_hz, dt) + self.derivative_path(dt, dgyro_cutoff_hz))

    def from_target(self, dt: float) -> DiscreteTF:
        """Output per rate set-point (measurement 0): ``K (P + I T/(z − 1)) + FF``."""
        return self.error_path(dt) + self.FF

    def from_attitude(self, dt: float) -> DiscreteTF:
        """Output per measured attitude (attitude set-point 0): ``−ATT_P·from_target``."""
        return self.from_target(dt) * (-self.ATT_P)


    def responses(self, z: ComplexArray, dt: float, gyro_hz: float,
                  dgyro_hz: float) -> tuple[ComplexArray, ComplexArray]:
        """``(from_measurement, from_attitude)`` at ``z`` in closed form (the design search's fast path)."""
        zi = 1.0 / z
        err = self.K * (self.P + self.I * dt * zi / (1.0 - zi))
        gyro, dgyro = _biquad(gyro_hz, dt, zi), _biquad(dgyro_hz, dt, zi)
        meas = err * gyro + self.K * self.D * dgyro * (1.0 - zi) / dt
        return -meas, -self.ATT_P * (err + self.FF)


def _biquad(cutoff_hz: float, dt: float, zi: ComplexArray) -> ComplexArray:
    b, a = biquad_coefficients(cutoff_hz, dt)
    return (b[0] + b[1] * zi + b[2] * zi * zi) / (a[0] + a[1] * zi + a[2] * zi * zi)


class PX4RateEmulator:
    """One PX4 rate axis stepped at the loop rate (RateControl::update and updateIntegral)."""

    def __init__(self, gains: PX4RateGains, dt: float, *, gyro_cutoff_hz: float = 0.0,
                 dgyro_cutoff_hz: float = 0.0, output_max: float = 1.0) -> None:
        self.g = gains
        self.dt = dt
        self.output_max = output_max
        self.gyro = Biquad(gyro_cutoff_hz, dt)
        self.dgyro = Biquad(dgyro_cutoff_hz, dt)
        self.integral = 0.0
        self.raw_last = 0.0
        self.started = False
        self.saturated = 0  # +1 / -1: the allocator's saturation in that direction on the last call

    def step(self, setpoint: float, gyro: float) -> float:
        g, dt = self.g, self.dt
        if not self.started:
            self.gyro.reset(gyro)
            self.dgyro.reset(0.0)
            self.raw_last = gyro
            self.started = True
        rate = self.gyro.apply(gyro)
        accel = self.dgyro.apply((gyro - self.raw_last) / dt)
        self.raw_last = gyro
        error = setpoint - rate
        raw = g.K * g.P * error + self.integral - g.K * g.D * accel + g.FF * setpoint
        out = min(max(raw, -self.output_max), self.output_max)
        # updateIntegral: no growth in the direction the allocator reported saturated (last call);
        # i_factor reduces the gain for large errors; the state is K·I·∫e, clamped to ±MC_RR_INT_LIM
        if not (self.saturated > 0 and error > 0) and not (self.saturated < 0 and error < 0):
            factor = max(0.0, 1.0 - (error / I_FACTOR_RATE) ** 2)
            self.integral = min(max(self.integral + factor * g.K * g.I * error * dt, -g.INT_LIM), g.INT_LIM)
        self.saturated = 1 if raw >= self.output_max else (-1 if raw <= -self.output_max else 0)
        return out
