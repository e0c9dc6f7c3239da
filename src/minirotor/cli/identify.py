"""``minirotor identify``: flight records (or responses) -> the pipeline of minirotor.ident.pipeline -> model.

The verb only parses options and prints: the selection, fit, reduction and verdict are
:func:`minirotor.ident.pipeline.identify`.
"""

from __future__ import annotations

import argparse

from ..errors import ArgumentError
from ._design_chapter import add_design_arguments, check_design_arguments, design_chapter_for
from ._ident_args import add_fit_arguments, add_reduction_arguments, fit_settings, reduction_settings
from ._records import RECORDS_HELP, add_log_arguments, apply_free_fix, load_start, read_windowed_records

HELP = "identify model parameters from flight records or logs (CIFER-style frequency-domain fit)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``identify``."""
    parser.add_argument("records", nargs="+", metavar="FLIGHT",
                        help=f"{RECORDS_HELP}, or frequency-response CSV files with --responses")
    parser.add_argument("--start", required=True, metavar="NAME|FILE",
                        help="starting model: a preset name (e.g. r50-hover) or a preset/structure TOML file")
    parser.add_argument("--free", nargs="+", default=[], metavar="NAME", help="parameters to free")
    parser.add_argument("--fix", nargs="+", default=[], metavar="NAME[=VALUE]",
                        help="parameters to fix (at VALUE, in SI, if given), e.g. tau_lat=0 pins a delay")
    parser.add_argument("--fixed-delays", action="store_true",
                        help="keep the start's delays as they are (default: free the delay of every fitted input)")
    add_reduction_arguments(parser)
    parser.add_argument("--responses", action="store_true",
                        help="the files are frequency-response CSV files (FrequencyResponse.to_csv)")
    add_log_arguments(parser, units=True, window=True)
    parser.add_argument("--band-all", nargs=2, type=float, metavar=("MIN", "MAX"), default=None,
                        help="band [rad/s] of the frequency-response estimate from the flight records (default "
                             "0.3 40); --band OUT/IN=LO:HI sets a fitted band")
    parser.add_argument("--inputs", nargs="+", default=None, metavar="NAME", help="inputs to fit (default all)")
    parser.add_argument("--outputs", nargs="+", default=None, metavar="NAME", help="outputs to fit (default all)")
    add_fit_arguments(parser)
    parser.add_argument("--starts", type=int, default=None, metavar="N",
                        help="with --plain-fit: number of starts (±30 %% perturbations; default 1); the default "
                             "fit from a far start draws its own")
    parser.add_argument("--plain-fit", action="store_true",
                        help="one least_squares from the start instead of the staged multi-start from a far "
                             "start (minirotor.ident.strategy.robust_fit, the default)")
    parser.add_argument("-o", "--output", metavar="model.toml", default=None,
                        help="write the identified model (preset TOML format)")
    parser.add_argument("--report", metavar="DIR", default=None, help="write an HTML report into DIR")
    parser.add_argument("--covariance", dest="covariance_output", metavar="FILE.json", default=None,
                        help="write the calibrated Cramér-Rao covariance of the estimates (for minirotor design "
                             "--covariance: robust margins over the uncertainty)")
    add_design_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the pipeline, write the model and report, print the result (verdict first)."""
    from ..ident.pipeline import PipelineOptions, identify
    from ._output import Progress, check_output, print_json

    check_output(args.output, "-o")
    check_output(args.report, "--report", directory=True)
    check_output(args.covariance_output, "--covariance")
    check_design_arguments(args, report_option="report")
    if args.output is not None and not args.output.lower().endswith(".toml"):
        raise ArgumentError(f"-o {args.output!r}: the identified model is a preset TOML file; expected a .toml name")
    if args.responses and (args.mapping is not None or args.signal or args.unit or args.window is not None
                           or args.band_all is not None):
        raise ArgumentError("--mapping, --signal, --unit, --window and --band-all read flight records (--band-all "
                            "is the band of the frequency-response estimate); with --responses the files are "
                            "frequency-response CSV files, already estimated: set a fitted band with "
                            "--band OUT/IN=LO:HI")
    options = PipelineOptions(
        band=PipelineOptions().band if args.band_all is None else (args.band_all[0], args.band_all[1]),
        outputs=tuple(args.outputs) if args.outputs else None,
        inputs=tuple(args.inputs) if args.inputs else None, free_delays=not args.fixed_delays,
        pinned=tuple(item.partition("=")[0] for item in args.fix), reduce=args.reduce,
        reduce_anyway=args.reduce_anyway, reduction=reduction_settings(args), far_start=not args.plain_fit,
        **fit_settings(args),
    )
    progress = Progress(args.quiet)
    preset = load_start(args.start)
    start = apply_free_fix(preset.parameters, args.free, args.fix)
    if args.responses:
        from ..ident.response import FrequencyResponse

        data = [FrequencyResponse.from_csv(p) for p in args.records]
        progress(f"read {len(data)} frequency-response files")
    else:
        data = [r for _, r in read_windowed_records(args, progress)[0]]
    result = identify(data, preset.structure, start, options=options, progress=progress)
    fit = result.fit
    if args.output:
        identified = fit.to_preset(name=f"{preset.name}-identified")
        # the verdict first (reasons, what is not determined, cautions); the start preset's physical data
        # (thrust, inertias, ...) beside the identified values
        from dataclasses import replace

        from ._records import identified_title

        written = preset.with_parameters(identified.parameters, name=identified.name, notes=result.notes(),
                                         structure=fit.structure)
        replace(written, title=identified_title(preset, args.records, result.trustworthy)).write(args.output)
        progress(f"wrote {args.output}")
    if args.covariance_output:
        from ..control.robust import ParameterCovariance

        ParameterCovariance.from_accuracy(fit.accuracy).to_json(args.covariance_output)
        progress(f"wrote {args.covariance_output}")
    if args.report:
        from ..report.html import write_identification_report

        chapters = []
        if args.design is not None:
            chapters.append(_design(args, fit, result, progress))
        path = write_identification_report(args.report, fit, result=result, verifications=result.verifications,
                                           chapters=chapters, progress=progress)
        progress(f"wrote {path}")
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.summary())
    return 0


def _design(args: argparse.Namespace, fit, result, progress):
    """The Control design chapter on the identified model, robust over its calibrated covariance."""
    from ..control.robust import ParameterCovariance
    from ..errors import ArgumentError as _Bad

    try:
        uncertainty = (fit.structure, fit.parameters, ParameterCovariance.from_accuracy(fit.accuracy))
    except _Bad as exc:  # no finite calibrated bound: the nominal design only, and said
        progress(f"design: no robust check ({exc})")
        uncertainty = None
    caution = "" if result.trustworthy else ("The identified model is NOT TRUSTWORTHY (its verdict above): these "
                                             "gains are what it would give, not gains to fly.")
    return design_chapter_for(args, fit.model, uncertainty=uncertainty, progress=progress, caution=caution)
