"""Scaled models: a parameter set or preset at scale N, every derivative by the law its unit implies.

A derivative of unit ``m^a s^b`` (from :func:`minirotor.model.parameters.dimension`) scales as
``N^(-a - k b)`` under a law with rotor-speed exponent ``k`` (Table 4: lengths ``1/N``, times ``N^-k``):

=================  ==========================  ========  ========
unit               examples                    Froude    Mach
=================  ==========================  ========  ========
``1/s``            Xu, Yv, Zw, Nr              N^1/2     N
``1/s^2``          Lb, Ma                      N         N^2
``s``              tau_f, tau_s, delays        N^-1/2    N^-1
``m/s^2``          Za, Zb, Zcol                1         N
``rad/(m*s)``      Lu, Lv, Mu, Mv              N^3/2     N^2
``1``, ``rad``     Ab, Ba, Ac, Bd, Blat, Dlat  1         1
=================  ==========================  ========  ========

Inputs are fractions of full deflection and angles are radians, both independent of size, so
control derivatives follow the same rule (seed, Angular Flying Qualities).

Physically constant terms
-------------------------
``Xa = -g`` and ``Yb = +g`` are the tilt of the hover thrust vector per unit flapping, ``∓T/m``;
in trim ``T = W`` at every scale, so they stay ``∓g``, whereas their unit (m/s^2) alone would give
``N^(2k-1)`` (Mach: ``N``, i.e. a thrust N times the weight).  The same holds for a parameter ``g``.
These names (:data:`HOVER_TRIM_CONSTANTS`) are held at their prototype value by default and listed in
the result; pass ``hold=()`` to scale them by their unit too.  Under Froude scaling the choice makes no
difference (``N^0``), which is the dynamic similarity the law is named for.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from ..errors import ScalingError
from ..model import LinearModel
from ..model.parameters import ParameterSet, dimension
from .laws import ScalingLaw
from .laws import law as _law

if TYPE_CHECKING:
    from ..model import ModelStructure, Preset

__all__ = ["HOVER_TRIM_CONSTANTS", "ScaledParameters", "unit_exponent", "scale_parameters", "scale_model",
           "scale_preset"]

HOVER_TRIM_CONSTANTS: tuple[str, ...] = ("Xa", "Yb", "g")
"""Parameters whose hover value is ∓g (T = W) at every scale; held by default (see module notes)."""


def unit_exponent(unit: str, scaling_law: ScalingLaw | str) -> float:
    """Exponent of N of a parameter of ``unit`` under a law: ``-L - k T`` with ``(L, T) = dimension(unit)``.

    Examples
    --------
    >>> unit_exponent("1/s^2", "mach"), unit_exponent("s", "froude")
    (2.0, -0.5)
    """
    length, time = dimension(unit)
    return _law(scaling_law).dimension_exponent(length, time)


@dataclass(frozen=True, slots=True)
class ScaledParameters:
    """A parameter set predicted at scale N, with the exponent applied to each parameter.

    Attributes
    ----------
    parameters : ParameterSet
        The scaled set (values and bounds scaled; sources say from what and how).
    prototype : ParameterSet
        The set it was scaled from.
    law : ScalingLaw
    scale : float
        N [-].
    exponents : Mapping[str, float]
        Exponent e of N applied to each parameter (``value_m = value_p N^e``); 0 for held ones.
    held : tuple[str, ...]
        Parameters held at their prototype value as physical constants.
    """

    parameters: ParameterSet
    prototype: ParameterSet
    law: ScalingLaw
    scale: float
    exponents: MappingProxyType[str, float]
    held: tuple[str, ...]

    def ratio(self, name: str) -> float:
        """Scaled over prototype value of one parameter, ``N^e`` [-]."""
        return float(self.scale ** self.exponents[name])


def scale_parameters(parameters: ParameterSet, scaling_law: ScalingLaw | str, scale: float, *,
                     hold: tuple[str, ...] | None = None) -> ScaledParameters:
    """The same design's parameters at scale N: each value (and bound) times ``N^e(unit)``.

    Parameters
    ----------
    parameters : ParameterSet
        Prototype parameters with units (see :mod:`minirotor.model.parameters`).
    scaling_law : ScalingLaw or str
        ``"froude"``, ``"mach"``, ``"rotor-speed"`` or any :class:`~minirotor.scaling.laws.ScalingLaw`.
    scale : float
        N [-] (``R_m = R_p / N``; N > 1 is smaller).
    hold : tuple of str, optional
        Parameters kept at their prototype value.  Default: those of :data:`HOVER_TRIM_CONSTANTS`
        present in the set.  Names given explicitly must exist.

    Returns
    -------
    ScaledParameters
    """
    lw = _law(scaling_law)
    n = float(scale)
    if not math.isfinite(n) or n <= 0:
        raise ScalingError(f"scale factor N must be positive and finite, got {scale!r}")
    names = tuple(parameters.names)
    if hold is None:
        held = tuple(h for h in HOVER_TRIM_CONSTANTS if h in names)
    else:
        unknown = [h for h in hold if h not in names]
        if unknown:
            raise ScalingError(f"hold names {unknown} are not parameters of the set; "
                             f"parameters: {', '.join(names)}")
        held = tuple(hold)
    exponents: dict[str, float] = {}
    scaled = []
    where = f"{lw.title or lw.name} scaling, N = {n:g}"
    for name in names:
        p = parameters[name]
        e = 0.0 if name in held else unit_exponent(p.unit, lw)
        exponents[name] = e
        f = n**e
        how = "held (hover trim constant)" if name in held else f"x N^{e:g}"
        source = f"{where}, {how}" + (f"; prototype: {p.source}" if p.source else "")
        scaled.append(dataclasses.replace(p, value=p.value * f, lower=p.lower * f, upper=p.upper * f,
                                          source=source))
    return ScaledParameters(ParameterSet(scaled), parameters, lw, n, MappingProxyType(exponents), held)


def scale_model(structure: ModelStructure, parameters: ParameterSet, scaling_law: ScalingLaw | str, scale: float, *,
                hold: tuple[str, ...] | None = None) -> tuple[ScaledParameters, LinearModel]:
    """Scale a model given as structure and parameters, and build the scaled LinearModel.

    A bare LinearModel is not scaled directly: its A matrix mixes aerodynamic derivatives with
    gravity terms (``-g`` at ``F[u,theta]``, ``Xa``) that a Mach model must keep, and only the structure
    says which entry is which.

    Parameters
    ----------
    structure : ModelStructure
        E.g. ``minirotor.model.hover_structure()`` (Fig. 4).
    parameters : ParameterSet
    scaling_law, scale, hold
        As for :func:`scale_parameters`.

    Returns
    -------
    (ScaledParameters, LinearModel)
    """
    sp = scale_parameters(parameters, scaling_law, scale, hold=hold)
    return sp, LinearModel.from_parameters(structure, sp.parameters)


def scale_preset(preset: Preset, scaling_law: ScalingLaw | str, scale: float, *,
                 hold: tuple[str, ...] | None = None) -> tuple[ScaledParameters, LinearModel]:
    """Scale a model preset (``minirotor.model.load_preset(...)``) and build its LinearModel.

    Returns
    -------
    (ScaledParameters, LinearModel)
        The scaled parameters and ``LinearModel.from_parameters(preset.structure, scaled)``.
    """
    return scale_model(preset.structure, preset.parameters, scaling_law, scale, hold=hold)
