"""The sections of a vehicle report: every value of a :class:`~minirotor.report.vehicle.VehicleReport`
formatted once into tables, and its figures drawn by :mod:`minirotor.plotting`.

Formatting only: nothing is computed here that the result objects do not already hold (the figures
evaluate the models' frequency responses, as every plot does).
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import numpy as np

from ..plotting.qualities import compared_rate_responses_plot, quasi_steady_plot, rate_responses_plot
from ..qualities import DEFAULT_FAST_STATES, METRICS, quasi_steady_model, residualize
from ..scaling import CHARACTERISTICS
from ..scaling.laws import TABLE4_QUANTITIES
from .document import Figure, Paragraph, Section, Table

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ..model import LinearModel, ModelStructure, Parameter, Preset
    from ..qualities import FlyingQualities, PhysicsComparison, QualitiesComparison
    from .vehicle import ScaledAnalysis, VehicleAnalysis, VehicleReport

__all__ = ["is_derived", "report_sections"]

Block = Paragraph | Table | Figure
_FQ_HEADER = ("Metric", "Unit")


def _g(x: float | None, digits: int = 4) -> str:
    """``digits`` significant figures; "n/a" for NaN and infinities."""
    if x is None or not math.isfinite(x):
        return "n/a"
    return format(float(x), f".{digits}g")


def _fq(x: float | None) -> str:
    """Flying-quality metrics at three significant figures (the seed's precision at most); "absent" for
    a quantity the model cannot give (the table's notes say why)."""
    return "absent" if x is None else _g(x, 3)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def _figure(fig: MplFigure, filename: str, caption: str) -> Figure:
    return Figure.of(fig, filename, caption)


def is_derived(parameter: Parameter) -> bool:
    """A value backed out of others: tied, scaled, or labelled ``derived`` in its source."""
    source = parameter.source.lower()
    return bool(parameter.tie) or source.startswith("derived") or "scaling, n =" in source


# ------------------------------------------------------------------------------------------- tables
def _parameters_table(preset: Preset) -> Table:
    rows = []
    for name, p in preset.parameters.items():
        status = f"= {p.tie}" if p.tie else ("free" if p.is_free else "fixed")
        rows.append((name, _g(p.value), p.unit, status, "derived" if is_derived(p) else "", p.source, p.note))
    n_derived = sum(1 for r in rows if r[4])
    return Table(("symbol", "value", "unit", "status", "derived", "source", "note"), tuple(rows),
                 title=f"Parameters ({len(rows)}, {len(preset.parameters.free_names)} free, {n_derived} derived)",
                 notes=("derived: backed out of other values (tied, scaled, or labelled 'derived' in its source), "
                        "not measured or identified on this vehicle",
                        "units SI; inputs are fractions of full deflection, angles rad"))


def _physical_table(preset: Preset) -> Table | Paragraph:
    if not preset.physical:
        return Paragraph("No physical data in this model (seed Tables 2 and 5): no physical predictions.", note=True)
    rows = tuple((k, _g(q.value), q.unit, q.source) for k, q in preset.physical.items())
    return Table(("quantity", "value", "unit", "source"), rows, title="Physical data (seed Tables 2 and 5)")


def _modes_table(model: LinearModel) -> Table:
    rows = []
    for m in model.modes():
        lam = m.eigenvalue
        eig = f"{lam.real:.4g} ± {lam.imag:.4g}j" if m.is_oscillatory else f"{lam.real:.4g}"
        if m.is_integrator:  # λ = 0: ζ and T undefined (None)
            rows.append((eig, _g(m.frequency), "integrator", "—", " ".join(m.dominant_states[:4]), "neutral"))
            continue
        rows.append((eig, _g(m.frequency), _g(m.damping, 3), _g(m.time_constant), " ".join(m.dominant_states[:4]),
                     "" if m.is_stable else "unstable"))
    notes = ["time constant −1/Re λ (negative when unstable: the e-folding time of the divergence)",
             "dominant states: eigenvector components at least 0.3 of the largest, largest first"]
    if any(m.is_integrator for m in model.modes()):
        notes.append("integrator: λ = 0, neither decays nor diverges; damping and time constant undefined")
    return Table(("eigenvalue [1/s]", "frequency ω_n [rad/s]", "damping ζ", "time constant [s]",
                  "dominant states", ""), tuple(rows), title=f"Modes of A ({len(model.states)} states)",
                 notes=tuple(notes))


def _symbolic(structure: ModelStructure, matrix: str) -> Table:
    """A Fig. 4-style matrix: the parameter (or constant) at each position."""
    rows_of = structure.outputs if matrix.startswith("H") else structure.states
    cols_of = structure.inputs if matrix == "G" else structure.states
    cells: dict[tuple[str, str], list[str]] = {(r, c): [] for r in rows_of for c in cols_of}
    for e in structure.entries:
        if e.matrix == matrix:
            cells[(e.row, e.col)].append(str(e).split(" = ", 1)[1])
    if matrix == "M":  # identity, a diagonal entry replacing the 1 of its row
        for s in structure.states:
            cells[(s, s)] = cells[(s, s)] or ["1"]
    rows = tuple((r, *(" + ".join(cells[(r, c)]) or "·" for c in cols_of)) for r in rows_of)
    return Table(("", *cols_of), rows, title=f"{matrix} (symbols of the structure)", matrix=True)


def _numeric(name: str, mat: np.ndarray, rows_of: tuple[str, ...], cols_of: tuple[str, ...]) -> Table:
    rows = tuple((r, *(("·" if v == 0 else _g(v, 3)) for v in row)) for r, row in zip(rows_of, mat, strict=True))
    return Table(("", *cols_of), rows, title=name, matrix=True)


def _qualities_table(fq: FlyingQualities) -> Table:
    columns = fq.columns()  # an axis the model lacks is left out (the notes say why)
    rows = tuple((label, unit, *("absent" if q is None else _fq(q.metric(key)) for _, q in columns))
                 for key, (label, unit, _) in METRICS.items())
    notes = [*fq.ratio_notes(), *fq.footnotes(),
             "bare = without the stabilizer bar (its states left out: B_d = A_c = 0), an extrapolation for a "
             "vehicle flown with one",
             "from the model's matrices: each axis cut to its rate, rotor and bar states, rotor and bar "
             "residualised, off-axis terms discarded (Eqs. 9-12); sensitivities per full deflection"]
    return Table((*_FQ_HEADER[:2], *(head for head, _ in columns)), rows,
                 title=f"Angular flying qualities: {fq.name} (seed Table 3, Eqs. 13-16)",
                 notes=tuple(notes))


def _comparison_table(c: QualitiesComparison, what: str) -> Table:
    a, b = c.reference.name, c.model.name
    header = ("Metric", "Unit", f"{a} w/", f"{b} w/", f"{a} w/o", f"{b} w/o", "Ratio w/", "Froude", "Mach")
    rows = tuple((r.label, r.unit, _fq(r.reference), _fq(r.model), _fq(r.reference_bare), _fq(r.model_bare),
                  _fq(r.ratio), _fq(r.froude), _fq(r.mach)) for r in c.rows)
    return Table(header, rows, title=f"{c.axis.capitalize()} flying qualities, {b} vs {a}, N = {_fq(c.scale_factor)} "
                                     f"({what})",
                 notes=(f"w/ = with the stabilizer bar, w/o = without; Ratio = {b}/{a} with the bar",
                        "Froude ~ N^(-k/2), Mach ~ N^(-k) for a metric of time exponent k (Table 3)",
                        *(f"{fq.name}: {line}" for fq in (c.reference, c.model) for line in fq.footnotes()
                          if line.startswith(c.axis.capitalize()))))


def _bandwidth_table(a: VehicleAnalysis) -> Table:
    rows: list[tuple[str, ...]] = []
    notes: list[str] = []
    for m in a.metrics:
        bw = m.ads33
        rows.append((f"{m.output}/{m.input}", _g(m.gain_at_1rad_s, 3), "rad/s", _g(m.phase_bandwidth, 3),
                     _g(bw.omega_180, 3), _g(bw.omega_bw_phase, 3), _g(bw.omega_bw_gain, 3), _g(bw.omega_bw, 3),
                     bw.limited_by, _g(bw.phase_delay, 3)))
        notes += [f"{m.output}/{m.input}: {n}" for n in (*bw.notes, *m.notes)]
    if math.isfinite(a.heave_sensitivity):
        rows.append(("az/col", _g(a.heave_sensitivity, 3), "m/s^2", *("n/a",) * 5, "", "n/a"))
        note = "az/col: heave sensitivity |a_z/δ_col| at 1 rad/s (seed Fig. 10, Eq. 28); no attitude bandwidth"
        if "az_max" in a.preset.physical:
            q = a.preset.physical["az_max"]
            note += f"; the physical data give a_z,max = {_g(q.value, 3)} {q.unit} ({q.source})"
        notes.append(note)
    notes.append("−135° (rate): first −135° crossing of the rate response's phase (Figs. 5-6); ADS-33E-PRF "
                 "bandwidths and phase delay τ_p of the attitude response (rate/s), rate response type")
    notes.append("|H| at 1 rad/s is the marker of Figs. 5-6, not the rate sensitivity of Tables 3 and 7 (the "
                 "steady state of the quasi-steady model, Eq. 15, in the table above)")
    return Table(("response", "|H| at 1 rad/s", "unit", "−135° (rate) [rad/s]", "ω_180 [rad/s]",
                  "ω_BW,phase [rad/s]", "ω_BW,gain [rad/s]", "ω_BW [rad/s]", "limited by", "τ_p [s]"),
                 tuple(rows), title="Gain at 1 rad/s, bandwidth and phase delay (seed Figs. 5-6, ADS-33)",
                 notes=tuple(notes))


def _qualities_blocks(a: VehicleAnalysis) -> tuple[Block, ...]:
    blocks: list[Block] = [] if a.qualities is None else [_qualities_table(a.qualities)]
    if a.metrics or math.isfinite(a.heave_sensitivity):
        blocks.append(_bandwidth_table(a))
    blocks += [Paragraph(n, note=True) for n in a.notes]
    return tuple(blocks)


def _physics_table(pc: PhysicsComparison) -> Table | Paragraph:
    if not pc.rows:
        return Paragraph("No physical predictions: " + "; ".join(pc.notes), note=True)
    rows = tuple((r.symbol, r.unit, _g(r.identified), _g(r.predicted),
                  "n/a" if math.isnan(r.relative_difference) else f"{100 * r.relative_difference:+.1f} %",
                  r.equation) for r in pc.rows)
    return Table(("symbol", "unit", "model", "predicted", "difference", "from"), rows,
                 title=f"Physical predictions: {pc.name} (seed Eqs. 4, 6-8; Table 1 parentheses)",
                 notes=(f"k_beta/(T h) = {_g(pc.stiffness_ratio)} (Table 2)", *pc.notes))


# ------------------------------------------------------------------------------------------ figures
def _response_figures(a: VehicleAnalysis, slug: str, *, quasi_steady: bool = True, rates: bool = True) -> list[Figure]:
    """Figs. 8-9 style (full against quasi-steady) and Figs. 5-6 style (rate responses with markers)."""
    model, pairs = a.model, a.pairs
    out = []
    fast = [x for x in DEFAULT_FAST_STATES if x in model.states]  # the rotor and bar states it has
    if quasi_steady and fast and len(fast) < len(model.states):
        residual = residualize(model, fast, name=f"residualised {','.join(fast)}")
        angular = [p for p in pairs if p in (("p", "lat"), ("q", "lon"))]
        if angular:
            reduced = [residual]
            if a.qualities is not None:  # Eq. 12 from the model's matrices, for the axes it has
                reduced.append(quasi_steady_model(model, name="Eq. 12 quasi-steady"))
            out.append(_figure(quasi_steady_plot(model, reduced, pairs=angular),
                               f"{slug}-quasi-steady-roll-pitch.png",
                               "Full-order model against the residualised model (rotor and bar at steady state, "
                               "couplings kept) and the seed's Eq. 12 quasi-steady model; dotted lines where each "
                               "parts from the full model by 1 dB or 10° (seed Figs. 8-9)."))
        other = [p for p in pairs if p not in angular]
        if other:
            out.append(_figure(quasi_steady_plot(model, [residual], pairs=other),
                               f"{slug}-quasi-steady-yaw-heave.png",
                               "Yaw and heave: full-order against residualised model (Eq. 12 has no yaw or heave "
                               "axis)."))
    rate_pairs = tuple((m_.output, m_.input) for m_ in a.metrics)
    if rates and rate_pairs:
        out.append(_figure(rate_responses_plot(model, pairs=rate_pairs), f"{slug}-rate-responses.png",
                           "Rate responses with the gain at 1 rad/s and the −135° phase crossing marked (seed "
                           "Figs. 5-6); dotted: the rate sensitivity of Table 3 (Eq. 15, the steady state)."))
    return out


def _overlay_figure(a: VehicleAnalysis, b: VehicleAnalysis, slug: str) -> Figure | None:
    pairs = tuple((m.output, m.input) for m in a.metrics if (m.output, m.input) in
                  {(n.output, n.input) for n in b.metrics})
    if not pairs:
        return None
    fig = compared_rate_responses_plot(a.model, b.model, pairs=pairs, title=(
        f"{a.preset.name} and {b.preset.name}: rate responses, gain at 1 rad/s and "
        "-135 deg crossing (seed Figs. 5-6)"))
    return _figure(fig, f"{slug}-rate-responses-compared.png",
                   f"Rate responses of {a.preset.name} and {b.preset.name} on the same axes (seed Figs. 5-6).")


# ----------------------------------------------------------------------------------------- sections
def _vehicle_sections(a: VehicleAnalysis, *, heading: str, slug: str, matrices: bool = True,
                      rates: bool = True) -> list[Section]:
    p, m = a.preset, a.model
    delays = ", ".join(f"{u} {t:g} s" for u, t in zip(m.inputs, m.delays, strict=True))
    about = [Paragraph(f"{p.title or p.name} (model {p.name!r}): {len(m.states)} states "
                       f"({' '.join(m.states)}), inputs {' '.join(m.inputs)}, outputs {' '.join(m.outputs)}; "
                       f"input delays {delays}.")]
    if p.notes:
        about.append(Paragraph(p.notes, note=True))
    out = [Section(heading, (*about, _parameters_table(p), _physical_table(p)), anchor=f"{slug}-model"),
           Section("Modes", (_modes_table(m),), level=3)]
    if matrices:
        st = p.structure
        blocks: list[Block] = [Paragraph("M ẋ = F x + G u(t − τ) (seed Eq. 1, Fig. 4): the symbols at each "
                                       "position, then A = M⁻¹F and B = M⁻¹G at the parameter values.", note=True)]
        blocks += [_symbolic(st, name) for name in ("M", "F", "G")]
        blocks += [_numeric("A = M⁻¹F [SI]", m.A, m.states, m.states),
                   _numeric("B = M⁻¹G [SI per full deflection]", m.B, m.states, m.inputs)]
        out.append(Section("System matrices (seed Fig. 4)", tuple(blocks), level=3))
    out.append(Section("On-axis frequency responses", tuple(_response_figures(a, slug, rates=rates)), level=3))
    out.append(Section("Flying qualities", _qualities_blocks(a), level=3))
    caveats = tuple(Paragraph(f"Caveat: {c}", note=True) for c in getattr(p, "caveats", ()))
    out.append(Section("Physical predictions against the model", (_physics_table(a.physics), *caveats), level=3))
    return out


def _scaled_sections(s: ScaledAnalysis) -> list[Section]:
    lw, n = s.law, s.scale
    name = lw.title or lw.name
    blocks: list[Block] = [Paragraph(
        f"The same design at scale N = {n:g} (R_model = R_prototype / N) by the {name} law: rotor speed ~ "
        f"N^{lw.rotor_speed_exponent:g} (Table 4); every derivative times N^e by its unit.", note=True)]
    blocks.append(Table(("quantity", "exponent e", "ratio N^e"),
                        tuple((q, f"{lw.exponent(q):g}", _g(n ** lw.exponent(q))) for q in TABLE4_QUANTITIES),
                        title=f"{name} scaling rules, X_model = X_prototype N^e (seed Table 4)"))
    sv = s.vehicle
    if sv is None:
        blocks.append(Paragraph("No vehicle file is linked to this model (minirotor.scaling.vehicles): the design "
                                "data and rotor characteristics of Tables 5-6 are not computed.", note=True))
    else:
        blocks.append(Table(("quantity", "unit", "prototype", "scaled"),
                            tuple((k, q.unit, _g(sv.prototype[k]), _g(q.value))
                                  for k, q in sv.vehicle.quantities.items()),
                            title=f"Design data: {sv.prototype.title} and at N = {n:g}"))
        rows = []
        for key, (label, unit) in CHARACTERISTICS.items():
            a0, a1 = getattr(sv.prototype_characteristics, key), getattr(sv.characteristics, key)
            if a0 is not None and a1 is not None:
                rows.append((label, unit, _g(float(a0)), _g(float(a1)), _g(sv.ratio(key))))
        blocks.append(Table(("characteristic", "unit", "prototype", "scaled", "ratio"), tuple(rows),
                            title="Rotor characteristics near hover (seed Tables 5-6, Eqs. 23-27)"))
    sp = s.parameters
    blocks.append(Table(("symbol", "unit", "e", "prototype", "scaled"),
                        tuple((k, sp.parameters[k].unit, f"{sp.exponents[k]:g}", _g(sp.prototype[k].value),
                               _g(sp.parameters[k].value)) for k in sp.parameters.names),
                        title="Scaled model parameters",
                        notes=("held at the hover trim value (T = W at every scale): "
                               + (", ".join(sp.held) or "none"),)))
    blocks += [_comparison_table(c, "flying-quality ratios, as Table 7") for c in s.comparisons]
    a = s.analysis
    out = [Section(f"At scale N = {n:g} ({name})", tuple(blocks), anchor="scaled"),
           Section("Modes of the scaled model", (_modes_table(a.model),), level=3),
           Section("Flying qualities of the scaled model", _qualities_blocks(a), level=3),
           Section("Rate responses of the scaled model",
                   tuple(_response_figures(a, _slug(a.preset.name), quasi_steady=False)), level=3)]
    return out


def report_sections(report: VehicleReport) -> list[Section]:
    """All sections of a :class:`~minirotor.report.vehicle.VehicleReport`, figures drawn."""
    v = report.vehicle
    out = _vehicle_sections(v, heading=f"Model: {v.preset.title or v.preset.name}", slug=_slug(v.preset.name))
    if report.compare is not None:
        c = report.compare
        blocks: list[Block] = [_comparison_table(report.comparisons[0], "seed Table 7")]
        blocks += [_comparison_table(x, "Table 7 layout") for x in report.comparisons[1:]]
        overlay = _overlay_figure(v, c, _slug(f"{v.preset.name}-{c.preset.name}"))
        if overlay is not None:
            blocks.append(overlay)
        out.append(Section(f"Comparison: {c.preset.title or c.preset.name} against {v.preset.title or v.preset.name}",
                           tuple(blocks), anchor="comparison"))
        out += _vehicle_sections(c, heading=f"Compared model: {c.preset.title or c.preset.name}",
                                 slug=_slug(c.preset.name), matrices=False, rates=overlay is None)
    if report.scaled is not None:
        out += _scaled_sections(report.scaled)
    return out
