"""``minirotor simulate NAME|FILE --axis lat --manoeuvre sweep -o sweep_lat.csv``: a simulated flight test."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError

HELP = "fly a simulated flight-test manoeuvre (sweep, doublet, 3-2-1-1) on a model and write the record"

AXES = ("lat", "lon", "ped", "col")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--axis", default="lat", choices=(*AXES, "all"),
                        help="excited input; 'all' flies every axis and writes one file per record into -o DIR")
    parser.add_argument("--manoeuvre", default="sweep", choices=("sweep", "doublet", "3211"))
    parser.add_argument("--index", type=int, default=1, help="which sweep of the axis plan, 1-3 (default 1)")
    parser.add_argument("--sweeps", type=int, default=None,
                        help="sweeps per axis with --axis all (1-3; 2-3 recommended, default 3)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise and turbulence (default 0)")
    parser.add_argument("--fs", type=float, default=100.0, help="sample rate [Hz] (default 100)")
    parser.add_argument("--duration", type=float, help="excitation length [s] (default: 90/100/110 s sweeps, 10 s)")
    parser.add_argument("--snr", type=float, default=30.0, help="output signal-to-noise ratio [dB] (default 30)")
    parser.add_argument("--actuator-delay", type=float, default=0.02, help="actuator delay [s] (default 0.02)")
    parser.add_argument("--turbulence", type=float, metavar="SIGMA",
                        help="add Dryden turbulence of this rms gust velocity [m/s]")
    parser.add_argument("-o", "--output", required=True,
                        help="output file (.csv canonical CSV, .parquet), or a directory with --axis all")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from ..flight.io import write_record
    from ..flight.simulate import Turbulence, simulate_flight_test, simulate_manoeuvre
    from ..model import load_preset
    from ._output import Progress, check_output, print_json

    if args.axis != "all" and args.sweeps is not None:
        raise ArgumentError(
            f"--sweeps {args.sweeps} is the number of sweeps per axis of --axis all, not of --axis {args.axis}"
        )
    check_output(args.output, "-o", directory=args.axis == "all")
    progress = Progress(args.quiet or args.json)
    model = load_preset(args.model).model()
    turbulence = Turbulence(sigma=args.turbulence) if args.turbulence is not None else None
    kw = dict(seed=args.seed, fs=args.fs, snr_db=args.snr, turbulence=turbulence, actuator_delay=args.actuator_delay)
    out = Path(args.output)
    if args.axis == "all":
        sweeps = 3 if args.sweeps is None else args.sweeps
        records = simulate_flight_test(model, sweeps_per_axis=sweeps, verification=True, **kw)
        out.mkdir(parents=True, exist_ok=True)
        paths = [write_record(r, out / f"{r.name}.csv") for r in records]
    else:
        if not 1 <= args.index <= 3:
            raise ArgumentError(f"--index {args.index}: expected 1, 2 or 3")
        records = (simulate_manoeuvre(model, args.axis, args.manoeuvre, index=args.index - 1,
                                      duration=args.duration, **kw),)
        paths = [write_record(records[0], out)]
    summary: list[dict[str, Any]] = [{"file": str(p), "name": r.name, "duration_s": r.duration, "samples": len(r),
                "signals": list(r.names),
                "rms": {k: float(np.sqrt(np.mean(np.square(r[k])))) for k in r.names}}
               for p, r in zip(paths, records, strict=True)]
    if args.json:
        print_json({"model": args.model, "records": summary})
        return 0
    for s in summary:
        progress(f"wrote {s['file']}: {s['name']}, {s['duration_s']:.1f} s, {s['samples']} samples")
    if args.quiet:
        return 0
    for s in summary:
        print(f"{s['file']}  {s['name']}  {s['duration_s']:.1f} s  rms " +
              "  ".join(f"{k}={v:.3g}" for k, v in s["rms"].items() if k in AXES))
    return 0
