"""Analytic predictions of key derivatives from physical data (seed Eqs. 4, 6–8; Table 1 parentheses).

* Flapping spring derivatives from rotor-head stiffness and thrust tilt (Eq. 6), hinge-offset couple
  neglected: L_b = (k_β + T h)/I_xx, M_a = (k_β + T h)/I_yy.
* Rotor and stabilizer-bar flapping time constants of an idealised teetering rotor (Eq. 7),
  τ = 16/(γ Ω), with the Lock number γ given or computed from blade data (Eq. 8),
  γ = ρ c c_α (R⁴ − r⁴)/I_β.
* Stabilizer-bar couplings from the mixer gain (Eq. 4): A_c = A_lon K_c, B_d = B_lat K_d (K_d = K_c
  unless measured separately, as the seed expects).

:func:`physical_predictions` puts these beside the identified values, as the parentheses of Table 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from .._table import Table, check_format
from ..constants import AIR_DENSITY
from ..errors import QualitiesError
from ._values import ParameterSource, parameter_values, physical_values
from .angular import stiffness_ratio

__all__ = [
    "AIR_DENSITY",
    "TEETERING_ROTOR_CONSTANT",
    "Prediction",
    "PhysicsComparison",
    "flapping_spring",
    "flapping_time_constant",
    "lock_number",
    "stabilizer_coupling",
    "physical_predictions",
]

TEETERING_ROTOR_CONSTANT = 16.0
"""Numerator of Eq. 7, τ = 16/(γ Ω): first-order tip-path-plane lag of an idealised teetering rotor."""


def _positive(**values: float) -> None:
    for label, value in values.items():
        if not math.isfinite(value) or value <= 0.0:
            raise QualitiesError(f"{label}={value!r} must be a positive finite number")


def flapping_spring(k_beta: float, thrust: float, height: float, inertia: float) -> float:
    """Flapping spring derivative L_b or M_a, Eq. 6 (hinge-offset couple L_e neglected) [1/s²].

    L_b = (k_β + T h) / I_xx   (M_a likewise with I_yy)

    Parameters
    ----------
    k_beta : float
        Effective rotor-head spring constant [N·m/rad].
    thrust : float
        Hover thrust T [N].
    height : float
        Height h of the rotor hub above the centre of gravity [m].
    inertia : float
        Roll (I_xx, for L_b) or pitch (I_yy, for M_a) moment of inertia [kg·m²].

    Examples
    --------
    >>> round(flapping_spring(471.0, 680.0, 0.57, 5.98), 1)  # R-50 L_b, Table 2 data
    143.6
    """
    _positive(thrust=thrust, height=height, inertia=inertia)
    if not math.isfinite(k_beta) or k_beta < 0.0:
        raise QualitiesError(f"k_beta={k_beta!r} must be a non-negative finite number [N*m/rad]")
    return (k_beta + thrust * height) / inertia


def flapping_time_constant(lock_number: float, rotor_speed: float) -> float:
    """First-order flapping time constant of an idealised teetering rotor, Eq. 7 [s].

    τ = 16 / (γ Ω)

    Parameters
    ----------
    lock_number : float
        Blade (or stabilizer-bar paddle) Lock number γ [1].
    rotor_speed : float
        Rotor angular velocity Ω [rad/s].

    Examples
    --------
    >>> round(flapping_time_constant(3.8, 89.0), 4)  # R-50 main rotor: Table 2 and Table 5
    0.0473
    """
    _positive(lock_number=lock_number, rotor_speed=rotor_speed)
    return TEETERING_ROTOR_CONSTANT / (lock_number * rotor_speed)


def lock_number(chord: float, lift_slope: float, radius: float, flapping_inertia: float, *,
                inner_radius: float = 0.0, density: float = AIR_DENSITY) -> float:
    """Blade Lock number, Eq. 8: ratio of aerodynamic to inertial flapping forces [1].

    γ = ρ c c_α (R⁴ − r⁴) / I_β

    Parameters
    ----------
    chord : float
        Blade (paddle) chord c [m].
    lift_slope : float
        Lift-curve slope c_α [1/rad].
    radius : float
        Outer radius R of the lifting surface [m].
    flapping_inertia : float
        Flapping moment of inertia I_β of one blade about the flapping hinge [kg·m²].
    inner_radius : float
        Inner radius r where the lifting surface starts [m] (stabilizer paddles start well outboard).
    density : float
        Air density ρ [kg/m³].

    Notes
    -----
    For a uniform blade hinged at the centre, I_β = m R³/3 and γ = 3 ρ c c_α R / m.

    Examples
    --------
    >>> round(lock_number(0.1, 5.7, 1.5, 1.0), 3)
    3.535
    """
    _positive(chord=chord, lift_slope=lift_slope, radius=radius, flapping_inertia=flapping_inertia,
              density=density)
    if not math.isfinite(inner_radius) or not 0.0 <= inner_radius < radius:
        raise QualitiesError(f"inner_radius={inner_radius!r} must lie in [0, radius={radius!r}) [m]")
    return density * chord * lift_slope * (radius**4 - inner_radius**4) / flapping_inertia


def stabilizer_coupling(cyclic: float, mixer_gain: float) -> float:
    """Stabilizer-bar coupling derivative from the Bell–Hiller mixer gain, Eq. 4 [1].

    A_c = A_lon K_c   (B_d = B_lat K_d likewise)

    Parameters
    ----------
    cyclic : float
        Direct cyclic derivative A_lon (or B_lat) [rad per full deflection].
    mixer_gain : float
        Mixer gain K_c (or K_d): blade cyclic pitch from one radian of bar flapping relative to that
        from a full-deflection stick input [full deflection/rad] (seed: "the ratio of main rotor blade
        cyclic input contributions from the swashplate and stabilizer bar").
    """
    if not (math.isfinite(cyclic) and math.isfinite(mixer_gain)):
        raise QualitiesError(f"cyclic={cyclic!r} and mixer_gain={mixer_gain!r} must be finite")
    return cyclic * mixer_gain


@dataclass(frozen=True, slots=True)
class Prediction:
    """One derivative, identified and predicted from physical data (a Table 1 row).

    Attributes
    ----------
    symbol : str
        Parameter symbol (``Lb``, ``Ma``, ``tau_f``, ``tau_s``, ``Ac``, ``Bd``).
    unit : str
        Its unit.
    identified : float
        Value of the model (NaN when the model lacks it).
    predicted : float
        Analytic prediction.
    equation : str
        The seed equation used, with its inputs.
    """

    symbol: str
    unit: str
    identified: float
    predicted: float
    equation: str

    @property
    def relative_difference(self) -> float:
        """predicted / identified − 1 [1] (NaN without an identified value)."""
        return self.predicted / self.identified - 1.0 if self.identified else math.nan


@dataclass(frozen=True, slots=True)
class PhysicsComparison:
    """Identified derivatives beside their physical predictions (Table 1's parentheses).

    Attributes
    ----------
    name : str
        Vehicle or model name.
    rows : tuple of Prediction
        One per derivative that the physical data allow predicting, in Table 1's order.
    stiffness_ratio : float
        k_β/(T h) [1] (Table 2), NaN without the data.
    notes : tuple of str
        Every prediction not made, with the missing data.
    """

    name: str
    rows: tuple[Prediction, ...]
    stiffness_ratio: float
    notes: tuple[str, ...]

    def row(self, symbol: str) -> Prediction:
        """The row of ``symbol``."""
        for r in self.rows:
            if r.symbol == symbol:
                return r
        raise KeyError(f"no prediction for {symbol!r}; predicted: {[r.symbol for r in self.rows]}")

    def to_dict(self) -> dict[str, object]:
        """Plain mapping of every value, for JSON output."""
        return {
            "name": self.name,
            "rows": [{"symbol": r.symbol, "unit": r.unit, "identified": r.identified,
                      "predicted": r.predicted, "relative_difference": r.relative_difference,
                      "equation": r.equation} for r in self.rows],
            "stiffness_ratio": self.stiffness_ratio,
            "notes": list(self.notes),
        }

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Fixed-format report: identified (predicted) per derivative, as Table 1."""
        header = ["Symbol", "Unit", "Identified", "Predicted", "Difference", "From"]
        rows = [[r.symbol, r.unit, _fmt(r.identified), _fmt(r.predicted),
                 "n/a" if math.isnan(r.relative_difference) else f"{100 * r.relative_difference:+.1f} %",
                 r.equation] for r in self.rows]
        title = f"Physical predictions: {self.name or 'model'} (seed Eqs. 4, 6-8; Table 1 parentheses)"
        foot = [f"k_beta/(T h) = {_fmt(self.stiffness_ratio)} (Table 2)"] + list(self.notes)
        check_format(format, ("text", "markdown"))
        return Table(tuple(header), tuple(tuple(r) for r in rows), title=title, notes=tuple(foot)).render(format)


def _fmt(value: float) -> str:
    return "n/a" if not math.isfinite(value) else format(value, ".4g")


def _lock(p: Mapping[str, float], which: Literal["f", "s"]) -> tuple[float, str] | None:
    """γ given directly (gamma_f / gamma_s) or from Eq. 8 blade data; None when neither is there."""
    direct = f"gamma_{which}"
    if direct in p:
        return p[direct], f"{direct} = {p[direct]:.4g}"
    suffix = "" if which == "f" else "_s"
    keys = [k + suffix for k in ("chord", "lift_slope", "R", "I_beta")]
    if all(k in p for k in keys):
        gamma = lock_number(p[keys[0]], p[keys[1]], p[keys[2]], p[keys[3]],
                            inner_radius=p.get("r" + suffix, 0.0), density=p.get("rho", AIR_DENSITY))
        return gamma, f"Eq. 8 gamma_{which} = {gamma:.4g}"
    return None


def physical_predictions(source: ParameterSource, *, physical: Mapping[str, object] | None = None,
                         name: str = "") -> PhysicsComparison:
    """Predict L_b, M_a, τ_f, τ_s, A_c, B_d from physical data, beside the identified values.

    Parameters
    ----------
    source : Preset or ParameterSet or Mapping[str, float]
        The identified (or preset) parameters; a Preset also supplies ``physical`` and ``name``.
    physical : Mapping[str, float], optional
        Physical data (numbers or objects with ``.value``), keys as in the presets' ``[physical]``
        table: ``k_beta`` [N·m/rad], ``T`` [N], ``h`` [m], ``Ixx``, ``Iyy`` [kg·m²], ``Omega``
        [rad/s], ``gamma_f``, ``gamma_s`` [1] (or Eq. 8 data ``chord``, ``lift_slope``, ``R``, ``r``,
        ``I_beta``, ``rho`` and ``chord_s``, ``lift_slope_s``, ``R_s``, ``r_s``, ``I_beta_s``), and the
        mixer gains ``K_c``, ``K_d`` [full deflection/rad] (K_d defaults to K_c).
    name : str
        Name in reports.

    Returns
    -------
    PhysicsComparison
        A prediction for every derivative the data allow, and a note for each one they do not.
    """
    values, default_physical, default_name = parameter_values(source)
    data = physical_values(physical if physical is not None else default_physical) or {}
    name = name or default_name
    rows: list[Prediction] = []
    notes: list[str] = []

    def identified(symbol: str) -> float:
        return values.get(symbol, math.nan)

    def lacking(symbol: str, keys: list[str]) -> list[str]:
        missing = [k for k in keys if k not in data]
        if missing:
            notes.append(f"{symbol} not predicted: physical data {missing} not given")
        return missing

    for symbol, which in (("tau_f", "f"), ("tau_s", "s")):
        gamma = _lock(data, which)  # type: ignore[arg-type]
        if gamma is None:
            notes.append(f"{symbol} not predicted: neither gamma_{which} nor the Eq. 8 blade data given")
        elif not lacking(symbol, ["Omega"]):
            rows.append(Prediction(symbol, "s", identified(symbol),
                                   flapping_time_constant(gamma[0], data["Omega"]),
                                   f"Eq. 7: 16/(gamma Omega), {gamma[1]}"))
    for symbol, inertia in (("Lb", "Ixx"), ("Ma", "Iyy")):
        if not lacking(symbol, ["k_beta", "T", "h", inertia]):
            rows.append(Prediction(symbol, "1/s^2", identified(symbol),
                                   flapping_spring(data["k_beta"], data["T"], data["h"], data[inertia]),
                                   f"Eq. 6: (k_beta + T h)/{inertia}"))
    for symbol, cyclic, gain in (("Ac", "Alon", "K_c"), ("Bd", "Blat", "K_d")):
        k = data.get(gain, data.get("K_c"))
        if k is None:
            notes.append(f"{symbol} not predicted: mixer gain {gain} not given")
        elif cyclic not in values:
            notes.append(f"{symbol} not predicted: the model has no {cyclic}")
        else:
            rows.append(Prediction(symbol, "1", identified(symbol), stabilizer_coupling(values[cyclic], k),
                                   f"Eq. 4: {cyclic} {gain if gain in data else 'K_c'} = "
                                   f"{values[cyclic]:.4g} x {k:.4g}"))
    if all(k in data for k in ("k_beta", "T", "h")):
        ratio = stiffness_ratio(data["k_beta"], data["T"], data["h"])
    else:
        ratio = math.nan
    return PhysicsComparison(name=name, rows=tuple(rows), stiffness_ratio=ratio, notes=tuple(notes))
