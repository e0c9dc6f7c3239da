"""``minirotor design MODEL --target ardupilot-heli|px4 --mixer-gain K -o DIR``: gains with margins, exported.

The verb parses, runs :func:`minirotor.control.design_controller` and writes; docs/control.md is the method.
"""

from __future__ import annotations

import argparse

from ..errors import ArgumentError

HELP = ("design rate and attitude gains from a model (ArduPilot heli or PX4) with guaranteed margins, checked on "
        "the coupled loop, exported as a parameter file")

PARAM_FILE = {"ardupilot-heli": "design.param", "px4": "design.params"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", metavar="MODEL|PRESET|FILE", help="preset name (r50-hover, ...) or model TOML file")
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
    parser.add_argument("-o", "--output", metavar="DIR", required=True,
                        help="write design.json and design.param (ArduPilot) or design.params (PX4) into DIR")


def _summary(d, written: list[str]) -> str:
    from ..control import summary_table

    lines = [summary_table(d)]
    lines += [f"wrote {p}" for p in written]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from .._files import write_text
    from ..control import ParameterCovariance, changed, design_controller, read_params
    from ..control import write_ardupilot_params, write_px4_params
    from ..control.spec import DesignSpec
    from ._output import Progress, check_output, print_json, to_jsonable
    from ._records import load_start

    param_name = PARAM_FILE[args.target]
    check_output(args.output, "-o", directory=True, names=("design.json", param_name))
    progress = Progress(args.quiet or args.json)
    preset = load_start(args.model)
    model = preset.model()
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
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    result = d.to_dict()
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
    write_text(out / "design.json", json.dumps(to_jsonable(result), indent=1) + "\n")
    written.insert(0, str(out / "design.json"))
    if args.json:
        print_json(result)
    else:
        print(_summary(d, written))
    if not d.feasible:
        import sys

        worst = "; ".join(f"{k} short by {v:.3g}" for k, v in {**d.nominal_violations, **d.robust_violations}.items())
        print(f"design: the constraints are not met ({worst}); no parameter file written", file=sys.stderr)
        return 1
    return 0
