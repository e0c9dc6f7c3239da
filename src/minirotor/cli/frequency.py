"""``minirotor frequency FLIGHT...``: composite, conditioned frequency responses with coherence."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError
from ._records import add_log_arguments

GRID_COLUMNS = 4
"""Pairs per row of a ``--plot-grid`` figure."""

HELP = "estimate frequency responses (FRESPID, MISOSA, COMPOSITE) with coherence from flight records or logs"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ._records import RECORDS_HELP

    parser.add_argument("records", nargs="+", metavar="FLIGHT", help=f"{RECORDS_HELP}, e.g. the sweeps")
    parser.add_argument("--inputs", nargs="+",
                        help="input signals (default: the canonical inputs lat lon ped col of the first record "
                             "holding any); records without all inputs and outputs are left out (named)")
    parser.add_argument("--outputs", nargs="+",
                        help="output signals (default: every other signal of the kept records but a SystemID "
                             "test's injected chirp)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("MIN", "MAX"), default=(0.3, 40.0),
                        help="frequency band [rad/s] (default 0.3 40)")
    parser.add_argument("--n-omega", type=int, default=200, help="log-spaced frequencies (default 200)")
    parser.add_argument("--windows", nargs="+", type=float, metavar="T",
                        help="window lengths [s] (default: five chosen from the records and band)")
    parser.add_argument("--conditioning", choices=("miso", "siso"), default="miso",
                        help="condition on all inputs (miso, default) or ordinary single-input spectra")
    add_log_arguments(parser, units=True, window=True)
    parser.add_argument("-o", "--output", required=True, help="responses CSV to write")
    parser.add_argument("--plot", metavar="DIR",
                        help="write one Bode PNG (with coherence) per pair with coherent data (γ² ≥ 0.6 somewhere) "
                             "into DIR")
    parser.add_argument("--plot-all", action="store_true",
                        help="with --plot, also plot the pairs whose coherence never reaches 0.6")
    parser.add_argument("--plot-grid", action="store_true",
                        help="with --plot, one grid figure per input (bode_INPUT.png, a column per plotted output) "
                             "instead of one PNG per pair")
    parser.add_argument("--model", help="overlay this preset (name or TOML file) on the Bode plots")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from .._files import safe_name, save_figure
    from ..flight.readers import default_inputs, select_records
    from ..ident.cost import COHERENCE_MIN
    from ..ident.frespid import estimate_frequency_responses
    from ._output import Progress, check_output, print_json, table
    from ._records import read_windowed_records, record_label

    if (args.plot_all or args.plot_grid) and not args.plot:
        option = "--plot-all" if args.plot_all else "--plot-grid"
        raise ArgumentError(f"{option} chooses what --plot DIR draws; give --plot DIR")
    if args.model and not args.plot:
        raise ArgumentError(f"--model {args.model!r} is overlaid on the Bode plots; give --plot DIR")
    check_output(args.output, "-o")
    check_output(args.plot, "--plot", directory=True)
    overlay = None
    if args.model:
        from ._records import load_start

        overlay = load_start(args.model).model()
    progress = Progress(args.quiet or args.json)
    pairs, several = read_windowed_records(args, progress)
    every = [r for _, r in pairs]
    source = ", ".join(args.records)
    inputs = list(args.inputs or default_inputs(every, source=source))
    records = select_records(every, inputs, args.outputs or (), source=source)
    left_out = [record_label(p, r, several) for p, r in pairs if not any(r is k for k in records)]
    if left_out:
        progress(f"left out {', '.join(left_out)}: without all of {inputs + list(args.outputs or [])}")
    present = set.intersection(*(set(r.names) for r in records))
    # a SystemID test's chirp is the injected excitation, not a response
    outputs = args.outputs or [n for n in records[0].names if n in present and n not in inputs and n != "chirp"]
    if not outputs:
        raise ArgumentError(f"no output signal beside the inputs {inputs} in {source}; name them with --outputs")
    progress(f"{len(records)} records, {sum(r.duration for r in records):.1f} s; inputs {inputs}, outputs {outputs}")
    if args.plot:  # the PNG names a run can write are known now: refuse an existing one before the estimate
        names = ([f"bode_{safe_name(i)}.png" for i in inputs] if args.plot_grid else
                 [f"bode_{safe_name(o)}_{safe_name(i)}.png" for o in outputs for i in inputs])
        check_output(args.plot, "--plot", directory=True, names=names)
    from ..flight.resample import check_array_size

    # the spectral matrices: n_omega x (inputs + outputs)^2 complex values per window
    check_array_size((args.n_omega, (len(inputs) + len(outputs)) ** 2, 2), f"spectra at {args.n_omega} frequencies",
                     f"--n-omega {args.n_omega}")
    fr = estimate_frequency_responses(records, inputs, outputs, band=tuple(args.band), n_omega=args.n_omega,
                                      windows=args.windows, conditioning=args.conditioning)
    path = fr.to_csv(args.output, units=records[0].units)
    progress(f"windows {', '.join(f'{w:.3g}' for w in fr.provenance['windows'])} s; wrote {path}")
    rows: list[dict[str, Any]] = []  # JSON rows
    for j, o in enumerate(fr.outputs):
        for i, name in enumerate(fr.inputs):
            g2 = fr.coherence[j, i]
            good = g2 >= COHERENCE_MIN
            lo, hi = (float(fr.omega[good][0]), float(fr.omega[good][-1])) if good.any() else (np.nan, np.nan)
            assert fr.biased is not None  # FrequencyResponse.__post_init__ fills all-False flags when none given
            flagged = fr.biased[j, i]
            rows.append({"output": o, "input": name, "max_coherence": float(g2.max()),
                         "fraction_coherent": float(good.mean()), "coherent_from_rad_s": lo, "coherent_to_rad_s": hi,
                         "biased_points": int(flagged.sum()), "biased_coherent_points": int((flagged & good).sum())})
    plots = []
    if args.plot:
        from ..plotting.bode import bode_plot

        folder = Path(args.plot)
        from .._files import make_directory

        make_directory(folder)
        units = records[0].units
        chosen = [(r["output"], r["input"]) for r in rows if args.plot_all or r["fraction_coherent"] > 0]
        skipped = len(rows) - len(chosen)
        if skipped:
            progress(f"plotting {len(chosen)} of {len(rows)} pairs: {skipped} never reach γ² = 0.6 "
                     "(--plot-all draws them too)")
        if args.plot_grid:
            from matplotlib.figure import Figure

            by_input = {name: [o for o, i in chosen if i == name] for name in fr.inputs}
            by_input = {name: outs for name, outs in by_input.items() if outs}
            for k, (name, outs) in enumerate(by_input.items(), 1):
                ncol = min(GRID_COLUMNS, len(outs))
                blocks = -(-len(outs) // ncol)  # rows of pairs, each 3 axes high
                fig = Figure(figsize=(3.6 * ncol, 5.2 * blocks))
                grid = fig.subplots(3 * blocks, ncol, squeeze=False,
                                    gridspec_kw={"height_ratios": [3, 3, 1.4] * blocks})
                for c, o in enumerate(outs):
                    b, col = divmod(c, ncol)
                    has_pair = overlay is not None and o in overlay.outputs and name in overlay.inputs
                    bode_plot(fr, o, name, units=(units[o], units[name]), ax=list(grid[3 * b:3 * b + 3, col]),
                              model=overlay if has_pair else None, title=f"{o} / {name}")
                for c in range(len(outs), blocks * ncol):  # empty cells of the last row
                    b, col = divmod(c, ncol)
                    for a in grid[3 * b:3 * b + 3, col]:
                        a.set_visible(False)
                fig.suptitle(f"responses to {name}: magnitude, phase, coherence γ²")
                fig.tight_layout()
                png = folder / f"bode_{safe_name(name)}.png"
                save_figure(fig, png, dpi=90)
                plots.append(str(png))
                progress(f"[{k}/{len(by_input)}] wrote {png}")
        for k, (o, name) in enumerate([] if args.plot_grid else chosen, 1):
            has_pair = overlay is not None and o in overlay.outputs and name in overlay.inputs
            fig = bode_plot(fr, o, name, units=(units[o], units[name]), model=overlay if has_pair else None)
            png = folder / f"bode_{safe_name(o)}_{safe_name(name)}.png"
            save_figure(fig, png, dpi=110)
            plots.append(str(png))
            progress(f"[{k}/{len(chosen)}] wrote {png}")
        progress(f"wrote {len(plots)} Bode plots into {folder}")
    if args.json:
        print_json({"responses": str(path), "method": fr.method, "windows_s": fr.provenance["windows"],
                    "counts": fr.provenance["counts"],
                    "leakage_orders": fr.provenance["leakage_orders"], "band_rad_s": list(args.band), "pairs": rows,
                    "plots": plots,
                    "records": [r.name for r in records], "left_out": left_out})
        return 0
    if not args.quiet:
        print(table(["output", "input", "max γ²", f"γ²≥{COHERENCE_MIN:g}", "from [rad/s]", "to [rad/s]",
                     f"biased (γ²≥{COHERENCE_MIN:g})"],
                    [(r["output"], r["input"], r["max_coherence"], f"{100 * r['fraction_coherent']:.0f} %",
                      r["coherent_from_rad_s"], r["coherent_to_rad_s"],
                      f"{r['biased_points']} ({r['biased_coherent_points']})") for r in rows], floatfmt=".3g"))
    return 0
