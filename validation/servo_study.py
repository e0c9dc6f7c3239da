"""Servo lag and bound coverage on independent flight tests (issue 19): the raw study.

Each realisation is one vehicle flown by ``validation/independent_sim.py`` (its own ZOH, pilot, sweeps,
delays of 2–4 samples; none of minirotor's simulator) and identified by the default pipeline
(:func:`minirotor.identify`, with its delay-or-lag decision) from the ``r50-hover`` preset, as a user
would.  Cases (``--case``):

* ``baseline``: 2 % output noise, no servo;
* ``fast``: the faster rotor (L_b, M_a ×2.5, τ_f, τ_s ÷1.58), 2 % noise;
* ``noise5``: 5 % output noise;
* ``servo20``, ``servo40``: a 20 ms or 40 ms first-order servo lag on every input, 2 % noise.

A realisation ``SEED`` flies the R-50 (fixed delays 2, 3, 4, 3 samples) and one random vehicle (every
angular parameter ×0.5–×2) with the noise seeds of ``SEED``.  One JSON line per vehicle goes to
``OUT`` (appended: a study can be resumed): the verdict, J_ave, s, the lag decision, and for each of the
ten excited angular parameters the estimate, the truth, the Gauss–Newton CR bound and the calibrated one.
``validation/bound_coverage.py`` reads these lines.

Run (background; about 8 s of CPU per realisation of two flight tests, measured)::

    nohup nice python validation/servo_study.py --case baseline --seeds 1:11 --out study.jsonl &
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import independent_sim as sim  # noqa: E402

EXCITED = ("Lb", "Ma", "tau_f", "tau_s", "Ac", "Bd", "Alon", "Blat", "Clon", "Dlat")
CASES = {  # noise, servo [s], fast rotor
    "baseline": (0.02, 0.0, False),
    "fast": (0.02, 0.0, True),
    "noise5": (0.05, 0.0, False),
    "servo20": (0.02, 0.02, False),
    "servo40": (0.02, 0.04, False),
}


HAC_LAGS = (0, 1, 2, 4, 8)
"""Bandwidths L [points] of the Newey–West estimates of the score covariance recorded per fit."""


def _bound_variants(fit) -> dict[str, dict]:
    """Per excited parameter, bounds other than the library's, from the fit's own residuals r and Jacobian S
    (to compare calibrations offline): the sandwich H⁻¹ Ω H⁻¹ with Ω the Newey–West (Bartlett, bandwidth L
    points along each pair's frequency axis) covariance of the per-point scores g_k = S_kᵀ r_k, for each L of
    :data:`HAC_LAGS`; the correlation with τ_f and the largest correlation."""
    import numpy as np

    from minirotor.ident.fit import ModelResponse

    data = fit.data
    ev = ModelResponse(fit.structure, fit.parameters, data)
    theta = np.asarray(fit.parameters.vector(), dtype=float)
    t, dt = ev.evaluate(theta)
    r, jac = data.residuals(t), data.jacobian(t, dt)
    npts = data.n_points
    g = jac[:npts] * r[:npts, None] + jac[npts:] * r[npts:, None]  # (points, n): each point's score
    h = jac.T @ jac
    hinv = np.linalg.pinv(h)
    starts = np.cumsum([0] + [p.n_points for p in data.pairs])
    names = list(fit.accuracy.names)
    out: dict[str, dict] = {n: {} for n in EXCITED if n in names}
    for lag in HAC_LAGS:
        omega = np.zeros_like(h)
        for a, b in zip(starts[:-1], starts[1:], strict=True):
            gp = g[a:b]
            omega += gp.T @ gp
            for k in range(1, min(lag, b - a - 1) + 1):
                w = 1.0 - k / (lag + 1.0)
                c = gp[k:].T @ gp[:-k]
                omega += w * (c + c.T)
        cov = hinv @ omega @ hinv
        for n in out:
            i = names.index(n)
            out[n][f"cr_hac{lag}"] = float(np.sqrt(max(cov[i, i], 0.0)))
    corr = fit.accuracy.correlation
    for n in out:
        i = names.index(n)
        row = np.where(np.isfinite(corr[i]), np.abs(corr[i]), 0.0)
        row[i] = 0.0
        j = int(np.argmax(row))
        out[n]["rho_max"] = float(corr[i, j])
        out[n]["rho_with"] = names[j]
        out[n]["rho_tau_f"] = float(corr[i, names.index("tau_f")]) if "tau_f" in names else None
        out[n]["insensitivity"] = float(fit.accuracy.insensitivity[i])
    return out


def run(case: str, seed: int, n_random: int = 1) -> list[dict]:
    """Fly and identify the vehicles of one realisation; one record per vehicle."""
    import minirotor as mr
    from minirotor.flight.io import read_csv
    from minirotor.ident.accuracy import at_bound

    sim.NOISE_FRAC, sim.SERVO_TAU, sim.FAST_ROTOR = CASES[case]
    preset = mr.load_preset("r50-hover")
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim.main(tmp, seed, n_random, quiet=True)
        for vdir in sorted(Path(tmp).iterdir()):
            info = json.loads((vdir / "truth.json").read_text())
            truth = info["truth"]
            t0 = time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                records = [read_csv(vdir / f"sweep_{a}.csv") for a in sim.INPUTS]
                result = mr.identify(records, preset.structure, preset.parameters)
            cpu = time.process_time() - t0
            fit, acc = result.fit, result.fit.accuracy
            params = {}
            for name in EXCITED:
                i = acc.index(name) if name in acc.names else None
                params[name] = {"estimate": fit.parameters.value(name), "truth": truth[name],
                                "cr": float(acc.cramer_rao[i]) if i is not None else None,
                                "cr_cal": float(acc.calibrated_cramer_rao[i]) if i is not None else None}
            lag = result.lag.to_dict() if result.lag else None
            extra = _bound_variants(fit)
            for name in EXCITED:
                params[name].update(extra.get(name, {}))
            out.append({"case": case, "seed": seed, "vehicle": vdir.name, "trustworthy": result.trustworthy,
                        "reasons": list(result.reasons), "j_ave": fit.average_cost, "s": acc.residual_std,
                        "m": acc.n_residuals, "n": len(acc.names),
                        "unreduced_s": result.unreduced.accuracy.residual_std,
                        "lag": lag, "servo_truth": CASES[case][1],
                        "delays": {d: fit.parameters.value(d) for d in ("tau_lat", "tau_lon", "tau_ped", "tau_col")
                                   if d in fit.parameters},
                        "delay_truth": info["delay_equivalent_zoh_s"], "cpu_s": cpu, "params": params,
                        "not_determined": list(result.not_determined),
                        "removed": sorted(set(result.unreduced.accuracy.names) - set(acc.names)),
                        "at_bound": [n for n in acc.names if at_bound(fit.parameters, n) is not None],
                        "factors": info["factors"]})
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=sorted(CASES), required=True)
    parser.add_argument("--seeds", default="1:11", help="FIRST:STOP of the realisation seeds")
    parser.add_argument("--n-random", type=int, default=1, help="random vehicles per realisation")
    parser.add_argument("--out", required=True, help="JSON-lines file, appended")
    args = parser.parse_args(argv)
    first, stop = (int(x) for x in args.seeds.split(":"))
    for seed in range(first, stop):
        for rec in run(args.case, seed, args.n_random):
            with open(args.out, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(rec) + "\n")
            lag = rec["lag"] or {}
            worst = max(EXCITED, key=lambda n: abs(rec["params"][n]["estimate"] - rec["params"][n]["truth"])
                        / (rec["params"][n]["cr_cal"] or float("inf")))
            p = rec["params"][worst]
            print(f"{rec['case']} {seed} {rec['vehicle']}: {'trusted' if rec['trustworthy'] else 'NOT'} "
                  f"J_ave {rec['j_ave']:.3g} lag {lag.get('adopted')} tau {lag.get('tau_act', float('nan')):.4f} "
                  f"F {lag.get('f_statistic', float('nan')):.3g}/{lag.get('f_critical', float('nan')):.3g} "
                  f"worst {worst} {abs(p['estimate'] - p['truth']) / (p['cr_cal'] or float('inf')):.2f} CRcal "
                  f"({rec['cpu_s']:.1f} s CPU)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
