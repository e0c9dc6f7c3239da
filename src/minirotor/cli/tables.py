"""``minirotor tables``: seed Tables 4, 5, 6 and 7 computed by minirotor, beside the printed values."""

from __future__ import annotations

import argparse

HELP = "print seed Tables 4-7 as computed by minirotor, with the printed values and the difference"

_LABELS = {
    "scale_ratio": "N",
    "froude_number": "Froude",
    "tip_mach": "Mach",
    "thrust_to_weight_max": "T_max/W",
    "thrust_coefficient": "c_T",
    "disc_loading": "DL [N/m^2]",
    "induced_velocity": "v_i [m/s]",
    "inflow_ratio": "lambda_i",
    "tip_reynolds": "Re_tip",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--plot", metavar="DIR", help="also write Fig. 11 (fig11.png) into DIR")


def _rows(comparisons, notes):
    rows = []
    for c in comparisons:
        mark = ""
        if c.note:
            notes.append(f"[{len(notes) + 1}] {c.row} {_LABELS.get(c.quantity, c.quantity)}: {c.note}")
            mark = f"[{len(notes)}]"
        rows.append((c.row, _LABELS.get(c.quantity, c.quantity), c.computed, c.printed,
                     f"{100 * c.relative_difference:+.1f} %" if c.printed else f"{c.difference:+.3g}", mark))
    return rows


def _table7():
    """Table 7 from the identified R-50 and X-Cell presets (minirotor.qualities, Eqs. 13-16)."""
    from ..model import load_preset
    from ..qualities import compare_qualities, flying_qualities
    from ..scaling.tables import SEED_TABLE7, TABLE7_COLUMNS, Comparison

    cmp = compare_qualities(flying_qualities(load_preset("r50-hover")), flying_qualities(load_preset("xcell-hover")),
                            scale_factor=2.0, axis="roll")
    rows = []
    for r in cmp.rows:
        computed = (r.reference, r.model, r.reference_bare, r.model_bare, r.ratio, r.froude, r.mach)
        for column, a, b in zip(TABLE7_COLUMNS, computed, SEED_TABLE7[r.metric], strict=True):
            rows.append(Comparison(r.metric, column, float("nan") if a is None else float(a), b))  # None: absent
    return tuple(rows)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._files import save_figure
    from ..scaling import AIR_DENSITY, DYNAMIC_VISCOSITY, GRAVITY, SPEED_OF_SOUND, table4, table5, table6
    from ._output import check_output, print_json, table

    check_output(args.plot, "--plot", directory=True, names=("fig11.png",))

    tables = {"table4": table4(), "table5": table5(), "table6": table6()}
    table7 = _table7()
    constants = {"air_density_kg_m3": AIR_DENSITY, "gravity_m_s2": GRAVITY, "speed_of_sound_m_s": SPEED_OF_SOUND,
                 "dynamic_viscosity_Pa_s": DYNAMIC_VISCOSITY}
    figure = None
    if args.plot:
        from ..plotting.scaling import fig11_plot

        out = Path(args.plot)
        from .._files import make_directory

        make_directory(out)
        figure = out / "fig11.png"
        save_figure(fig11_plot(), figure, dpi=120)
    if args.json:
        print_json({
            "constants": constants,
            **{name: [{"row": c.row, "quantity": c.quantity, "computed": c.computed, "printed": c.printed,
                       "difference": c.difference, "note": c.note} for c in rows] for name, rows in tables.items()},
            "table7": [
                {"row": c.row, "quantity": c.quantity, "computed": c.computed, "printed": c.printed,
                 "difference": c.difference} for c in table7],
            "figures": [str(figure)] if figure else [],
        })
        return 0
    print("Table 4  Froude and Mach scaling rules: exponent e in X_m = X_p N^e")
    print(table(["quantity", "law", "minirotor", "seed", "difference"],
                [(c.row, c.quantity, f"{c.computed:g}", f"{c.printed:g}", f"{c.difference:+g}")
                 for c in tables["table4"]]))
    notes: list[str] = []
    header = ["vehicle", "quantity", "minirotor", "seed", "difference", "note"]
    from ..scaling.vehicles import load_vehicle, vehicle_names

    print("\nVehicles (seed Table 5 lists the model helicopters at their nominal and instrumented weights):")
    for name in vehicle_names():
        v = load_vehicle(name)
        print(f"  {v.name:<11s} {v.title}, W = {v.weight:g} N")
    print("\nTable 5  computed characteristics (N against the R-50)")
    print(table(header, _rows(tables["table5"], notes)))
    print("\nTable 6  rotor aerodynamic parameters near hover")
    print(table(header, _rows(tables["table6"], notes)))
    print()
    print("\n".join(notes))
    print(f"\nrho {AIR_DENSITY} kg/m^3, g {GRAVITY} m/s^2, speed of sound {SPEED_OF_SOUND} m/s (recovered from "
          f"Table 5's Mach column), mu {DYNAMIC_VISCOSITY} Pa s.  Inputs: seed Table 5; blade data as labelled "
          "in the vehicle files (minirotor.scaling.vehicles).")
    print("\nTable 7  roll flying qualities, X-Cell vs R-50 (presets r50-hover, xcell-hover), N = 2; "
          "w/ = with the stabilizer bar")
    print(table(["metric", "column", "minirotor", "seed", "difference"],
                [(c.row, c.quantity, c.computed, c.printed, f"{100 * c.relative_difference:+.1f} %")
                 for c in table7]))
    if figure:
        print(f"wrote {figure}")
    return 0
