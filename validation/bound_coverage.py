"""Coverage of the calibrated Cramér–Rao bounds per angular parameter and case (issue 19), from the JSON
lines of ``validation/servo_study.py``: the factors measured on a calibration set, their coverage on a
separate check set, with binomial intervals, never pooled over cases.

The calibrated bound (:attr:`minirotor.ident.accuracy.Accuracy.calibrated_cramer_rao`) is
max(c_i·CR_i^HAC, f·CR_i): CR^HAC the Newey–West sandwich bound of the fit's own residuals
(:mod:`minirotor.ident.hac`, bandwidth L = 2 points), CR the Gauss–Newton bound, f the floor.  For each of
the ten excited angular parameters, 2·c_i is the 96 % quantile of |θ̂ − θ|/CR^HAC over every fit of the
calibration files (the cases together), rounded to 0.05; the library's constants are printed beside what
the calibration files give.  Then, per case of the check files and per parameter, the share of estimates
within ±2 calibrated bounds (library constants, the bounds recomputed from each record's CR^HAC and CR so
that a study run before a change of the constants is read with the new ones) and its 95 % Clopper–Pearson
interval; a cell whose interval misses 90–98 % is marked ``!`` (with 40 fits one miss is 2.5 %, and a true
coverage of 95 % gives 36–39 hits only 73 % of the time, so the interval, not the point, is the test).
Then every trustworthy estimate beyond 3 calibrated bounds, and, for comparison, the same table for the
previous max(c_i·s, f)·CR with c_i measured the same way on the calibration files and for other bandwidths.

Last, for the files of ``--servo`` (the servo cases), the pipeline's decision between delay and lag per case:
how often the lag was kept, τ_act, τ_f within 10 %, the largest error in calibrated bounds, and how many
results are right or NOT TRUSTWORTHY (never trustworthy and wrong).

Run: ``python validation/bound_coverage.py --calibration cal.jsonl --check chk.jsonl [--servo servo.jsonl]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from minirotor.ident.accuracy import (  # noqa: E402
    CRAMER_RAO_FACTORS,
    CRAMER_RAO_FLOOR,
    CRAMER_RAO_HAC_FACTOR,
)
from minirotor.ident.hac import HAC_BANDWIDTH  # noqa: E402

EXCITED = ("Lb", "Ma", "tau_f", "tau_s", "Ac", "Bd", "Alon", "Blat", "Clon", "Dlat")
ORDER = ("baseline", "fast", "noise5", "servo20", "servo40")
COVERAGE = 0.96
"""The quantile that 2·c_i is set to on the calibration set: a little above 95 % so that a check set's
coverage, which scatters binomially, lies in 90–98 % more often than below it."""
TARGET = (0.90, 0.98)


def load(paths: list[str]) -> list[dict]:
    """The study's records, each (case, seed, vehicle) once (the last line wins: a resumed study)."""
    seen: dict[tuple, dict] = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                seen[(r["case"], r["seed"], r["vehicle"])] = r
    return list(seen.values())


def errors(recs: list[dict], key: str) -> np.ndarray:
    """|θ̂ − θ| over the bound ``key`` of each record ("s" for s·CR), shape (fits, 10)."""
    def one(r: dict, n: str) -> float:
        p = r["params"][n]
        bound = r["s"] * p["cr"] if key == "s" else p[key]
        return abs(p["estimate"] - p["truth"]) / bound if bound else float("inf")
    return np.array([[one(r, n) for n in EXCITED] for r in recs])


def factors(recs: list[dict], key: str) -> np.ndarray:
    """2·c_i = the :data:`COVERAGE` quantile of |err|/bound over ``recs``, rounded to 0.05."""
    return np.round(np.quantile(errors(recs, key), COVERAGE, axis=0) / 2 / 0.05) * 0.05


