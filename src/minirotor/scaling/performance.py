"""Hover performance: thrust margin (Eq. 27), climb (Eq. 29) and every computed characteristic of
Tables 5 and 6, for one vehicle or arrays of designs at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import overload

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import ScalingError
from .laws import ScalingLaw
from .laws import law as _law
from .rotor import (
    AIR_DENSITY,
    DYNAMIC_VISCOSITY,
    GRAVITY,
    SPEED_OF_SOUND,
    blade_loading,
    disc_loading,
    froude_number,
    induced_power,
    induced_velocity,
    inflow_ratio,
    thrust_coefficient,
    tip_mach,
    tip_reynolds,
    tip_speed,
)
from .vehicles import Vehicle, load_vehicle

__all__ = [
    "max_thrust",
    "max_climb_velocity",
    "RotorCharacteristics",
    "CHARACTERISTICS",
    "rotor_characteristics",
    "vehicle_characteristics",
    "scaled_characteristics",
    "thrust_to_weight_curve",
]

ArrayLike = float | FloatArray


def max_thrust(blade_loading_max: ArrayLike, blade_area: ArrayLike, rotor_speed: ArrayLike,
               radius: ArrayLike, *, air_density: float = AIR_DENSITY) -> FloatArray:
    """Blade-loading-limited thrust ``T_max = (c_T/σ)_max ρ A_b (ΩR)^2`` (Eq. 27) [N].

    Parameters
    ----------
    blade_loading_max : array_like
        (c_T/σ)_max [-], about 0.12 for a typical helicopter (seed, after Eq. 26).
    blade_area : array_like
        A_b [m^2].
    rotor_speed, radius : array_like
        Ω [rad/s], R [m].
    """
    v = tip_speed(rotor_speed, radius)
    limit = np.asarray(blade_loading_max, dtype=float)
    return limit * air_density * np.asarray(blade_area, dtype=float) * v * v


def max_climb_velocity(rotor_speed: ArrayLike, radius: ArrayLike, collective_max: ArrayLike) -> FloatArray:
    """Maximum vertical velocity ``w_max = -(4/3) ΩR Θ_0`` (Eq. 29) [m/s], z down (negative is climb).

    ``collective_max`` is the collective pitch range Θ_0 [rad].
    """
    return -4.0 / 3.0 * tip_speed(rotor_speed, radius) * np.asarray(collective_max, dtype=float)


@dataclass(frozen=True, slots=True)
class RotorCharacteristics:
    """Computed hover characteristics of one or many designs (Tables 5 and 6); read-only arrays.

    All arrays share the broadcast shape of the inputs.  A characteristic whose input was not given
    (no reference, blade area, chord, (c_T/σ)_max or collective range) is None.

    Attributes
    ----------
    scale_ratio : FloatArray or None
        N = R_ref / R [-] against the reference radius.
    froude_number : FloatArray
        (ΩR)^2 / (R g) (Eq. 17) [-].
    tip_mach : FloatArray
        ΩR / a [-].
    tip_speed : FloatArray
        ΩR [m/s].
    thrust_coefficient : FloatArray
        c_T in hover, T = W (Eq. 23) [-].
    disc_loading : FloatArray
        W / A [N/m^2].
    induced_velocity : FloatArray
        v_i (Eq. 24) [m/s].
    inflow_ratio : FloatArray
        λ_i (Eq. 25) [-].
    induced_power : FloatArray
        P_i = T v_i [W].
    tip_reynolds : FloatArray or None
        ρ ΩR c / μ [-].
    blade_loading : FloatArray or None
        Hover c_T/σ (Eq. 26) [-].
    thrust_max : FloatArray or None
        T_max (Eq. 27) [N].
    thrust_to_weight_max : FloatArray or None
        T_max / W [-].
    climb_velocity_max : FloatArray or None
        w_max (Eq. 29) [m/s], negative up.
    """

    scale_ratio: FloatArray | None
    froude_number: FloatArray
    tip_mach: FloatArray
    tip_speed: FloatArray
    thrust_coefficient: FloatArray
    disc_loading: FloatArray
    induced_velocity: FloatArray
    inflow_ratio: FloatArray
    induced_power: FloatArray
    tip_reynolds: FloatArray | None
    blade_loading: FloatArray | None
    thrust_max: FloatArray | None
    thrust_to_weight_max: FloatArray | None
    climb_velocity_max: FloatArray | None

    def to_dict(self) -> dict[str, FloatArray | None]:
        """The characteristics by field name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


