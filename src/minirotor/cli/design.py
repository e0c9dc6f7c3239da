"""``minirotor design MODEL --target ardupilot-heli|px4 --mixer-gain K -o DIR``: gains with margins, exported.

The verb parses, runs :func:`minirotor.control.design_controller` and writes; docs/control.md is the method.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError
from ._records import add_log_arguments

HELP = ("design rate and attitude gains from a model (ArduPilot heli or PX4) with guaranteed margins, checked on "
        "the coupled loop, exported as a parameter file")

PARAM_FILE = {"ardupilot-heli": "design.param", "px4": "design.params"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", metavar="MODEL|PRESET|FILE",
                        help="preset name (r50-hover, ...), model TOML file, or a fit-tf result (tf.json from "
                             "minirotor fit-tf ... -o tf.json: the one axis of its pair, e.g. p/lat roll)")
    parser.add_argument("--target", required=True, choices=("ardupilot-heli", "px4"), help="firmware")
    parser.add_argument("--mixer-gain", type=float, required=True, metavar="K",
                        help="the model's input per unit of the firmware's normalised output (1 for a model identified "
                             "against RATE.ROut/POut/YOut of a SystemID mixer test); never guessed")
    parser.add_argument("--params", metavar="CURRENT.param",
                        help="the vehicle's present parameters (.param/.parm or QGC .params): loop rate, filters, "
                             "gains; only the parameters that change are exported")
    parser.add_argument("--spec", metavar="spec.toml", help="a [spec] table overriding the design specification")
    parser.add_argument("--covariance", metavar="FILE.json",
                        help="calibrated parameter covariance of an identified model (minirotor identify "
                             "--covariance) for the robust check over draws")
    parser.add_argument("--draws", type=int, default=None, metavar="N", help="robust draws (default 256)")
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="seed of the draws (default 0)")
    parser.add_argument("--axes", nargs="+", choices=("roll", "pitch", "yaw"), default=None,
                        help="axes to design (default: every axis the model has)")
    parser.add_argument("--firmware-version", default="4.6", metavar="X.Y",
                        help="ArduPilot version: before 4.3 the feed-forward is ATC_RAT_*_VFF (default 4.6)")
    parser.add_argument("--delay-includes-hold", action="store_true",
                        help="the model's delays were identified from logged commands and include the hold's half "
                             "period (taken out before sampling)")
    parser.add_argument("--flight", nargs="+", default=None, metavar="FLIGHT",
                        help="flight records or logs of bare-airframe tests (e.g. a SystemID mixer chirp): the "
                             "designed loop on the measured responses beside the model's, margins from data inside "
                             "the coherent band, the extrapolated ones named")
    parser.add_argument("--flight-band", nargs=2, type=float, default=(0.5, 60.0), metavar=("MIN", "MAX"),
                        help="band [rad/s] of the frequency responses estimated from --flight (default 0.5 60)")
    add_log_arguments(parser, units=True, window=True)
    parser.add_argument("--scale", type=float, default=None, metavar="N",
                        help="design for the vehicle scaled by N (R_model = R/N) with --law, and print what the scale "
                             "demands: crossover, loop rate, gyro filter and servo bandwidth for the margins")
    parser.add_argument("--law", choices=("froude", "mach"), default="mach", help="scaling law of --scale (default mach)")
    parser.add_argument("--flybarless", action="store_true",
                        help="also give the electronic stabilizer bar: rate feedback on the model without the bar that "
                             "reproduces the bar-equipped vehicle's Table 7 rate sensitivity and time constant")
    parser.add_argument("--plot", metavar="DIR",
                        help="write the figures (broken-loop Bode per axis, sensitivity, emulator responses, robust "
                             "spread, flight loops) as PNGs into DIR")
    parser.add_argument("--report", metavar="DIR", help="write an HTML report with the Control design chapter into DIR")
    parser.add_argument("-o", "--output", metavar="DIR", required=True,
                        help="write design.json and design.param (ArduPilot) or design.params (PX4) into DIR")


def _summary(d, written: list[str]) -> str:
    from ..control import summary_table

    lines = [summary_table(d)]
    lines += [f"wrote {p}" for p in written]
    return "\n".join(lines)


def _flight(args: argparse.Namespace, d, axes: list[str], progress) -> list:
    from ..control.flight import flight_margins
    from ..control.plant import AXES
    from ..ident.frespid import estimate_frequency_responses
    from ._records import read_windowed_records

    ns = argparse.Namespace(**vars(args))
    ns.records = list(args.flight)
    records = [r for _, r in read_windowed_records(ns, progress)[0]]
    names = set.intersection(*(set(r.names) for r in records))
    chosen = [a for a in AXES if a.name in axes and a.input in names and a.rate in names]
    if not chosen:
        raise ArgumentError(f"--flight records have none of the pairs {[(a.input, a.rate) for a in AXES if a.name in axes]}"
                            f" of the designed axes (signals {sorted(names)})")
    lo, hi = args.flight_band
    if not 0 < lo < hi:
        raise ArgumentError(f"--flight-band {lo:g} {hi:g}; expected 0 < MIN < MAX [rad/s]")
    out = []
    for ax in chosen:
        progress(f"design: measured {ax.rate}/{ax.input} response from {len(records)} records")
        fr = estimate_frequency_responses(records, [ax.input], [ax.rate], band=(lo, hi))
        out.append(flight_margins(d.controller, d.plant, fr, ax.name))
    return out


def _flight_table(f) -> str:
    import math

    from .._table import Table

    def cell(m, key):
        if m is None:
            return "-"
        v = m.to_dict()[key]
        return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.3g}"

    keys = [("gain_margin_db", "GM [dB]"), ("gain_margin_frequency_rad_s", "at [rad/s]"),
            ("phase_margin_deg", "PM [deg]"), ("crossover_rad_s", "crossover [rad/s]"), ("disk_margin", "disk")]
    rows = [[label, *(cell(m, k) for k, _ in keys)] for label, m in (("model", f.model), ("flight data", f.data))]
    table = Table.of(["loop", *(h for _, h in keys)], rows, align="right",
                     title=f"{f.axis} loop (this axis only) on the measured response and on the model").render()
    return "\n".join([table, *f.statements])


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from .._files import write_text
    from ..control import (
        ParameterCovariance,
        changed,
        design_controller,
        read_params,
        write_ardupilot_params,
        write_px4_params,
    )
    from ..control.spec import DesignSpec
    from ._output import Progress, check_output, print_json, to_jsonable
    from ._records import load_start

    from ..control.plant import mixer_gain_error

    why = mixer_gain_error(args.mixer_gain)
    if why is not None:
        raise ArgumentError(f"--mixer-gain: {why}")
    param_name = PARAM_FILE[args.target]
    check_output(args.output, "-o", directory=True, names=("design.json", param_name))
    check_output(args.plot, "--plot", directory=True)
    check_output(args.report, "--report", directory=True)
    progress = Progress(args.quiet or args.json)
    from ..control.tfplant import is_tf_file, read_tf_plant

    from_tf = is_tf_file(args.model)
    preset: Any  # a Preset, or a TransferFunctionPlant (name and title only: the options that need more are refused)
    if from_tf:  # a fit-tf result: the one axis of its pair
        for option, given in (("--covariance", args.covariance), ("--scale", args.scale),
                              ("--flybarless", args.flybarless)):
            if given:
                raise ArgumentError(f"{option} needs a model of the vehicle; {args.model!r} is a transfer-function "
                                    "fit of one pair")
        preset = read_tf_plant(args.model)
        model = preset.model
    else:
        preset = load_start(args.model)
        model = preset.model()
    if args.scale is not None:
        if not args.scale > 0:
            raise ArgumentError(f"--scale {args.scale!r}; expected N > 0")
        from ..scaling.models import scale_preset

        scaled, model = scale_preset(preset, args.law, args.scale)
        preset = preset.with_parameters(scaled.parameters, name=f"{preset.name}-{args.law}-x{args.scale:g}")
    spec = DesignSpec.from_toml(args.spec) if args.spec else DesignSpec()
    from dataclasses import replace

    if args.draws is not None:
        if args.draws < 1:
            raise ArgumentError(f"--draws {args.draws}; expected at least 1")
        spec = replace(spec, draws=args.draws)
    if args.seed is not None:
        spec = replace(spec, seed=args.seed)
    current = read_params(args.params) if args.params else None
    uncertainty = None
    if args.covariance:
        uncertainty = (preset.structure, preset.parameters, ParameterCovariance.from_json(args.covariance))
    axes = args.axes or [a for a, (u, r) in {"roll": ("lat", "p"), "pitch": ("lon", "q"), "yaw": ("ped", "r")}.items()
                         if u in model.inputs and (r in model.outputs or r in model.states)]
    if not axes:
        raise ArgumentError(f"the model has none of the inputs lat, lon, ped with their rates; inputs {model.inputs}")
    d = design_controller(model, target=args.target, mixer_gain=args.mixer_gain, axes=axes, params=current,
                          spec=spec, version=args.firmware_version, delay_includes_hold=args.delay_includes_hold,
                          uncertainty=uncertainty, progress=progress)
    if from_tf:
        from ..control.tfplant import band_notes

        d = replace(d, notes=(*d.notes, *band_notes(preset, d.coupled.evaluation)))
    flights = _flight(args, d, axes, progress) if args.flight else []
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    result = d.to_dict()
    result["flight"] = [f.to_dict() for f in flights]
    from ..control.api import demands
    from ..control.simulate import design_scenarios

    result["demands"] = demands(d)
    autotune = []
    if args.target == "ardupilot-heli":
        from ..control.autotune import autotune_limits

        autotune = [autotune_limits(d.plant, d.controller, axis) for axis in d.axes]
        result["autotune"] = [a.to_dict() for a in autotune]
    steps = design_scenarios(d)
    result["responses"] = [r.to_dict() for r in steps]
    bar = None
    if args.flybarless:
        from ..control.flybar import electronic_bar

        bar = electronic_bar(preset)
        result["flybarless"] = bar.to_dict()
    result["model"] = {"name": preset.name, "title": preset.title, "source": args.model}
    written = []
    if d.feasible:
        values = changed(d.parameters(args.firmware_version), current)
        path = out / param_name
        if args.target == "ardupilot-heli":
            write_ardupilot_params(path, values)
        else:
            write_px4_params(path, values, header=f"minirotor design of {preset.name}")
        result["exported"] = {"file": str(path), "parameters": values}
        written.append(str(path))
    else:
        result["exported"] = None
    if args.plot or args.report:
        from .._files import write_bytes
        from ..report.control import control_design_section, design_figures
        from ..report.document import write_document

        figures = design_figures(d, steps, flights)
        if args.plot:
            folder = Path(args.plot)
            folder.mkdir(parents=True, exist_ok=True)
            for fig in figures:
                write_bytes(folder / fig.filename, fig.png)
                written.append(str(folder / fig.filename))
            result["plots"] = [str(Path(args.plot) / f.filename) for f in figures]
        if args.report:
            files = write_document(args.report, f"Control design: {preset.title or preset.name}",
                                   [control_design_section(d, steps, flights, figures)])
            written.append(str(files["html"]))
            result["report"] = str(files["html"])
    write_text(out / "design.json", json.dumps(to_jsonable(result), indent=1) + "\n")
    written.insert(0, str(out / "design.json"))
    if args.json:
        print_json(result)
    else:
        print(_summary(d, written))
        for f in flights:
            print(_flight_table(f))
        for axis, dm in demands(d).items():
            print(f"{axis}: crossover {dm['crossover_rad_s']:.3g} rad/s demands a loop rate >= "
                  f"{dm['loop_rate_hz_min']:.3g} Hz, a gyro filter >= {dm['gyro_filter_hz_min']:.3g} Hz and a servo "
                  f"bandwidth >= {dm['servo_bandwidth_rad_s_min']:.3g} rad/s")
        for a in autotune:
            for line in a.statements():
                print(f"AutoTune parity: {line}")
        if bar is not None:
            for axis, (kp, kff) in bar.gains.items():
                w, f = bar.with_bar[axis], bar.flybarless[axis]
                print(f"flybarless {axis}: K_p = {kp:.4g} per rad/s, K_ff = {kff:.4g} (through tau_s): |H(1 rad/s)| "
                      f"{f['gain_at_1rad_s']:.3g} (bar {w['gain_at_1rad_s']:.3g}) rad/s, -135 deg "
                      f"bandwidth {f['phase_bandwidth_rad_s']:.3g} (bar {w['phase_bandwidth_rad_s']:.3g}) rad/s, time "
                      f"constant {f['quasi_steady_time_constant_s']:.3g} s (Table 7 {bar.table7[axis]['time_constant_s']:.3g})")
    if not d.feasible:
        import sys

        worst = "; ".join(f"{k} short by {v:.3g}" for k, v in {**d.nominal_violations, **d.robust_violations}.items())
        print(f"design: the constraints are not met ({worst}); no parameter file written", file=sys.stderr)
        return 1
    return 0
