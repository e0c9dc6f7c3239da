"""Angular flying qualities of the quasi-steady roll and pitch dynamics (seed Eqs. 13–16, Table 3).

With the rotor and stabilizer-bar flapping at steady state (Eqs. 9–11) the roll axis becomes the
first-order system of Eq. 12,

    ṗ = (L_p)_e p + (L_δlat)_e δ_lat,   (L_p)_e = −L_b (τ_f + B_d τ_s),
                                        (L_δlat)_e = L_b (B_lat + B_d D_lat),

and its flying qualities follow (Table 3): effective damping (Eq. 13), control sensitivity (Eq. 14),
rate sensitivity (Eq. 15) and rate-response time constant (Eq. 16).  Without the stabilizer bar
B_d = 0.  The pitch axis is the same with M_a, A_c, A_lon, C_lon in place of L_b, B_d, B_lat, D_lat
(seed: "longitudinal metrics obtained similarly"; the signs follow Fig. 4).

:func:`flying_qualities` computes them from the model's own matrices (the axis cut to its rate,
rotor and bar states, rotor and bar residualised: :mod:`.reduced`), so any structure gets the
values its equations have, and a quantity it cannot give is absent with the reason.  The closed
forms above, :func:`axis_qualities`, are the cross-check on the Fig. 4 structure.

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
from ..model import LinearModel
from ..scaling.laws import scaling_ratio
from ._values import ParameterSource, physical_values
from .reduced import FIG4_AXES, AxisReduction, AxisSpec, model_of, own_time_constant, reduce_axis, unstable_mode_notes

__all__ = [
    "AxisQualities",
    "FlyingQualities",
    "METRICS",
    "axis_qualities",
    "flying_qualities",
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

    A metric the model cannot give is None, and :attr:`absent` says why (an unstable quasi-steady
    mode has a damping and a control sensitivity but no steady-state rate and no time constant).

    Attributes
    ----------
    axis : {"roll", "pitch"}
    has_stabilizer : bool
        Whether the stabilizer bar is included (its states residualised) or removed.
    damping : float
        Effective damping (L_p)_e or (M_q)_e, Eq. 13 [1/s].
    control_sensitivity : float
        (L_δlat)_e or (M_δlon)_e, Eq. 14 [rad/s² per full deflection].
    rate_sensitivity : float or None
        Steady-state rate per input, Eq. 15 [rad/s per full deflection].
    time_constant : float or None
        Rate-response time constant, Eq. 16 [s].
    absent : Mapping[str, str]
        Metric (a key of :data:`METRICS`) -> why it is None (read-only).
    """

    axis: Axis
    has_stabilizer: bool
    damping: float
    control_sensitivity: float
    rate_sensitivity: float | None
    time_constant: float | None
    absent: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        object.__setattr__(self, "absent", MappingProxyType(dict(self.absent)))

    def metric(self, name: str) -> float | None:
        """Value of the metric ``name`` (a key of :data:`METRICS`); None when absent (see :attr:`absent`)."""
        if name not in METRICS:
            raise QualitiesError(f"metric {name!r} is not one of {list(METRICS)}")
        value = getattr(self, name)
        return None if value is None else float(value)


