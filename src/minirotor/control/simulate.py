"""Closed-loop time responses with the firmware's nonlinear controllers stepped on the sampled model.

The sampled plant (with its delay lines) runs at the loop rate; each axis's emulator (:mod:`.ardupilot`,
:mod:`.px4`) reads the raw rate and returns its clamped output; ArduPilot's attitude loop runs
``sqrt_controller`` with the acceleration limit on the attitude error, its target shaped by INPUT_TC (a
first-order lag, the discrete low-pass at 1/(2π TC) Hz), and roll and pitch share the cyclic circle
(AP_MotorsHeli_Single.cpp ``move_actuators``: when |(roll, pitch)| > 1 both are scaled back to the
circle and the axes flagged limited); PX4's attitude P is linear, its rate set-point limited to
MC_ROLLRATE_MAX.  Scenarios (docs/control.md §11): an attitude step, a rate step (the axis's attitude
loop off, as in ACRO), and a step disturbance added at the actuator with the targets at zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray
from ..errors import ArgumentError
from .ardupilot import ACPIDEmulator, ACPIDGains, sqrt_controller
from .discrete import lowpass_alpha
from .plant import AXES
from .px4 import PX4RateEmulator

__all__ = ["StepResponse", "closed_loop_response", "design_scenarios", "HELI_ACCEL_MAX", "PX4_RATE_MAX"]

HELI_ACCEL_MAX = math.radians(1100.0)
"""ATC_ACCEL_R_MAX of the heli defaults, 110000 cdeg/s² [rad/s²] (AC_AttitudeControl_Heli.h)."""
PX4_RATE_MAX = math.radians(220.0)
"""MC_ROLLRATE_MAX default [rad/s]."""


@dataclass(frozen=True)
class StepResponse:
    """One scenario's time histories: per axis rate [rad/s], attitude [rad], output (normalised)."""

    scenario: str
    axis: str
    amplitude: float
    time: FloatArray
    rate: dict[str, FloatArray]
    attitude: dict[str, FloatArray]
    output: dict[str, FloatArray]

    @property
    def response(self) -> FloatArray:
        return self.rate[self.axis] if self.scenario == "rate" else self.attitude[self.axis]

    def metrics(self) -> dict[str, float]:
        """Overshoot [%] (of the commanded step; for the disturbance the peak deviation), the 2 % settling
        time [s] and the peak |output| of every axis."""
        y = self.response
        peak = max(float(np.max(np.abs(v))) for v in self.output.values())
        if self.scenario == "disturbance":
            return {"peak_deviation": float(np.max(np.abs(y))), "final": float(y[-1]), "peak_output": peak}
        target = self.amplitude
        over = 100.0 * (float(np.max(y * np.sign(target))) - abs(target)) / abs(target)
        outside = np.flatnonzero(np.abs(y - target) > 0.02 * abs(target))
        settle = float(self.time[outside[-1] + 1]) if outside.size and outside[-1] + 1 < y.size else (
            math.inf if outside.size else 0.0)
        return {"overshoot_percent": max(over, 0.0), "settling_time_s": settle, "peak_output": peak}

    def to_dict(self) -> dict[str, object]:
        return {"scenario": self.scenario, "axis": self.axis, "amplitude": self.amplitude, **self.metrics()}


def closed_loop_response(design, axis: str, scenario: str = "attitude", amplitude: float = math.radians(10.0),
                         duration: float = 2.0, accel_max: float = HELI_ACCEL_MAX) -> StepResponse:
    """Simulate ``scenario`` ("attitude", "rate" or "disturbance") on ``design`` (a ControllerDesign)."""
    if scenario not in ("attitude", "rate", "disturbance"):
        raise ArgumentError(f"scenario {scenario!r}; expected attitude, rate or disturbance")
    c, plant = design.controller, design.plant
    axes = [a for a in AXES if a.name in c.gains]
    if axis not in [a.name for a in axes]:
        raise ArgumentError(f"axis {axis!r} is not controlled; controlled: {[a.name for a in axes]}")
    dt = c.dt
    inputs = [a.input for a in axes]
    A, B, _ = plant.state_space(inputs)
    rows_rate = plant.state_rows([a.rate for a in axes], A.shape[0])
    rows_att = plant.state_rows([a.attitude for a in axes], A.shape[0])
    emus: dict[str, ACPIDEmulator | PX4RateEmulator] = {}
    for a in axes:
        g = c.gains[a.name]
        if isinstance(g, ACPIDGains):
            emus[a.name] = ACPIDEmulator(g, dt, gyro_filter_hz=c.gyro_filter_hz)
        else:
            emus[a.name] = PX4RateEmulator(g, dt, gyro_cutoff_hz=c.gyro_filter_hz, dgyro_cutoff_hz=c.dgyro_filter_hz)
    n = int(round(duration / dt)) + 1
    x = np.zeros(A.shape[0])
    shaped = {a.name: 0.0 for a in axes}
    alpha_tc = lowpass_alpha(dt, 1.0 / (2 * math.pi * c.input_tc)) if c.input_tc > 0 else 1.0
    out = {a.name: np.zeros(n) for a in axes}
    rate = {a.name: np.zeros(n) for a in axes}
    att = {a.name: np.zeros(n) for a in axes}
    for k in range(n):
        r_meas, a_meas = rows_rate @ x, rows_att @ x
        u = np.zeros(len(axes))
        for i, a in enumerate(axes):
            rate[a.name][k], att[a.name][k] = r_meas[i], a_meas[i]
            g = c.gains[a.name]
            if scenario == "rate" and a.name == axis:
                target = amplitude
            else:
                cmd = amplitude if (scenario == "attitude" and a.name == axis) else 0.0
                shaped[a.name] += alpha_tc * (cmd - shaped[a.name])
                err = shaped[a.name] - a_meas[i]
                if isinstance(g, ACPIDGains):
                    target = sqrt_controller(err, g.ANG_P, accel_max, dt)
                else:
                    target = min(max(g.ATT_P * err, -PX4_RATE_MAX), PX4_RATE_MAX)
            u[i] = emus[a.name].step(target, float(r_meas[i]))
        names = [a.name for a in axes]
        if "roll" in names and "pitch" in names and c.target == "ardupilot-heli":
            i, j = names.index("roll"), names.index("pitch")
            norm = math.hypot(u[i], u[j])
            if norm > 1.0:  # the cyclic circle: both scaled back, both flagged limited
                u[i], u[j] = u[i] / norm, u[j] / norm
                for name in ("roll", "pitch"):
                    emu = emus[name]
                    if isinstance(emu, ACPIDEmulator):
                        emu.limited = True
        for i, a in enumerate(axes):
            out[a.name][k] = u[i]
        applied = u.copy()
        if scenario == "disturbance":
            applied[names.index(axis)] += amplitude
        x = A @ x + B @ applied
    return StepResponse(scenario, axis, amplitude, np.arange(n) * dt, rate, att, out)


def design_scenarios(design) -> list[StepResponse]:
    """The design's own scenarios on every designed axis: a 10° attitude step, a 30°/s rate step and a
    0.05 step disturbance at the actuator (what ``minirotor design`` and its report chapter show)."""
    out = []
    for axis in design.axes:
        out.append(closed_loop_response(design, axis, "attitude", math.radians(10.0)))
        out.append(closed_loop_response(design, axis, "rate", math.radians(30.0)))
        out.append(closed_loop_response(design, axis, "disturbance", 0.05))
    return out
