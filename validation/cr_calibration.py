"""Monte-Carlo calibration of the Cramér–Rao bounds of the angular parameters (issue 13).

For a few random vehicles (``validation/random_vehicles.py``: drawn around both presets, flown by
the project's simulator with its pilot, a transport delay and 30 dB output noise; turbulence in
every other realisation), each flight test is repeated with independent noise (and gust) seeds and
identified by the default pipeline (:func:`minirotor.ident.pipeline.identify`: trusted-frequency
rule, pair selection, delays free; no reduction, so that every realisation has the same free set),
starting at the truth so that every realisation measures the estimator at its own minimum. For each
of the ten excited angular parameters of the seed's Table 1 and each realisation the error in CR
units, z = (θ̂ − θ)/CR (Gauss–Newton CR), and the residual standard deviation s = sqrt(J/(m − n)) of
the fit are recorded.  Printed per parameter: the bias (mean) and scatter (standard deviation) of z
and of z/(c·s), the coverage of ±2 CR, of ±2 c·s·CR and of ±2 max(c·s, 1)·CR; then the pooled numbers,
the c that 95 % coverage asks for, and the coverage of the library's bound max(c·s, f)·CR
(``minirotor.ident.accuracy``: c = CRAMER_RAO_CORRELATION_FACTOR, f = CRAMER_RAO_FLOOR).
``--snr`` and ``--turbulence`` change the data quality: c must hold across them.

Run: ``nice env PYTHONPATH=src python validation/cr_calibration.py [--vehicles 0 3 4 7] [--runs 13]
[--snr 30] [--turbulence SIGMA] [--save F.npz | --load F.npz] [--workers N | --scheduler ADDRESS]``
(about 3 s of CPU per realisation; two worker processes by default, through minirotor.fleets' engine:
a study of 1,000 realisations on a Dask cluster is ``--runs 250 --scheduler tcp://HOST:8786``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import random_vehicles as rv  # noqa: E402

TURBULENCE = 0.0
"""σ [m/s] of the Dryden gusts of every other realisation (0: noise only).  With σ = 0.3 the default
pipeline's fits of the turbulent flight tests of vehicles 0 and 3 end at J_ave 90–330 (pairs above
J_l = 200): the cost guidelines reject them, so they say nothing about the bounds of a trusted fit."""
SEED_BASE = 1000
"""Noise seeds of the realisations: SEED_BASE + run (the validation table uses 1 + index)."""


def realisation(
    vehicle_index: int, run: int, snr_db: float = 30.0, sigma: float | None = None
) -> tuple[int, int, list[float], list[float], float, float]:
    """One noisy flight test of one vehicle (output noise ``snr_db``; Dryden gusts of σ = ``sigma``
    [m/s] in every realisation, or by default :data:`TURBULENCE` in every other one), identified by the
    default pipeline (no reduction) from its truth (with the R-50 start's free set):
    (vehicle, run, errors, Gauss–Newton CRs, J_ave, residual standard deviation s)."""
    import warnings

    from threadpoolctl import threadpool_limits

    from minirotor.flight.simulate import Turbulence, simulate_flight_test
    from minirotor.model import load_preset

    warnings.simplefilter("ignore")
    with threadpool_limits(1):
        v = rv.draw_vehicle(vehicle_index)
        if sigma is not None:
            turbulence = Turbulence(sigma=sigma) if sigma > 0 else None
        else:
            turbulence = Turbulence(sigma=TURBULENCE) if TURBULENCE and run % 2 else None
        records = simulate_flight_test(v.model, seed=SEED_BASE + run, turbulence=turbulence, snr_db=snr_db)
        start = load_preset("r50-hover").parameters
        start = start.with_values(**{n: v.truth.value(n) for n in (*start.free_names, *rv.DELAYS)})
        fit = rv.identify(records, start, reduce=False).fit
    acc = fit.accuracy
    err = [fit.parameters.value(n) - v.truth.value(n) for n in rv.EXCITED]
    cr = [float(acc.cramer_rao[acc.index(n)]) for n in rv.EXCITED]
    return vehicle_index, run, err, cr, fit.average_cost, acc.residual_std


def _realisation(job: tuple[int, int, float, float | None]) -> tuple[int, int, list[float], list[float], float, float]:
    return realisation(*job)


def needed_factor(z: np.ndarray, coverage: float = 0.95) -> float:
    """c such that ±2 c·s·CR holds ``coverage`` of the errors, from z = (θ̂ − θ)/(s·CR)."""
    return float(np.quantile(np.abs(z).ravel(), coverage)) / 2.0


def summarise(z: np.ndarray, s: np.ndarray, factor: float, floor: float = 1.0) -> str:
    """Bias and scatter per parameter in plain CR and in c·s·CR (c = ``factor``), and the coverage of
    ±2 plain CR, ±2 c·s·CR and ±2 max(c·s, ``floor``)·CR; z = (θ̂ − θ)/CR (plain), s per row."""
    scale = factor * s[:, None]
    zc = z / scale
    zf = z / np.maximum(scale, floor)
    lines = [f"{'parameter':<9} {'bias[CR]':>9} {'scat[CR]':>9} {'bias[cal]':>10} {'scat[cal]':>10} "
             f"{'|z|<=2':>7} {'cal<=2':>7} {'floor<=2':>8}"]
    for j, n in enumerate(rv.EXCITED):
        col, cc = z[:, j], zc[:, j]
        lines.append(f"{n:<9} {np.mean(col):>+9.2f} {np.std(col, ddof=1):>9.2f} {np.mean(cc):>+10.2f} "
                     f"{np.std(cc, ddof=1):>10.2f} {100 * np.mean(np.abs(col) <= 2):>6.0f}% "
                     f"{100 * np.mean(np.abs(cc) <= 2):>6.0f}% {100 * np.mean(np.abs(zf[:, j]) <= 2):>7.0f}%")
    a, ac, af = np.abs(z).ravel(), np.abs(zc).ravel(), np.abs(zf).ravel()
    lines.append(f"pooled ({z.shape[0]} realisations x {z.shape[1]} parameters; s median {np.median(s):.3g}, "
                 f"range {np.min(s):.3g}-{np.max(s):.3g}): bias {np.mean(z):+.3f} CR = {np.mean(zc):+.3f} cal, "
                 f"scatter {np.std(z, ddof=1):.3f} CR = {np.std(zc, ddof=1):.3f} cal")
    lines.append(f"  coverage of +/-2 plain CR {100 * np.mean(a <= 2):.1f} %, of +/-2 c*s*CR (c = {factor:.3g}) "
                 f"{100 * np.mean(ac <= 2):.1f} %, of +/-2 max(c*s, {floor:g})*CR {100 * np.mean(af <= 2):.1f} %; "
                 f"95 % coverage needs c = {needed_factor(z / s[:, None]):.3g}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from minirotor.ident.accuracy import CRAMER_RAO_CORRELATION_FACTOR, CRAMER_RAO_FLOOR

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, nargs="+", default=[0, 3, 4, 7])
    parser.add_argument("--runs", type=int, default=13, help="realisations per vehicle (default 13)")
    parser.add_argument("--snr", type=float, default=30.0, help="output noise SNR [dB] (default 30)")
    parser.add_argument("--turbulence", type=float, default=None,
                        help="Dryden gust sigma [m/s] in every realisation (default: TURBULENCE, every other one)")
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes (minirotor.fleets: a Dask LocalCluster, or a process pool without Dask)")
    parser.add_argument("--scheduler", default=None, help="a running Dask scheduler instead (docs/fleet.md)")
    parser.add_argument("--factor", type=float, default=None,
                        help="c to judge (default: CRAMER_RAO_CORRELATION_FACTOR, or the measured one if unset)")
    parser.add_argument("--save", default=None, help="write the raw errors, bounds and s to this .npz")
    parser.add_argument("--load", default=None, help="summarise a saved .npz instead of running")
    args = parser.parse_args(argv)
    if args.load:
        saved = np.load(args.load)
        err, cr, veh, j_ave, s = saved["err"], saved["cr"], saved["vehicle"], saved["j_ave"], saved["s"]
        args.vehicles = sorted({int(k) for k in veh})
    else:
        from minirotor.fleets import map_unordered, open_executor

        jobs = [(k, r, args.snr, args.turbulence) for k in args.vehicles for r in range(args.runs)]
        say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
        results: dict[int, tuple[int, int, list[float], list[float], float, float]] = {}
        with open_executor(args.workers, args.scheduler, say) as executor:
            for j, o in map_unordered(_realisation, jobs, executor=executor):
                results[j] = o
                say(f"[{len(results)}/{len(jobs)}] vehicle {o[0]} run {o[1]}: J_ave {o[4]:.3g}")
        out = [results[j] for j in range(len(jobs))]
        err = np.array([o[2] for o in out])
        cr = np.array([o[3] for o in out])
        veh = np.array([o[0] for o in out])
        j_ave = np.array([o[4] for o in out])
        s = np.array([o[5] for o in out])
    z = err / cr
    if args.save and not args.load:
        np.savez(args.save, err=err, cr=cr, vehicle=veh, j_ave=j_ave, s=s, names=np.array(rv.EXCITED))
    factor = args.factor if args.factor is not None else CRAMER_RAO_CORRELATION_FACTOR
    if not np.isfinite(factor):
        factor = needed_factor(z / s[:, None])
    print(f"J_ave over realisations: median {np.median(j_ave):.3g}, max {np.max(j_ave):.3g}")
    for k in args.vehicles:
        print(f"\nvehicle {k} ({rv.draw_vehicle(k).base}-based), {np.sum(veh == k)} realisations")
        print(summarise(z[veh == k], s[veh == k], factor))
    print("\nall vehicles")
    print(summarise(z, s, factor))
    print(f"with the library's floor f = {CRAMER_RAO_FLOOR:g}:")
    print(summarise(z, s, factor, CRAMER_RAO_FLOOR).splitlines()[-1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
