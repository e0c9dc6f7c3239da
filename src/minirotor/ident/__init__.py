"""Frequency responses (FRESPID, MISOSA, COMPOSITE) and, on top of them, parameter identification."""

from typing import TYPE_CHECKING

from .._lazy import lazy_namespace

# also the name of a module: bound now, before that module is imported (minirotor._lazy)
from .composite import composite
from .verify import verify

# the other names are imported on first use (minirotor._lazy: `minirotor frequency` needs few of them)
_ORIGINS = {
    "Accuracy": "accuracy",
    "parameter_accuracy": "accuracy",
    "CompositeSpectra": "composite",
    "ConditionedSpectra": "conditioning",
    "condition": "conditioning",
    "CostData": "cost",
    "FitPair": "cost",
    "coherence_weight": "cost",
    "cost_data": "cost",
    "FitOptions": "fit",
    "fit_parameters": "fit",
    "SpectralDatabase": "frespid",
    "estimate_frequency_responses": "frespid",
    "spectral_database": "frespid",
    "IdentificationResult": "pipeline",
    "PipelineOptions": "pipeline",
    "identify": "pipeline",
    "reduce_structure": "reduction",
    "FrequencyResponse": "response",
    "ResponsePair": "response",
    "FitResult": "results",
    "FitStatistics": "results",
    "ReductionStep": "results",
    "Report": "results",
    "PairSelection": "selection",
    "select_pairs": "selection",
    "SpectralMatrix": "spectra",
    "log_omega": "spectra",
    "random_error": "spectra",
    "spectral_matrix": "spectra",
    "fit_transfer_function": "tffit",
    "TransferFunctionFit": "tfresult",
    "UnstableMode": "verdict",
    "unstable_modes": "verdict",
    "VerificationResult": "verify",
    "choose_windows": "windows",
    "overlap_error_factor": "windows",
}
__getattr__, __dir__ = lazy_namespace(__name__, _ORIGINS)

if TYPE_CHECKING:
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
