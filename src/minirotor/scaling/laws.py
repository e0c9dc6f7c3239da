"""Scaling laws as data: Froude, Mach, constant rotor speed and any rotor-speed exponent (Table 4).

A model exists at scale ``N`` relative to a prototype when ``R_m = R_p / N`` (seed, "Effect of Size on
Rotorcraft Dynamics"); ``N > 1`` is the smaller vehicle.  Every law here keeps geometric similarity and
equal vehicle and air densities, and differs only in how the rotor speed follows the size:

    Ω_m = Ω_p N^k,     k = 1/2 (Froude, Eq. 18),  k = 1 (Mach, Eq. 21),  k = 0 (constant rotor speed).

From these three base scales (length ``N^-1``, time ``N^-k`` because every vehicle timescale follows
the rotor, Eqs. 19 and 22, and mass ``N^-3`` at equal density) a quantity of dimension
``L^a T^b M^c`` scales as ``N^(-a - k b - 3 c)``.  Gravity does not scale: weight is ``m g`` and
follows the mass (``N^-3`` under every law, Table 4), whereas rotor forces follow ``ρ A (ΩR)^2``
(``N^(2k-4)``).  Only the Froude law (``k = 1/2``) scales ``g`` (an acceleration, ``N^(2k-1)``) to
itself, which is why it alone gives dynamic similarity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

import numpy as np

from .._typing import FloatArray
from ..errors import ScalingError

__all__ = [
    "ScalingLaw",
    "Dimension",
    "FROUDE",
    "MACH",
    "CONSTANT_ROTOR_SPEED",
    "LAWS",
    "LawName",
    "QUANTITIES",
    "TABLE4_QUANTITIES",
    "SEED_TABLE4",
    "law",
    "scaling_ratio",
]

LawName = Literal["froude", "mach", "rotor-speed"]


@dataclass(frozen=True, slots=True)
class Dimension:
    """Dimension of a physical quantity as exponents of length, time and mass.

    Attributes
    ----------
    length, time, mass : float
        Exponents ``a, b, c`` of ``L^a T^b M^c``.
    description : str
        What the quantity is, with its SI unit.
    """

    length: float
    time: float
    mass: float = 0.0
    description: str = ""


QUANTITIES: MappingProxyType[str, Dimension] = MappingProxyType(
    {
        "length": Dimension(1, 0, 0, "any length, e.g. rotor radius R [m]"),
        "time constant": Dimension(0, 1, 0, "any vehicle timescale, e.g. tau_f [s]"),
        "speed": Dimension(1, -1, 0, "any speed, e.g. tip speed Omega R [m/s]"),
        "weight": Dimension(0, 0, 1, "weight m g [N] (g does not scale: weight follows the mass)"),
        "moment of inertia": Dimension(2, 0, 1, "moment of inertia [kg m^2]"),
        "frequency": Dimension(0, -1, 0, "any frequency, e.g. rotor speed Omega [rad/s]"),
        "mass": Dimension(0, 0, 1, "mass [kg]"),
        "area": Dimension(2, 0, 0, "rotor disc or blade area [m^2]"),
        "acceleration": Dimension(1, -2, 0, "translational acceleration [m/s^2]"),
        "angular acceleration": Dimension(0, -2, 0, "angular acceleration, e.g. L_b [1/s^2]"),
        "rotor thrust": Dimension(1, -2, 1, "aerodynamic force rho A (Omega R)^2 [N]"),
        "disc loading": Dimension(-1, -2, 1, "rotor thrust per disc area [N/m^2]"),
        "induced power": Dimension(2, -3, 1, "rotor thrust times a speed [W]"),
        "moment": Dimension(2, -2, 1, "aerodynamic moment [N m]"),
    }
)
"""Dimensions of the quantities of Table 4 and those that follow from them.

"weight" is listed as a mass because ``g`` is the same for model and prototype (Table 4 gives
``W_m = W_p / N^3`` for both laws); "rotor thrust", "disc loading", "induced power" and "moment" are
aerodynamic quantities built from ``ρ``, lengths and the rotor speed.
"""

TABLE4_QUANTITIES: tuple[str, ...] = (
    "length",
    "time constant",
    "speed",
    "weight",
    "moment of inertia",
    "frequency",
)
"""The rows of seed Table 4, in the seed's order."""

SEED_TABLE4: MappingProxyType[str, tuple[float, float]] = MappingProxyType(
    {
        "length": (-1.0, -1.0),
        "time constant": (-0.5, -1.0),
        "speed": (-0.5, 0.0),
        "weight": (-3.0, -3.0),
        "moment of inertia": (-5.0, -5.0),
        "frequency": (0.5, 1.0),
    }
)
"""Seed Table 4 as printed: (Froude, Mach) exponent of N in ``X_m = X_p N^e``."""


