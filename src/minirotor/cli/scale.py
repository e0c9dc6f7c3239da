"""``minirotor scale NAME|FILE --factor N --law mach|froude|rotor-speed``: a design at another scale."""

from __future__ import annotations

import argparse

HELP = "predict a vehicle (and its model preset) at scale N by the Froude, Mach or rotor-speed law"

_VEHICLE_KEYS = ("weight", "radius", "rotor_speed", "chord", "blade_area")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("vehicle", help="shipped vehicle name (R-50, X-Cell, ...) or a vehicle TOML file")
    parser.add_argument("--factor", type=float, required=True, metavar="N",
                        help="scale factor N (R_model = R_prototype / N; N > 1 is smaller)")
    parser.add_argument("--law", choices=("froude", "mach", "rotor-speed"), default="mach",
                        help="scaling law (default mach); rotor-speed keeps the rotor speed unless "
                             "--rotor-speed-exponent is given")
    parser.add_argument("--rotor-speed-exponent", type=float, metavar="K",
                        help="with --law rotor-speed: a general law Omega_m = Omega_p N^K")
    parser.add_argument("--preset", metavar="NAME|FILE",
                        help="model preset to scale (default: the vehicle's own preset, if it names one); "
                             "'none' to skip the model")
    parser.add_argument("--characteristic", default="thrust_to_weight_max",
                        help="characteristic of the --plot design-space chart (default thrust_to_weight_max)")
    parser.add_argument("--plot", metavar="DIR", help="write the design-space chart (design_space.png) into DIR")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..scaling import CHARACTERISTICS, ScalingLaw, law, load_vehicle, scale_vehicle, vehicle_characteristics
    from ._output import print_json, table

    if args.rotor_speed_exponent is not None:
        if args.law != "rotor-speed":
            raise ValueError(f"--rotor-speed-exponent goes with --law rotor-speed, not --law {args.law}")
        lw = ScalingLaw.general(args.rotor_speed_exponent)
    else:
        lw = law(args.law)
    if args.characteristic not in CHARACTERISTICS:
        raise ValueError(f"unknown --characteristic {args.characteristic!r}; known: {', '.join(CHARACTERISTICS)}")
    proto = load_vehicle(args.vehicle)
    scaled = scale_vehicle(proto, lw, args.factor)
    c0 = vehicle_characteristics(proto, reference=None).as_dict()
    c1 = vehicle_characteristics(scaled, reference=None).as_dict()
    chars = [(k, CHARACTERISTICS[k], float(c0[k]), float(c1[k])) for k in CHARACTERISTICS
             if c0.get(k) is not None and c1.get(k) is not None]

    preset_name = proto.preset if args.preset is None else ("" if args.preset == "none" else args.preset)
    model = None
    if preset_name:
        from ..model import load_preset
        from ..scaling import scale_preset

        preset = load_preset(preset_name)
        sp, scaled_model = scale_preset(preset, lw, args.factor)
        model = {"preset": preset.name, "scaled": sp, "modes": scaled_model.modes(),
                 "prototype_modes": preset.model().modes()}

    figure = None
    if args.plot:
        from ..plotting.scaling import design_space_plot

        out = Path(args.plot)
        out.mkdir(parents=True, exist_ok=True)
        figure = out / "design_space.png"
        design_space_plot(proto, args.characteristic).savefig(figure, dpi=120)

    if args.json:
        payload = {
            "vehicle": proto.name, "law": lw.name, "rotor_speed_exponent": lw.rotor_speed_exponent,
            "factor": args.factor,
            "scaled_vehicle": {k: {"value": q.value, "unit": q.unit, "source": q.source}
                               for k, q in scaled.quantities.items()},
            "characteristics": {k: {"prototype": a, "scaled": b, "unit": lab[1]} for k, lab, a, b in chars},
            "figures": [str(figure)] if figure else [],
        }
        if model:
            sp = model["scaled"]
            payload["model"] = {
                "preset": model["preset"], "held": sp.held,
                "parameters": {k: {"prototype": sp.prototype[k].value, "scaled": sp.parameters[k].value,
                                   "unit": sp.parameters[k].unit, "exponent": sp.exponents[k]}
                               for k in sp.parameters.names},
                "modes": [{"eigenvalue": m.eigenvalue, "frequency_rad_s": m.frequency, "damping": m.damping}
                          for m in model["modes"]],
            }
        print_json(payload)
        return 0

    print(f"{proto.title} at N = {args.factor:g} by the {lw.title or lw.name} law "
          f"(rotor speed ~ N^{lw.rotor_speed_exponent:g}, Table 4)\n")
    print(table(["quantity", "prototype", "scaled", "unit"],
                [(k, proto[k], scaled[k], proto.quantities[k].unit) for k in _VEHICLE_KEYS if k in scaled.quantities]))
    print()
    print(table(["characteristic", "prototype", "scaled", "ratio", "unit"],
                [(lab[0], a, b, b / a if a else float("nan"), lab[1]) for _, lab, a, b in chars]))
    if model:
        sp = model["scaled"]
        print(f"\nModel preset {model['preset']} scaled (each derivative x N^e by its unit; "
              f"held at the hover trim value: {', '.join(sp.held) or 'none'})")
        print(table(["parameter", "unit", "e", "prototype", "scaled"],
                    [(k, sp.parameters[k].unit, f"{sp.exponents[k]:g}", sp.prototype[k].value, sp.parameters[k].value)
                     for k in sp.parameters.names]))
        print("\nModes of the scaled model")
        print(table(["eigenvalue [1/s]", "omega_n [rad/s]", "zeta", "dominant states"],
                    [(f"{m.eigenvalue:.4g}", m.frequency, m.damping, " ".join(m.dominant_states[:3]))
                     for m in model["modes"]]))
    if figure:
        print(f"\nwrote {figure}")
    return 0
