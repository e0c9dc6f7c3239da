"""Angular flying qualities of the quasi-steady roll and pitch dynamics (seed Eqs. 13–16, Table 3).

With the rotor and stabilizer-bar flapping at steady state (Eqs. 9–11) the roll axis becomes the
first-order system of Eq. 12,

    ṗ = (L_p)_e p + (L_δlat)_e δ_lat,   (L_p)_e = −L_b (τ_f + B_d τ_s),
                                        (L_δlat)_e = L_b (B_lat + B_d D_lat),

and its flying qualities follow in closed form (Table 3): effective damping (Eq. 13), control
sensitivity (Eq. 14), rate sensitivity (Eq. 15) and rate-response time constant (Eq. 16).  Without the
stabilizer bar B_d = 0.  The pitch axis is the same with M_a, A_c, A_lon, C_lon in place of L_b, B_d,
B_lat, D_lat (seed: "longitudinal metrics obtained similarly"; the signs follow Fig. 4).

Every metric of Table 3 has a unit built only from time, angle and input fraction, so under a scale
factor N (model = prototype / N) a metric of time exponent k scales as N^(−k/2) for Froude models
(Eq. 19) and N^(−k) for Mach models (Eq. 22): the last columns of Tables 3 and 7.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

from .._table import Table, check_format
from ..errors import ParameterError, QualitiesError
from ..scaling.laws import scaling_ratio
from ._values import ParameterSource, parameter_values, physical_values, require

__all__ = [
    "AxisQualities",
    "FlyingQualities",
    "QualitiesComparison",
    "ComparisonRow",
    "METRICS",
    "axis_qualities",
    "flying_qualities",
    "compare_qualities",
    "scaling_ratio",
    "stiffness_ratio",
]

Axis = Literal["roll", "pitch"]

# Table 3: metric -> (label, unit, time exponent of the unit)
METRICS: Mapping[str, tuple[str, str, int]] = {
    "damping": ("Effective damping", "1/s", -1),
    "control_sensitivity": ("Control sensitivity", "rad/s^2", -2),
    "rate_sensitivity": ("Rate sensitivity", "rad/s", -1),
    "time_constant": ("Rate response time constant", "s", 1),
}
"""The four metrics of Table 3: attribute name -> (label, unit per full deflection, time exponent)."""

# Symbols of each axis: (flapping spring, coupling to the bar, direct cyclic, bar cyclic)
_SYMBOLS: Mapping[str, tuple[str, str, str, str]] = {
    "roll": ("Lb", "Bd", "Blat", "Dlat"),
    "pitch": ("Ma", "Ac", "Alon", "Clon"),
}


@dataclass(frozen=True, slots=True)
class AxisQualities:
    """Quasi-steady flying qualities of one axis, with or without the stabilizer bar (Table 3).

    Attributes
    ----------
    axis : {"roll", "pitch"}
    has_stabilizer : bool
        Whether the stabilizer bar is included (B_d or A_c kept) or removed (set to zero).
    damping : float
        Effective damping (L_p)_e or (M_q)_e, Eq. 13 [1/s].
    control_sensitivity : float
        (L_δlat)_e or (M_δlon)_e, Eq. 14 [rad/s² per full deflection].
    rate_sensitivity : float
        Steady-state rate per input, Eq. 15 [rad/s per full deflection].
    time_constant : float
        Rate-response time constant, Eq. 16 [s].
    """

    axis: Axis
    has_stabilizer: bool
    damping: float
    control_sensitivity: float
    rate_sensitivity: float
    time_constant: float

    def metric(self, name: str) -> float:
        """Value of the metric ``name`` (a key of :data:`METRICS`)."""
        if name not in METRICS:
            raise QualitiesError(f"metric {name!r} is not one of {list(METRICS)}")
        return float(getattr(self, name))


def axis_qualities(
    spring: float, tau_f: float, cyclic: float, *, bar_gain: float = 0.0, tau_s: float = 0.0,
    bar_cyclic: float = 0.0, axis: Axis = "roll",
) -> AxisQualities:
    """Flying qualities of one axis from its derivatives (Table 3, Eqs. 13–16).

    Parameters
    ----------
    spring : float
        Flapping spring derivative L_b (roll) or M_a (pitch) [1/s²].
    tau_f : float
        Main-rotor flapping time constant [s].
    cyclic : float
        Direct cyclic derivative B_lat (roll) or A_lon (pitch) [rad per full deflection].
    bar_gain : float
        Stabilizer-bar coupling B_d (roll) or A_c (pitch) [1]; 0 removes the bar.
    tau_s : float
        Stabilizer-bar time constant [s].
    bar_cyclic : float
        Stabilizer-bar cyclic derivative D_lat (roll) or C_lon (pitch) [rad per full deflection].
    axis : {"roll", "pitch"}
        Label of the result.

    Returns
    -------
    AxisQualities

    Examples
    --------
    The R-50 roll axis from Table 1 (Table 7, first column):

    >>> fq = axis_qualities(166.0, 0.046, 0.07, bar_gain=0.71, tau_s=0.34, bar_cyclic=0.135)
    >>> round(fq.damping, 1), round(fq.control_sensitivity, 1), round(fq.rate_sensitivity, 2)
    (-47.7, 27.5, 0.58)
    """
    if axis not in _SYMBOLS:
        raise QualitiesError(f"axis {axis!r} is not 'roll' or 'pitch'")
    for label, value in (("spring", spring), ("tau_f", tau_f), ("tau_s", tau_s)):
        if not math.isfinite(value) or value < 0.0 or (label != "tau_s" and value == 0.0):
            raise QualitiesError(f"{label}={value!r} must be a positive finite number")
    lag = tau_f + bar_gain * tau_s  # disc lag per unit rate, Eq. 11: b = −(τ_f + B_d τ_s) p + ...
    gain = cyclic + bar_gain * bar_cyclic  # Eq. 11: (B_lat + B_d D_lat) δ_lat
    if lag <= 0.0:
        raise QualitiesError(f"tau_f + bar_gain*tau_s = {lag!r} s must be positive (bar_gain={bar_gain!r})")
    damping = -spring * lag  # Eq. 13
    control = spring * gain  # Eq. 14
    return AxisQualities(
        axis=axis,
        has_stabilizer=bar_gain != 0.0,
        damping=damping,
        control_sensitivity=control,
        rate_sensitivity=gain / lag,  # Eq. 15 = control / |damping|
        time_constant=1.0 / (spring * lag),  # Eq. 16
    )


@dataclass(frozen=True, slots=True)
class FlyingQualities:
    """Angular flying qualities of one vehicle (seed Table 3, Table 7, Table 2 last row).

    An axis whose parameters are wholly absent (a roll-only model has no ``Ma, Alon, Ac, Clon``) is
    not computed: its attributes are None and :attr:`missing` says why.  Eqs. 13–16 of one axis use
    only that axis's symbols, so the other axis is unaffected.

    Attributes
    ----------
    name : str
        Vehicle or model name.
    roll, pitch : AxisQualities or None
        With the stabilizer bar (equal to the bare values when the model has none); None for an
        axis listed in :attr:`missing`.
    roll_bare, pitch_bare : AxisQualities or None
        Without the stabilizer bar (B_d = A_c = 0), an extrapolation for a vehicle flown with one.
    tau_ratio : float
        τ_s/τ_f [1] (seed text after Eq. 8: 4.2 X-Cell, 7.4 R-50); NaN without a bar.
    stiffness_ratio : float
        k_β/(T h) [1] (Table 2); NaN when the physical data are not given.
    has_stabilizer : bool
        Whether the parameters include a stabilizer bar.
    missing : Mapping[str, str]
        Axis not computed -> the reason (read-only; empty when both axes are computed).
    """

    name: str
    roll: AxisQualities | None
    pitch: AxisQualities | None
    roll_bare: AxisQualities | None
    pitch_bare: AxisQualities | None
    tau_ratio: float
    stiffness_ratio: float
    has_stabilizer: bool
    missing: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        object.__setattr__(self, "missing", MappingProxyType(dict(self.missing)))

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes computed, in the order roll, pitch."""
        return tuple(a for a in _SYMBOLS if a not in self.missing)

    def axis(self, axis: Axis, *, stabilizer: bool = True) -> AxisQualities:
        """The qualities of ``axis`` with (default) or without the stabilizer bar.

        Raises
        ------
        ParameterError
            When ``axis`` was not computed (see :attr:`missing`).
        ValueError
            When ``axis`` is not "roll" or "pitch".
        """
        if axis not in _SYMBOLS:
            raise QualitiesError(f"axis {axis!r} is not 'roll' or 'pitch'")
        if axis in self.missing:
            raise ParameterError(
                f"the {axis} axis of {self.name or 'the model'} was not computed: {self.missing[axis]}")
        q: AxisQualities = getattr(self, axis if stabilizer else axis + "_bare")
        return q

    def to_dict(self) -> dict[str, object]:
        """Plain nested mapping of every value (SI units), for JSON output; None for a missing axis."""
        def one(q: AxisQualities | None) -> dict[str, float] | None:
            return None if q is None else {m: q.metric(m) for m in METRICS}

        return {
            "name": self.name,
            "has_stabilizer": self.has_stabilizer,
            "roll": one(self.roll),
            "roll_bare": one(self.roll_bare),
            "pitch": one(self.pitch),
            "pitch_bare": one(self.pitch_bare),
            "tau_ratio": self.tau_ratio,
            "stiffness_ratio": self.stiffness_ratio,
            "missing": dict(self.missing),
        }

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Fixed-format report: Table 3's metrics for the axes computed, with and without the bar."""
        columns = [(f"{a.capitalize()}{suffix}", getattr(self, a + attr)) for a in self.axes
                   for suffix, attr in (("", ""), (" bare", "_bare"))]
        header = ["Metric", "Unit"] + [label for label, _ in columns]
        rows = []
        for key, (label, unit, _) in METRICS.items():
            rows.append([label, unit] + [_fmt(q.metric(key)) for _, q in columns])
        title = f"Angular flying qualities: {self.name or 'model'} (seed Table 3, Eqs. 13-16)"
        foot = [f"tau_s/tau_f = {_fmt(self.tau_ratio)}", f"k_beta/(T h) = {_fmt(self.stiffness_ratio)}"]
        if not self.has_stabilizer:
            foot.append("no stabilizer bar in the parameters: 'with' equals 'bare'")
        foot += [f"{axis} axis not computed: {reason}" for axis, reason in self.missing.items()]
        foot.append("sensitivities are per full deflection (input fraction 1)")
        check_format(format, ("text", "markdown"))
        return Table(tuple(header), tuple(tuple(r) for r in rows), title=title, notes=tuple(foot)).render(format)


