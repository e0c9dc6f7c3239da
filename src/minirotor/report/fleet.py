"""The fleet page: what changed first, then every parameter's estimates per vehicle over its flights.

Built from the rows of a fleet table (:mod:`minirotor.fleets.table`) with the report document model
(:mod:`minirotor.report.document`): changed entries, failed entries and untrustworthy ones in tables at
the top, then one small figure per parameter (each vehicle's estimates with ±2 calibrated bounds over its
flights, the fleet median and its robust ±2σ spread as a band).
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .._files import safe_name
from .._table import Table
from ..fleets.table import CHANGE_BOUNDS, Change, json_list, parameter_names
from ..plotting.fleet import fleet_parameter_plot
from .document import Figure, Paragraph, Section, write_document

__all__ = ["fleet_sections", "write_fleet_report"]

MAX_FIGURES = 60
"""Parameters drawn (the first ones with a determined estimate); the table holds every one."""


def _estimates(rows: Sequence[Mapping[str, Any]], name: str) -> dict[str, list[tuple[str, float, float]]]:
    out: dict[str, list[tuple[str, float, float]]] = {}
    for r in rows:
        x, b = r.get(f"value.{name}"), r.get(f"bound.{name}")
        if r.get("status") != "ok" or not r.get(f"determined.{name}") or x is None or b is None:
            continue
        out.setdefault(str(r["vehicle"]), []).append((str(r["flight"]), float(x), float(b)))
    return out


def _figure(name: str, estimates: dict[str, list[tuple[str, float, float]]], flagged: set[tuple[str, str]]) -> Figure:
    fig = fleet_parameter_plot(name, estimates, flagged, bounds=CHANGE_BOUNDS)
    return Figure.of(fig, f"fleet_{safe_name(name)}.png",
                     f"{name}: each vehicle's flights in order, ±{CHANGE_BOUNDS:g} calibrated bounds; "
                     "red rings: changed")


def _fmt(x: Any) -> str:
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.4g}"


def _design_section(rows: Sequence[Mapping[str, Any]]) -> Section | None:
    """Each designed entry's status, per axis the coupled phase and gain margins (nominal and robust worst)
    and crossover, and the gains that would be loaded."""
    designed = [r for r in rows if r.get("design")]
    if not designed:
        return None
    axes = list(dict.fromkeys(k.split(".")[1] for r in designed for k in r if k.startswith("margin.")))
    gains = list(dict.fromkeys(k for r in designed for k in r if k.startswith("gain.")))
    metrics = ("PM [deg]", "GM [dB]", "worst PM", "crossover [Hz]")
    head = ("vehicle", "flight", "target", "design", *(f"{a} {m}" for a in axes for m in metrics))
    body = []
    for r in designed:
        status = str(r.get("design_status") or "")
        why = r.get("design_error") or ", ".join(_keys(r.get("design_violations")))
        body.append((str(r["vehicle"]), str(r["flight"]), str(r["design"]), status + (f": {why}" if why else ""),
                     *(_fmt(r.get(f"{p}.{a}.{m}")) for a in axes
                       for p, m in (("margin", "phase_deg"), ("margin", "gain_db"), ("robust", "phase_deg"),
                                    ("margin", "crossover_hz")))))
    gain_rows = tuple((str(r["vehicle"]), str(r["flight"]), *(_fmt(r.get(g)) for g in gains))
                      for r in designed if r.get("design_status") == "feasible")
    items: list[Any] = [Table(head, tuple(body), notes=(
        "margins of the loop broken at each actuator with every loop closed; worst PM: the robust worst case over "
        "the draws from the calibrated covariance (minirotor design)",))]
    if gains and gain_rows:
        items.append(Table(("vehicle", "flight", *(g.removeprefix("gain.") for g in gains)), gain_rows,
                           notes=("feasible designs only: an infeasible one is never a set of gains to load",)))
    return Section("Control designs", tuple(items), anchor="designs")


def _keys(text: Any) -> list[str]:
    """The names of a JSON object cell (the constraints a design does not meet)."""
    try:
        value = json.loads(text) if text else {}
    except (TypeError, ValueError):
        return []
    return [str(k) for k in value] if isinstance(value, dict) else []


def fleet_sections(rows: Sequence[Mapping[str, Any]], found: Sequence[Change]) -> tuple[list[Paragraph], list[Section]]:
    """The intro (the fleet's headline) and the sections of the page."""
    failed = [r for r in rows if r.get("status") != "ok"]
    untrusted = [r for r in rows if r.get("status") == "ok" and not r.get("trustworthy")]
    vehicles = list(dict.fromkeys(str(r["vehicle"]) for r in rows))
    intro = [Paragraph(f"{len(rows)} entries of {len(vehicles)} vehicles: "
                       f"{len(rows) - len(failed) - len(untrusted)} trustworthy, {len(untrusted)} NOT TRUSTWORTHY, "
                       f"{len(failed)} failed; {len(found)} estimates changed beyond their combined "
                       f"±{CHANGE_BOUNDS:g} calibrated bounds.")]
    sections = []
    change_rows = [(c.vehicle, c.flight, c.parameter, c.against, _fmt(c.value), _fmt(c.reference), f"{c.margin:.2f}")
                   for c in found]
    sections.append(Section("What changed", (
        Table(("vehicle", "flight", "parameter", "against", "estimate", "reference", "× combined bounds"),
              tuple(change_rows) or (("none", "", "", "", "", "", ""),),
              notes=("against a flight: the vehicle's previous flight (manifest order); against the fleet: the "
                     "median of the vehicles' medians",
                     f"flagged when the ±{CHANGE_BOUNDS:g}-bound intervals do not overlap (docs/fleet.md)")),),
        anchor="changes"))
    if untrusted or failed:
        sections.append(Section("Entries not to use", (
            Table(("vehicle", "flight", "status", "why"),
                  (*((str(r["vehicle"]), str(r["flight"]), "NOT TRUSTWORTHY",
                      "; ".join(map(str, json_list(r.get("reasons"))))) for r in untrusted),
                   *((str(r["vehicle"]), str(r["flight"]), str(r["status"]), str(r.get("error") or ""))
                     for r in failed))),),
            anchor="not-used"))
    names = parameter_names(rows)
    flagged: dict[str, set[tuple[str, str]]] = {}
    for c in found:
        flagged.setdefault(c.parameter, set()).add((c.vehicle, c.flight))
    figures: list[Figure] = []
    summary: list[tuple[str, ...]] = []
    for name in names:
        est = _estimates(rows, name)
        if not est:
            continue
        values = [x for e in est.values() for _, x, _ in e]
        med = statistics.median(values)
        spread = 1.4826 * statistics.median(abs(x - med) for x in values)
        summary.append((name, str(len(values)), _fmt(med), _fmt(spread), str(len(flagged.get(name, ())))))
        if len(figures) < MAX_FIGURES:
            figures.append(_figure(name, est, flagged.get(name, set())))
    design = _design_section(rows)
    if design is not None:
        sections.append(design)
    sections.append(Section("Fleet median and spread", (
        Table(("parameter", "estimates", "median", "robust σ", "changed"), tuple(summary)),), anchor="spread"))
    sections.append(Section("Estimates per vehicle", tuple(figures), anchor="estimates", grid=True))
    return intro, sections


def write_fleet_report(directory: str | Path, rows: Sequence[Mapping[str, Any]], found: Sequence[Change]) -> Path:
    """Write ``index.html`` (and ``report.md`` with its figures) of the fleet into ``directory``."""
    intro, sections = fleet_sections(rows, found)
    return write_document(directory, "minirotor fleet", sections, intro=intro)["html"]
