"""``minirotor agility NAME|FILE --speed 5``: bank angle, turn radius and acceleration (Eqs. 28, 30)."""

from __future__ import annotations

import argparse

from ..errors import ArgumentError

HELP = "manoeuvre limits of a vehicle: maximum bank, minimum turn radius, 180-deg turn space, acceleration"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("vehicle", help="shipped vehicle name (CMU R-50, MIT X-Cell, ...) or a vehicle TOML file")
    parser.add_argument("--speed", type=float, nargs="+", default=[5.0], metavar="V",
                        help="flight speeds [m/s] (default 5)")
    parser.add_argument("--thrust-to-weight", type=float, metavar="L",
                        help="use this (T/W)_max instead of the vehicle's (a_z,max / g, or Eq. 27)")
    parser.add_argument("--plot", metavar="DIR", help="write turn radius against speed (turn_radius.png) into DIR")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from .. import units
    from .._files import save_figure
    from ..scaling import (
        FROUDE,
        GRAVITY,
        MACH,
        agility,
        load_vehicle,
        manoeuvre_scaling,
        thrust_to_weight_from_heave,
        vehicle_characteristics,
    )
    from ._output import check_output, print_json, table

    check_output(args.plot, "--plot", directory=True, names=("turn_radius.png",))

    v = load_vehicle(args.vehicle)
    if args.thrust_to_weight is not None:
        lbar, source = args.thrust_to_weight, "given on the command line"
    elif v.get("heave_acceleration_max") is not None:
        lbar = float(thrust_to_weight_from_heave(v["heave_acceleration_max"], gravity=GRAVITY))
        source = f"a_z,max / g = {v['heave_acceleration_max']:g} / {GRAVITY:g} (Eq. 28)"
    else:
        tw = vehicle_characteristics(v, reference=None).thrust_to_weight_max
        if tw is None:
            raise ArgumentError(f"vehicle {v.name!r} gives neither heave_acceleration_max nor blade_area and "
                             "blade_loading_max; pass --thrust-to-weight")
        lbar, source = float(tw), "T_max / W from the blade loading limit (Eq. 27)"
    if lbar == 1.0:  # no thrust left to bank with: every turn radius is infinite (below 1: cannot hover)
        blame = f"--thrust-to-weight {lbar:g}" if args.thrust_to_weight is not None else (
            f"vehicle {v.name!r}: T_max / W = {lbar:g} ({source})")
        raise ArgumentError(f"{blame}: a vehicle with a thrust-to-weight ratio of exactly 1 can hover but not bank "
                            "in a level turn (phi_max = arccos(1 / L) = 0), so it cannot turn; expected a ratio "
                            "above 1")
    with np.errstate(over="ignore"):
        a = agility(lbar, np.asarray(args.speed, dtype=float), gravity=GRAVITY)
    overflow = [s for s, r in zip(args.speed, np.atleast_1d(a.turn_radius), strict=True) if not np.isfinite(r)]
    if overflow:
        raise ArgumentError(f"--speed {overflow}: the turn radius overflows the floating-point range; expected "
                         "speeds of a flying vehicle (m/s)")
    laws = [manoeuvre_scaling(lw) for lw in (FROUDE, MACH)]
    figure = None
    if args.plot:
        from ..plotting.scaling import turn_radius_plot

        out = Path(args.plot)
        from .._files import make_directory

        make_directory(out)
        figure = out / "turn_radius.png"
        save_figure(turn_radius_plot({v.name: lbar}, gravity=GRAVITY), figure, dpi=120)
    if args.json:
        print_json({
            "vehicle": v.name, "thrust_to_weight": lbar, "thrust_to_weight_source": source,
            "bank_angle_deg": float(units.deg(a.bank_angle)), "acceleration_m_s2": a.acceleration,
            "acceleration_g": a.acceleration_g,
            "speeds": [{"speed_m_s": s, "turn_radius_m": r, "turn_space_m": d, "turn_time_s": t}
                       for s, r, d, t in zip(a.speed, a.turn_radius, a.turn_space, a.turn_time, strict=True)],
            "scaling_exponents": {m.law.name: {"acceleration": m.acceleration,
                                               "time_to_velocity_change": m.time_to_velocity_change,
                                               "time_to_displacement": m.time_to_displacement,
                                               "angular_acceleration": m.angular_acceleration,
                                               "time_to_attitude_change": m.time_to_attitude_change}
                                  for m in laws},
            "figures": [str(figure)] if figure else [],
        })
        return 0
    print(f"{v.title}: (T/W)_max = {lbar:.3g} ({source})")
    print(f"maximum bank angle {float(units.deg(a.bank_angle)):.1f} deg, maximum level acceleration "
          f"{a.acceleration_g:.3g} g ({a.acceleration:.3g} m/s^2)\n")
    print(table(["speed [m/s]", "rho_min [m]", "180-deg turn space [m]", "180-deg turn time [s]"],
                zip(a.speed, a.turn_radius, a.turn_space, a.turn_time, strict=True)))
    print("\nScale laws (exponent of N; seed, Maneuvering and Flight Operations)")
    print(table(["law", "acceleration", "t(dv)", "t(displacement)", "angular accel.", "t(attitude)"],
                [(m.law.title, f"{m.acceleration:g}", f"{m.time_to_velocity_change:g}",
                  f"{m.time_to_displacement:g}", f"{m.angular_acceleration:g}", f"{m.time_to_attitude_change:g}")
                 for m in laws]))
    if figure:
        print(f"\nwrote {figure}")
    return 0