def axis_qualities(
    spring: float, tau_f: float, cyclic: float, *, bar_gain: float = 0.0, tau_s: float = 0.0,
    bar_cyclic: float = 0.0, axis: Axis = "roll",
) -> AxisQualities:
    """Flying qualities of one axis from the seed's closed forms of its derivatives (Table 3, Eqs. 13–16).

    These hold for the Fig. 4 structure only; :func:`flying_qualities` computes the same metrics from
    any model's matrices and equals these on Fig. 4 (the cross-check of
    ``tests/qualities/test_qualities_from_matrices.py``).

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

    Computed from the model's matrices (:mod:`minirotor.qualities.reduced`).  An axis the model
    lacks (a roll-only model has no q state) is not computed: its attributes are None and
    :attr:`missing` says why.  A column the model cannot give (no bar state: no "with bar" figure)
    is None and :attr:`absent` says why.

    Attributes
    ----------
    name : str
        Vehicle or model name.
    roll, pitch : AxisQualities or None
        With the stabilizer bar (its states residualised); None for an axis in :attr:`missing` or
        a model without bar states (:attr:`absent`).
    roll_bare, pitch_bare : AxisQualities or None
        Without the stabilizer bar (its states left out: B_d = A_c = 0 in Fig. 4), an
        extrapolation for a vehicle flown with one.
    tau_ratio : float
        τ_s/τ_f [1] from the bar's and rotor's own lags, −1/A[x, x] (seed text after Eq. 8: 4.2
        X-Cell, 7.4 R-50); NaN without a bar.
    stiffness_ratio : float
        k_β/(T h) [1] (Table 2); NaN when the physical data are not given.
    has_stabilizer : bool
        Whether the model has a stabilizer bar on an axis computed.
    missing : Mapping[str, str]
        Axis not computed -> the reason (read-only; empty when both axes are computed).
    absent : Mapping[str, str]
        Column (``"roll"``, ``"pitch_bare"``, ...) of an axis computed but None, or ``"tau_ratio"``,
        ``"stiffness_ratio"`` when NaN -> the reason.
    notes : tuple of str
        The model's unstable modes (eigenvalue and time to double), and how the axes were cut.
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
    absent: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "missing", MappingProxyType(dict(self.missing)))
        object.__setattr__(self, "absent", MappingProxyType(dict(self.absent)))

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes computed, in the order roll, pitch."""
        return tuple(a for a in _SYMBOLS if a not in self.missing)

    def axis(self, axis: Axis, *, stabilizer: bool = True) -> AxisQualities:
        """The qualities of ``axis`` with (default) or without the stabilizer bar.

        Raises
        ------
        ParameterError
            When ``axis`` was not computed (see :attr:`missing`) or the column is absent
            (:attr:`absent`, e.g. "with bar" of a model without bar states).
        QualitiesError
            When ``axis`` is not "roll" or "pitch".
        """
        if axis not in _SYMBOLS:
            raise QualitiesError(f"axis {axis!r} is not 'roll' or 'pitch'")
        if axis in self.missing:
            raise ParameterError(
                f"the {axis} axis of {self.name or 'the model'} was not computed: {self.missing[axis]}")
        column = axis if stabilizer else axis + "_bare"
        q: AxisQualities | None = getattr(self, column)
        if q is None:
            raise ParameterError(f"the {_column_label(column)} qualities of {self.name or 'the model'} are "
                                 f"absent: {self.absent.get(column, 'not computed')}")
        return q

    def to_dict(self) -> dict[str, object]:
        """Plain nested mapping of every value (SI units), for JSON output.

        A missing axis or absent column is None, with its reason under ``missing``/``absent``; a
        metric that is None has its reason under the column's ``absent``.
        """
        def one(q: AxisQualities | None) -> dict[str, object] | None:
            if q is None:
                return None
            return {**{m: q.metric(m) for m in METRICS}, "absent": dict(q.absent)}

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
            "absent": dict(self.absent),
            "notes": list(self.notes),
        }

    def columns(self) -> list[tuple[str, AxisQualities | None]]:
        """(label, qualities or None) of every column of the computed axes: with, then without the bar."""
        return [(f"{a.capitalize()}{suffix}", getattr(self, a + attr)) for a in self.axes
                for suffix, attr in (("", ""), (" bare", "_bare"))]

    def ratio_notes(self) -> list[str]:
        """τ_s/τ_f and k_β/(T h), each with the reason when absent."""
        out = []
        for key, label, value, source in (("tau_ratio", "tau_s/tau_f", self.tau_ratio, ""),
                                          ("stiffness_ratio", "k_beta/(T h)", self.stiffness_ratio, " (Table 2)")):
            why = f" (absent: {self.absent[key]})" if key in self.absent else ""
            out.append(f"{label} = {_fmt(value)}{source}{why}")
        return out

    def footnotes(self) -> list[str]:
        """Why each absent column or metric is absent, and the notes, one line each."""
        out = [f"{_column_label(c)}: absent: {reason}" for c, reason in self.absent.items() if c not in _RATIOS]
        for label, q in self.columns():
            if q is not None:
                out += [f"{label} {METRICS[m][0].lower()}: absent: {r}" for m, r in q.absent.items()]
        out += [f"{axis} axis not computed: {reason}" for axis, reason in self.missing.items()]
        return out + list(self.notes)

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Fixed-format report: Table 3's metrics for the axes computed, with and without the bar."""
        columns = self.columns()
        header = ["Metric", "Unit"] + [label for label, _ in columns]
        rows = []
        for key, (label, unit, _) in METRICS.items():
            rows.append([label, unit] + ["absent" if q is None else _fmt(q.metric(key)) for _, q in columns])
        title = f"Angular flying qualities: {self.name or 'model'} (seed Table 3, Eqs. 13-16)"
        foot = self.ratio_notes() + self.footnotes()
        foot.append("from the model's matrices: rotor and bar states residualised, off-axis terms discarded "
                    "(Eqs. 9-12); sensitivities per full deflection (input fraction 1)")
        check_format(format, ("text", "markdown"))
        return Table(tuple(header), tuple(tuple(r) for r in rows), title=title, notes=tuple(foot)).render(format)


_RATIOS = ("tau_ratio", "stiffness_ratio")


def _column_label(column: str) -> str:
    axis, _, bare = column.partition("_")
    return f"{axis.capitalize()} {'bare' if bare else 'with bar'}"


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


