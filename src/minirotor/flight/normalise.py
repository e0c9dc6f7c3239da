"""Pilot and servo inputs to fractions of full deflection, trim removed, mapping kept in metadata.

A stick or servo signal ``x`` (PWM microseconds, stick units, degrees of a surface) becomes

    delta = (x - trim) / (maximum - trim)   for x >= trim
    delta = (x - trim) / (trim - minimum)   for x <  trim

so that ``delta`` is 0 at trim and +-1 at full deflection, as ArduPilot's ``RC_Channel::norm_input``
does for ``RCn_MIN/TRIM/MAX`` and ``SERVOn_MIN/TRIM/MAX``.  The seed's model inputs are such fractions
(Mettler et al., Fig. 4: ``delta_lat``, ``delta_lon``, ``delta_ped``, ``delta_col``).  A sample at or
beyond a limit saturates: the linear model does not hold there, so :func:`normalise_inputs` warns with
:class:`~minirotor.errors.SaturationWarning` (and never clips).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import RecordError, SaturationWarning
from .record import FlightRecord

__all__ = ["InputMapping", "normalise_inputs", "servo_mapping", "SATURATION_MARGIN"]

SATURATION_MARGIN = 0.005
"""A sample within 0.5 % of full deflection of a limit counts as saturated."""


@dataclass(frozen=True, slots=True)
class InputMapping:
    """How one raw input maps to a fraction of full deflection.

    Parameters
    ----------
    minimum, trim, maximum : float
        Raw values at full negative deflection, at trim, and at full positive deflection
        (``minimum < trim < maximum``).
    reversed : bool
        Flip the sign (a servo mounted the other way).
    source : str
        Where the limits came from (``"PARM SERVO1_MIN/TRIM/MAX"``, ``"given"``).
    """

    minimum: float
    trim: float
    maximum: float
    reversed: bool = False
    source: str = "given"

    def __post_init__(self) -> None:
        values = (self.minimum, self.trim, self.maximum)
        if not all(math.isfinite(v) for v in values) or not self.minimum < self.trim < self.maximum:
            raise RecordError(
                f"input mapping minimum={self.minimum!r}, trim={self.trim!r}, maximum={self.maximum!r}: "
                "need finite minimum < trim < maximum"
            )

    def to_fraction(self, values: np.ndarray) -> np.ndarray:
        """Raw values to fractions of full deflection (0 at trim, +-1 at the limits)."""
        x = np.asarray(values, dtype=float)
        out = np.where(
            x >= self.trim,
            (x - self.trim) / (self.maximum - self.trim),
            (x - self.trim) / (self.trim - self.minimum),
        )
        return -out if self.reversed else out


def servo_mapping(params: Mapping[str, float], channel: int, *, prefix: str = "SERVO") -> InputMapping:
    """The mapping of an ArduPilot output (``SERVOn_*``) or RC input (``RCn_*``) from the log's parameters."""
    keys = [f"{prefix}{channel}_{k}" for k in ("MIN", "TRIM", "MAX")]
    missing = [k for k in keys if k not in params]
    if missing:
        raise RecordError(f"parameters {missing} are not in the log; give the input mapping explicitly")
    # SERVOn_REVERSED / RCn_REVERSED = 1 reverse a channel; older logs use RCn_REV = -1
    reversed_ = (
        params.get(f"{prefix}{channel}_REVERSED", 0.0) == 1.0 or params.get(f"{prefix}{channel}_REV") == -1.0
    )
    return InputMapping(
        params[keys[0]], params[keys[1]], params[keys[2]], reversed_, f"PARM {prefix}{channel}_MIN/TRIM/MAX"
    )


def normalise_inputs(
    record: FlightRecord,
    mappings: Mapping[str, InputMapping],
    *,
    margin: float = SATURATION_MARGIN,
) -> FlightRecord:
    """Replace raw inputs by fractions of full deflection with the trim removed.

    Parameters
    ----------
    record : FlightRecord
        Holds the raw inputs (any unit; dimensionless ``"1"`` for PWM or stick units).
    mappings : Mapping[str, InputMapping]
        Signal name -> its mapping.
    margin : float
        Saturation margin as a fraction of full deflection.

    Returns
    -------
    FlightRecord
        The named signals as fractions (unit ``"1"``); ``metadata["input_normalisation"]`` holds each
        mapping and its saturated share.

    Warns
    -----
    SaturationWarning
        When a signal reaches ``1 - margin`` of full deflection.
    """
    new: dict[str, np.ndarray] = {}
    recorded: dict[str, Any] = dict(record.metadata.get("input_normalisation", {}))
    for name, mapping in mappings.items():
        frac = mapping.to_fraction(record[name])
        saturated = np.abs(frac) >= 1.0 - margin
        share = float(saturated.mean())
        if share > 0:
            first = float(record.time[np.flatnonzero(saturated)[0]])
            warnings.warn(
                f"input {name!r} is at full deflection in {100 * share:.3g} % of the samples (first at "
                f"t={first:.6g} s, raw limits {mapping.minimum:g}..{mapping.maximum:g}); the linear model "
                "does not hold there: cut those parts out",
                SaturationWarning,
                stacklevel=2,
            )
        new[name] = frac
        recorded[name] = {**asdict(mapping), "unit_before": record.units[name], "saturated_fraction": share}
    out = record.with_signals(new, {k: "1" for k in new})
    return out.with_metadata(input_normalisation=recorded)