CHARACTERISTICS: MappingProxyType[str, tuple[str, str]] = MappingProxyType(
    {
        "scale_ratio": ("scale ratio N", "-"),
        "froude_number": ("Froude number", "-"),
        "tip_mach": ("tip Mach number", "-"),
        "tip_speed": ("tip speed", "m/s"),
        "thrust_coefficient": ("hover c_T", "-"),
        "disc_loading": ("disc loading", "N/m^2"),
        "induced_velocity": ("induced velocity v_i", "m/s"),
        "inflow_ratio": ("inflow ratio lambda_i", "-"),
        "induced_power": ("induced power P_i", "W"),
        "tip_reynolds": ("tip Reynolds number", "-"),
        "blade_loading": ("hover c_T/sigma", "-"),
        "thrust_max": ("maximum thrust T_max", "N"),
        "thrust_to_weight_max": ("T_max/W", "-"),
        "climb_velocity_max": ("w_max", "m/s"),
    }
)
"""Label and unit of every field of :class:`RotorCharacteristics`."""


@overload
def _ro(x: FloatArray) -> FloatArray: ...
@overload
def _ro(x: None) -> None: ...
def _ro(x: FloatArray | None) -> FloatArray | None:
    return None if x is None else readonly(x)


def rotor_characteristics(
    weight: ArrayLike,
    radius: ArrayLike,
    rotor_speed: ArrayLike,
    *,
    blade_area: ArrayLike | None = None,
    chord: ArrayLike | None = None,
    blade_loading_max: ArrayLike | None = None,
    collective_max: ArrayLike | None = None,
    reference_radius: float | None = None,
    air_density: float = AIR_DENSITY,
    gravity: float = GRAVITY,
    speed_of_sound: float = SPEED_OF_SOUND,
    dynamic_viscosity: float = DYNAMIC_VISCOSITY,
) -> RotorCharacteristics:
    """Every hover characteristic of Tables 5 and 6 for arrays of designs (broadcast).

    Parameters
    ----------
    weight, radius, rotor_speed : array_like
        W [N] (hover thrust T = W), R [m], Ω [rad/s].
    blade_area, chord, blade_loading_max, collective_max : array_like, optional
        A_b [m^2], c [m], (c_T/σ)_max [-], Θ_0 [rad]; the characteristics that need them are None
        when they are not given.
    reference_radius : float, optional
        R of the reference vehicle [m] for the scale ratio N = R_ref / R (Table 5 uses the R-50).
    air_density, gravity, speed_of_sound, dynamic_viscosity : float
        ρ [kg/m^3], g [m/s^2], a [m/s], μ [Pa s]; defaults in :mod:`minirotor.scaling.rotor`.

    Examples
    --------
    >>> c = rotor_characteristics([431.0, 44.5], [1.52, 0.76], [89.0, 167.0], reference_radius=1.52)
    >>> c.scale_ratio.tolist(), c.thrust_coefficient.round(4).tolist()
    ([1.0, 2.0], [0.0026, 0.0012])
    """
    w = np.asarray(weight, dtype=float)
    r = np.asarray(radius, dtype=float)
    om = np.asarray(rotor_speed, dtype=float)
    for label, x in (("weight", w), ("radius", r), ("rotor_speed", om)):
        if not np.all(x > 0) or not np.all(np.isfinite(x)):
            raise ScalingError(f"{label} must be positive and finite in every design, got {x!r}")
    ct = thrust_coefficient(w, r, om, air_density=air_density)
    dl = disc_loading(w, r)
    vi = induced_velocity(dl, air_density=air_density)
    optional = [np.shape(x) for x in (blade_area, chord, blade_loading_max, collective_max) if x is not None]
    shape = np.broadcast_shapes(w.shape, r.shape, om.shape, *optional)

    def full(x: FloatArray) -> FloatArray:
        return np.broadcast_to(x, shape)

    tmax = None
    if blade_area is not None and blade_loading_max is not None:
        tmax = full(max_thrust(blade_loading_max, blade_area, om, r, air_density=air_density))
    reynolds = None if chord is None else full(tip_reynolds(
        om, r, chord, air_density=air_density, dynamic_viscosity=dynamic_viscosity))
    loading = None if blade_area is None else full(blade_loading(w, blade_area, om, r, air_density=air_density))
    climb = None if collective_max is None else full(max_climb_velocity(om, r, collective_max))
    return RotorCharacteristics(
        scale_ratio=None if reference_radius is None else _ro(full(float(reference_radius) / r)),
        froude_number=_ro(full(froude_number(om, r, gravity=gravity))),
        tip_mach=_ro(full(tip_mach(om, r, speed_of_sound=speed_of_sound))),
        tip_speed=_ro(full(tip_speed(om, r))),
        thrust_coefficient=_ro(full(ct)),
        disc_loading=_ro(full(dl)),
        induced_velocity=_ro(full(vi)),
        inflow_ratio=_ro(full(inflow_ratio(ct))),
        induced_power=_ro(full(induced_power(w, vi))),
        tip_reynolds=_ro(reynolds),
        blade_loading=_ro(loading),
        thrust_max=_ro(tmax),
        thrust_to_weight_max=None if tmax is None else _ro(tmax / w),
        climb_velocity_max=_ro(climb),
    )


