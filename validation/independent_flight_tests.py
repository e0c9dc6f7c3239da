"""Identification of flight tests from an independent simulator (issue 13: calibrate and check on flight
tests the model did not generate).

Vehicles: the R-50 preset and random ones with every angular parameter of the seed's Table 1 ×0.5–×2
(log-uniform), flown by ``validation/independent_sim.py`` (its own ZOH, pilot, sweeps, delays of
2–4 samples, 2 % output noise), written as CSV, read back as a user's files and identified by the
default pipeline (:func:`minirotor.identify`) from the ``r50-hover`` preset.  Printed per vehicle:
the verdict, J_ave, the worst of the ten excited angular parameters (L_b, M_a, τ_f, τ_s, A_c, B_d,
A_lon, B_lat, C_lon, D_lat) in % and in calibrated Cramér–Rao bounds; then the share of the estimates
within ±2 calibrated bounds for the library's c and for other c (the bound is max(c·s, f)·CR,
``minirotor.ident.accuracy``), and how many are trustworthy yet beyond 10 % or 3 bounds.

Run: ``nice env PYTHONPATH=src python validation/independent_flight_tests.py [--sets 2026:3 99:6]
[--noise 0.02] [--servo 0] [--gust 0]`` (about 10 s per vehicle).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import independent_sim as sim  # noqa: E402

EXCITED = ("Lb", "Ma", "tau_f", "tau_s", "Ac", "Bd", "Alon", "Blat", "Clon", "Dlat")
FACTORS = (2.2, 2.4, 2.6, 2.8, 3.0, 3.2)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", nargs="+", default=["2026:3", "99:6"],
                        help="SEED:N_RANDOM per set (each set also flies the R-50 itself)")
    parser.add_argument("--noise", type=float, default=sim.NOISE_FRAC)
    parser.add_argument("--servo", type=float, default=0.0)
    parser.add_argument("--gust", type=float, default=0.0)
    args = parser.parse_args(argv)
    sim.NOISE_FRAC, sim.SERVO_TAU, sim.GUST_SIGMA = args.noise, args.servo, args.gust

    import minirotor as mr
    from minirotor.flight.io import read_csv
    from minirotor.ident.accuracy import CRAMER_RAO_CORRELATION_FACTOR, CRAMER_RAO_FLOOR

    preset = mr.load_preset("r50-hover")
    z, s, k, trusted, wrong, lags = [], [], [], [], 0, 0
    print(f"{'set':>7} {'vehicle':<8} {'verdict':<15} {'J_ave':>7} {'worst %':>14} {'worst CRcal':>14}")
    with tempfile.TemporaryDirectory() as tmp:
        for spec in args.sets:
            seed, n = (int(x) for x in spec.split(":"))
            root = Path(tmp) / f"set{seed}"
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sim.main(str(root), seed, n, quiet=True)
            for vdir in sorted(root.iterdir()):
                truth = json.loads((vdir / "truth.json").read_text())["truth"]
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    records = [read_csv(vdir / f"sweep_{a}.csv") for a in sim.INPUTS]
                    result = mr.identify(records, preset.structure, preset.parameters)
                fit, acc = result.fit, result.fit.accuracy
                pct, cal = {}, {}
                for name in EXCITED:
                    e = fit.parameters.value(name) - truth[name]
                    cr = float(acc.cramer_rao[acc.index(name)])
                    pct[name] = 100 * e / abs(truth[name])
                    cal[name] = abs(e) / float(acc.calibrated_cramer_rao[acc.index(name)])
                    if result.trustworthy:
                        z.append(e / cr)
                        s.append(acc.residual_std)
                        k.append(float(acc.calibrated_cramer_rao[acc.index(name)]) / cr)
                wp = max(pct, key=lambda k: abs(pct[k]))
                wc = max(cal, key=cal.get)
                bad = result.trustworthy and (abs(pct[wp]) > 10 or cal[wc] > 3)
                wrong += bad
                trusted.append(result.trustworthy)
                verdict = "trustworthy" if result.trustworthy else "NOT TRUSTWORTHY"
                print(f"{seed:>7} {vdir.name:<8} {verdict:<15} {fit.average_cost:>7.3g} {wp:>6} {pct[wp]:>+7.1f} "
                      f"{wc:>6} {cal[wc]:>7.2f}" + ("  <- trustworthy and beyond 10 % or 3 bounds" if bad else "")
                      + (f"  servo lag {1000 * result.lag.tau:.3g} ms" if result.lag and result.lag.adopted else ""),
                      flush=True)
                lags += bool(result.lag and result.lag.adopted)
    za, sa = np.abs(np.array(z)), np.array(s)
    print(f"\n{sum(trusted)} of {len(trusted)} trustworthy; {za.size} estimates of trustworthy fits "
          f"(s {sa.min():.3f}-{sa.max():.3f}); trustworthy yet beyond 10 % or 3 calibrated bounds: {wrong} vehicles; "
          f"servo lag adopted on {lags}")
    factors = sorted({*FACTORS, CRAMER_RAO_CORRELATION_FACTOR})
    cov = {c: 100 * np.mean(za / np.maximum(c * sa, CRAMER_RAO_FLOOR) <= 2) for c in factors}
    needed = float(np.quantile(za / sa, 0.95)) / 2.0
    print(f"coverage of +/-2 max(c*s, {CRAMER_RAO_FLOOR:g})*CR: "
          + ", ".join(f"c = {c:g}: {v:.1f} %" for c, v in cov.items())
          + f"  (library c = {CRAMER_RAO_CORRELATION_FACTOR:g}; 95 % of ±2 c·s·CR needs c = {needed:.3g})")
    print(f"coverage of +/-2 plain CR: {100 * np.mean(za <= 2):.1f} %")
    within = 100 * np.mean(za <= 2 * np.array(k))
    print(f"coverage of +/-2 library calibrated CR (c_i times the sandwich bound): {within:.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
