"""minirotor: flight dynamics of small-scale helicopters.

Identification of the 13-state parameterised hover model of Mettler, Kanade & Tischler (Fig. 4),
CIFER-style; flying qualities; physical checks; Froude and Mach scaling.
"""

from __future__ import annotations

__version__ = "0.1.0"

from . import errors, units
from .flight import FlightRecord

__all__ = ["__version__", "errors", "units", "FlightRecord"]
