"""A design predicted at another scale: vehicle, rotor characteristics and (optionally) its model.

:func:`predict_at_scale` bundles :func:`~minirotor.scaling.vehicles.scale_vehicle`,
:func:`~minirotor.scaling.performance.vehicle_characteristics` and
:func:`~minirotor.scaling.models.scale_parameters` into one :class:`ScaledVehicle` result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .._table import Table, check_format
from ..errors import ScalingError
from ..model import LinearModel, Preset, load_preset
from .laws import ScalingLaw
from .laws import law as _law
from .models import ScaledParameters, scale_parameters
from .performance import CHARACTERISTICS, RotorCharacteristics, vehicle_characteristics
from .vehicles import Vehicle, load_vehicle, scale_vehicle

__all__ = ["ScaledVehicle", "predict_at_scale"]

_VEHICLE_KEYS = ("weight", "radius", "rotor_speed", "chord", "blade_area")


@dataclass(frozen=True, slots=True)
class ScaledVehicle:
    """A vehicle's design at scale N under a law, beside the prototype.

    Attributes
    ----------
    prototype, vehicle : Vehicle
        The prototype and the scaled design (Table 4).
    law : ScalingLaw
    scale : float
        N [-] (``R_m = R_p / N``).
    prototype_characteristics, characteristics : RotorCharacteristics
        Tables 5–6 characteristics of both (0-d arrays).
    parameters : ScaledParameters or None
        The scaled model parameters, when a model preset was scaled too.
    preset : Preset or None
        The prototype's model preset, when one was scaled.
    """

    prototype: Vehicle
    vehicle: Vehicle
    law: ScalingLaw
    scale: float
    prototype_characteristics: RotorCharacteristics
    characteristics: RotorCharacteristics
    parameters: ScaledParameters | None
    preset: Preset | None

    def ratio(self, characteristic: str) -> float:
        """Scaled over prototype value of one characteristic (NaN where either is not computed)."""
        if characteristic not in CHARACTERISTICS:
            raise ScalingError(f"unknown characteristic {characteristic!r}; known: {', '.join(CHARACTERISTICS)}")
        a = getattr(self.prototype_characteristics, characteristic)
        b = getattr(self.characteristics, characteristic)
        return math.nan if a is None or b is None else float(b) / float(a)

    def model(self) -> LinearModel:
        """The scaled LinearModel (``LinearModel.from_parameters`` on the preset's structure)."""
        if self.parameters is None or self.preset is None:
            raise ScalingError(f"no model preset was scaled with {self.prototype.name!r}; pass preset=")
        return LinearModel.from_parameters(self.preset.structure, self.parameters.parameters)

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Fixed-format report: vehicle data, characteristics and scaled derivatives."""
        check_format(format, ("text", "markdown"))
        lw = self.law
        title = (f"{self.prototype.title} at N = {self.scale:g} by the {lw.title or lw.name} law "
                 f"(rotor speed ~ N^{lw.rotor_speed_exponent:g}, Table 4)")
        parts = [title if format == "text" else f"### {title}", ""]
        parts.append(_table(["quantity", "prototype", "scaled", "unit"],
                            [[k, _f(self.prototype[k]), _f(self.vehicle[k]), self.prototype.quantities[k].unit]
                             for k in _VEHICLE_KEYS if k in self.vehicle.quantities], format))
        rows = []
        for key, (label, unit) in CHARACTERISTICS.items():
            a = getattr(self.prototype_characteristics, key)
            b = getattr(self.characteristics, key)
            if a is not None and b is not None:
                rows.append([label, _f(float(a)), _f(float(b)), _f(self.ratio(key)), unit])
        parts += ["", _table(["characteristic", "prototype", "scaled", "ratio", "unit"], rows, format)]
        if self.parameters is not None:
            sp = self.parameters
            held = ", ".join(sp.held) or "none"
            parts += ["", f"Model {getattr(self.preset, 'name', '')} scaled: each derivative x N^e by its unit; "
                          f"held at the hover trim value: {held}", ""]
            parts.append(_table(["parameter", "unit", "e", "prototype", "scaled"],
                                [[k, sp.parameters[k].unit, f"{sp.exponents[k]:g}", _f(sp.prototype[k].value),
                                  _f(sp.parameters[k].value)] for k in sp.parameters.names], format))
        return "\n".join(parts)


def _f(x: float) -> str:
    return "nan" if not math.isfinite(x) else f"{x:.4g}"


def _table(header: list[str], rows: list[list[str]], format: str) -> str:
    return Table(tuple(header), tuple(tuple(r) for r in rows)).render(format)


def predict_at_scale(vehicle: Vehicle | str, scaling_law: ScalingLaw | str, scale: float, *,
                     preset: Preset | str | None = "auto", hold: tuple[str, ...] | None = None) -> ScaledVehicle:
    """Predict a vehicle's design (and model) at scale N.

    Parameters
    ----------
    vehicle : Vehicle or str
        Prototype vehicle or its name / file.
    scaling_law : ScalingLaw or str
        ``"froude"``, ``"mach"``, ``"rotor-speed"`` or any :class:`ScalingLaw`.
    scale : float
        N [-].
    preset : "auto", str, Preset or None
        Model preset to scale: "auto" uses the vehicle file's ``preset`` (none if it names none), a
        string is loaded with ``minirotor.model.load_preset``, None skips the model.
    hold : tuple of str, optional
        Passed to :func:`~minirotor.scaling.models.scale_parameters`.

    Examples
    --------
    >>> s = predict_at_scale("R-50", "mach", 2.0)
    >>> round(s.ratio("thrust_to_weight_max"), 3), s.parameters.ratio("Lb")
    (2.0, 4.0)
    """
    proto = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    lw = _law(scaling_law)
    scaled = scale_vehicle(proto, lw, scale)
    if isinstance(preset, str) and preset == "auto":
        preset = proto.preset or None
    if isinstance(preset, str):
        preset = load_preset(preset)
    params = None if preset is None else scale_parameters(preset.parameters, lw, scale, hold=hold)
    return ScaledVehicle(
        prototype=proto,
        vehicle=scaled,
        law=lw,
        scale=float(scale),
        prototype_characteristics=vehicle_characteristics(proto, reference=None),
        characteristics=vehicle_characteristics(scaled, reference=None),
        parameters=params,
        preset=preset,
    )
