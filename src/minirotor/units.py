"""Units: SI inside, other units only at the edges.

All conversions go through this module.  Multiply a value in a named unit by its factor to get SI
(``12 * units.FOOT`` is metres); divide an SI value by the factor to leave SI.

:func:`to_si` converts arrays given a unit string, as found in a flight-log header or a mapping file.
The vocabulary of SI unit strings that a :class:`~minirotor.flight.record.FlightRecord` may carry is
:data:`SI_UNITS`.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ArgumentError

__all__ = [
    "FOOT",
    "DEG",
    "G0",
    "RPM",
    "KNOT",
    "SI_UNITS",
    "CONVERSIONS",
    "to_si",
    "si_unit",
    "db",
    "deg",
    "DISPLAY_UNITS",
    "display",
    "HZ",
    "CDEG",
    "hz_to_rad_s",
    "rad_s_to_hz",
]

FOOT = 0.3048
"""One foot [m]."""
DEG = math.pi / 180.0
"""One degree [rad]."""
G0 = 9.80665
"""Standard gravity [m/s²] (used for the unit 'g' only; models carry their own g parameter)."""
RPM = 2.0 * math.pi / 60.0
"""One revolution per minute [rad/s]."""
KNOT = 1852.0 / 3600.0
"""One knot [m/s]."""
HZ = 2.0 * math.pi
"""One hertz as an angular frequency [rad/s] (a firmware's filter cut-offs are in Hz)."""
CDEG = DEG / 100.0
"""One centidegree [rad] (ArduPilot's H_CYC_MAX, ATC_ACCEL_*_MAX in cdeg/s²)."""

SI_UNITS: frozenset[str] = frozenset(
    {"s", "1", "m", "m/s", "m/s^2", "rad", "rad/s", "rad/s^2", "N", "kg", "Hz", "Pa", "K", "V", "A"}
)
"""Unit strings allowed in a FlightRecord ("1" is dimensionless, e.g. fraction of full deflection)."""

# unit string -> (SI unit string, factor, offset): si = value * factor + offset
CONVERSIONS: dict[str, tuple[str, float, float]] = {
    **{u: (u, 1.0, 0.0) for u in SI_UNITS},
    "": ("1", 1.0, 0.0),
    "-": ("1", 1.0, 0.0),
    "fraction": ("1", 1.0, 0.0),
    "%": ("1", 0.01, 0.0),
    "percent": ("1", 0.01, 0.0),
    "ms": ("s", 1e-3, 0.0),
    "us": ("s", 1e-6, 0.0),
    "deg": ("rad", DEG, 0.0),
    "cdeg": ("rad", DEG / 100.0, 0.0),
    "deg/s": ("rad/s", DEG, 0.0),
    "cdeg/s": ("rad/s", DEG / 100.0, 0.0),
    "cdeg/s^2": ("rad/s^2", DEG / 100.0, 0.0),
    "deg/s^2": ("rad/s^2", DEG, 0.0),
    "rpm": ("rad/s", RPM, 0.0),
    "ft": ("m", FOOT, 0.0),
    "ft/s": ("m/s", FOOT, 0.0),
    "ft/s^2": ("m/s^2", FOOT, 0.0),
    "kt": ("m/s", KNOT, 0.0),
    "cm": ("m", 0.01, 0.0),
    "cm/s": ("m/s", 0.01, 0.0),
    "mm": ("m", 1e-3, 0.0),
    "g": ("m/s^2", G0, 0.0),
    "mg": ("m/s^2", G0 * 1e-3, 0.0),
    "degC": ("K", 1.0, 273.15),
    "mbar": ("Pa", 100.0, 0.0),
    "hPa": ("Pa", 100.0, 0.0),
}
"""Every unit string minirotor can convert, with its SI unit, factor and offset."""


def si_unit(unit: str) -> str:
    """Return the SI unit string that ``unit`` converts to.

    Raises
    ------
    ValueError
        If the unit is not in :data:`CONVERSIONS`.
    """
    try:
        return CONVERSIONS[unit.strip()][0]
    except KeyError:
        known = ", ".join(sorted(k for k in CONVERSIONS if k))
        raise ArgumentError(f"unit {unit!r} cannot be converted to SI; known units: {known}") from None


def to_si(values: np.ndarray | float, unit: str) -> tuple[np.ndarray, str]:
    """Convert ``values`` given in ``unit`` to SI.

    Returns
    -------
    (values_si, si_unit)
        A new float array and the SI unit string.
    """
    target = si_unit(unit)
    _, factor, offset = CONVERSIONS[unit.strip()]
    return np.asarray(values, dtype=float) * factor + offset, target


def hz_to_rad_s(f: np.ndarray | float) -> np.ndarray:
    """A frequency in Hz as an angular frequency [rad/s] (×2π)."""
    return np.asarray(f, dtype=float) * HZ


def rad_s_to_hz(omega: np.ndarray | float) -> np.ndarray:
    """An angular frequency [rad/s] in Hz (÷2π)."""
    return np.asarray(omega, dtype=float) / HZ


def db(magnitude: np.ndarray | float) -> np.ndarray:
    """Magnitude in decibels, 20 log10 |x| (presentation only)."""
    return 20.0 * np.log10(np.abs(magnitude))


def deg(angle_rad: np.ndarray | float) -> np.ndarray:
    """Radians to degrees (presentation only)."""
    return np.asarray(angle_rad, dtype=float) / DEG


DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "rad": ("deg", DEG),
    "rad/s": ("deg/s", DEG),
    "rad/s^2": ("deg/s^2", DEG),
}
"""SI unit -> (unit printed and plotted, its size in SI): angles in degrees, everything else in SI.

The one display convention of every verb, report and plot (docs/conventions.md, Units and signals)."""


def display(values: np.ndarray | float, si: str) -> tuple[np.ndarray, str]:
    """SI ``values`` in the display unit of :data:`DISPLAY_UNITS` (degrees for angles; SI otherwise)."""
    shown, factor = DISPLAY_UNITS.get(si, (si, 1.0))
    return np.asarray(values, dtype=float) / factor, shown
