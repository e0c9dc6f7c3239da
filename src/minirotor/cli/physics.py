"""``minirotor physics NAME|FILE``: identified derivatives beside their physical predictions (Table 1)."""

from __future__ import annotations

import argparse

HELP = "physical predictions of Lb, Ma, tau_f, tau_s, Ac, Bd (seed Eqs. 4, 6-8) beside the model's values"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--mixer-gain", type=float, metavar="K_C",
                        help="stabilizer-bar mixer gain K_c [full deflection/rad] for Ac and Bd (Eq. 4), "
                             "when the model's physical data lack it")


def run(args: argparse.Namespace) -> int:
    from ..qualities import physical_predictions
    from ._output import print_json
    from ._records import load_start

    preset = load_start(args.model)
    physical = {k: q.value for k, q in preset.physical.items()}
    if args.mixer_gain is not None:
        physical["K_c"] = args.mixer_gain
    result = physical_predictions(preset, physical=physical)
    if args.json:
        print_json({**result.to_dict(), "caveats": list(preset.caveats)})
    else:
        print(result.summary())
        for caveat in preset.caveats:
            print(f"\ncaveat: {caveat}")
    return 0
