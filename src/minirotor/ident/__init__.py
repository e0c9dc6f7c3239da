"""Frequency responses (FRESPID, MISOSA, COMPOSITE) and, on top of them, parameter identification."""

from .composite import CompositeSpectra, composite
from .conditioning import ConditionedSpectra, condition
from .frespid import SpectralDatabase, estimate_frequency_responses, spectral_database
from .response import FrequencyResponse
from .spectra import SpectralMatrix, log_omega, random_error, spectral_matrix
from .windows import choose_windows, overlap_error_factor

__all__ = [
    "CompositeSpectra",
    "ConditionedSpectra",
    "FrequencyResponse",
    "SpectralDatabase",
    "SpectralMatrix",
    "choose_windows",
    "composite",
    "condition",
    "estimate_frequency_responses",
    "log_omega",
    "overlap_error_factor",
    "random_error",
    "spectral_database",
    "spectral_matrix",
]
