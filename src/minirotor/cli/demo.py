"""``minirotor demo``: the built-in R-50 example (a first form: model, modes, simulated doublet)."""

from __future__ import annotations

import argparse

HELP = "run the built-in R-50 example: model, modes and a simulated lateral doublet"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--preset", default="r50-hover", help="preset to use (default r50-hover)")


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from ..model import load_preset
    from ..model.manoeuvres import doublet
    from ..units import deg
    from ._output import print_json, table
    from .model import modes_rows

    preset = load_preset(args.preset)
    model = preset.model()
    time = np.arange(0.0, 4.0, 0.01)
    lat = doublet(time, amplitude=0.1, start=0.5, pulse_width=0.5)
    sim = model.simulate(time, {"lat": lat})
    peaks = {name: float(np.max(np.abs(sim.output(name)))) for name in ("p", "phi", "q", "v")}
    if args.json:
        print_json({"preset": preset.name, "modes": [m.eigenvalue for m in model.modes()], "doublet_peaks": peaks})
        return 0
    print(f"{preset.title}: modes of the 13-state hover model (seed Fig. 4)")
    print(table(["eigenvalue [1/s]", "ω_n [rad/s]", "ζ", "T [s]", "dominant states"], modes_rows(model)))
    print("\nLateral doublet, 10 % of full deflection, 0.5 s pulses: peak responses")
    print(f"  roll rate p   {deg(peaks['p']):7.2f} deg/s")
    print(f"  roll angle φ  {deg(peaks['phi']):7.2f} deg")
    print(f"  pitch rate q  {deg(peaks['q']):7.2f} deg/s  (off-axis)")
    print(f"  side speed v  {peaks['v']:7.3f} m/s")
    return 0