def stiffness_ratio(k_beta: float, thrust: float, height: float) -> float:
    """Rotor-head stiffness relative to the thrust-tilt moment, k_β/(T h) (Table 2, last row).

    Parameters
    ----------
    k_beta : float
        Effective rotor spring constant [N·m/rad].
    thrust : float
        Hover thrust [N].
    height : float
        Height of the rotor hub above the centre of gravity [m].

    Examples
    --------
    >>> round(stiffness_ratio(471.0, 680.0, 0.57), 1)  # R-50, Table 2
    1.2
    """
    for label, value in (("k_beta", k_beta), ("thrust", thrust), ("height", height)):
        if not math.isfinite(value) or value <= 0.0:
            raise QualitiesError(f"{label}={value!r} must be a positive finite number")
    return k_beta / (thrust * height)


def flying_qualities(parameters: ParameterSource, *, physical: Mapping[str, float] | None = None,
                     name: str = "", axes: Iterable[Axis] | None = None) -> FlyingQualities:
    """Angular flying qualities of a vehicle from its model parameters (Table 3, Eqs. 13–16).

    Parameters
    ----------
    parameters : Mapping[str, float] or ParameterSet or Preset
        Seed symbols ``tau_f`` and, per axis, ``Lb, Blat`` (roll) and ``Ma, Alon`` (pitch); for the
        stabilizer bar ``tau_s`` and ``Bd, Dlat`` (roll), ``Ac, Clon`` (pitch).  An axis whose four
        symbols are all absent (a roll-only model) is left out and named in ``missing``.  A Preset
        also supplies ``physical`` and ``name``.
    physical : Mapping[str, float], optional
        Physical data with ``k_beta`` [N·m/rad], ``T`` [N], ``h`` [m] for k_β/(T h) (Table 2).
    name : str
        Name of the vehicle in reports.
    axes : iterable of {"roll", "pitch"}, optional
        The axes that must be computed (an error when one cannot be); default every axis whose
        parameters are present.

    Returns
    -------
    FlyingQualities

    Raises
    ------
    ParameterError
        When an axis has only part of its symbols (a symbol of it missing, or only part of the
        stabilizer-bar set), when an axis in ``axes`` cannot be computed, or when neither axis can.

    Examples
    --------
    >>> xcell = dict(Lb=320, Ma=204, tau_f=0.052, tau_s=0.22, Bd=1.15, Ac=1.15, Blat=0.42,
    ...              Alon=0.53, Dlat=0.11, Clon=0.11)
    >>> round(flying_qualities(xcell).roll.control_sensitivity)
    175
    >>> roll_only = {k: xcell[k] for k in ("Lb", "tau_f", "tau_s", "Bd", "Blat", "Dlat")}
    >>> flying_qualities(roll_only).axes
    ('roll',)
    """
    values, default_physical, default_name = parameter_values(parameters)
    physical = physical_values(physical if physical is not None else default_physical)
    name = name or default_name
    wanted = None if axes is None else list(axes)
    for a in wanted or ():
        if a not in _SYMBOLS:
            raise QualitiesError(f"axis {a!r} is not 'roll' or 'pitch'")
    has_bar = any(k in values for k in ("tau_s", "Bd", "Dlat", "Ac", "Clon"))
    missing: dict[str, str] = {}
    for axis, symbols in _SYMBOLS.items():
        if not any(k in values for k in symbols):
            s_spring, s_gain, s_cyclic, s_bar = symbols
            missing[axis] = (f"the parameters have none of its symbols {s_spring}, {s_cyclic}, {s_gain}, {s_bar} "
                             f"(a model without the {axis} axis)")
    for a in wanted or ():
        if a in missing:
            raise ParameterError(f"the {a} axis was asked for but cannot be computed: {missing[a]}")
    if len(missing) == len(_SYMBOLS):
        raise ParameterError(
            f"no angular axis can be computed: the parameters have none of Lb, Blat, Bd, Dlat (roll) "
            f"or Ma, Alon, Ac, Clon (pitch); given: {sorted(values)}")
    tau_f = require(values, ["tau_f"])[0]
    if has_bar:
        bar = ["tau_s"] + [k for axis, (_, g, _, b) in _SYMBOLS.items() if axis not in missing for k in (g, b)]
        present = [k for k in bar if k in values]
        if len(present) != len(bar):
            absent = [k for k in bar if k not in values]
            raise ParameterError(
                f"stabilizer-bar parameters {absent} are missing while {present} are given; "
                f"give all of {', '.join(bar)} or none (a vehicle without a bar)"
            )
    tau_s = values["tau_s"] if has_bar else 0.0
    result: dict[str, AxisQualities | None] = {}
    for axis, (spring_name, gain_name, cyclic_name, bar_cyclic_name) in _SYMBOLS.items():
        if axis in missing:
            result[axis] = result[axis + "_bare"] = None
            continue
        spring, cyclic = require(values, [spring_name, cyclic_name], what=f"the {axis} axis (Eqs. 13-16)")
        gain = values[gain_name] if has_bar else 0.0
        bar_cyclic = values[bar_cyclic_name] if has_bar else 0.0
        result[axis] = axis_qualities(spring, tau_f, cyclic, bar_gain=gain, tau_s=tau_s,
                                      bar_cyclic=bar_cyclic, axis=axis)  # type: ignore[arg-type]
        result[axis + "_bare"] = axis_qualities(spring, tau_f, cyclic, axis=axis)  # type: ignore[arg-type]
    if physical is not None and all(k in physical for k in ("k_beta", "T", "h")):
        ratio = stiffness_ratio(physical["k_beta"], physical["T"], physical["h"])
    else:
        ratio = math.nan
    return FlyingQualities(
        name=name,
        roll=result["roll"],
        pitch=result["pitch"],
        roll_bare=result["roll_bare"],
        pitch_bare=result["pitch_bare"],
        tau_ratio=tau_s / tau_f if has_bar else math.nan,
        stiffness_ratio=ratio,
        has_stabilizer=has_bar,
        missing=missing,
    )


