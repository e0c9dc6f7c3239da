"""The fleet page: what changed first, then every parameter's estimates per vehicle over its flights.

Built from the rows of a fleet table (:mod:`minirotor.fleets.table`) with the report document model
(:mod:`minirotor.report.document`): changed entries, failed entries and untrustworthy ones in tables at
the top, then one small figure per parameter (each vehicle's estimates with ±2 calibrated bounds over its
flights, the fleet median and its robust ±2σ spread as a band).
"""

from __future__ import annotations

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
    sections.append(Section("Fleet median and spread", (
        Table(("parameter", "estimates", "median", "robust σ", "changed"), tuple(summary)),), anchor="spread"))
    sections.append(Section("Estimates per vehicle", tuple(figures), anchor="estimates", grid=True))
    return intro, sections


def write_fleet_report(directory: str | Path, rows: Sequence[Mapping[str, Any]], found: Sequence[Change]) -> Path:
    """Write ``index.html`` (and ``report.md`` with its figures) of the fleet into ``directory``."""
    intro, sections = fleet_sections(rows, found)
    return write_document(directory, "minirotor fleet", sections, intro=intro)["html"]