def interval(hits: int, n: int) -> tuple[float, float]:
    """The 95 % Clopper–Pearson interval of a share of ``hits`` in ``n``."""
    lo = float(stats.beta.ppf(0.025, hits, n - hits + 1)) if hits > 0 else 0.0
    hi = float(stats.beta.ppf(0.975, hits + 1, n - hits)) if hits < n else 1.0
    return lo, hi


def table(title: str, recs: list[dict], within: Callable[[list[dict]], np.ndarray]) -> int:
    """Print the coverage per case and parameter; return the number of cells whose interval misses the target.
    ``within`` gives |err|/calibrated bound (fits × 10)."""
    print(f"\n{title}")
    print(f"{'case':<9} {'fits':>4} {'s':>11}  " + " ".join(f"{n:>15}" for n in EXCITED))
    missed = 0
    far = []
    for case in [c for c in ORDER if any(r["case"] == c for r in recs)]:
        rs = [r for r in recs if r["case"] == case]
        z = within(rs)
        s = np.array([r["s"] for r in rs])
        cells = []
        for j in range(len(EXCITED)):
            hits = int(np.sum(z[:, j] <= 2.0))
            lo, hi = interval(hits, len(rs))
            bad = not (lo <= TARGET[1] and hi >= TARGET[0])
            missed += bad
            cells.append(f"{100 * hits / len(rs):3.0f} ({100 * lo:2.0f}-{100 * hi:3.0f}){'!' if bad else ' '}")
        print(f"{case:<9} {len(rs):>4} {s.min():5.3f}-{s.max():5.3f}  " + " ".join(f"{c:>15}" for c in cells))
        far += [(case, r, EXCITED[j], z[i, j]) for i, r in enumerate(rs) for j in range(len(EXCITED))
                if z[i, j] > 3.0 and r["trustworthy"]]
    print(f"cells whose 95 % interval misses {100 * TARGET[0]:g}-{100 * TARGET[1]:g} %: {missed}; "
          f"trustworthy estimates beyond 3 calibrated bounds: {len(far)}")
    for case, r, name, zz in far:
        p = r["params"][name]
        print(f"    {case} seed {r['seed']} {r['vehicle']}: {name} {100 * (p['estimate'] / p['truth'] - 1):+.1f} % "
              f"at {zz:.2f} bounds ({abs(p['estimate'] - p['truth']) / p['cr']:.2f} plain CR, J_ave "
              f"{r['j_ave']:.3g}, most correlated with {p.get('rho_with')} {p.get('rho_max', float('nan')):+.2f}, "
              f"not determined {r.get('not_determined')}, removed {r.get('removed')})")
    return missed


def library(recs: list[dict]) -> np.ndarray:
    """|err| over the library's calibrated bound, recomputed with its constants."""
    key = f"cr_hac{HAC_BANDWIDTH}"
    c = np.array([CRAMER_RAO_FACTORS.get(n, CRAMER_RAO_HAC_FACTOR) for n in EXCITED])
    err = errors(recs, "cr")  # in plain CR
    ratio = np.array([[r["params"][n][key] / r["params"][n]["cr"] for n in EXCITED] for r in recs])
    return err / np.maximum(c[None] * ratio, CRAMER_RAO_FLOOR)