@dataclass(frozen=True, slots=True)
class ComparisonRow:
    """One metric of Table 7 for a reference vehicle and a model vehicle.

    Attributes
    ----------
    metric, label, unit : str
        Key of :data:`METRICS`, its label and unit.
    reference, model : float
        With the stabilizer bar.
    reference_bare, model_bare : float
        Without the stabilizer bar.
    ratio : float
        model / reference, with the bar (Table 7's "Ratio w/ stabilizer") [1].
    froude, mach : float
        Ratio expected for the scale factor under Froude and Mach scaling [1].
    """

    metric: str
    label: str
    unit: str
    reference: float
    model: float
    reference_bare: float
    model_bare: float
    ratio: float
    froude: float
    mach: float


@dataclass(frozen=True, slots=True)
class QualitiesComparison:
    """Two vehicles' flying qualities side by side with the scaling expectations (Table 7).

    Attributes
    ----------
    reference, model : FlyingQualities
        The prototype (e.g. the R-50) and the smaller vehicle (e.g. the X-Cell).
    scale_factor : float
        N = R_reference / R_model [1] (2 for X-Cell vs R-50, Table 5).
    axis : {"roll", "pitch"}
    rows : tuple of ComparisonRow
        One row per metric of :data:`METRICS`, in Table 7's order.
    """

    reference: FlyingQualities
    model: FlyingQualities
    scale_factor: float
    axis: Axis
    rows: tuple[ComparisonRow, ...]

    def row(self, metric: str) -> ComparisonRow:
        """The row of ``metric`` (a key of :data:`METRICS`)."""
        for r in self.rows:
            if r.metric == metric:
                return r
        raise QualitiesError(f"metric {metric!r} is not one of {list(METRICS)}")

    def to_dict(self) -> dict[str, object]:
        """Plain mapping of every row, for JSON output."""
        return {
            "reference": self.reference.name,
            "model": self.model.name,
            "scale_factor": self.scale_factor,
            "axis": self.axis,
            "rows": [
                {f: getattr(r, f) for f in ComparisonRow.__slots__}
                for r in self.rows
            ],
        }

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Table 7's layout: both vehicles with and without the bar, ratio, Froude and Mach."""
        a, b = self.reference.name or "reference", self.model.name or "model"
        header = ["Metric", "Unit", f"{a} w/", f"{b} w/", f"{a} w/o", f"{b} w/o", "Ratio w/",
                  "Froude", "Mach"]
        rows = [[r.label, r.unit, _fmt(r.reference), _fmt(r.model), _fmt(r.reference_bare),
                 _fmt(r.model_bare), _fmt(r.ratio), _fmt(r.froude), _fmt(r.mach)] for r in self.rows]
        title = (f"{self.axis.capitalize()} flying qualities, {b} vs {a}, scale factor N = "
                 f"{_fmt(self.scale_factor)} (seed Table 7)")
        foot = ["w/ = with stabilizer bar, w/o = without; Ratio = " f"{b}/{a} with the bar",
                "Froude ~ N^(-k/2), Mach ~ N^(-k) for a unit of time exponent k (Table 3)"]
        check_format(format, ("text", "markdown"))
        return Table(tuple(header), tuple(tuple(r) for r in rows), title=title, notes=tuple(foot)).render(format)


