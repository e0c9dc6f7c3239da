"""``minirotor qualities NAME|FILE``: angular flying qualities (Tables 3 and 7), bandwidths, Figs. 8-9."""

from __future__ import annotations

import argparse

from ..errors import ArgumentError

HELP = ("angular flying qualities (seed Table 3/7) from the model's matrices, ADS-33 bandwidth, and the "
        "unstable modes named")

_PAIRS = (("p", "lat"), ("q", "lon"))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--compare", metavar="NAME|FILE",
                        help="a second (smaller) vehicle: Table 7 layout with Froude and Mach ratios")
    parser.add_argument("--scale-factor", type=float, metavar="N",
                        help="N = R_model/R_compare for --compare (default: from the rotor radii R)")
    parser.add_argument("--axis", choices=("roll", "pitch"), default="roll",
                        help="axis of the --compare table (the seed's Table 7 is roll)")
    parser.add_argument("--plot", metavar="DIR",
                        help="write PNGs into DIR: full vs quasi-steady Bode (Figs. 8-9) and rate "
                             "responses with their markers (Figs. 5-6)")


BANDWIDTH_NOTE = (
    "ADS-33 bandwidth of the attitude response (rate/s), rate response type: the smaller of BW phase (phase "
    "-135 deg, 45 deg margin) and BW gain (gain 6 dB above the gain at omega_180); 'gain' means the 6 dB "
    "margin is reached first. A small model change can move the limit from one to the other, so the "
    "bandwidth can jump while both frequencies change smoothly (docs/method.md §7). |H| at 1 rad/s is the "
    "marker of the seed's Figs. 5-6, not the rate sensitivity above (Table 3, Eq. 15: the steady state).")


def _frequency_rows(metrics) -> list[tuple]:
    import math

    def cell(x: float) -> object:
        return x if math.isfinite(x) else "n/a"  # not defined: the notes under the table say why

    rows = []
    for m in metrics:
        bw = m.ads33
        rows.append((f"{m.output}/{m.input}", *(cell(x) for x in (m.gain_at_1rad_s, m.phase_bandwidth, bw.omega_180,
                     bw.omega_bw_phase, bw.omega_bw_gain, bw.omega_bw)), bw.limited_by, cell(bw.phase_delay)))
    return rows


def _scale_factor(reference, model, given: float | None) -> float:
    if given is not None:
        return given
    try:
        return reference.physical["R"].value / model.physical["R"].value
    except KeyError:
        raise ArgumentError(
            f"the rotor radius R is missing from the physical data of {reference.name!r} or {model.name!r}; "
            "give --scale-factor N"
        ) from None


def _common_pairs(results: list) -> list[tuple[str, str]]:
    """The (output, input) pairs both compared vehicles have, in the first vehicle's order."""
    (_, _, _, fa), (_, _, _, fb) = results
    second = {(n.output, n.input) for n in fb}
    return [(m.output, m.input) for m in fa if (m.output, m.input) in second]


def _compared_name(a: str, b: str, pair: tuple[str, str]) -> str:
    from .._files import safe_name

    return safe_name(f"{a}-vs-{b}-{pair[0]}-{pair[1]}") + ".png"


def _plot_names(results: list, common: list[tuple[str, str]]) -> list[str]:
    """The file names ``--plot DIR`` receives, in the order they are written."""
    from .._files import safe_name

    kinds = ("quasi-steady",) if len(results) > 1 else ("quasi-steady", "rate-responses")
    names = [f"{safe_name(preset.name)}-{kind}.png" for preset, *_ in results for kind in kinds]
    if len(results) > 1:
        names += [_compared_name(results[0][0].name, results[1][0].name, pair) for pair in common]
    return names


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._files import safe_name, save_figure
    from ..qualities import compare_qualities, flying_qualities, frequency_metrics
    from ._output import Progress, check_output, print_json, table
    from ._records import load_start

    if args.scale_factor is not None and not args.compare:
        raise ArgumentError(f"--scale-factor {args.scale_factor:g} sets N for --compare; give --compare NAME|FILE")
    check_output(args.plot, "--plot", directory=True)
    progress = Progress(args.quiet or args.json)
    presets = [load_start(args.model)]
    if args.compare:
        presets.append(load_start(args.compare))
    results = []
    for preset in presets:
        model = preset.model()
        results.append((preset, model, flying_qualities(preset),
                        [frequency_metrics(model, o, i) for o, i in _PAIRS
                         if o in model.outputs and i in model.inputs]))
    comparison = None
    if args.compare:
        comparison = compare_qualities(results[0][2], results[1][2], axis=args.axis,
                                       scale_factor=_scale_factor(presets[0], presets[1], args.scale_factor))
    written = []
    if args.plot:
        from ..plotting.qualities import compared_rate_responses_plot, quasi_steady_plot, rate_responses_plot
        from ..qualities import DEFAULT_FAST_STATES, quasi_steady_model, residualize

        folder = Path(args.plot)
        compared = len(results) > 1
        common = _common_pairs(results) if compared else []
        # every PNG is checked (exists without --force, a directory, an input) before the first is drawn;
        # the output transaction then renames them into place together, or none when one fails
        check_output(args.plot, "--plot", directory=True, names=_plot_names(results, common))
        from .._files import make_directory

        make_directory(folder)
        for preset, model, _, fm in results:
            fast = [x for x in DEFAULT_FAST_STATES if x in model.states]
            reduced = [residualize(model, fast, name=f"residualised {','.join(fast)}")] if fast else []
            reduced.append(quasi_steady_model(model, name="Eq. 12 quasi-steady"))
            pairs = [p for p in _PAIRS if p[0] in model.outputs and p[1] in model.inputs]
            fig = quasi_steady_plot(model, reduced, pairs=pairs)
            figures = {"quasi-steady": fig}
            if not compared:
                figures["rate-responses"] = rate_responses_plot(model, pairs=[(m.output, m.input) for m in fm])
            for kind, figure in figures.items():
                path = folder / f"{safe_name(preset.name)}-{kind}.png"
                save_figure(figure, path, dpi=120)
                written.append(str(path))
                progress(f"wrote {path}")
        if compared:  # one figure per pair, both models on the same axes
            (a, ma, _, _), (b, mb, _, _) = results
            for pair in common:
                figure = compared_rate_responses_plot(ma, mb, pairs=[pair], title=(
                    f"{a.name} and {b.name}: {pair[0]}/{pair[1]}\nrate sensitivity at 1 rad/s, -135 deg crossing "
                    "(seed Figs. 5-6)"))
                path = folder / _compared_name(a.name, b.name, pair)
                save_figure(figure, path, dpi=120)
                written.append(str(path))
                progress(f"wrote {path}")
    if args.json:
        print_json({
            "vehicles": [{"qualities": fq.to_dict(), "frequency": [m.to_dict() for m in fm]}
                         for _, _, fq, fm in results],
            "comparison": None if comparison is None else comparison.to_dict(),
            "plots": written,
        })
        return 0
    for _, _, fq, fm in results:
        print(fq.summary())
        print()
        print(table(["response", "|H| at 1 rad/s [rad/s]", "-135 deg rate [rad/s]", "omega_180 [rad/s]",
                     "BW phase [rad/s]", "BW gain [rad/s]", "ADS-33 BW [rad/s]", "limited by", "tau_p [s]"],
                    _frequency_rows(fm)))
        print(BANDWIDTH_NOTE)
        for m in fm:
            for note in (*m.ads33.notes, *m.notes):
                print(f"  {m.output}/{m.input}: {note}")
        print()
    if comparison is not None:
        print(comparison.summary())
    return 0
