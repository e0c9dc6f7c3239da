"""``minirotor verify``: time-domain check of a model on dissimilar manoeuvres (VERIFY)."""

from __future__ import annotations

import argparse

HELP = "check a model in the time domain against flight records (J_rms, Theil inequality)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``verify``."""
    parser.add_argument("model", metavar="MODEL", help="a preset name or a model TOML file (e.g. from identify)")
    parser.add_argument("records", nargs="+", metavar="FLIGHT.csv", help="manoeuvres not used in the fit")
    parser.add_argument("--mapping", metavar="FILE", default=None,
                        help="TOML column/unit mapping for non-canonical CSV files")
    parser.add_argument("--outputs", nargs="+", default=None, metavar="NAME", help="outputs to compare")
    parser.add_argument("--no-bias", action="store_true", help="do not estimate output biases")
    parser.add_argument("--no-shift", action="store_true", help="do not estimate input reference shifts")
    parser.add_argument("--plot", metavar="DIR", default=None, help="write one PNG per record into DIR")


def run(args: argparse.Namespace) -> int:
    """Simulate the model with each record's inputs and report J_rms and TIC."""
    from pathlib import Path

    from ..ident.verify import J_RMS_MAX, TIC_MAX, verify
    from ._output import Progress, print_json, table
    from .identify import load_start, read_records

    progress = Progress(args.quiet)
    model = load_start(args.model).model()
    records = read_records(args.records, args.mapping)
    results = []
    for rec, path in zip(records, args.records, strict=True):
        progress(f"simulating {path} ({rec.duration:.3g} s)")
        res = verify(model, rec, outputs=args.outputs, estimate_bias=not args.no_bias,
                     estimate_shift=not args.no_shift)
        results.append(res)
        if args.plot:
            from ..plotting.fit import verification_plot

            folder = Path(args.plot)
            folder.mkdir(parents=True, exist_ok=True)
            fig = verification_plot(res)
            fig.savefig(folder / f"{Path(path).stem}.png", dpi=110)
    if args.json:
        print_json({"records": [r.as_dict() for r in results], "j_rms_max": J_RMS_MAX, "tic_max": TIC_MAX})
        return 0
    rows = [(Path(p).name, r.j_rms, ", ".join(f"{o} {t:.3f}" for o, t in zip(r.outputs, r.tic, strict=True)))
            for p, r in zip(args.records, results, strict=True)]
    print(table(("record", "J_rms", "TIC per output"), rows))
    print(f"guidelines: J_rms <= 1-{J_RMS_MAX:g} (unit weights deg, deg/s, ft/s, ft/s^2), TIC <= 0.25-{TIC_MAX:g}")
    for r in results:
        print()
        print(r.summary())
    return 0