def compare_qualities(reference: FlyingQualities, model: FlyingQualities, *, scale_factor: float,
                      axis: Axis = "roll") -> QualitiesComparison:
    """Compare two vehicles' angular flying qualities as Table 7 does.

    Parameters
    ----------
    reference, model : FlyingQualities
        Prototype and (smaller) model vehicle.
    scale_factor : float
        N = R_reference / R_model [1].
    axis : {"roll", "pitch"}
        The seed's Table 7 is the roll axis.

    Returns
    -------
    QualitiesComparison
    """
    rows = []
    for key, (label, unit, k) in METRICS.items():
        ref = reference.axis(axis).metric(key)
        mod = model.axis(axis).metric(key)
        rows.append(ComparisonRow(
            metric=key, label=label, unit=unit, reference=ref, model=mod,
            reference_bare=reference.axis(axis, stabilizer=False).metric(key),
            model_bare=model.axis(axis, stabilizer=False).metric(key),
            ratio=mod / ref, froude=scaling_ratio(k, scale_factor, "froude"),
            mach=scaling_ratio(k, scale_factor, "mach"),
        ))
    return QualitiesComparison(reference=reference, model=model, scale_factor=float(scale_factor),
                               axis=axis, rows=tuple(rows))


def _fmt(value: float) -> str:
    """Three significant figures, the seed's precision at most."""
    if not math.isfinite(value):
        return "n/a"
    return format(value, ".3g")
