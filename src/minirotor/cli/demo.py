"""``minirotor demo``: the whole identification pipeline on the simulated R-50 flight test.

The work is :func:`minirotor.ident.demo.run_demo` (simulated flight test → the default pipeline of
:mod:`minirotor.ident.pipeline` from a ±30 % start → comparison with the truth); this verb adds the
flying qualities of the identified and true models, writes the HTML report and prints.
"""

from __future__ import annotations

import argparse

from ..errors import ArgumentError
from ._ident_args import add_reduction_arguments, reduction_settings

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
                        help="directory of the HTML report (default ./minirotor-demo)")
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
    report_dir = args.report or "minirotor-demo"
    if not args.no_report:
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
        import html

        from ..report.html import write_identification_report

        extra = (demo.report_html() + "<h2>Flying qualities of the true model (for comparison)</h2>"
                 f"<pre>{html.escape(true_qualities.summary())}</pre>")
        path = write_identification_report(
            report_dir, fit, verifications=demo.result.verifications, qualities=qualities,
            title="minirotor demo: identification of the simulated Yamaha R-50 in hover", extra=extra,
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
