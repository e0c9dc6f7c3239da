"""``minirotor frequency FLIGHT.csv...``: composite, conditioned frequency responses with coherence."""

from __future__ import annotations

import argparse

HELP = "estimate frequency responses (FRESPID, MISOSA, COMPOSITE) with coherence from flight records"

INPUT_NAMES = ("lat", "lon", "ped", "col")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("records", nargs="+", help="flight records (canonical CSV or Parquet), e.g. the sweeps")
    parser.add_argument("--inputs", nargs="+", help="input signals (default: the canonical inputs present)")
    parser.add_argument("--outputs", nargs="+", help="output signals (default: every other signal)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("MIN", "MAX"), default=(0.3, 40.0),
                        help="frequency band [rad/s] (default 0.3 40)")
    parser.add_argument("--n-omega", type=int, default=200, help="log-spaced frequencies (default 200)")
    parser.add_argument("--windows", nargs="+", type=float, metavar="T",
                        help="window lengths [s] (default: five chosen from the records and band)")
    parser.add_argument("--conditioning", choices=("miso", "siso"), default="miso",
                        help="condition on all inputs (miso, default) or ordinary single-input spectra")
    parser.add_argument("--mapping", help="TOML column/unit mapping for non-canonical CSV files")
    parser.add_argument("-o", "--output", required=True, help="responses CSV to write")
    parser.add_argument("--plot", metavar="DIR", help="write one Bode PNG (with coherence) per pair into DIR")
    parser.add_argument("--model", help="overlay this preset (name or TOML file) on the Bode plots")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from ..flight.io import read_record
    from ..ident.frespid import estimate_frequency_responses
    from ._output import Progress, print_json, table

    progress = Progress(args.quiet or args.json)
    records = [read_record(p, mapping=args.mapping) for p in args.records]
    present = set.intersection(*(set(r.names) for r in records))
    inputs = args.inputs or [n for n in INPUT_NAMES if n in present]
    if not inputs:
        raise ValueError(f"no canonical input ({', '.join(INPUT_NAMES)}) in the records; name them with --inputs")
    outputs = args.outputs or [n for n in records[0].names if n in present and n not in inputs]
    progress(f"{len(records)} records, {sum(r.duration for r in records):.1f} s; inputs {inputs}, outputs {outputs}")
    fr = estimate_frequency_responses(records, inputs, outputs, band=tuple(args.band), n_omega=args.n_omega,
                                      windows=args.windows, conditioning=args.conditioning)
    path = fr.to_csv(args.output)
    progress(f"windows {', '.join(f'{w:.3g}' for w in fr.provenance['windows'])} s; wrote {path}")
    rows = []
    for j, o in enumerate(fr.outputs):
        for i, name in enumerate(fr.inputs):
            g2 = fr.coherence[j, i]
            good = g2 >= 0.6
            lo, hi = (float(fr.omega[good][0]), float(fr.omega[good][-1])) if good.any() else (np.nan, np.nan)
            rows.append({"output": o, "input": name, "max_coherence": float(g2.max()),
                         "fraction_coherent": float(good.mean()), "coherent_from_rad_s": lo, "coherent_to_rad_s": hi})
    plots = []
    if args.plot:
        from ..plotting.bode import bode_plot

        folder = Path(args.plot)
        folder.mkdir(parents=True, exist_ok=True)
        units = records[0].units
        overlay = None
        if args.model:
            from ..model import load_preset

            overlay = load_preset(args.model).model()
        for o in fr.outputs:
            for name in fr.inputs:
                has_pair = overlay is not None and o in overlay.outputs and name in overlay.inputs
                fig = bode_plot(fr, o, name, units=(units[o], units[name]), model=overlay if has_pair else None)
                png = folder / f"bode_{o}_{name}.png"
                fig.savefig(png, dpi=110)
                plots.append(str(png))
        progress(f"wrote {len(plots)} Bode plots into {folder}")
    if args.json:
        print_json({"responses": str(path), "method": fr.method, "windows_s": fr.provenance["windows"],
                    "counts": fr.provenance["counts"], "band_rad_s": list(args.band), "pairs": rows, "plots": plots})
        return 0
    if not args.quiet:
        print(table(["output", "input", "max γ²", "γ²≥0.6", "from [rad/s]", "to [rad/s]"],
                    [(r["output"], r["input"], r["max_coherence"], f"{100 * r['fraction_coherent']:.0f} %",
                      r["coherent_from_rad_s"], r["coherent_to_rad_s"]) for r in rows], floatfmt=".3g"))
    return 0
