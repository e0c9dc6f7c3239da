"""Agility and manoeuvring: thrust margin, bank, turn radius, rectilinear acceleration (Eqs. 28, 30).

The seed's "Maneuvering and Flight Operations": at a given speed the minimum turn radius follows from
the maximum thrust-to-weight ratio ``L̄``; a level coordinated turn at ``L̄`` banks to
``cos φ̄ = 1 / L̄`` and accelerates sideways at ``g L̄ sin φ̄``, so

    ρ_min = v^2 / (g L̄ sin φ̄)                                  (Eq. 30, with g written explicitly)

(the seed prints ``v^2 / L̄ sin φ̄`` with ``L̄`` in g).  The same tilt gives the maximum rectilinear
acceleration ``ā_x = L̄ sin φ̄`` [g].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import ScalingError
from .laws import ScalingLaw
from .laws import law as _law
from .rotor import GRAVITY

__all__ = [
    "thrust_to_weight_from_heave",
    "bank_angle_max",
    "turn_radius_min",
    "acceleration_max",
    "turn_space",
    "time_to_velocity_change",
    "time_to_displacement",
    "Agility",
    "agility",
    "ManoeuvreScaling",
    "manoeuvre_scaling",
]

ArrayLike = float | FloatArray


def _lift_ratio(thrust_to_weight: ArrayLike) -> FloatArray:
    lbar = np.asarray(thrust_to_weight, dtype=float)
    if not np.all(np.isfinite(lbar)) or np.any(lbar < 1.0):
        raise ScalingError(f"thrust_to_weight {thrust_to_weight!r} must be at least 1 (the vehicle must hover)")
    return lbar


def thrust_to_weight_from_heave(heave_acceleration_max: ArrayLike, *, gravity: float = GRAVITY) -> FloatArray:
    """``T_max/W = m a_z,max / (m g) = a_z,max / g`` (Eq. 28) [-] from a_z,max [m/s^2].

    Examples
    --------
    >>> thrust_to_weight_from_heave([21.0, 11.0]).round(2).tolist()   # X-Cell, R-50: 2.1 and 1.1
    [2.14, 1.12]
    """
    return np.asarray(heave_acceleration_max, dtype=float) / gravity


def bank_angle_max(thrust_to_weight: ArrayLike) -> FloatArray:
    """Maximum bank angle of a level turn ``φ̄ = arccos(1 / L̄)`` [rad]."""
    return np.arccos(1.0 / _lift_ratio(thrust_to_weight))


def acceleration_max(thrust_to_weight: ArrayLike, *, gravity: float = GRAVITY) -> FloatArray:
    """Maximum level acceleration ``ā = g L̄ sin φ̄ = g sqrt(L̄^2 - 1)`` [m/s^2]."""
    lbar = _lift_ratio(thrust_to_weight)
    return gravity * np.sqrt(lbar * lbar - 1.0)


def turn_radius_min(speed: ArrayLike, thrust_to_weight: ArrayLike, *, gravity: float = GRAVITY) -> FloatArray:
    """Minimum level turn radius ``ρ_min = v^2 / (g L̄ sin φ̄)`` (Eq. 30) [m]; speed v [m/s].

    Infinite for ``L̄ = 1`` (no thrust margin, no turn).
    """
    v = np.asarray(speed, dtype=float)
    a = acceleration_max(thrust_to_weight, gravity=gravity)
    with np.errstate(divide="ignore"):
        return v * v / a


def turn_space(speed: ArrayLike, thrust_to_weight: ArrayLike, *, gravity: float = GRAVITY) -> FloatArray:
    """Lateral space of a 180° turn at the minimum radius, ``2 ρ_min`` [m]."""
    return 2.0 * turn_radius_min(speed, thrust_to_weight, gravity=gravity)


def time_to_velocity_change(velocity_change: ArrayLike, acceleration: ArrayLike) -> FloatArray:
    """Time to change speed by Δv at constant acceleration, ``Δv / a`` [s] (Δv [m/s], a [m/s^2])."""
    return np.abs(np.asarray(velocity_change, dtype=float)) / np.asarray(acceleration, dtype=float)


def time_to_displacement(displacement: ArrayLike, acceleration: ArrayLike) -> FloatArray:
    """Time to move a distance d from rest at constant acceleration, ``sqrt(2 d / a)`` [s]."""
    d = np.abs(np.asarray(displacement, dtype=float))
    return np.sqrt(2.0 * d / np.asarray(acceleration, dtype=float))


@dataclass(frozen=True, slots=True)
class Agility:
    """Manoeuvre limits at one or many speeds for a given thrust margin.

    Attributes
    ----------
    thrust_to_weight : float
        L̄ = (T/W)_max [-].
    speed : FloatArray
        Flight speeds v [m/s].
    bank_angle : float
        φ̄ [rad].
    acceleration : float
        ā = g L̄ sin φ̄ [m/s^2].
    turn_radius : FloatArray
        ρ_min at each speed (Eq. 30) [m].
    turn_space : FloatArray
        2 ρ_min, the space of a 180° turn [m].
    turn_time : FloatArray
        π ρ_min / v, the time of a 180° turn [s].
    gravity : float
        g [m/s^2].
    """

    thrust_to_weight: float
    speed: FloatArray
    bank_angle: float
    acceleration: float
    turn_radius: FloatArray
    turn_space: FloatArray
    turn_time: FloatArray
    gravity: float

    @property
    def acceleration_g(self) -> float:
        """ā in units of g [-] (``L̄ sin φ̄`` as the seed prints it)."""
        return self.acceleration / self.gravity


def agility(thrust_to_weight: float, speed: ArrayLike, *, gravity: float = GRAVITY) -> Agility:
    """Bank angle, acceleration and turn radius for ``L̄ = thrust_to_weight`` at ``speed`` [m/s].

    Examples
    --------
    >>> a = agility(2.1, 5.0)          # MIT X-Cell, seed: 62 deg, 1.4 m
    >>> round(float(np.degrees(a.bank_angle))), round(float(a.turn_radius), 1)
    (62, 1.4)
    """
    lbar = float(_lift_ratio(thrust_to_weight))
    v = np.asarray(speed, dtype=float)
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ScalingError(f"speed {np.atleast_1d(v).tolist()} m/s: expected positive finite speeds")
    radius = turn_radius_min(v, lbar, gravity=gravity)
    return Agility(
        thrust_to_weight=lbar,
        speed=readonly(v),
        bank_angle=float(bank_angle_max(lbar)),
        acceleration=float(acceleration_max(lbar, gravity=gravity)),
        turn_radius=readonly(radius),
        turn_space=readonly(2.0 * radius),
        turn_time=readonly(np.pi * radius / v),
        gravity=gravity,
    )


@dataclass(frozen=True, slots=True)
class ManoeuvreScaling:
    """Exponents of N of the manoeuvre quantities under one law (seed, Maneuvering and Flight Operations).

    Attributes
    ----------
    law : ScalingLaw
    acceleration : float
        ā_x, ā_y ∝ N^e, following (T/W)_max ∝ N^(2k-1) for ``L̄ ≫ 1`` (Mach: N; Froude: 1).
    time_to_velocity_change : float
        Δv / ā ∝ N^-(2k-1) (Mach: 1/N).
    time_to_displacement : float
        sqrt(2 d / ā) ∝ N^-(2k-1)/2 (Mach: 1/√N).
    angular_acceleration : float
        Angular acceleration per unit cyclic, L_b-like ∝ N^2k (Mach: N^2; Froude: N).
    time_to_attitude_change : float
        ∝ N^-k (Mach: 1/N; Froude: 1/√N).
    """

    law: ScalingLaw
    acceleration: float
    time_to_velocity_change: float
    time_to_displacement: float
    angular_acceleration: float
    time_to_attitude_change: float


def manoeuvre_scaling(scaling_law: ScalingLaw | str) -> ManoeuvreScaling:
    """Scale laws of acceleration and manoeuvre times for a scaling law.

    Fixed absolute velocity changes and displacements; the rectilinear acceleration taken as the
    thrust margin's law (exact for ``L̄ ≫ 1``, the seed's approximation).

    Examples
    --------
    >>> m = manoeuvre_scaling("mach")
    >>> m.time_to_velocity_change, m.time_to_displacement, m.time_to_attitude_change
    (-1.0, -0.5, -1.0)
    """
    lw = _law(scaling_law)
    e = lw.thrust_to_weight_exponent
    return ManoeuvreScaling(
        law=lw,
        acceleration=e,
        time_to_velocity_change=-e + 0.0,
        time_to_displacement=-e / 2.0 + 0.0,
        angular_acceleration=lw.exponent("angular acceleration"),
        time_to_attitude_change=lw.exponent("time constant"),
    )
