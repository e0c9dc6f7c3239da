"""``minirotor scale NAME|FILE --factor N --law mach|froude|rotor-speed``: a design at another scale."""

from __future__ import annotations

import argparse

from ..errors import ArgumentError

HELP = "predict a vehicle (and its model preset) at scale N by the Froude, Mach or rotor-speed law"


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
    parser.add_argument("-o", "--output", metavar="model.toml",
                        help="write the scaled model as a preset TOML file (usable by model, qualities, report, "
                             "simulate); the prototype's lab data are left out: they do not scale with the model")


def _qualities(scaled):
    """Roll flying qualities of prototype and scaled model (Table 3, Eqs. 13-16)."""
    from ..model import LinearModel
    from ..qualities import flying_qualities

    sp, structure = scaled.parameters, scaled.preset.structure  # the model's own structure, not Fig. 4's names
    proto, model = (flying_qualities(LinearModel.from_parameters(structure, ps))
                    for ps in (sp.prototype, sp.parameters))
    rows = []
    for stab in (True, False):
        column = "roll" if stab else "roll_bare"
        a, b = getattr(proto, column), getattr(model, column)  # None: absent, the reason in the row
        for key in ("damping", "control_sensitivity", "rate_sensitivity", "time_constant"):
            row = {"metric": key, "stabilizer": stab, "prototype": None if a is None else a.metric(key),
                   "scaled": None if b is None else b.metric(key)}
            row["absent"] = _absent(proto, a, column, key) or _absent(model, b, column, key)
            rows.append(row)
    return rows


def _absent(fq, q, column: str, key: str) -> str | None:
    """Why a flying-quality value is absent (no roll axis, no bar, an unstable mode), or None."""
    return fq.missing.get("roll") or fq.absent.get(column) or (None if q is None else q.absent.get(key))


def _scaled_preset(s, lw, factor: float):
    """The scaled model as a Preset: the prototype's structure with the scaled parameter set."""
    from ..model import Preset

    proto = s.preset
    name = f"{proto.name}-{lw.name}-x{factor:g}"
    notes = (f"{proto.title} scaled by N = {factor:g} with the {lw.name} law "
             f"(rotor speed x N^{lw.rotor_speed_exponent:g}), "
             "written by minirotor scale: each derivative is multiplied by N^e by its unit (seed Table 4). "
             "The prototype's physical (lab) data are left out: they do not scale with the model.")
    return Preset(name, f"{proto.title}, {lw.name}-scaled N = {factor:g}", proto.structure, s.parameters.parameters,
                  {}, notes)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._files import save_figure
    from ..scaling import CHARACTERISTICS, ScalingLaw, law, predict_at_scale
    from ._output import check_output, print_json, table

    check_output(args.output, "-o")
    check_output(args.plot, "--plot", directory=True, names=("design_space.png",))
    if args.output is not None and not args.output.lower().endswith(".toml"):
        raise ArgumentError(f"-o {args.output!r}: the scaled model is a preset TOML file; expected a .toml name")

    if args.rotor_speed_exponent is not None:
        if args.law != "rotor-speed":
            raise ArgumentError(f"--rotor-speed-exponent goes with --law rotor-speed, not --law {args.law}")
        lw = ScalingLaw.general(args.rotor_speed_exponent)
    else:
        lw = law(args.law)
    if args.characteristic not in CHARACTERISTICS:
        raise ArgumentError(f"unknown --characteristic {args.characteristic!r}; known: {', '.join(CHARACTERISTICS)}")
    preset = "auto" if args.preset is None else (None if args.preset == "none" else args.preset)
    try:
        s = predict_at_scale(args.vehicle, lw, args.factor, preset=preset)
    except OverflowError:
        given = f"--factor {args.factor:g}" + (f" with --rotor-speed-exponent {args.rotor_speed_exponent:g}"
                                               if args.rotor_speed_exponent is not None else "")
        raise ArgumentError(f"{given}: a scaled quantity overflows the floating-point range; expected a factor "
                         "(and exponent) that keeps N^k finite") from None
    if args.output is not None and s.parameters is None:
        raise ArgumentError(f"-o {args.output!r} writes the scaled model, but no model preset was scaled "
                            f"(vehicle {s.prototype.name!r} names none, or --preset none); give --preset NAME|FILE")
    fq = _qualities(s) if s.parameters is not None else None
    written = _scaled_preset(s, lw, args.factor).write(args.output) if args.output is not None else None
    modes = s.model().modes() if s.parameters is not None else ()

    figure = None
    if args.plot:
        from ..plotting.scaling import design_space_plot

        out = Path(args.plot)
        from .._files import make_directory

        make_directory(out)
        figure = out / "design_space.png"
        save_figure(design_space_plot(s.prototype, args.characteristic), figure, dpi=120)

    if args.json:
        c0, c1 = s.prototype_characteristics.to_dict(), s.characteristics.to_dict()
        payload = {
            "vehicle": s.prototype.name, "law": lw.name, "rotor_speed_exponent": lw.rotor_speed_exponent,
            "factor": s.scale,
            "scaled_vehicle": {k: {"value": q.value, "unit": q.unit, "source": q.source}
                               for k, q in s.vehicle.quantities.items()},
            "characteristics": {k: {"prototype": c0[k], "scaled": c1[k], "unit": CHARACTERISTICS[k][1]}
                                for k in CHARACTERISTICS if c0[k] is not None and c1[k] is not None},
            "figures": [str(figure)] if figure else [],
            "model_file": str(written) if written else None,
        }
        if s.parameters is not None:
            sp = s.parameters
            payload["model"] = {
                "preset": None if s.preset is None else s.preset.name, "held": sp.held,
                "parameters": {k: {"prototype": sp.prototype[k].value, "scaled": sp.parameters[k].value,
                                   "unit": sp.parameters[k].unit, "exponent": sp.exponents[k]}
                               for k in sp.parameters.names},
                "modes": [{"eigenvalue": m.eigenvalue, "frequency_rad_s": m.frequency, "damping": m.damping,
                           "integrator": m.is_integrator} for m in modes],
                "flying_qualities": fq,
            }
        print_json(payload)
        return 0

    print(s.summary())
    if modes:
        print("\nModes of the scaled model")
        print(table(["eigenvalue [1/s]", "omega_n [rad/s]", "zeta", "dominant states"],
                    [(f"{m.eigenvalue:.4g}", m.frequency, "integrator" if m.is_integrator else m.damping,
                      " ".join(m.dominant_states[:3]))
                     for m in modes]))
    if fq:
        print("\nRoll flying qualities (Table 3, Eqs. 13-16)")
        print(table(["metric", "stabilizer bar", "prototype", "scaled", "ratio"],
                    [(r["metric"], "with" if r["stabilizer"] else "without",
                      *(("absent",) * 3 if r["absent"]
                        else (r["prototype"], r["scaled"], r["scaled"] / r["prototype"])))
                     for r in fq]))
        for reason in dict.fromkeys(r["absent"] for r in fq if r["absent"]):
            print(f"  absent: {reason}")
    if figure:
        print(f"\nwrote {figure}")
    if written:
        print(f"\nwrote the scaled model {written}")
    return 0
