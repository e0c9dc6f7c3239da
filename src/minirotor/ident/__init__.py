"""Frequency responses (FRESPID, MISOSA, COMPOSITE) and, on top of them, parameter identification."""

from .accuracy import Accuracy, parameter_accuracy
from .composite import CompositeSpectra, composite
from .conditioning import ConditionedSpectra, condition
from .cost import CostData, FitPair, coherence_weight, cost_data
from .fit import FitOptions, fit_parameters
from .frespid import SpectralDatabase, estimate_frequency_responses, spectral_database
from .pipeline import IdentificationResult, PipelineOptions, identify
from .reduction import reduce_structure
from .response import FrequencyResponse, ResponsePair
from .results import FitResult, FitStatistics, ReductionStep, Report
from .selection import PairSelection, select_pairs
from .spectra import SpectralMatrix, log_omega, random_error, spectral_matrix
from .tffit import fit_transfer_function
from .tfresult import TransferFunctionFit
from .verdict import UnstableMode, unstable_modes
from .verify import VerificationResult, verify
from .windows import choose_windows, overlap_error_factor

__all__ = [
    "IdentificationResult",
    "PairSelection",
    "PipelineOptions",
    "identify",
    "select_pairs",
    "Accuracy",
    "CompositeSpectra",
    "CostData",
    "FitOptions",
    "FitPair",
    "FitResult",
    "ReductionStep",
    "FitStatistics",
    "Report",
    "UnstableMode",
    "unstable_modes",
    "VerificationResult",
    "coherence_weight",
    "cost_data",
    "fit_parameters",
    "parameter_accuracy",
    "reduce_structure",
    "verify",
    "ConditionedSpectra",
    "FrequencyResponse",
    "ResponsePair",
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
    "fit_transfer_function",
    "TransferFunctionFit",
]