@dataclass(frozen=True, slots=True)
class ScalingLaw:
    """A scaling law, fixed by the exponent ``k`` of rotor speed with scale: ``Ω_m = Ω_p N^k``.

    Attributes
    ----------
    name : str
        Short name (``"froude"``, ``"mach"``, ``"rotor-speed"`` or ``"k=0.75"``).
    rotor_speed_exponent : float
        ``k``: 1/2 for Froude (Eq. 18), 1 for Mach (Eq. 21), 0 for constant rotor speed.
    title : str
        Human-readable name for tables and plot legends.

    Examples
    --------
    >>> MACH.exponent("time constant"), FROUDE.exponent("frequency")
    (-1.0, 0.5)
    >>> float(MACH.factor("angular acceleration", 2.0))
    4.0
    """

    name: str
    rotor_speed_exponent: float
    title: str = ""

    @classmethod
    def general(cls, rotor_speed_exponent: float) -> ScalingLaw:
        """A law with any rotor-speed exponent ``k`` (``Ω_m = Ω_p N^k``)."""
        k = float(rotor_speed_exponent)
        if not np.isfinite(k):
            raise ScalingError(f"{rotor_speed_exponent=} must be a finite number")
        return cls(f"k={k:g}", k, f"rotor speed ~ N^{k:g}")

    def dimension_exponent(self, length: float, time: float, mass: float = 0.0) -> float:
        """Exponent of N for a quantity of dimension ``L^length T^time M^mass``.

        ``X_m = X_p N^e`` with ``e = -length - k time - 3 mass`` (length ``1/N``, time ``N^-k``,
        mass ``N^-3``; see the module notes).
        """
        e = -float(length) - self.rotor_speed_exponent * float(time) - 3.0 * float(mass)
        return e + 0.0  # no negative zero in tables

    def exponent(self, quantity: str) -> float:
        """Exponent of N for a named quantity of :data:`QUANTITIES` (e.g. ``"frequency"``)."""
        try:
            d = QUANTITIES[quantity]
        except KeyError:
            known = ", ".join(QUANTITIES)
            raise ScalingError(f"unknown quantity {quantity!r}; known quantities: {known}") from None
        return self.dimension_exponent(d.length, d.time, d.mass)

    def factor(self, quantity: str, scale: float | FloatArray) -> FloatArray:
        """Ratio model/prototype ``N^e`` of a named quantity at scale ``N`` [-]."""
        n = _check_scale(scale)
        return np.power(n, self.exponent(quantity))

    @property
    def thrust_to_weight_exponent(self) -> float:
        """Exponent of N of ``T_max / W`` (Eq. 27 over weight): ``2k - 1``.

        Froude 0 (similar thrust margin), Mach 1 (``(T/W)_max ∝ N``), constant rotor speed -1.
        """
        return self.exponent("rotor thrust") - self.exponent("weight")


def _check_scale(scale: float | FloatArray) -> FloatArray:
    n = np.asarray(scale, dtype=float)
    if not np.all(np.isfinite(n)) or np.any(n <= 0):
        raise ScalingError(f"scale factor N must be positive and finite, got {scale!r}")
    return n


FROUDE = ScalingLaw("froude", 0.5, "Froude")
"""Froude scaling: equal Froude number ``(ΩR)^2 / (R g)`` (Eqs. 17–19), ``Ω ∝ √N``."""
MACH = ScalingLaw("mach", 1.0, "Mach")
"""Mach scaling: equal tip speed ``ΩR`` (Eqs. 20–22), ``Ω ∝ N``."""
CONSTANT_ROTOR_SPEED = ScalingLaw("rotor-speed", 0.0, "constant rotor speed")
"""Constant rotor speed ``Ω_m = Ω_p`` (the third curve of Fig. 11)."""

LAWS: MappingProxyType[str, ScalingLaw] = MappingProxyType(
    {law.name: law for law in (FROUDE, MACH, CONSTANT_ROTOR_SPEED)}
)
"""The three named laws of the seed, by name."""


def law(name: str | ScalingLaw) -> ScalingLaw:
    """Look up a law by name (``"froude"``, ``"mach"``, ``"rotor-speed"``) or pass one through."""
    if isinstance(name, ScalingLaw):
        return name
    try:
        return LAWS[name.strip().lower()]
    except KeyError:
        raise ScalingError(f"unknown scaling law {name!r}; expected one of {', '.join(LAWS)}") from None


def scaling_ratio(time_exponent: float, scale_factor: float, scaling_law: ScalingLaw | str) -> float:
    """Expected ratio model/prototype of a quantity of unit T^k at scale N under a law.

    A model at scale N (R_m = R_p/N) has time scales T_m = T_p/√N (Froude, Eq. 19) or T_p/N (Mach,
    Eq. 22), so a quantity whose unit is time^k (angles and input fractions are scale free) scales
    as N^(−k/2) or N^(−k): the last two columns of seed Table 3 (and of Table 7).

    Examples
    --------
    >>> round(scaling_ratio(-2, 2.0, "froude"), 3), round(scaling_ratio(1, 2.0, "mach"), 3)
    (2.0, 0.5)
    """
    if not math.isfinite(scale_factor) or scale_factor <= 0.0:
        raise ScalingError(f"scale_factor={scale_factor!r} must be a positive finite number")
    return float(scale_factor ** law(scaling_law).dimension_exponent(0.0, time_exponent))
