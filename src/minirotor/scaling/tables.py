"""Seed Tables 4, 5 and 6 as computed by minirotor, beside the values the seed prints (and Table 7's
printed values, which ``minirotor tables`` compares with :mod:`minirotor.qualities`).

Each table is a tuple of :class:`Comparison` rows (one per vehicle and quantity); the CLI and the
tests format and check them.  Nothing here is tuned to the printed values: they come from the vehicle
files' ``[printed]`` tables and :data:`~minirotor.scaling.laws.SEED_TABLE4` and are only compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .laws import FROUDE, MACH, SEED_TABLE4, TABLE4_QUANTITIES
from .performance import vehicle_characteristics
from .rotor import AIR_DENSITY, DYNAMIC_VISCOSITY, GRAVITY, SPEED_OF_SOUND
from .vehicles import load_vehicle

__all__ = ["Comparison", "TABLE5_QUANTITIES", "TABLE6_QUANTITIES", "SEED_VEHICLES", "SEED_TABLE7", "TABLE7_COLUMNS",
           "table4", "table5",
           "table6"]

SEED_VEHICLES: tuple[str, ...] = ("UH-1H", "R22", "R-50", "CMU R-50", "X-Cell", "MIT X-Cell")
"""The vehicles of Tables 5 and 6, in the seed's column order."""
TABLE5_QUANTITIES: tuple[str, ...] = ("scale_ratio", "froude_number", "tip_mach", "thrust_to_weight_max")
"""The computed columns of Table 5."""
TABLE6_QUANTITIES: tuple[str, ...] = ("thrust_coefficient", "disc_loading", "induced_velocity", "inflow_ratio",
                                      "tip_reynolds")
"""The rows of Table 6."""


@dataclass(frozen=True, slots=True)
class Comparison:
    """One computed value beside the seed's printed value.

    Attributes
    ----------
    row : str
        Vehicle name (Tables 5, 6) or quantity (Table 4).
    quantity : str
        Characteristic name (Tables 5, 6) or law (Table 4).
    computed : float
        minirotor's value (SI units; exponents of N in Table 4).
    printed : float
        The seed's printed value (NaN where the seed prints none).
    note : str
        Why the printed value cannot be reproduced, where it cannot ("" otherwise).
    """

    row: str
    quantity: str
    computed: float
    printed: float
    note: str = ""

    @property
    def difference(self) -> float:
        """``computed - printed``."""
        return self.computed - self.printed

    @property
    def relative_difference(self) -> float:
        """``(computed - printed) / |printed|`` [-] (NaN for a printed zero)."""
        return self.difference / abs(self.printed) if self.printed else math.nan


def table4() -> tuple[Comparison, ...]:
    """Table 4: exponent e of N (``X_m = X_p N^e``) per quantity, Froude and Mach."""
    rows = []
    for q in TABLE4_QUANTITIES:
        froude, mach = SEED_TABLE4[q]
        rows.append(Comparison(q, "froude", FROUDE.exponent(q), froude))
        rows.append(Comparison(q, "mach", MACH.exponent(q), mach))
    return tuple(rows)


def _vehicle_table(quantities: tuple[str, ...], *, air_density: float, gravity: float, speed_of_sound: float,
                   dynamic_viscosity: float) -> tuple[Comparison, ...]:
    rows = []
    for name in SEED_VEHICLES:
        v = load_vehicle(name)
        c = vehicle_characteristics(v, reference="R-50", air_density=air_density, gravity=gravity,
                                    speed_of_sound=speed_of_sound, dynamic_viscosity=dynamic_viscosity)
        for q in quantities:
            value = getattr(c, q)
            rows.append(Comparison(name, q, math.nan if value is None else float(value),
                                   float(v.printed.get(q, math.nan)), v.printed_notes.get(q, "")))
    return tuple(rows)


def table5(*, air_density: float = AIR_DENSITY, gravity: float = GRAVITY, speed_of_sound: float = SPEED_OF_SOUND,
           dynamic_viscosity: float = DYNAMIC_VISCOSITY) -> tuple[Comparison, ...]:
    """Table 5's computed columns (N against the R-50, Froude, tip Mach, T_max/W) for the six vehicles."""
    return _vehicle_table(TABLE5_QUANTITIES, air_density=air_density, gravity=gravity,
                          speed_of_sound=speed_of_sound, dynamic_viscosity=dynamic_viscosity)


def table6(*, air_density: float = AIR_DENSITY, gravity: float = GRAVITY, speed_of_sound: float = SPEED_OF_SOUND,
           dynamic_viscosity: float = DYNAMIC_VISCOSITY) -> tuple[Comparison, ...]:
    """Table 6 (c_T, DL, v_i, λ_i, Re_tip in hover) for the six vehicles."""
    return _vehicle_table(TABLE6_QUANTITIES, air_density=air_density, gravity=gravity,
                          speed_of_sound=speed_of_sound, dynamic_viscosity=dynamic_viscosity)


SEED_TABLE7: dict[str, tuple[float, float, float, float, float, float, float]] = {
    "damping": (-48.0, -98.0, -7.6, -17.0, 2.0, 1.4, 2.0),
    "control_sensitivity": (27.5, 175.0, 11.5, 134.0, 6.4, 2.0, 4.0),
    "rate_sensitivity": (0.58, 1.8, 1.5, 8.1, 3.1, 1.4, 2.0),
    "time_constant": (0.021, 0.010, 0.13, 0.06, 0.48, 0.7, 0.5),
}
"""Seed Table 7 as printed, per roll metric: R-50 and X-Cell with the stabilizer bar, both without it,
the X-Cell/R-50 ratio with the bar, and the Froude and Mach ratios expected at N = 2."""

TABLE7_COLUMNS: tuple[str, ...] = ("R-50 w/", "X-Cell w/", "R-50 w/o", "X-Cell w/o", "ratio w/", "Froude", "Mach")
"""Column labels of :data:`SEED_TABLE7` (w/ = with the stabilizer bar)."""
