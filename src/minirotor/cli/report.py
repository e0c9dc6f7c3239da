"""``minirotor report NAME|FILE -o DIR``: a self-contained HTML (and Markdown) report of a vehicle model."""

from __future__ import annotations

import argparse

from ..errors import ArgumentError
from ._design_chapter import add_design_arguments, check_design_arguments, design_chapter_for

HELP = "write a self-contained HTML and Markdown report of a vehicle model (modes, flying qualities, scaling)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--compare", metavar="NAME|FILE",
                        help="a second vehicle: seed Table 7 layout, N = R_model / R_compare")
    parser.add_argument("--scale", type=float, metavar="N",
                        help="also predict the design and model at scale N (R_scaled = R / N; seed Tables 4-6)")
    parser.add_argument("--law", choices=("mach", "froude"), default=None,
                        help="scaling law of --scale (default mach)")
    parser.add_argument("-o", "--output", metavar="DIR", required=True,
                        help="directory of index.html, report.md and figures/ (created when missing)")
    add_design_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from ..report.vehicle import vehicle_report, write_vehicle_report
    from ._output import Progress, check_output, print_json

    if args.law is not None and args.scale is None:
        raise ArgumentError(f"--law {args.law} is the scaling law of --scale N; give --scale N")
    check_design_arguments(args)
    check_output(args.output, "-o", directory=True, names=("index.html", "report.md"))
    progress = Progress(args.quiet or args.json)
    from ._records import load_start

    compare = load_start(args.compare) if args.compare is not None else None  # vehicle names too, as every verb
    preset = load_start(args.model)
    report = vehicle_report(preset, compare=compare, scale=args.scale, law=args.law or "mach")
    progress(f"analysed {args.model}" + (f" and {args.compare}" if args.compare else "")
             + (f", and at scale N = {args.scale:g}" if args.scale is not None else "")
             + ": modes, flying qualities, ADS-33 bandwidth, physical predictions")
    chapter = design_chapter_for(args, preset.model(), progress=progress)
    files = write_vehicle_report(args.output, report,
                                 sections=None if chapter is None else [*report.sections(), chapter])
    if args.json:
        print_json({**report.to_dict(), "files": {"html": str(files["html"]), "markdown": str(files["markdown"]),
                                                  "figures": [str(p) for p in files["figures"]]}})
        return 0
    progress(f"wrote {files['html']} and {files['markdown']} ({len(files['figures'])} figures)")
    print(files["html"])
    return 0