def lag_summary(recs: list[dict]) -> None:
    """Per case: the delay-or-lag decision and whether a trustworthy result is right (module docstring)."""
    print("\ndelay or lag (per case): lag kept, τ_act [ms] (truth), τ_f within 10 %, worst |err|/CRcal, verdicts")
    for case in [c for c in ORDER if any(r["case"] == c for r in recs)]:
        rs = [r for r in recs if r["case"] == case]
        worst = library(rs).max(axis=1)
        kept = [1000 * r["lag"]["tau_act"] for r in rs if r["lag"] and r["lag"]["adopted"]]
        tau_f = [abs(r["params"]["tau_f"]["estimate"] / r["params"]["tau_f"]["truth"] - 1) <= 0.10 for r in rs]
        right = [((not r["servo_truth"]) or (r["lag"] and r["lag"]["adopted"]
                                            and abs(r["lag"]["tau_act"] / r["servo_truth"] - 1) <= 0.25))
                 and w <= 3 and t for r, w, t in zip(rs, worst, tau_f, strict=True)]
        wrong = sum(bool(r["trustworthy"] and not ok) for r, ok in zip(rs, right, strict=True))
        fine = sum(bool(ok or not r["trustworthy"]) for r, ok in zip(rs, right, strict=True))
        print(f"{case:<9} kept {len(kept)}/{len(rs)} τ_act {min(kept, default=0):.1f}-{max(kept, default=0):.1f} "
              f"(truth {1000 * rs[0]['servo_truth']:g}); τ_f ±10 % {sum(tau_f)}/{len(rs)}; worst CRcal "
              f"{worst.max():.2f}; right or NOT TRUSTWORTHY {fine}/{len(rs)}, trustworthy and wrong {wrong}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calibration", nargs="+", required=True, help="JSON lines the factors are measured on")
    parser.add_argument("--check", nargs="+", required=True, help="JSON lines they are checked on (other seeds)")
    parser.add_argument("--servo", nargs="*", default=[], help="JSON lines of the servo cases (the lag decision)")
    args = parser.parse_args(argv)
    cal, chk = load(args.calibration), load(args.check)
    overlap = {(r["case"], r["seed"]) for r in cal} & {(r["case"], r["seed"]) for r in chk}
    if overlap:
        print(f"the calibration and check sets share realisations {sorted(overlap)[:5]}: not a check", file=sys.stderr)
        return 2
    key = f"cr_hac{HAC_BANDWIDTH}"
    measured = factors(cal, key)
    pooled = float(np.round(np.quantile(errors(cal, key), COVERAGE) / 2 / 0.05) * 0.05)
    print(f"calibration set: {len(cal)} fits, {sorted({r['case'] for r in cal})}; check set: {len(chk)} fits")
    print(f"c_i from the calibration set (2·c_i = {100 * COVERAGE:g} % quantile of |err|/CR^HAC, L = "
          f"{HAC_BANDWIDTH}), beside the library's:")
    for n, c in zip(EXCITED, measured, strict=True):
        print(f"  {n:<6} {c:.2f}  library {CRAMER_RAO_FACTORS.get(n, float('nan')):.2f}")
    print(f"  pooled (the other parameters) {pooled:.2f}  library {CRAMER_RAO_HAC_FACTOR:.2f}")
    table("CHECK SET, library calibration max(c_i·CR^HAC, f·CR): coverage of ±2 bounds [%] (95 % interval)",
          chk, library)
    table("calibration set (in sample), library calibration", cal, library)
    c_s = factors(cal, "s")
    print(f"\nfor comparison: max(c_i·s, f)·CR with c_i from the calibration set {np.round(c_s, 2).tolist()}")
    table("CHECK SET, max(c_i·s, f)·CR", chk,
          lambda rs: errors(rs, "cr") / np.maximum(c_s[None] * np.array([r["s"] for r in rs])[:, None],
                                                   CRAMER_RAO_FLOOR))
    for lag in (0, 1, 4, 8):
        k = f"cr_hac{lag}"
        if k not in chk[0]["params"]["Lb"]:
            continue
        c_l = factors(cal, k)
        print(f"\nbandwidth L = {lag}: c_i from the calibration set {np.round(c_l, 2).tolist()}")
        table(f"CHECK SET, max(c_i·CR^HAC(L={lag}), f·CR)", chk,
              lambda rs, k=k, c_l=c_l: errors(rs, "cr") / np.maximum(
                  c_l[None] * np.array([[r["params"][n][k] / r["params"][n]["cr"] for n in EXCITED] for r in rs]),
                  CRAMER_RAO_FLOOR))
    if args.servo:
        lag_summary(load(args.servo))
    return 0


if __name__ == "__main__":
    sys.exit(main())
