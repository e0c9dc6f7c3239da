"""Flight-control design from an identified model (issue 20; docs/control.md).

* :mod:`.discrete`, :mod:`.ardupilot`, :mod:`.px4`: the firmware's controllers as transfer functions of
  z and as step-by-step emulators;
* :mod:`.plant`: the model sampled at the loop rate with its delays and hold;
* :mod:`.margins`, :mod:`.loops`, :mod:`.check`: broken loops, margins and closed-loop eigenvalues;
* :mod:`.design`, :mod:`.evaluate`, :mod:`.spec`, :mod:`.targets`: the per-axis constrained design;
* :mod:`.coupled`: every loop closed; :mod:`.robust`: draws from the calibrated covariance;
* :mod:`.params`: parameter files; :mod:`.api`: :func:`design_controller`.
"""

from __future__ import annotations

from .api import INPUT_TC_RANGE, ControllerDesign, controller_from_params, design_controller
from .ardupilot import HELI_DEFAULTS, HELI_LEAK_RATE, HELI_RANGES, ACPIDEmulator, ACPIDGains, sqrt_controller
from .check import LoopCheck, check_loop
from .coupled import CoupledCheck, coupled_check
from .design import AxisDesign
from .discrete import DiscreteTF, biquad_lowpass, lowpass, lowpass_alpha
from .loops import Block, closed_loop_eigenvalues, siso_loop
from .margins import LoopMargins, disk_gain_db, disk_phase, interpolated_loop, loop_margins
from .params import changed, read_params, write_ardupilot_params, write_px4_params
from .plant import AXES, DiscretePlant, sampled_plant
from .px4 import PX4_RANGES, PX4RateEmulator, PX4RateGains
from .report import summary_table
from .robust import ParameterCovariance, RobustResult, robust_margins
from .spec import DesignSpec
from .targets import ControllerSet, default_controller

__all__ = [
    "INPUT_TC_RANGE", "ControllerDesign", "controller_from_params", "design_controller",
    "HELI_DEFAULTS", "HELI_LEAK_RATE", "HELI_RANGES", "ACPIDEmulator", "ACPIDGains", "sqrt_controller",
    "LoopCheck", "check_loop", "CoupledCheck", "coupled_check", "AxisDesign",
    "DiscreteTF", "biquad_lowpass", "lowpass", "lowpass_alpha", "Block", "closed_loop_eigenvalues", "siso_loop",
    "LoopMargins", "disk_gain_db", "disk_phase", "interpolated_loop", "loop_margins",
    "changed", "read_params", "write_ardupilot_params", "write_px4_params",
    "AXES", "DiscretePlant", "sampled_plant", "PX4_RANGES", "PX4RateEmulator", "PX4RateGains", "summary_table",
    "ParameterCovariance", "RobustResult", "robust_margins", "DesignSpec", "ControllerSet", "default_controller",
]
