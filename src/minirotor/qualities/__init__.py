"""Flying qualities and physical validation (seed Eqs. 2–16, Tables 1–3 and 7, Figs. 5–9).

* :mod:`.angular`: quasi-steady angular flying qualities (Table 3, Eqs. 13–16) and the Table 7
  comparison of two vehicles with Froude and Mach expectations.
* :mod:`.reduced`: each angular axis condensed to first order from the model's own matrices.
* :mod:`.phase`: a model's phase on its high-frequency branch; the unstable modes a response carries.
* :mod:`.bandwidth`: gain at 1 rad/s, phase bandwidth, ADS-33 bandwidth and phase delay.
* :mod:`.physics`: analytic derivatives from physical data (Eqs. 4, 6–8).
* :mod:`.lab`: the laboratory tests that supply those data.
* :mod:`.quasisteady`: the quasi-steady reduction (Eqs. 9–12) and general residualisation.
"""

from __future__ import annotations

from .angular import (
    METRICS,
    AxisQualities,
    FlyingQualities,
    axis_qualities,
    flying_qualities,
    scaling_ratio,
    stiffness_ratio,
)
from .bandwidth import (
    DEFAULT_OMEGA,
    GAIN_MARGIN_DB,
    GAIN_OMEGA,
    PHASE_MARGIN,
    Bandwidth,
    FrequencyMetrics,
    bandwidth,
    crossing,
    frequency_metrics,
    gain_at,
    phase_bandwidth,
    phase_delay,
    unwrapped_phase,
)
from .comparison import ComparisonRow, QualitiesComparison, compare_qualities
from .lab import (
    SlopeFit,
    bifilar_pendulum_inertia,
    compound_pendulum_inertia,
    fit_slope,
    mixer_gain,
    rotor_stiffness,
    torsion_stiffness,
    torsional_pendulum_inertia,
)
from .phase import model_phase, modes_in_response
from .physics import (
    AIR_DENSITY,
    TEETERING_ROTOR_CONSTANT,
    PhysicsComparison,
    Prediction,
    flapping_spring,
    flapping_time_constant,
    lock_number,
    physical_predictions,
    stabilizer_coupling,
)
from .quasisteady import DEFAULT_FAST_STATES, departure_frequency, quasi_steady_model, residualize
from .reduced import FIG4_AXES, AxisReduction, AxisSpec, reduce_axis, unstable_modes

__all__ = [
    # angular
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
    # bandwidth
    "DEFAULT_OMEGA",
    "GAIN_MARGIN_DB",
    "PHASE_MARGIN",
    "GAIN_OMEGA",
    "Bandwidth",
    "FrequencyMetrics",
    "bandwidth",
    "crossing",
    "frequency_metrics",
    "phase_bandwidth",
    "phase_delay",
    "gain_at",
    "unwrapped_phase",
    # physics
    "AIR_DENSITY",
    "TEETERING_ROTOR_CONSTANT",
    "PhysicsComparison",
    "Prediction",
    "flapping_spring",
    "flapping_time_constant",
    "lock_number",
    "physical_predictions",
    "stabilizer_coupling",
    # reduced and phase
    "FIG4_AXES",
    "AxisReduction",
    "AxisSpec",
    "reduce_axis",
    "unstable_modes",
    "model_phase",
    "modes_in_response",
    # quasi-steady
    "DEFAULT_FAST_STATES",
    "departure_frequency",
    "quasi_steady_model",
    "residualize",
    # lab
    "SlopeFit",
    "bifilar_pendulum_inertia",
    "compound_pendulum_inertia",
    "fit_slope",
    "mixer_gain",
    "rotor_stiffness",
    "torsion_stiffness",
    "torsional_pendulum_inertia",
]