def _reference_radius(reference: Vehicle | str | None) -> float | None:
    if reference is None:
        return None
    return (reference if isinstance(reference, Vehicle) else load_vehicle(reference)).radius


def vehicle_characteristics(vehicle: Vehicle | str, *, reference: Vehicle | str | None = "R-50",
                            air_density: float = AIR_DENSITY, gravity: float = GRAVITY,
                            speed_of_sound: float = SPEED_OF_SOUND,
                            dynamic_viscosity: float = DYNAMIC_VISCOSITY) -> RotorCharacteristics:
    """Tables 5 and 6 for one vehicle (0-d arrays); the scale ratio is against ``reference``."""
    v = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    return rotor_characteristics(
        v.weight, v.radius, v.rotor_speed,
        blade_area=v.get("blade_area"), chord=v.get("chord"),
        blade_loading_max=v.get("blade_loading_max"), collective_max=v.get("collective_max"),
        reference_radius=_reference_radius(reference),
        air_density=air_density, gravity=gravity, speed_of_sound=speed_of_sound,
        dynamic_viscosity=dynamic_viscosity,
    )


def scaled_characteristics(vehicle: Vehicle | str, scaling_law: ScalingLaw | str, scale: ArrayLike, *,
                           air_density: float = AIR_DENSITY, gravity: float = GRAVITY,
                           speed_of_sound: float = SPEED_OF_SOUND,
                           dynamic_viscosity: float = DYNAMIC_VISCOSITY) -> RotorCharacteristics:
    """Characteristics of a vehicle's design at every scale N in ``scale`` under a law (vectorised).

    The scale ratio in the result is N itself (relative to ``vehicle``).  Lengths go as 1/N, weight
    as 1/N^3, rotor speed as N^k (Table 4); blade loading limit and collective range carry over.
    """
    v = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    lw = _law(scaling_law)
    n = np.asarray(scale, dtype=float)
    if not np.all(np.isfinite(n)) or np.any(n <= 0):
        raise ScalingError(f"scale factors N must be positive and finite, got {scale!r}")
    length = n ** lw.exponent("length")
    area = v.get("blade_area")
    chord = v.get("chord")
    return rotor_characteristics(
        v.weight * n ** lw.exponent("weight"),
        v.radius * length,
        v.rotor_speed * n ** lw.exponent("frequency"),
        blade_area=None if area is None else area * n ** lw.exponent("area"),
        chord=None if chord is None else chord * length,
        blade_loading_max=v.get("blade_loading_max"), collective_max=v.get("collective_max"),
        reference_radius=v.radius,
        air_density=air_density, gravity=gravity, speed_of_sound=speed_of_sound,
        dynamic_viscosity=dynamic_viscosity,
    )


def thrust_to_weight_curve(thrust_to_weight_ref: float, scaling_law: ScalingLaw | str,
                           scale: ArrayLike) -> FloatArray:
    """``(T/W)_max`` at scale N from the reference value: ``(T/W)_ref N^(2k-1)`` (Eq. 27 over W).

    Froude: constant; Mach: ∝ N; constant rotor speed: ∝ 1/N (the three curves of Fig. 11).
    """
    if not math.isfinite(thrust_to_weight_ref) or thrust_to_weight_ref <= 0:
        raise ScalingError(f"{thrust_to_weight_ref=} must be positive and finite")
    n = np.asarray(scale, dtype=float)
    if not np.all(np.isfinite(n)) or np.any(n <= 0):
        raise ScalingError(f"scale factors N must be positive and finite, got {scale!r}")
    return thrust_to_weight_ref * n ** _law(scaling_law).thrust_to_weight_exponent
