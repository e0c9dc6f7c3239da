"""The "Control design" chapter: the design's summary, its figures and the flight comparison (docs/control.md)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..control.api import ControllerDesign
from ..control.flight import FlightComparison
from ..control.report import summary_table
from ..control.simulate import StepResponse, design_scenarios
from ..plotting.control import flight_loop_plot, loop_bode_plot, response_plot, robust_plot, sensitivity_plot
from .document import Figure, Paragraph, Preformatted, Section

__all__ = ["control_design_section", "design_figures", "design_chapter"]


def design_figures(design: ControllerDesign, responses: Sequence[StepResponse],
                   flights: Sequence[FlightComparison] = (), *, prefix: str = "") -> list[Figure]:
    """Every figure of a design as PNG blocks: one Bode per axis, sensitivity, responses, robust, flight
    (file names after ``prefix``: a chapter in another report keeps clear of its figures)."""
    figs = [Figure.of(loop_bode_plot(design, a), f"{prefix}loop_{a}.png",
                      f"{a}: loop broken at the actuator with every loop closed, and the rate loop alone")
            for a in design.axes]
    figs.append(Figure.of(sensitivity_plot(design), f"{prefix}sensitivity.png", "sensitivity |S| at each actuator"))
    if responses:
        figs.append(Figure.of(response_plot(responses), f"{prefix}responses.png",
                              "closed-loop responses of the nonlinear emulator (limits, leak, cyclic circle)"))
    if design.robust is not None:
        figs.append(Figure.of(robust_plot(design), f"{prefix}robust.png", "margins over the robust draws"))
    for f in flights:
        figs.append(Figure.of(flight_loop_plot(f), f"{prefix}flight_{f.axis}.png",
                              f"{f.axis}: the designed loop on the measured response"))
    return figs


def design_chapter(design: ControllerDesign) -> Section:
    """The "Control design" chapter of another report (``minirotor report`` / ``identify --report`` with
    ``--design``): the design's own scenarios on the emulator and every figure ``design --report`` has,
    their files prefixed ``design-``."""
    steps = design_scenarios(design)
    return control_design_section(design, steps, (), design_figures(design, steps, prefix="design-"))


def control_design_section(design: ControllerDesign, responses: Sequence[StepResponse],
                           flights: Sequence[FlightComparison] = (),
                           figures: Sequence[Figure] | None = None) -> Section:
    """The chapter: verdict, gains and margins (text), the emulator's scenario metrics, the flight statements,
    the figures."""
    blocks: list = [Paragraph("meets every constraint" if design.feasible else
                              "DOES NOT meet its constraints: no parameter file is written"),
                    Preformatted(summary_table(design))]
    for r in responses:
        m = r.metrics()
        text = ", ".join(f"{k.replace('_', ' ')} {v:.3g}" for k, v in m.items() if math.isfinite(v))
        blocks.append(Paragraph(f"{r.scenario} step on {r.axis} ({r.amplitude:.3g} SI): {text}"))
    for f in flights:
        blocks += [Paragraph(s) for s in f.statements]
    blocks += list(figures if figures is not None else design_figures(design, responses, flights))
    return Section("Control design", tuple(blocks), anchor="control-design")
