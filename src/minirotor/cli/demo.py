"""``minirotor demo``: the whole identification pipeline on the simulated R-50 flight test.

The work is :func:`minirotor.ident.demo.run_demo` (simulated flight test → the default pipeline of
:mod:`minirotor.ident.pipeline` from a ±30 % start → comparison with the truth); this verb adds the
flying qualities of the identified and true models, writes the HTML report and prints.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ArgumentError
from ._ident_args import add_reduction_arguments, reduction_settings

if TYPE_CHECKING:
    from ..ident.demo import DemoResult
    from ..report.document import Section

DEMO_DIR = "minirotor-demo"
"""The demo's report folder when ``--report`` is not given: the demo owns it, and a rerun replaces the
report in it (README: ``minirotor demo`` writes ``minirotor-demo/index.html``)."""

HELP = "run the whole identification pipeline on the simulated R-50 flight test and write a report"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``demo``."""
    parser.add_argument("--seed", type=int, default=1, help="seed of the flight test and of the start (default 1)")
    parser.add_argument("--spread", type=float, default=0.3,
                        help="relative perturbation of the start values (default 0.3 = ±30 %%)")
    add_reduction_arguments(parser)
    parser.add_argument("--max-evaluations", type=int, default=500, metavar="N",
                        help="limit on cost evaluations of the fit (default 500)")
    parser.add_argument("--report", metavar="DIR", default=None,
                        help=f"directory of the HTML report (default ./{DEMO_DIR}, which the demo owns: a rerun "
                             "replaces the report in it)")
    parser.add_argument("--no-report", action="store_true", help="do not write the report")


def run(args: argparse.Namespace) -> int:
    """Run the demo, print the comparison, write the report."""
    import math
    import time

    from ..ident.demo import run_demo
    from ..ident.fit import FitOptions
    from ..ident.pipeline import PipelineOptions
    from ..qualities import flying_qualities
    from ._output import Progress, check_output, print_json

    if not (math.isfinite(args.spread) and 0 <= args.spread < 1):
        raise ArgumentError(f"--spread {args.spread!r}: expected a relative perturbation in [0, 1), e.g. 0.3 for ±30 %")
    if args.no_report and args.report is not None:
        raise ArgumentError(f"--report {args.report!r} and --no-report contradict each other; give one")
    if args.max_evaluations < 1:
        raise ArgumentError(f"--max-evaluations {args.max_evaluations}: expected a positive number of evaluations")
    options = PipelineOptions(reduce=args.reduce, reduce_anyway=args.reduce_anyway,
                              reduction=reduction_settings(args),
                              fit=FitOptions(max_evaluations=args.max_evaluations))
    report_dir = args.report or DEMO_DIR
    owned = args.report is None and Path(DEMO_DIR).exists()  # a rerun in the same folder: replace the report
    if owned:
        check_demo_folder(Path(DEMO_DIR))
    elif not args.no_report:
        check_output(report_dir, "--report", directory=True)
    progress = Progress(args.quiet or args.json)
    t0 = time.perf_counter()
    demo = run_demo(seed=args.seed, spread=args.spread, options=options, progress=progress)
    preset, fit = demo.preset, demo.result.fit
    # the identified model carries the start preset's physical data (T, h, k_beta, inertias, ...)
    identified = fit.to_preset(name=f"{preset.name}-identified", title=f"{preset.title}, identified",
                               physical=preset.physical)
    qualities = flying_qualities(identified, name="R-50 (identified)")
    true_qualities = flying_qualities(preset, name="R-50 (true)")
    if not args.no_report:
        from .._files import output_transaction
        from ..report.html import write_identification_report

        # the default folder is the demo's own: its report there is replaced (nothing else is in it)
        with output_transaction(force=True) if owned else contextlib.nullcontext():
            path = write_identification_report(
                report_dir, fit, result=demo.result, verifications=demo.result.verifications, qualities=qualities,
                title="minirotor demo: identification of the simulated Yamaha R-50 in hover",
                chapters=demo_chapters(demo), appendix=demo_appendix(demo, true_qualities.summary()),
                progress=progress)
        progress(f"report: {path}")
    if args.json:
        print_json({**demo.to_dict(), "qualities": qualities.to_dict(), "qualities_true": true_qualities.to_dict(),
                    "elapsed_s": time.perf_counter() - t0})
        return 0
    print(demo.summary())
    print()
    print(qualities.summary())
    print()
    print(true_qualities.summary())
    print(f"\ntotal time {time.perf_counter() - t0:.1f} s")
    return 0


def check_demo_folder(folder: Path) -> None:
    """Refuse to replace the report in ``folder`` unless it holds only what a demo writes (``index.html``,
    ``report.md``, ``figures/*.png``): a folder of the same name made by someone else is left alone."""
    if folder.is_symlink() or not folder.is_dir():
        raise ArgumentError(f"./{folder} exists and is not a folder the demo wrote; move it, or give --report DIR")
    for entry in folder.iterdir():
        mine = (entry.name in ("index.html", "report.md") and entry.is_file() and not entry.is_symlink()) or (
            entry.name == "figures" and entry.is_dir() and not entry.is_symlink()
            and all(f.suffix == ".png" and f.is_file() and not f.is_symlink() for f in entry.iterdir()))
        if not mine:
            raise ArgumentError(f"./{folder} holds {entry.name!r}, which the demo does not write: the demo replaces "
                                f"its own report in ./{folder} only; move that file, or give --report DIR")


def demo_chapters(demo: DemoResult) -> list[Section]:
    """The demo's own chapter of its report: every parameter identified against the true value."""
    from ..report.document import Section, Table

    rows = tuple((f"{r['name']}{' (Table 1)' if r['table1'] else ''}", f"{r['true']:.4g}", f"{r['identified']:.4g}",
                  f"{r['error_percent']:+.2f}", f"{r['cramer_rao_percent']:.3g}", f"{r['error_in_cr']:.2f}",
                  f"{r['error_in_calibrated_cr']:.2f}") for r in demo.rows)
    table = Table(("parameter", "true", "identified", "error %", "CR %", "|error|/CR", "|error|/CRcal"), rows)
    return [Section("Identified against true parameters (simulated R-50)", (table,), anchor="truth")]


def demo_appendix(demo: DemoResult, true_qualities: str) -> list[Section]:
    """The demo's closing chapters: the outputs each manoeuvre excites, the true model's flying qualities."""
    from ..report.document import Paragraph, Preformatted, Section, Table

    excited = Table(("manoeuvre", "excited outputs"), tuple((k, ", ".join(v)) for k, v in demo.excited.items()))
    return [Section("Outputs each verification manoeuvre excites",
                    (Paragraph("Those with coherent data to the manoeuvre's input in the sweeps; VERIFY (J_rms, "
                               "TIC) is over these.", note=True), excited), anchor="excited"),
            Section("Flying qualities of the true model (for comparison)", (Preformatted(true_qualities),),
                    anchor="qualities-true")]
