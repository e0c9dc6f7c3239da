"""Report of a vehicle model for a reader who has run nothing yet (``minirotor report``).

:func:`vehicle_report` computes everything once through the library: the preset's modes, the angular
flying qualities with and without the stabilizer bar (seed Table 3, Eqs. 13–16), the rate
sensitivity, −135° phase bandwidth and ADS-33 bandwidth and phase delay of the on-axis rate responses
(Figs. 5–6), the physical predictions of Table 1's parentheses (Eqs. 4, 6–8), optionally the Table 7
comparison with a second vehicle, and optionally the design and model at scale N (Tables 4–6 and the
flying-quality ratios).  :class:`VehicleReport` renders the result as a self-contained HTML page, as
Markdown, and as plain data (:meth:`VehicleReport.to_dict`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .._version import __version__
from ..errors import ArgumentError, ParameterError, ScalingError
from ..model import LinearModel, Preset, load_preset
from ..qualities import (
    FlyingQualities,
    FrequencyMetrics,
    PhysicsComparison,
    QualitiesComparison,
    compare_qualities,
    flying_qualities,
    frequency_metrics,
    gain_at,
    physical_predictions,
)
from ..qualities.angular import Axis
from ..qualities.bandwidth import DEFAULT_OMEGA
from ..scaling import (
    ScaledParameters,
    ScaledVehicle,
    ScalingLaw,
    law,
    load_vehicle,
    predict_at_scale,
    scale_parameters,
)
from ..scaling.laws import TABLE4_QUANTITIES
from ._vehicle_sections import is_derived, report_sections
from .document import Paragraph, ReportFiles, Section, png_bytes, write_document

__all__ = ["RATE_PAIRS", "HEAVE_PAIR", "VehicleAnalysis", "ScaledAnalysis", "VehicleReport",
           "analyse_vehicle", "vehicle_report", "write_vehicle_report", "png_bytes"]

RATE_PAIRS: tuple[tuple[str, str], ...] = (("p", "lat"), ("q", "lon"), ("r", "ped"))
"""On-axis angular-rate responses: rate sensitivity, −135° bandwidth, ADS-33 bandwidth (Figs. 5–6)."""
HEAVE_PAIR: tuple[str, str] = ("az", "col")
"""On-axis heave response: |a_z/δ_col| at 1 rad/s (seed Fig. 10, Eq. 28)."""
_AXES: tuple[Axis, ...] = ("roll", "pitch")


# ------------------------------------------------------------------------------------------- results
@dataclass(frozen=True, slots=True)
class VehicleAnalysis:
    """Everything the report shows about one model.

    Attributes
    ----------
    preset : Preset
    model : LinearModel
    qualities : FlyingQualities or None
        Table 3 with and without the stabilizer bar, for the axes whose symbols of Eqs. 13–16 the
        parameters have (``qualities.missing`` and ``notes`` name an axis left out); None when
        neither axis can be computed (``notes`` says why).
    metrics : tuple of FrequencyMetrics
        One per :data:`RATE_PAIRS` present in the model.
    heave_sensitivity : float
        |a_z/δ_col| at 1 rad/s [m/s² per full deflection]; NaN without the pair.
    physics : PhysicsComparison
        Identified against predicted derivatives (Table 1's parentheses).
    notes : tuple of str
        What could not be computed for this model, and why.
    """

    preset: Preset
    model: LinearModel
    qualities: FlyingQualities | None
    metrics: tuple[FrequencyMetrics, ...]
    heave_sensitivity: float
    physics: PhysicsComparison
    notes: tuple[str, ...] = ()

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The on-axis pairs the model has (rate pairs, then heave)."""
        m = self.model
        return tuple(p for p in (*RATE_PAIRS, HEAVE_PAIR) if p[0] in m.outputs and p[1] in m.inputs)

    def to_dict(self) -> dict[str, object]:
        """Plain data (SI units) of every value shown."""
        p, m = self.preset, self.model
        return {
            "name": p.name, "title": p.title, "notes": p.notes,
            "states": list(m.states), "inputs": list(m.inputs), "outputs": list(m.outputs),
            "delays_s": dict(zip(m.inputs, m.delays, strict=True)),
            "parameters": {k: {"value": q.value, "unit": q.unit, "free": q.is_free, "tie": q.tie,
                               "source": q.source, "note": q.note, "derived": is_derived(q)}
                           for k, q in p.parameters.items()},
            "physical": {k: {"value": q.value, "unit": q.unit, "source": q.source} for k, q in p.physical.items()},
            "modes": [md.to_dict() for md in m.modes()],
            "entries": [str(e) for e in p.structure.entries],
            "A": m.A, "B": m.B,
            "qualities": None if self.qualities is None else self.qualities.to_dict(),
            "frequency": [fm.to_dict() for fm in self.metrics],
            "heave_sensitivity_m_s2": self.heave_sensitivity,
            "physics": self.physics.to_dict(),
            "analysis_notes": list(self.notes),
        }


@dataclass(frozen=True, slots=True)
class ScaledAnalysis:
    """The model (and, when the preset is linked to a vehicle, the design) at scale N.

    Attributes
    ----------
    law : ScalingLaw
    scale : float
        N [-] (``R_m = R_p / N``).
    parameters : ScaledParameters
    vehicle : ScaledVehicle or None
        Design data and Tables 5–6 characteristics; None when no vehicle file is linked to the preset.
    analysis : VehicleAnalysis
        The scaled model analysed as any other (physical predictions empty: no scaled lab data).
    comparisons : tuple of QualitiesComparison
        Scaled against prototype, roll and pitch: the flying-quality ratios beside Froude and Mach.
    """

    law: ScalingLaw
    scale: float
    parameters: ScaledParameters
    vehicle: ScaledVehicle | None
    analysis: VehicleAnalysis
    comparisons: tuple[QualitiesComparison, ...]

    def to_dict(self) -> dict[str, object]:
        """Plain data of the scaled design and model."""
        out: dict[str, object] = {
            "law": self.law.name, "rotor_speed_exponent": self.law.rotor_speed_exponent, "scale": self.scale,
            "table4": {q: self.law.exponent(q) for q in TABLE4_QUANTITIES},
            "held": list(self.parameters.held),
            "exponents": dict(self.parameters.exponents),
            "model": self.analysis.to_dict(),
            "comparisons": [c.to_dict() for c in self.comparisons],
            "vehicle": None,
        }
        if self.vehicle is not None:
            s = self.vehicle
            c0, c1 = s.prototype_characteristics.to_dict(), s.characteristics.to_dict()
            out["vehicle"] = {
                "prototype": s.prototype.name,
                "quantities": {k: {"prototype": s.prototype[k], "scaled": q.value, "unit": q.unit}
                               for k, q in s.vehicle.quantities.items()},
                "characteristics": {k: {"prototype": c0[k], "scaled": c1[k], "ratio": s.ratio(k)}
                                    for k in c0 if c0[k] is not None and c1[k] is not None},
            }
        return out


@dataclass(frozen=True, slots=True)
class VehicleReport:
    """A vehicle model's report: its analysis, optionally a compared vehicle and a scaled design.

    Attributes
    ----------
    vehicle : VehicleAnalysis
    compare : VehicleAnalysis or None
    comparisons : tuple of QualitiesComparison
        Table 7 (roll) and its pitch analogue of ``compare`` against ``vehicle``; empty without one.
    scaled : ScaledAnalysis or None
    """

    vehicle: VehicleAnalysis
    compare: VehicleAnalysis | None = None
    comparisons: tuple[QualitiesComparison, ...] = ()
    scaled: ScaledAnalysis | None = None

    @property
    def title(self) -> str:
        """Page title."""
        p = self.vehicle.preset
        return f"minirotor vehicle report: {p.title or p.name}"

    def to_dict(self) -> dict[str, object]:
        """Plain data of everything the report shows (SI units, radians)."""
        return {
            "vehicle": self.vehicle.to_dict(),
            "compare": None if self.compare is None else self.compare.to_dict(),
            "comparisons": [c.to_dict() for c in self.comparisons],
            "scaled": None if self.scaled is None else self.scaled.to_dict(),
        }

    def sections(self) -> list[Section]:
        """The document: tables and figures (drawn here, once)."""
        return report_sections(self)

    def intro(self) -> list[Paragraph]:
        """Paragraphs under the title."""
        text = (f"Generated by minirotor {__version__} from the model {self.vehicle.preset.name!r}"
                + (f", compared with {self.compare.preset.name!r}" if self.compare else "")
                + (f", scaled by N = {self.scaled.scale:g} ({self.scaled.law.title or self.scaled.law.name})"
                   if self.scaled else "")
                + ".  SI units and rad/s inside; inputs are fractions of full deflection (−1…1); "
                  "figures in dB and degrees.  Seed: Mettler, Kanade & Tischler, Scaling Effects and "
                  "Dynamic Characteristics of Miniature Rotorcraft (JGCD 2004).")
        return [Paragraph(text, note=True)]


# ------------------------------------------------------------------------------------------ analysis
def analyse_vehicle(preset: Preset, *, model: LinearModel | None = None, name: str = "") -> VehicleAnalysis:
    """Analyse one preset: modes, Table 3, Figs. 5–6 metrics, heave sensitivity, Table 1 predictions.

    Parameters
    ----------
    preset : Preset
    model : LinearModel, optional
        Default ``preset.model()``.
    name : str
        Name in the result tables (default the preset's name).

    Returns
    -------
    VehicleAnalysis
    """
    model = preset.model() if model is None else model
    name = name or preset.name
    notes = []
    metrics = []
    for o, i in RATE_PAIRS:
        if o in model.outputs and i in model.inputs:
            try:
                metrics.append(frequency_metrics(model, o, i))
            except ValueError as exc:  # e.g. a response of negative sense, or no -135 deg crossing
                notes.append(f"{o}/{i}: no bandwidth ({exc})")
    heave = math.nan
    if HEAVE_PAIR[0] in model.outputs and HEAVE_PAIR[1] in model.inputs:
        H = model.frequency_response(DEFAULT_OMEGA, [HEAVE_PAIR[0]], [HEAVE_PAIR[1]])[0, 0]
        heave = gain_at(DEFAULT_OMEGA, H)
    qualities: FlyingQualities | None
    try:
        computed = flying_qualities(preset, name=name)
    except ParameterError as exc:  # a model with neither angular axis of Eqs. 13-16, or a partial one
        qualities = None
        notes.append(f"no angular flying qualities (Table 3): {exc}")
    else:
        qualities = computed
        notes += [f"no {axis} flying qualities (Table 3): {reason}" for axis, reason in computed.missing.items()]
    return VehicleAnalysis(preset, model, qualities, tuple(metrics), heave,
                           physical_predictions(preset, name=name), tuple(notes))


def _common_axes(a: FlyingQualities, b: FlyingQualities) -> tuple[Axis, ...]:
    """The angular axes computed for both vehicles, in the order of :data:`_AXES`."""
    return tuple(x for x in _AXES if x in a.axes and x in b.axes)


def _scale_factor(reference: Preset, model: Preset) -> float:
    """N = R_reference / R_model from the presets' physical rotor radii (Table 5)."""
    try:
        return reference.physical["R"].value / model.physical["R"].value
    except KeyError:
        raise ScalingError(f"the rotor radius R is missing from the physical data of {reference.name!r} or "
                         f"{model.name!r}: the scale factor N of the comparison is R_reference / R_model") from None


def _scaled(preset: Preset, law_name: str, scale: float, prototype: VehicleAnalysis) -> ScaledAnalysis:
    lw = law(law_name)
    try:
        vehicle = load_vehicle(preset.name)
    except ScalingError:  # a user's preset with no vehicle file: scale the model only
        vehicle = None
    sv = None if vehicle is None else predict_at_scale(vehicle, lw, scale, preset=preset)
    params = scale_parameters(preset.parameters, lw, scale) if sv is None or sv.parameters is None else sv.parameters
    name = f"{preset.name} {lw.name} N={scale:g}"
    notes = (f"{preset.title or preset.name} scaled by the {lw.title or lw.name} law, N = {scale:g}: every "
             "derivative times N^e by its unit (minirotor.scaling.models).")
    scaled_preset = Preset(name, f"{preset.title or preset.name} at N = {scale:g} ({lw.title or lw.name})",
                           preset.structure, params.parameters, {}, notes)
    analysis = analyse_vehicle(scaled_preset)
    comparisons = () if prototype.qualities is None or analysis.qualities is None else tuple(
        compare_qualities(prototype.qualities, analysis.qualities, scale_factor=scale, axis=a)
        for a in _common_axes(prototype.qualities, analysis.qualities))
    return ScaledAnalysis(lw, float(scale), params, sv, analysis, comparisons)


def vehicle_report(model: str | Path | Preset, *, compare: str | Path | Preset | None = None,
                   scale: float | None = None, law: str = "mach") -> VehicleReport:
    """Build the report of a vehicle model.

    Parameters
    ----------
    model : str or Path or Preset
        A built-in preset name (``"r50-hover"``), a preset TOML file or a Preset.
    compare : str or Path or Preset, optional
        A second vehicle: Table 7 (and its pitch analogue) with N = R_model / R_compare.
    scale : float, optional
        N [-]: predict the design and model at this scale (``R_m = R_p / N``).
    law : {"mach", "froude"}
        Scaling law for ``scale`` (seed Eqs. 18–22).

    Returns
    -------
    VehicleReport

    Raises
    ------
    ModelError
        For an unknown model name.
    ArgumentError
        For an unknown law.
    ScalingError
        For a bad scale, or a comparison without rotor radii.
    """
    presets = [m if isinstance(m, Preset) else load_preset(m) for m in (model, compare) if m is not None]
    if law not in ("mach", "froude"):
        raise ArgumentError(f"law {law!r} is not 'mach' or 'froude'")
    if scale is not None and (not math.isfinite(scale) or scale <= 0.0):
        raise ScalingError(f"scale factor N = {scale!r} must be a positive finite number")
    vehicle = analyse_vehicle(presets[0])
    other = comparisons = None
    if len(presets) == 2:
        other = analyse_vehicle(presets[1])
        for a in (vehicle, other):
            if a.qualities is None:
                raise ParameterError(f"--compare needs the flying qualities of both models; {a.notes[-1]}")
        fa, fb = vehicle.qualities, other.qualities
        assert fa is not None and fb is not None  # checked just above
        axes = _common_axes(fa, fb)
        if not axes:
            raise ParameterError(
                f"--compare needs an angular axis both models have; {fa.name!r} has "
                f"{list(fa.axes)}, {fb.name!r} has {list(fb.axes)}")
        n = _scale_factor(presets[0], presets[1])
        comparisons = tuple(compare_qualities(fa, fb, scale_factor=n, axis=a) for a in axes)
    scaled = None if scale is None else _scaled(presets[0], law, scale, vehicle)
    return VehicleReport(vehicle, other, comparisons or (), scaled)


def write_vehicle_report(directory: str | Path, report: VehicleReport, *,
                         sections: Sequence[Section] | None = None) -> ReportFiles:
    """Write ``index.html`` (self-contained), ``report.md`` and the PNGs it links into ``directory``.

    Parameters
    ----------
    directory : str or Path
        Created when missing.
    report : VehicleReport
    sections : sequence of Section, optional
        Already built ``report.sections()`` (default: built here).

    Returns
    -------
    ReportFiles
        ``{"html": path, "markdown": path, "figures": [paths]}``.
    """
    sections = report.sections() if sections is None else list(sections)
    return write_document(directory, report.title, sections, intro=report.intro())
