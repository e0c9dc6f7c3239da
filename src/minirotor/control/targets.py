"""The two firmware targets: their gains per axis, the blocks they put around the plant, their ranges.

``ardupilot-heli``: AC_PID rate loops with FF, the INS_GYRO_FILTER biquad on the gyro, ANG_P attitude
loops and INPUT_TC (:mod:`.ardupilot`).  ``px4``: the rate controller with D on the measurement,
IMU_GYRO_CUTOFF and IMU_DGYRO_CUTOFF, MC_ROLL_P (:mod:`.px4`).
"""

from __future__ import annotations

import functools

import numpy as np
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Literal, Union

from .._typing import ComplexArray
from ..errors import ArgumentError
from .ardupilot import HELI_DEFAULTS, HELI_RANGES, HELI_YAW_DEFAULTS, ACPIDGains
from .discrete import biquad_lowpass
from .loops import Block, Realised
from .realise import StateSpace, axis_state_space
from .plant import AXES, Axis
from .px4 import PX4_RANGES, PX4RateGains

__all__ = ["TARGETS", "TargetName", "Gains", "ControllerSet", "axis_named", "default_controller"]

TargetName = Literal["ardupilot-heli", "px4"]
TARGETS: tuple[str, ...] = ("ardupilot-heli", "px4")
Gains = Union[ACPIDGains, PX4RateGains]


def axis_named(name: str) -> Axis:
    for ax in AXES:
        if ax.name == name:
            return ax
    raise ArgumentError(f"axis {name!r}; expected one of {[a.name for a in AXES]}")


@dataclass(frozen=True)
class ControllerSet:
    """Every loop of one firmware target at a loop rate: gains per axis and the filters.

    ``gyro_filter_hz`` is INS_GYRO_FILTER (ArduPilot) or IMU_GYRO_CUTOFF (PX4); ``dgyro_filter_hz``
    IMU_DGYRO_CUTOFF (PX4 only); ``input_tc`` ATC_INPUT_TC [s] (ArduPilot only).
    """

    target: str
    loop_rate_hz: float
    gains: Mapping[str, Gains]
    gyro_filter_hz: float = 20.0
    dgyro_filter_hz: float = 20.0
    input_tc: float = 0.15
    attitude: bool = True
    extra: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.target not in TARGETS:
            raise ArgumentError(f"target {self.target!r}; expected one of {list(TARGETS)}")
        kind = ACPIDGains if self.target == "ardupilot-heli" else PX4RateGains
        for name, g in self.gains.items():
            axis_named(name)
            if not isinstance(g, kind):
                raise ArgumentError(f"axis {name!r}: gains of type {type(g).__name__} for target {self.target!r}; "
                                    f"expected {kind.__name__}")

    @property
    def dt(self) -> float:
        return 1.0 / self.loop_rate_hz

    @property
    def ranges(self) -> Mapping[str, tuple[float, float]]:
        return HELI_RANGES if self.target == "ardupilot-heli" else PX4_RANGES

    @property
    def attitude_gain_name(self) -> str:
        return "ANG_P" if self.target == "ardupilot-heli" else "ATT_P"

    def with_gains(self, axis: str, gains: Gains) -> ControllerSet:
        new = dict(self.gains)
        new[axis] = gains
        return replace(self, gains=new)

    def axis_blocks(self, axis: str, *, attitude: bool | None = None) -> list[Block]:
        """The blocks of one axis: rate feedback and (unless ``attitude`` is False) attitude feedback."""
        use_att = self.attitude if attitude is None else attitude
        return list(_axis_blocks(axis, self.gains[axis], self.dt, self.gyro_filter_hz, self.dgyro_filter_hz, use_att))

    def blocks(self, *, attitude: bool | None = None, axes: tuple[str, ...] | None = None) -> list[Block]:
        out: list[Block] = []
        for name in axes if axes is not None else tuple(self.gains):
            out += self.axis_blocks(name, attitude=attitude)
        return out

    def axis_responses(self, axis: str, z: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
        """``(K_rate(z), K_attitude(z))`` of one axis in closed form (K_attitude 0 without the attitude loop)."""
        g = self.gains[axis]
        if isinstance(g, ACPIDGains):
            kr, ka = g.responses(z, self.dt, self.gyro_filter_hz)
        else:
            kr, ka = g.responses(z, self.dt, self.gyro_filter_hz, self.dgyro_filter_hz)
        return kr, (ka if self.attitude else np.zeros_like(ka))

    def realised(self, *, attitude: bool | None = None) -> list[Realised]:
        """Each axis's controller as one state space (shared integrator once), for eigenvalues."""
        use_att = self.attitude if attitude is None else attitude
        out = []
        for name, g in self.gains.items():
            ax = axis_named(name)
            out.append(Realised(ax.input, (ax.rate, ax.attitude),
                                _realised(g, self.dt, self.gyro_filter_hz, self.dgyro_filter_hz, use_att)))
        return out

    def to_dict(self) -> dict[str, object]:
        return {"target": self.target, "loop_rate_hz": self.loop_rate_hz, "gyro_filter_hz": self.gyro_filter_hz,
                "dgyro_filter_hz": self.dgyro_filter_hz if self.target == "px4" else None,
                "input_tc_s": self.input_tc if self.target == "ardupilot-heli" else None,
                "gains": {a: g.to_dict() for a, g in self.gains.items()}}


@functools.lru_cache(maxsize=2048)
def _axis_blocks(axis: str, g: Gains, dt: float, gyro_hz: float, dgyro_hz: float, attitude: bool) -> tuple[Block, ...]:
    ax = axis_named(axis)
    if isinstance(g, ACPIDGains):
        blocks = [Block(ax.input, ax.rate, g.from_measurement(dt, biquad_lowpass(gyro_hz, dt)))]
    else:
        blocks = [Block(ax.input, ax.rate, g.from_measurement(dt, gyro_hz, dgyro_hz))]
    if attitude:
        blocks.append(Block(ax.input, ax.attitude, g.from_attitude(dt)))
    return tuple(blocks)


@functools.lru_cache(maxsize=2048)
def _realised(g: Gains, dt: float, gyro_hz: float, dgyro_hz: float, attitude: bool) -> StateSpace:
    return axis_state_space(g, dt, gyro_hz, dgyro_hz, attitude)


def default_controller(target: str, loop_rate_hz: float, axes: tuple[str, ...]) -> ControllerSet:
    """The firmware's default gains on ``axes`` (AC_AttitudeControl_Heli.h; mc_rate_control_params.yaml)."""
    if target == "ardupilot-heli":
        gains: dict[str, Gains] = {a: (HELI_YAW_DEFAULTS if a == "yaw" else HELI_DEFAULTS) for a in axes}
        return ControllerSet(target, loop_rate_hz, gains, gyro_filter_hz=20.0)
    if target == "px4":
        gains = {a: (PX4RateGains(P=0.2, I=0.1, D=0.0, ATT_P=2.8) if a == "yaw" else PX4RateGains()) for a in axes}
        return ControllerSet(target, loop_rate_hz, gains, gyro_filter_hz=40.0, dgyro_filter_hz=20.0)
    raise ArgumentError(f"target {target!r}; expected one of {list(TARGETS)}")
