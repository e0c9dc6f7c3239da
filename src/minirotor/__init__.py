"""minirotor: flight dynamics of small-scale helicopters.

Built on Mettler, Kanade & Tischler, *Scaling Effects and Dynamic Characteristics of Miniature
Rotorcraft* (JGCD 2004): identification of the 13-state parameterised hover model (Fig. 4),
CIFER-style; flying qualities (Tables 3, 7; ADS-33); physical checks (Eqs. 4, 6–8); Froude and Mach
scaling (Tables 4–6, Fig. 11, Eqs. 17–30).

The front door holds the names a session usually needs; everything else lives in the layer
packages ``minirotor.model``, ``.flight``, ``.ident``, ``.qualities``, ``.scaling``, ``.plotting``
and ``.report``.

Examples
--------
>>> import minirotor as mr
>>> model = mr.load_preset("r50-hover").model()
>>> round(mr.flying_qualities(mr.load_preset("r50-hover")).roll.rate_sensitivity, 2)
0.58
"""

from __future__ import annotations

from . import constants, errors, units
from ._version import __version__
from .flight import FlightRecord, read_log, read_record, simulate_flight_test, write_record
from .ident import (
    FitOptions,
    FitResult,
    FrequencyResponse,
    IdentificationResult,
    PipelineOptions,
    estimate_frequency_responses,
    fit_parameters,
    identify,
    reduce_structure,
    verify,
)
from .model import (
    LinearModel,
    ModelStructure,
    Parameter,
    ParameterSet,
    Preset,
    hover_structure,
    list_presets,
    load_preset,
)
from .qualities import bandwidth, flying_qualities, physical_predictions, quasi_steady_model, residualize
from .scaling import load_vehicle

__all__ = [
    "__version__",
    "constants",
    "errors",
    "units",
    # model
    "LinearModel",
    "ModelStructure",
    "Parameter",
    "ParameterSet",
    "Preset",
    "hover_structure",
    "list_presets",
    "load_preset",
    # flight data
    "FlightRecord",
    "read_log",
    "read_record",
    "write_record",
    "simulate_flight_test",
    # identification
    "FrequencyResponse",
    "estimate_frequency_responses",
    "FitOptions",
    "FitResult",
    "fit_parameters",
    "identify",
    "IdentificationResult",
    "PipelineOptions",
    "reduce_structure",
    "verify",
    # flying qualities and physics
    "flying_qualities",
    "bandwidth",
    "physical_predictions",
    "quasi_steady_model",
    "residualize",
    # scaling
    "load_vehicle",
]
