"""Flying qualities and physical validation (seed Eqs. 2–16, Tables 1–3 and 7, Figs. 5–9)."""

from __future__ import annotations

from .angular import (
    METRICS,
    AxisQualities,
    ComparisonRow,
    FlyingQualities,
    QualitiesComparison,
    axis_qualities,
    compare_qualities,
    flying_qualities,
    scaling_ratio,
    stiffness_ratio,
)
from .bandwidth import (
    GAIN_MARGIN_DB,
    PHASE_MARGIN,
    RATE_SENSITIVITY_OMEGA,
    Bandwidth,
    bandwidth,
    crossing,
    phase_bandwidth,
    phase_delay,
    rate_sensitivity,
    unwrapped_phase,
)

__all__ = [
    "GAIN_MARGIN_DB",
    "PHASE_MARGIN",
    "RATE_SENSITIVITY_OMEGA",
    "Bandwidth",
    "bandwidth",
    "crossing",
    "phase_bandwidth",
    "phase_delay",
    "rate_sensitivity",
    "unwrapped_phase",
    "METRICS",
    "AxisQualities",
    "ComparisonRow",
    "FlyingQualities",
    "QualitiesComparison",
    "axis_qualities",
    "compare_qualities",
    "flying_qualities",
    "scaling_ratio",
    "stiffness_ratio",
]
