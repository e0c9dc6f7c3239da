"""``minirotor fit-tf RESPONSES.csv --pair p/lat --order N/M | --form EXPR``: a transfer-function fit.

CIFER's NAVFIT (MATLAB's ``tfest``): one measured pair of a responses CSV (``minirotor frequency``),
fitted with the CIFER cost over its coherent band, with a free delay, Cramér–Rao bounds and the
verdict of ``identify`` (:func:`minirotor.ident.tffit.fit_transfer_function`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ..errors import ArgumentError

HELP = ("fit a transfer function (NAVFIT: --order N/M or --form EXPR, free delay) to one pair of a responses CSV "
        "with the CIFER cost, Cramér–Rao bounds and the identify verdict")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("responses", metavar="RESPONSES.csv", help="frequency responses written by minirotor frequency")
    parser.add_argument("--pair", metavar="OUTPUT/INPUT",
                        help="the pair to fit, e.g. p/lat (default: the only pair of the file)")
    form = parser.add_mutually_exclusive_group(required=True)
    form.add_argument("--order", metavar="N/M",
                      help="NAVFIT's polynomial form: numerator order N, denominator order M (D monic), "
                           "times exp(-tau*s) unless --no-delay")
    form.add_argument("--form", metavar="EXPR",
                      help="an expression in s and named parameters, e.g. "
                           "'K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))' (+ - * / ^, exp(-tau*s))")
    parser.add_argument("--no-delay", action="store_true", help="with --order, no delay term (default: a free delay)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("MIN", "MAX"),
                        help="fitted band [rad/s] (default: the coherent band, γ² >= 0.6)")
    parser.add_argument("--start", nargs="+", default=[], metavar="NAME=VALUE",
                        help="start values (default: seeded starts from the band, docs in ident/tffit.py)")
    parser.add_argument("--fix", nargs="+", default=[], metavar="NAME=VALUE", help="parameters held at a value")
    parser.add_argument("--starts", type=int, default=24, help="Latin-hypercube starts, 1-1000 (default 24)")
    parser.add_argument("--plot", metavar="PNG", help="write a Bode plot of the data with the fit")
    parser.add_argument("-o", "--output", metavar="FILE.json",
                        help="write the fit as JSON (the --json form): a plant for minirotor design FILE.json")


def _assignments(items: list[str], option: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_][A-Za-z_0-9]*", name):
            raise ArgumentError(f"{option} {item!r}: expected NAME=VALUE, e.g. tau=0.03")
        try:
            number = float(value)
        except ValueError:
            raise ArgumentError(f"{option} {item!r}: {value!r} is not a number") from None
        if name in out:
            raise ArgumentError(f"{option} names {name!r} twice")
        out[name] = number
    return out


def run(args: argparse.Namespace) -> int:
    from .._files import save_figure
    from ..ident.response import FrequencyResponse
    from ..ident.tffit import fit_transfer_function
    from ._output import Progress, check_output, print_json

    check_output(args.plot, "--plot")
    check_output(args.output, "-o")
    if args.plot:
        from .._files import check_figure_name

        check_figure_name(args.plot, "--plot")
        if args.output and Path(args.plot).resolve() == Path(args.output).resolve():
            raise ArgumentError(f"--plot {args.plot!r} and -o {args.output!r} name one file; expected two")
    if args.no_delay and args.order is None:
        raise ArgumentError("--no-delay applies to --order; with --form, leave exp(...) out of the expression")
    order = None
    if args.order is not None:
        m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", args.order)
        if m is None:
            raise ArgumentError(f"--order {args.order!r}: expected N/M, e.g. 0/2 or 1/3")
        order = (int(m.group(1)), int(m.group(2)))
    progress = Progress(args.quiet or args.json)
    response = FrequencyResponse.from_csv(args.responses)
    fit = fit_transfer_function(response, args.form, order=order, delay=not args.no_delay, pair=args.pair,
                                band=None if args.band is None else tuple(args.band),
                                start=_assignments(args.start, "--start"), fix=_assignments(args.fix, "--fix"),
                                n_starts=args.starts)
    progress(f"{fit.pair}: {fit.n_starts} starts, {fit.n_evaluations} evaluations, J = {fit.cost:.4g}")
    if args.plot:
        save_figure(fit.plot(), args.plot, dpi=110)
        progress(f"wrote {args.plot}")
    result = {**fit.to_dict(), "responses": args.responses, "plot": args.plot}
    if args.output:
        import json

        from .._files import write_text
        from ._output import to_jsonable

        write_text(args.output, json.dumps(to_jsonable(result), indent=1) + "\n")
        progress(f"wrote {args.output}")
    if args.json:
        print_json(result)
    elif not args.quiet:
        print(fit.summary())
    return 0
