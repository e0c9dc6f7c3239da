"""``--design TARGET --mixer-gain K`` of ``minirotor report`` and ``identify --report``: a "Control design"
chapter in their HTML report, the same chapter ``minirotor design --report`` writes (issue 20 item 10).

The design is :func:`minirotor.control.design_controller` on the report's model, every axis it has, at
the firmware's defaults (no parameter file is written: ``minirotor design`` exports); ``identify`` adds
the robust check over its own calibrated covariance.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from ..errors import ArgumentError

__all__ = ["add_design_arguments", "check_design_arguments", "design_chapter_for"]


def add_design_arguments(parser: argparse.ArgumentParser, design_help: str | None = None) -> None:
    """``--design TARGET --mixer-gain K`` (``design_help``: what ``--design`` does in this verb)."""
    parser.add_argument("--design", choices=("ardupilot-heli", "px4"), default=None,
                        help=design_help or "add a Control design chapter: rate and attitude gains for this firmware "
                             "designed on the model with their margins (as minirotor design --report); needs "
                             "--mixer-gain")
    parser.add_argument("--mixer-gain", type=float, default=None, metavar="K",
                        help="with --design: the model's input per unit of the firmware's normalised output (1 for a "
                             "model identified against RATE.ROut/POut/YOut); never guessed")


def check_design_arguments(args: argparse.Namespace, *, report_option: str | None = None) -> None:
    """Refuse, before any work, a --mixer-gain without --design, a --design without one, or (``identify``) a
    --design without the report it goes into."""
    if args.design is None:
        if args.mixer_gain is not None:
            raise ArgumentError(f"--mixer-gain {args.mixer_gain:g} is the mixer gain of --design TARGET; give --design")
        return
    if args.mixer_gain is None:
        raise ArgumentError(f"--design {args.design} needs --mixer-gain K: the model's input per unit of the "
                            "firmware's normalised output (1 for a model identified against RATE.ROut/POut/YOut)")
    from ..control.plant import mixer_gain_error

    why = mixer_gain_error(args.mixer_gain)
    if why is not None:
        raise ArgumentError(f"--mixer-gain: {why}")
    if report_option is not None and getattr(args, report_option) is None:
        raise ArgumentError(f"--design {args.design} adds a chapter to the HTML report; give --{report_option} DIR")


def design_chapter_for(args: argparse.Namespace, model: Any, *, uncertainty: Any = None,
                       progress: Callable[[str], None] | None = None, caution: str = "") -> Any:
    """The chapter (a report Section) for ``model``, or None without --design."""
    if args.design is None:
        return None
    from ..control import design_controller
    from ..control.plant import AXES
    from ..report.control import design_chapter
    from ..report.document import Paragraph

    axes = [a.name for a in AXES if a.input in model.inputs and (a.rate in model.outputs or a.rate in model.states)]
    if not axes:
        raise ArgumentError(f"--design: the model has none of the inputs lat, lon, ped with their rates; inputs "
                            f"{model.inputs}")
    d = design_controller(model, target=args.design, mixer_gain=args.mixer_gain, axes=axes, uncertainty=uncertainty,
                          progress=progress)
    if progress:
        progress(f"design: {args.design} gains on {', '.join(axes)}: "
                 + ("meets every constraint" if d.feasible else "DOES NOT meet its constraints"))
    section = design_chapter(d)
    if caution:
        from dataclasses import replace

        section = replace(section, blocks=(Paragraph(caution), *section.blocks))
    return section
