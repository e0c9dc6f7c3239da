"""Exceptions and warning classes of minirotor.

Every error that minirotor raises on purpose is a :class:`MinirotorError`; the CLI turns it into a
message on stderr and a non-zero exit code.  Errors that are also a ``ValueError`` (bad values) or a
``KeyError``-like lookup failure inherit from those too, so ``except ValueError`` keeps working.

Warnings have their own classes so that a user (or a test) can select them precisely, e.g.
``warnings.simplefilter("error", LowCoherenceWarning)``.
"""

from __future__ import annotations

__all__ = [
    "MinirotorError",
    "ArgumentError",
    "ModelError",
    "ParameterError",
    "RecordError",
    "LogFormatError",
    "MissingDependencyError",
    "EstimationError",
    "IdentificationError",
    "ConvergenceError",
    "QualitiesError",
    "ScalingError",
    "MissingQuantityError",
    "MinirotorWarning",
    "LowCoherenceWarning",
    "PoorConditioningWarning",
    "AccuracyWarning",
    "ConvergenceWarning",
    "DataGapWarning",
    "DamagedLogWarning",
    "SaturationWarning",
    "UnstableModelWarning",
    "WindowWarning",
    "DesignError",
    "DesignWarning",
]


class MinirotorError(Exception):
    """Base class of every error raised on purpose by minirotor."""


class ArgumentError(MinirotorError, ValueError):
    """An argument is not one the function accepts: an unknown name, format or option, a value out of range."""


class ModelError(MinirotorError, ValueError):
    """A model structure, parameter set or linear model is inconsistent (e.g. singular M)."""


class ParameterError(ModelError, KeyError):
    """A parameter is unknown, duplicated, or given an impossible value or bound."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class RecordError(MinirotorError, ValueError):
    """A flight record is malformed: bad time base, non-finite values, unknown units, ..."""


class LogFormatError(RecordError):
    """A flight-log file cannot be read: empty, truncated, or not of the expected format."""


class MissingDependencyError(MinirotorError, ImportError):
    """An optional dependency (pyulog, pymavlink, pyarrow) is needed and not installed."""


class EstimationError(MinirotorError, ValueError):
    """Frequency-response estimation is impossible with these data and settings."""


class IdentificationError(MinirotorError, ValueError):
    """Parameter identification is impossible as set up (no data, no free parameter, ...)."""


class ConvergenceError(IdentificationError):
    """The optimiser did not converge to a usable minimum."""


class QualitiesError(MinirotorError, ValueError):
    """A flying-quality metric cannot be computed from this model or response (no crossing, wrong sense, ...)."""


class ScalingError(MinirotorError, ValueError):
    """A scaling law, scale factor, vehicle file or vehicle quantity is unknown or impossible."""


class MissingQuantityError(ScalingError, KeyError):
    """A vehicle does not give the quantity asked for (``vehicle["chord"]``)."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class MinirotorWarning(UserWarning):
    """Base class of minirotor's warnings."""


class LowCoherenceWarning(MinirotorWarning):
    """Coherence is below the guideline (γ² < 0.6) over part or all of the requested band."""


class PoorConditioningWarning(MinirotorWarning):
    """Inputs are too correlated to separate reliably (multi-input conditioning)."""


class AccuracyWarning(MinirotorWarning):
    """A Cramér–Rao bound, insensitivity or cost exceeds its guideline (CR ≤ 20 %, I ≤ 10 %, J ≤ 100)."""


class ConvergenceWarning(MinirotorWarning):
    """An iterative method stopped before meeting its tolerance."""


class DataGapWarning(MinirotorWarning):
    """A flight log has gaps or dropouts in one of its signals."""


class DamagedLogWarning(MinirotorWarning):
    """A log ends in a zero-filled or damaged tail that was skipped (the warning says how many bytes)."""


class SaturationWarning(MinirotorWarning):
    """An input sits at its limit for part of the record (the linear model does not hold there)."""


class UnstableModelWarning(MinirotorWarning):
    """A simulation of an unstable model diverges over the requested time span."""


class WindowWarning(MinirotorWarning):
    """A spectral window choice breaks a guideline (too few independent windows, too short)."""


# --- issue 21 (safety): names and plausibility of what is read -----------------------------------------
class NameShadowWarning(MinirotorWarning):
    """A file in the working folder has the name of a built-in preset; the built-in is used (``./NAME``
    reads the file)."""


class UnitPlausibilityWarning(MinirotorWarning):
    """A signal's magnitude is impossible in its declared unit (degrees under rad, percent under a fraction,
    ms under s); the warning names the likely unit and how to declare it."""


# ---- control design (issue 20; minirotor.control) ----------------------------------------------
class DesignError(MinirotorError, ValueError):
    """A controller design is refused: it does not meet its constraints, or its closed loop is unstable."""


class DesignWarning(MinirotorWarning):
    """A control-design result carries a caveat: a margin extrapolated beyond the coherent band, a
    robust worst case below its requirement, a gain at the edge of its range."""
