"""``minirotor verify``: time-domain check of a model on dissimilar manoeuvres (VERIFY)."""

from __future__ import annotations

import argparse

from ..errors import ArgumentError

MIN_SAMPLES = 20
MIN_DURATION_S = 2.0
"""Shortest record verify compares: a J_rms of a few samples would pass any model (docs/bad-inputs.md)."""

HELP = "check a model in the time domain against flight records or logs (J_rms, Theil inequality)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``verify``."""
    parser.add_argument("model", metavar="MODEL", help="a preset name or a model TOML file (e.g. from identify)")
    from ._records import RECORDS_HELP, add_log_arguments

    parser.add_argument("records", nargs="+", metavar="FLIGHT",
                        help=f"manoeuvres not used in the fit: {RECORDS_HELP}; records without all the model's "
                             "inputs are left out (named)")
    add_log_arguments(parser, units=True, window=True)
    parser.add_argument("--outputs", nargs="+", default=None, metavar="NAME", help="outputs to compare")
    parser.add_argument("--no-bias", action="store_true", help="do not estimate output biases")
    parser.add_argument("--no-shift", action="store_true", help="do not estimate input reference shifts")
    parser.add_argument("--plot", metavar="DIR", default=None, help="write one PNG per record into DIR")


def run(args: argparse.Namespace) -> int:
    """Simulate the model with each record's inputs and report J_rms and TIC."""
    from pathlib import Path

    from .._files import safe_name, save_figure
    from ..flight.readers import select_records
    from ..ident.verify import EXCITATION_MIN, J_RMS_MAX, TIC_MAX, verify
    from ._output import Progress, check_output, print_json, table
    from ._records import load_start, read_windowed_records, record_label

    check_output(args.plot, "--plot", directory=True)
    progress = Progress(args.quiet)
    model = load_start(args.model).model()
    pairs, several = read_windowed_records(args, progress)
    kept = select_records([r for _, r in pairs], model.inputs, args.outputs or (), source=", ".join(args.records))
    wanted = (*model.inputs, *(args.outputs or ()))
    if args.plot:  # every PNG name is known now: refuse an existing one before the first simulation
        stems = [f"{Path(p).stem}_{r.name}" if several else Path(p).stem for p, r in pairs if any(r is k for k in kept)]
        check_output(args.plot, "--plot", directory=True, names=[f"{safe_name(s)}.png" for s in stems])
    labels, results = [], []
    for path, rec in pairs:
        label = record_label(path, rec, several)
        if not any(rec is k for k in kept):
            progress(f"left out {label}: it lacks {[n for n in wanted if n not in rec.signals]}")
            continue
        if len(rec) < MIN_SAMPLES or rec.duration < MIN_DURATION_S:
            raise ArgumentError(f"record {label} has {len(rec)} samples over {rec.duration:.3g} s; verify needs "
                                f"at least {MIN_SAMPLES} samples and {MIN_DURATION_S:g} s (a manoeuvre and its "
                                "response)")
        progress(f"simulating {label} ({rec.duration:.3g} s)")
        res = verify(model, rec, outputs=args.outputs, estimate_bias=not args.no_bias,
                     estimate_shift=not args.no_shift)
        results.append(res)
        labels.append(label)
        if args.plot:
            from ..plotting.fit import verification_plot

            folder = Path(args.plot)
            from .._files import make_directory

            make_directory(folder)
            fig = verification_plot(res)
            stem = f"{Path(path).stem}_{rec.name}" if several else Path(path).stem
            save_figure(fig, folder / f"{safe_name(stem)}.png", dpi=110)
    if args.json:
        print_json({"records": [r.to_dict() for r in results], "j_rms_max": J_RMS_MAX, "tic_max": TIC_MAX})
        return 0
    rows = [(label, r.j_rms, r.largest_excited_tic,
             ", ".join(f"{o} {t:.3f}" + ("" if e else "*")
                       for o, t, e in zip(r.outputs, r.tic, r.excited_flags, strict=True)))
            for label, r in zip(labels, results, strict=True)]
    print(table(("record", "J_rms", "max TIC (excited)", "TIC per output"), rows, floatfmt=".3g"))
    print(f"guidelines: J_rms <= 1-{J_RMS_MAX:g} (unit weights per deg, deg/s, ft/s, ft/s^2, the book's units), "
          f"TIC <= 0.25-{TIC_MAX:g}")
    if any(not all(r.excited_flags) for r in results):
        print(f"* not excited: the manoeuvre moves the output less than {EXCITATION_MIN:g} of its most-moved one; "
              "its TIC measures the fitted nuisance shifts, not the model, and is left out of the verdict")
    for r in results:
        print()
        print(r.summary())
    return 0
