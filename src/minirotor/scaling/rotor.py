"""Main-rotor aerodynamics near hover (seed Eqs. 17, 23–26), vectorised over arrays of designs.

Every function broadcasts its array arguments (numpy rules), so a sweep over a million designs is one
call.  Air properties and gravity are keyword parameters with the defaults below.

Defaults
--------
``AIR_DENSITY`` 1.225 kg/m^3 and ``DYNAMIC_VISCOSITY`` 1.789e-5 Pa s are the ISA sea-level values;
``GRAVITY`` 9.81 m/s^2 is the value the seed's Froude numbers and Eq. 28 use.  The seed does not state
its speed of sound: ``SPEED_OF_SOUND`` 332 m/s is recovered from the Mach column of Table 5 by
:func:`speed_of_sound_bounds` (the values consistent with all six printed Mach numbers, allowing for
the rounding of the printed radii and rotor speeds, lie in 330.3–335.5 m/s; the least-squares fit to
the printed values is 331.8 m/s).  It is not the ISA 340.3 m/s, which gives Mach 0.72 for the UH-1H
instead of the printed 0.75.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ..constants import AIR_DENSITY, DYNAMIC_VISCOSITY, GRAVITY
from ..errors import ScalingError

__all__ = [
    "AIR_DENSITY",
    "GRAVITY",
    "SPEED_OF_SOUND",
    "DYNAMIC_VISCOSITY",
    "disc_area",
    "tip_speed",
    "froude_number",
    "tip_mach",
    "thrust_coefficient",
    "disc_loading",
    "induced_velocity",
    "inflow_ratio",
    "induced_power",
    "tip_reynolds",
    "blade_loading",
    "speed_of_sound_bounds",
]

SPEED_OF_SOUND = 332.0
"""Speed of sound [m/s], recovered from seed Table 5's Mach column (see the module notes)."""

ArrayLike = float | FloatArray


def _arr(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=float)


def disc_area(radius: ArrayLike) -> FloatArray:
    """Rotor disc area ``A = π R^2`` [m^2] from the radius R [m]."""
    r = _arr(radius)
    return np.pi * r * r


def tip_speed(rotor_speed: ArrayLike, radius: ArrayLike) -> FloatArray:
    """Blade tip speed ``ΩR`` [m/s] from rotor speed Ω [rad/s] and radius R [m]."""
    return _arr(rotor_speed) * _arr(radius)


def froude_number(rotor_speed: ArrayLike, radius: ArrayLike, *, gravity: float = GRAVITY) -> FloatArray:
    """Froude number ``F = V^2 / (L g)`` with ``V = ΩR``, ``L = R`` (Eq. 17) [-].

    Examples
    --------
    >>> round(float(froude_number(89.0, 1.52)))   # R-50, Table 5 prints 1,230
    1227
    """
    v = tip_speed(rotor_speed, radius)
    return v * v / (_arr(radius) * gravity)


def tip_mach(rotor_speed: ArrayLike, radius: ArrayLike, *,
             speed_of_sound: float = SPEED_OF_SOUND) -> FloatArray:
    """Tip Mach number ``ΩR / a`` [-] (Table 5)."""
    return tip_speed(rotor_speed, radius) / speed_of_sound


def thrust_coefficient(thrust: ArrayLike, radius: ArrayLike, rotor_speed: ArrayLike, *,
                       air_density: float = AIR_DENSITY) -> FloatArray:
    """Thrust coefficient ``c_T = T / (ρ A (ΩR)^2)`` (Eq. 23) [-]; in hover T = W [N]."""
    v = tip_speed(rotor_speed, radius)
    return _arr(thrust) / (air_density * disc_area(radius) * v * v)


def disc_loading(thrust: ArrayLike, radius: ArrayLike) -> FloatArray:
    """Disc loading ``DL = T / A`` [N/m^2] (Table 6)."""
    return _arr(thrust) / disc_area(radius)


def induced_velocity(disc_load: ArrayLike, *, air_density: float = AIR_DENSITY) -> FloatArray:
    """Hover induced velocity ``v_i = sqrt(DL / 2ρ)`` (Eq. 24) [m/s] from the disc loading [N/m^2]."""
    return np.sqrt(_arr(disc_load) / (2.0 * air_density))


def inflow_ratio(thrust_coeff: ArrayLike) -> FloatArray:
    """Hover induced inflow ratio ``λ_i = v_i / ΩR = sqrt(c_T / 2)`` (Eq. 25) [-]."""
    return np.sqrt(_arr(thrust_coeff) / 2.0)


def induced_power(thrust: ArrayLike, induced_vel: ArrayLike) -> FloatArray:
    """Ideal induced power in hover ``P_i = T v_i`` [W] (thrust [N], induced velocity [m/s])."""
    return _arr(thrust) * _arr(induced_vel)


def tip_reynolds(rotor_speed: ArrayLike, radius: ArrayLike, chord: ArrayLike, *,
                 air_density: float = AIR_DENSITY,
                 dynamic_viscosity: float = DYNAMIC_VISCOSITY) -> FloatArray:
    """Blade tip Reynolds number ``Re = ρ ΩR c / μ`` [-] (Table 6); chord c [m]."""
    return air_density * tip_speed(rotor_speed, radius) * _arr(chord) / dynamic_viscosity


def blade_loading(thrust: ArrayLike, blade_area: ArrayLike, rotor_speed: ArrayLike, radius: ArrayLike, *,
                  air_density: float = AIR_DENSITY) -> FloatArray:
    """Blade loading coefficient ``c_T/σ = T / (ρ A_b (ΩR)^2)`` (Eq. 26) [-]; blade area A_b [m^2]."""
    v = tip_speed(rotor_speed, radius)
    return _arr(thrust) / (air_density * _arr(blade_area) * v * v)


def speed_of_sound_bounds(tip_speed_low: ArrayLike, tip_speed_high: ArrayLike, mach: ArrayLike, *,
                          mach_half_unit: ArrayLike = 0.005) -> tuple[float, float, float]:
    """Speeds of sound consistent with a column of printed Mach numbers.

    Each printed Mach number ``M`` (rounded to ± ``mach_half_unit``) of a tip speed known to lie in
    ``[tip_speed_low, tip_speed_high]`` [m/s] allows ``a`` in
    ``[V_low / (M + h), V_high / (M - h)]``; the speed of sound of the table lies in the intersection.

    Returns
    -------
    (low, high, least_squares)
        The interval [m/s] (``low > high`` when no single speed of sound fits every row) and the value
        minimising ``Σ (V/a - M)^2`` over the mid tip speeds.
    """
    lo, hi, m = _arr(tip_speed_low), _arr(tip_speed_high), _arr(mach)
    h = _arr(mach_half_unit)
    if np.any(lo > hi) or np.any(m - h <= 0):
        raise ScalingError("need tip_speed_low <= tip_speed_high and mach > mach_half_unit in every row")
    low = float(np.max(lo / (m + h)))
    high = float(np.min(hi / (m - h)))
    v = 0.5 * (lo + hi)
    least_squares = float(np.sum(v * v) / np.sum(v * m))
    return low, high, least_squares
