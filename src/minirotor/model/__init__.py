"""The model layer: structure, parameters, presets, linear model, manoeuvre inputs."""

from .hover import hover_structure
from .linear import LinearModel, Mode, Simulation
from .parameters import PARAMETER_UNITS, Parameter, ParameterSet, dimension
from .presets import PhysicalQuantity, Preset, list_presets, load_preset
from .structure import Entry, ModelStructure, SystemMatrices

__all__ = [
    "Entry",
    "LinearModel",
    "Mode",
    "ModelStructure",
    "PARAMETER_UNITS",
    "Parameter",
    "ParameterSet",
    "PhysicalQuantity",
    "Preset",
    "Simulation",
    "SystemMatrices",
    "dimension",
    "hover_structure",
    "list_presets",
    "load_preset",
]
