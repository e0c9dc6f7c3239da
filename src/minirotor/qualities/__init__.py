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

__all__ = [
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
