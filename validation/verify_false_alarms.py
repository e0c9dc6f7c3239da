"""VERIFY on doublets and 3-2-1-1s that minirotor's simulator did not make (issue 19 item 5).

The flights are flown by ``independent_sim.py`` (its own ZOH discretisation, its PD pilot with 0.15 s
reaction, random off-axis stick motion, 2 % output noise of each record's rms, 2–4 sample delays),
with its sweep replaced by a doublet or a 3-2-1-1 on one axis.  Each record is verified with

* the right model: the vehicle's parameters with the equivalent delays (n + ½)·Δt of its ZOH and
  sample delays, and
* a wrong one: the same model flown with an unmodelled first-order servo lag (``--servo`` s) in
  the simulation, verified without it,

and the script prints, per record, the TIC of every output, whether verify calls it excited, and the
largest excited TIC of each.  Usage: ``python validation/verify_false_alarms.py [--servo 0.03]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import independent_sim as sim  # noqa: E402

import minirotor as mr  # noqa: E402
from minirotor.ident.verify import verify  # noqa: E402

MANOEUVRE_T = 12.0  # s of manoeuvre and response (plus the simulator's 4 s lead and tail)
DEG = math.pi / 180
SENSOR_NOISE = {"u": 0.05, "v": 0.05, "w": 0.05, "p": 0.5 * DEG, "q": 0.5 * DEG, "r": 0.5 * DEG,
                "phi": 0.2 * DEG, "theta": 0.2 * DEG, "ax": 0.1, "ay": 0.1, "az": 0.1}
"""``--sensor-noise``: white noise of a fixed deviation per sensor [SI], as a real IMU and air-data
system have, instead of the simulator's 2 % of each record's rms (which scales with the motion, so
that no output ever sits at its noise floor)."""


def doublet(t: np.ndarray, amp: float) -> np.ndarray:
    tt = t - sim.LEAD
    width = 1.0
    return amp * (np.where((tt >= 0) & (tt < width), 1.0, 0.0) - np.where((tt >= width) & (tt < 2 * width), 1.0, 0.0))


def multistep_3211(t: np.ndarray, amp: float) -> np.ndarray:
    tt = t - sim.LEAD
    unit = 0.5
    edges = np.cumsum([0, 3, 2, 1, 1]) * unit
    signs = (1, -1, 1, -1)
    out = np.zeros_like(t)
    for (a, b), s in zip(zip(edges[:-1], edges[1:], strict=True), signs, strict=True):
        out[(tt >= a) & (tt < b)] = s * amp
    return out


def record(rec: dict) -> mr.FlightRecord:
    return mr.FlightRecord(rec["time"], {k: v for k, v in rec.items() if k != "time"}, name="flight")


def flights(servo: float, seed: int = 7, sensor_noise: bool = False):
    """(axis, manoeuvre, record, model) of the R-50 of the independent set, flown with ``servo`` s lag."""
    preset, vehicles = sim.vehicles(n_random=0)
    _, params, _, delays = vehicles[0]
    model = mr.LinearModel.from_parameters(preset.structure, params)
    taus = {f"tau_{a}": (d + 0.5) * sim.DT for a, d in zip(sim.INPUTS, delays, strict=True)}
    right = mr.LinearModel.from_parameters(preset.structure, params.with_values(**taus))
    rng = np.random.default_rng(seed)
    sim.SWEEP_T, sim.SERVO_TAU = MANOEUVRE_T, servo
    sim.NOISE_FRAC = 0.0 if sensor_noise else 0.02
    out = []
    for name, shape in (("doublet", doublet), ("3211", multistep_3211)):
        sim.sweep_signal = shape
        for axis in sim.INPUTS:
            rec, _ = sim.fly(model, delays, axis, rng)
            if sensor_noise:
                for o, sd in SENSOR_NOISE.items():
                    rec[o] = rec[o] + sd * rng.standard_normal(rec[o].size)
            out.append((axis, name, record(rec), right))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--servo", type=float, default=0.03, help="servo lag of the wrong model's flights [s]")
    ap.add_argument("--sensor-noise", action="store_true", help="fixed noise per sensor (SENSOR_NOISE)")
    ns = ap.parse_args()
    warnings.simplefilter("ignore")
    for label, servo in (("right model", 0.0), (f"servo {1000 * ns.servo:g} ms unmodelled", ns.servo)):
        print(f"== {label}")
        for axis, name, rec, model in flights(servo, sensor_noise=ns.sensor_noise):
            res = verify(model, rec)
            tics = " ".join(f"{o} {t:.2f}/{m:.2f}{'' if e else '*'}" for o, t, m, e in
                            zip(res.outputs, res.tic, res.model_tic, res.excited_flags, strict=True))
            print(f"{name:8s} {axis:4s} max TIC {res.largest_excited_tic:.3f}, model {res.largest_model_tic:.3f} "
                  f"{'pass' if res.is_acceptable else 'FAIL'}  {tics}")
    print("(TIC/model TIC per output; * not excited)")


if __name__ == "__main__":
    main()
