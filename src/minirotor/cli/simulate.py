"""``minirotor simulate NAME|FILE --axis lat --manoeuvre sweep -o sweep_lat.csv``: a simulated flight test."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError
from ._options import refuse_unused

HELP = "fly a simulated flight-test manoeuvre (sweep, doublet, 3-2-1-1) on a model and write the record"

AXES = ("lat", "lon", "ped", "col")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--axis", default="lat", choices=(*AXES, "all"),
                        help="excited input; 'all' flies every axis and writes one file per record into -o DIR")
    parser.add_argument("--manoeuvre", default=None, choices=("sweep", "doublet", "3211"),
                        help="the manoeuvre (default sweep); with --axis all and no --manoeuvre, the whole "
                             "flight test: the sweeps of every axis, then a doublet and a 3-2-1-1 per axis")
    parser.add_argument("--index", type=int, default=1,
                        help="which sweep of the axis plan, 1-3 (default 1): the N of the record name "
                             "sweep_AXIS_N; the record's metadata 'index' counts from 0, as the Python "
                             "API's index= (N - 1)")
    parser.add_argument("--sweeps", type=int, default=None,
                        help="sweeps per axis with --axis all (1-3; 2-3 recommended, default 3)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise and turbulence (default 0)")
    parser.add_argument("--fs", type=float, default=100.0, help="sample rate [Hz] (default 100)")
    parser.add_argument("--duration", type=float, help="excitation length [s] (default: 90/100/110 s sweeps, 10 s)")
    parser.add_argument("--snr", type=float, default=30.0, help="output signal-to-noise ratio [dB] (default 30)")
    parser.add_argument("--actuator-delay", type=float, default=0.02, help="actuator delay [s] (default 0.02)")
    parser.add_argument("--turbulence", type=float, metavar="SIGMA",
                        help="add Dryden turbulence of this rms gust velocity [m/s]")
    parser.add_argument("--format", choices=("record", "bin"), default="record",
                        help="record (default): canonical CSV or Parquet by the suffix of -o; bin: an ArduCopter "
                             "SystemID flight as a DataFlash log (.bin; mixer roll and pitch chirps at 400 Hz on "
                             "the model's rotor-body roll and pitch dynamics Lb, Ma, tau_f, Blat, Alon)")
    parser.add_argument("-o", "--output", required=True,
                        help="output file (.csv canonical CSV, .parquet; .bin with --format bin), or a directory "
                             "with --axis all")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from ..flight.io import write_record
    from ..flight.simulate import Turbulence, simulate_flight_test, simulate_manoeuvre
    from ._output import Progress, check_output, print_json
    from ._records import load_start

    if args.axis != "all" and args.sweeps is not None:
        raise ArgumentError(
            f"--sweeps {args.sweeps} is the number of sweeps per axis of --axis all, not of --axis {args.axis}"
        )
    if args.format == "bin":
        return _run_bin(args)
    if args.axis == "all" and args.manoeuvre in (None, "sweep"):
        refuse_unused(args, ["duration"], "by --axis all with sweeps (each axis flies its planned sweeps, 90/100/110 "
                                          "s); --duration sets the length of a --manoeuvre doublet or 3211, or of "
                                          "one --axis AXIS sweep")
    if args.axis == "all":
        refuse_unused(args, ["index"], "by --axis all, which flies every sweep of the plan (--sweeps N)")
    check_output(args.output, "-o", directory=args.axis == "all")
    progress = Progress(args.quiet or args.json)
    model = load_start(args.model).model()
    turbulence = Turbulence(sigma=args.turbulence) if args.turbulence is not None else None
    kw = dict(seed=args.seed, fs=args.fs, snr_db=args.snr, turbulence=turbulence, actuator_delay=args.actuator_delay)
    out = Path(args.output)
    if not 1 <= args.index <= 3:
        raise ArgumentError(f"--index {args.index}: expected 1, 2 or 3")
    if args.axis == "all" and args.sweeps is not None and args.manoeuvre not in (None, "sweep"):
        raise ArgumentError(f"--sweeps {args.sweeps} counts sweeps; --manoeuvre {args.manoeuvre} flies one per axis")
    if args.axis == "all":
        sweeps = 3 if args.sweeps is None else args.sweeps
        kw["axes"] = [ax for ax in AXES if ax in model.inputs]  # a roll-only model flies its one axis
        if args.manoeuvre is None:
            records = simulate_flight_test(model, sweeps_per_axis=sweeps, verification=True, progress=progress, **kw)
        elif args.manoeuvre == "sweep":
            records = simulate_flight_test(model, sweeps_per_axis=sweeps, verification=False, progress=progress,
                                           **kw)
        else:
            axes = kw.pop("axes")
            records = tuple(simulate_manoeuvre(model, ax, args.manoeuvre, duration=args.duration, **kw)
                            for ax in axes)
        from .._files import make_directory

        make_directory(out)
        paths = [write_record(r, out / f"{r.name}.csv") for r in records]
    else:
        records = (simulate_manoeuvre(model, args.axis, args.manoeuvre or "sweep", index=args.index - 1,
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


BIN_PARAMETERS = {"lb": "Lb", "ma": "Ma", "tau_f": "tau_f", "roll_gain": "Blat", "pitch_gain": "Alon"}
"""Keyword of :func:`minirotor.flight.sysid_log.write_sysid_log` -> model parameter."""


def _run_bin(args: argparse.Namespace) -> int:
    """``--format bin``: the SystemID flight of the model's roll and pitch rotor-body dynamics."""
    from ..flight.sysid_log import SETTINGS, write_sysid_log
    from ._output import Progress, check_output, print_json
    from ._records import load_start

    if args.axis == "all" or args.manoeuvre not in (None, "sweep") or args.sweeps is not None:
        raise ArgumentError("--format bin flies ArduCopter's SystemID chirps on roll and pitch; it takes no "
                         "--axis all, --manoeuvre or --sweeps")
    refuse_unused(args, ["axis", "index", "fs", "duration", "snr", "turbulence", "actuator_delay"],
                  "by --format bin: the SystemID flight has its own rate (400 Hz), chirps, sensor noise and no "
                  "turbulence nor actuator delay (minirotor.flight.sysid_log); --seed and the model are used")
    check_output(args.output, "-o")
    if not args.output.lower().endswith(".bin"):
        raise ArgumentError(f"-o {args.output!r}: --format bin writes an ArduPilot DataFlash log; expected a .bin name")
    preset = load_start(args.model)
    missing = [p for p in BIN_PARAMETERS.values() if p not in preset.parameters]
    if missing:
        raise ArgumentError(f"--format bin needs the rotor-body parameters {list(BIN_PARAMETERS.values())}; model "
                         f"{args.model!r} lacks {missing}")
    values = {k: float(preset.parameters[p].value) for k, p in BIN_PARAMETERS.items()}
    truth = write_sysid_log(args.output, args.seed, **values)
    summary = {"file": args.output, "format": "ArduPilot DataFlash (SystemID)", "fs_hz": 400.0,
               "tests": [{"axis": {10: "mix_roll", 11: "mix_pitch"}[seg["axis"]], "start_s": float(seg["start"]),
                          "stop_s": float(seg["stop"])} for seg in truth.segments],
               "chirp": dict(SETTINGS), "plant": {p: values[k] for k, p in BIN_PARAMETERS.items()}}
    if args.json:
        print_json({"model": args.model, "log": summary})
        return 0
    Progress(args.quiet)(f"wrote {args.output}: ArduCopter SystemID log, mixer roll and pitch chirps "
                         f"{SETTINGS['f_start_hz']:g}-{SETTINGS['f_stop_hz']:g} Hz at 400 Hz, plant "
                         + ", ".join(f"{p} {values[k]:.4g}" for k, p in BIN_PARAMETERS.items()))
    return 0
