"""Scaling: Froude and Mach laws, rotor aerodynamics, thrust margin, climb, agility, scaled models.

Seed sections "Effect of Size on Rotorcraft Dynamics" to the end (Tables 4–6, Fig. 11, Eqs. 17–30).
"""

from __future__ import annotations

from .agility import (
    Agility,
    ManoeuvreScaling,
    acceleration_max,
    agility,
    bank_angle_max,
    manoeuvre_scaling,
    thrust_to_weight_from_heave,
    time_to_displacement,
    time_to_velocity_change,
    turn_radius_min,
    turn_space,
)
from .laws import CONSTANT_ROTOR_SPEED, FROUDE, LAWS, MACH, QUANTITIES, ScalingLaw, law, scaling_ratio
from .models import HOVER_TRIM_CONSTANTS, ScaledParameters, scale_model, scale_parameters, scale_preset, unit_exponent
from .performance import (
    CHARACTERISTICS,
    RotorCharacteristics,
    max_climb_velocity,
    max_thrust,
    rotor_characteristics,
    scaled_characteristics,
    thrust_to_weight_curve,
    vehicle_characteristics,
)
from .prediction import ScaledVehicle, predict_at_scale
from .rotor import AIR_DENSITY, DYNAMIC_VISCOSITY, GRAVITY, SPEED_OF_SOUND, speed_of_sound_bounds
from .tables import Comparison, table4, table5, table6
from .vehicles import Quantity, Vehicle, load_vehicle, scale_vehicle, vehicle_names

__all__ = [
    "Agility",
    "ManoeuvreScaling",
    "acceleration_max",
    "agility",
    "bank_angle_max",
    "manoeuvre_scaling",
    "thrust_to_weight_from_heave",
    "time_to_displacement",
    "time_to_velocity_change",
    "turn_radius_min",
    "turn_space",
    "CONSTANT_ROTOR_SPEED",
    "FROUDE",
    "LAWS",
    "MACH",
    "QUANTITIES",
    "ScalingLaw",
    "law",
    "scaling_ratio",
    "HOVER_TRIM_CONSTANTS",
    "ScaledParameters",
    "scale_model",
    "scale_parameters",
    "scale_preset",
    "unit_exponent",
    "CHARACTERISTICS",
    "RotorCharacteristics",
    "max_climb_velocity",
    "max_thrust",
    "rotor_characteristics",
    "scaled_characteristics",
    "thrust_to_weight_curve",
    "vehicle_characteristics",
    "ScaledVehicle",
    "predict_at_scale",
    "AIR_DENSITY",
    "DYNAMIC_VISCOSITY",
    "GRAVITY",
    "SPEED_OF_SOUND",
    "speed_of_sound_bounds",
    "Comparison",
    "table4",
    "table5",
    "table6",
    "Quantity",
    "Vehicle",
    "load_vehicle",
    "scale_vehicle",
    "vehicle_names",
]
