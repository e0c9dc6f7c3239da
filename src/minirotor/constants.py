"""Physical constants shared by the layers (one definition each).

Every function that uses one takes it as a keyword argument with this default, so a user can
compute at another density or with another g.
"""

from __future__ import annotations

__all__ = ["AIR_DENSITY", "GRAVITY", "DYNAMIC_VISCOSITY"]

AIR_DENSITY = 1.225
"""Air density ρ [kg/m³], ISA sea level (seed Eqs. 8, 23–27)."""
GRAVITY = 9.81
"""Acceleration of gravity g [m/s²], as the seed uses it (Eqs. 17, 28; the presets' ``g``)."""
DYNAMIC_VISCOSITY = 1.789e-5
"""Dynamic viscosity of air μ [Pa·s], ISA sea level (tip Reynolds number, Table 6)."""