def flying_qualities(parameters: ParameterSource | LinearModel, *, physical: Mapping[str, float] | None = None,
                     name: str = "", axes: Iterable[Axis] | None = None,
                     specs: Mapping[str, AxisSpec] = FIG4_AXES) -> FlyingQualities:
    """Angular flying qualities of a model, from its matrices (Table 3, Eqs. 13–16).

    Each axis is cut to its rate, rotor and bar states and input, and the rotor and bar states are
    residualised (:func:`~minirotor.qualities.reduced.reduce_axis`); "without the bar" leaves the
    bar states out.  On the seed's Fig. 4 structure the result equals the closed forms of
    :func:`axis_qualities` (Eqs. 13–16); on any other structure it is what its equations give.

    Parameters
    ----------
    parameters : LinearModel or Preset or identified result or Mapping[str, float] or ParameterSet
        A model, or what makes one: a Preset (its structure at its parameters, with its physical
        data and name), a result with ``structure`` and ``parameters``, or seed symbols without a
        structure (a mapping or ParameterSet: read as Fig. 4's ``tau_f`` and, per axis, ``Lb,
        Blat`` / ``Ma, Alon``, with ``tau_s, Bd, Dlat`` / ``Ac, Clon`` for the bar).
    physical : Mapping[str, float], optional
        Physical data with ``k_beta`` [N·m/rad], ``T`` [N], ``h`` [m] for k_β/(T h) (Table 2).
    name : str
        Name of the vehicle in reports.
    axes : iterable of {"roll", "pitch"}, optional
        The axes that must be computed (an error when one cannot be); default every axis the model has.
    specs : Mapping[str, AxisSpec]
        The states and input of each axis; default Fig. 4's names (p, b, d, lat; q, a, c, lon).

    Returns
    -------
    FlyingQualities

    Raises
    ------
    ParameterError
        When symbols without a structure give only part of an axis, when an axis in ``axes``
        cannot be computed, or when neither axis can.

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
    model, default_physical, default_name, cut_missing = model_of(parameters)
    physical = physical_values(physical if physical is not None else default_physical)
    name = name or default_name
    wanted = None if axes is None else list(axes)
    for a in wanted or ():
        if a not in _SYMBOLS:
            raise QualitiesError(f"axis {a!r} is not 'roll' or 'pitch'")
    missing: dict[str, str] = {}
    absent: dict[str, str] = {}
    result: dict[str, AxisQualities | None] = {}
    for axis in _SYMBOLS:
        spec = specs.get(axis)
        bare = "no states and input are given for it" if spec is None else reduce_axis(model, spec, stabilizer=False)
        if isinstance(bare, str):
            missing[axis] = cut_missing.get(axis, bare)
            result[axis] = result[axis + "_bare"] = None
            continue
        assert spec is not None
        result[axis + "_bare"] = _from_reduction(bare)
        with_bar = reduce_axis(model, spec, stabilizer=True)
        if isinstance(with_bar, str):
            absent[axis] = with_bar
            result[axis] = None
        else:
            result[axis] = _from_reduction(with_bar)
    for a in wanted or ():
        if a in missing:
            raise ParameterError(f"the {a} axis was asked for but cannot be computed: {missing[a]}")
    if len(missing) == len(_SYMBOLS):
        raise ParameterError(f"no angular axis can be computed from {name or 'the model'}: "
                             + "; ".join(f"{a}: {r}" for a, r in missing.items()))
    tau_ratio = math.nan
    for axis in _SYMBOLS:
        spec = specs.get(axis)
        if spec is not None and result.get(axis) is not None:
            tau_f, tau_s = own_time_constant(model, spec.rotor), own_time_constant(model, spec.bar)
            if tau_f is not None and tau_s is not None:
                tau_ratio = tau_s / tau_f
                break
    if math.isnan(tau_ratio):
        absent["tau_ratio"] = "no axis has both a rotor and a bar state with its own lag (-1/A[x, x] > 0)"
    if physical is not None and all(k in physical for k in ("k_beta", "T", "h")):
        ratio = stiffness_ratio(physical["k_beta"], physical["T"], physical["h"])
    else:
        ratio = math.nan
        absent["stiffness_ratio"] = "the physical data k_beta, T, h are not given"
    return FlyingQualities(
        name=name,
        roll=result["roll"],
        pitch=result["pitch"],
        roll_bare=result["roll_bare"],
        pitch_bare=result["pitch_bare"],
        tau_ratio=tau_ratio,
        stiffness_ratio=ratio,
        has_stabilizer=any(result[a] is not None for a in _SYMBOLS),
        missing=missing,
        absent=absent,
        notes=unstable_mode_notes(model),
    )


def _from_reduction(r: AxisReduction) -> AxisQualities:
    """Table 3's metrics of one reduced axis; the steady-state ones absent for an unstable mode."""
    reason = r.steady_state_reason
    return AxisQualities(
        axis=r.spec.axis,  # type: ignore[arg-type]
        has_stabilizer=r.stabilizer,
        damping=r.damping,  # Eq. 13
        control_sensitivity=r.control,  # Eq. 14
        rate_sensitivity=r.rate_sensitivity,  # Eq. 15
        time_constant=r.time_constant,  # Eq. 16
        absent={m: reason for m in ("rate_sensitivity", "time_constant")} if reason else {},
    )


def _fmt(value: float | None) -> str:
    """Three significant figures, the seed's precision at most; "absent" for None."""
    if value is None:
        return "absent"
    if not math.isfinite(value):
        return "n/a"
    return format(value, ".3g")
