"""minirotor: flight dynamics of small-scale helicopters.

Built on Mettler, Kanade & Tischler, *Scaling Effects and Dynamic Characteristics of Miniature
Rotorcraft* (JGCD 2004): identification of the 13-state parameterised hover model (Fig. 4),
CIFER-style; flying qualities (Tables 3, 7; ADS-33); physical checks (Eqs. 4, 6–8); Froude and Mach
scaling (Tables 4–6, Fig. 11, Eqs. 17–30).

The front door holds the names a session usually needs; everything else lives in the layer
packages ``minirotor.model``, ``.flight``, ``.ident``, ``.qualities``, ``.scaling``, ``.plotting``
and ``.report``; fleets of flight tests in ``minirotor.fleets`` (``mr.fleet``).

Examples
--------
>>> import minirotor as mr
>>> model = mr.load_preset("r50-hover").model()
>>> round(mr.flying_qualities(mr.load_preset("r50-hover")).roll.rate_sensitivity, 2)
0.58
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import errors
from ._version import __version__

# The front-door names, and the modules but ``errors``, are imported on first use (PEP 562), so that
# ``import minirotor`` and the command line's start (``minirotor --version``, ``--help``) load neither
# numpy nor scipy, matplotlib or python-control; tests/test_imports.py checks which modules an import
# pulls in.
_LAZY = {
    "FlightRecord": "flight", "read_log": "flight", "read_record": "flight",
    "simulate_flight_test": "flight", "write_record": "flight",
    "FitOptions": "ident", "FitResult": "ident", "FrequencyResponse": "ident",
    "estimate_frequency_responses": "ident", "fit_parameters": "ident", "reduce_structure": "ident",
    "verify": "ident", "IdentificationResult": "ident", "PipelineOptions": "ident", "identify": "ident",
    "fit_transfer_function": "ident", "TransferFunctionFit": "ident",
    "LinearModel": "model", "ModelStructure": "model", "Parameter": "model", "ParameterSet": "model",
    "Preset": "model", "hover_structure": "model", "list_presets": "model", "load_preset": "model",
    "bandwidth": "qualities", "flying_qualities": "qualities", "physical_predictions": "qualities",
    "quasi_steady_model": "qualities", "residualize": "qualities",
    "load_vehicle": "scaling",
    "fleet": "fleets",
}
_SUBPACKAGES = ("constants", "units", "model", "flight", "ident", "qualities", "scaling", "fleets", "plotting",
                "report", "cli")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(_SUBPACKAGES))


if TYPE_CHECKING:
    from . import constants, units
    from .flight import FlightRecord, read_log, read_record, simulate_flight_test, write_record
    from .ident import (
        FitOptions,
        FitResult,
        FrequencyResponse,
        IdentificationResult,
        PipelineOptions,
        TransferFunctionFit,
        estimate_frequency_responses,
        fit_parameters,
        fit_transfer_function,
        identify,
        reduce_structure,
    )

    # from the module itself: ``minirotor.ident.verify`` is both a submodule and this function, and
    # mypy reads ``from .ident import verify`` as a second binding of the name (no-redef)
    from .ident.verify import verify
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
    from .fleets import fleet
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
    "fit_transfer_function",
    "TransferFunctionFit",
    # flying qualities and physics
    "flying_qualities",
    "bandwidth",
    "physical_predictions",
    "quasi_steady_model",
    "residualize",
    # scaling
    "load_vehicle",
]
