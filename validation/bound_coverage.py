"""Coverage of the calibrated Cramér–Rao bounds per angular parameter, and the servo-lag decision
(issue 19), from the JSON lines of ``validation/servo_study.py``.

For each case (baseline, faster rotor, 5 % noise, servos) and each of the ten excited angular
parameters: the share of the estimates within ±2 calibrated bounds, with the library's calibration
(:attr:`minirotor.ident.accuracy.Accuracy.calibration_multiple`, recomputed from each fit's s and m, n
so that a study run before a change of the constants is read with the new ones) and, for comparison,
the plain Gauss–Newton bound and the previous max(2.9·s, 0.12).  Then, per case, the decision of the
pipeline between delay and lag: how often the lag was kept, τ_act against the truth, τ_f within 10 %,
the largest error in calibrated bounds, and the verdicts.

Run: ``python validation/bound_coverage.py study.jsonl [more.jsonl ...]``.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from minirotor.ident.accuracy import CRAMER_RAO_FLOOR, calibration_multiples  # noqa: E402

EXCITED = ("Lb", "Ma", "tau_f", "tau_s", "Ac", "Bd", "Alon", "Blat", "Clon", "Dlat")
ORDER = ("baseline", "fast", "noise5", "servo20", "servo40")
COVERAGE = 0.96
"""The quantile of |θ̂ − θ|/(s·CR) that 2·c_i is set to, pooled over every set: a little above 95 % so that
the sets of 20, whose coverage scatters by ±5 % (binomial), fall within 90–98 % more often than below."""


def load(paths: list[str]) -> list[dict]:
    """The study's records, each (case, seed, vehicle) once (the last line wins: a resumed study)."""
    seen: dict[tuple, dict] = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                seen[(r["case"], r["seed"], r["vehicle"])] = r
    return list(seen.values())


def z_values(rec: dict) -> dict[str, float]:
    """|θ̂ − θ| in plain Gauss–Newton bounds, per excited parameter."""
    out = {}
    for n in EXCITED:
        p = rec["params"][n]
        out[n] = abs(p["estimate"] - p["truth"]) / p["cr"] if p["cr"] else float("inf")
    return out


def main(argv: list[str]) -> int:
    records = load(argv)
    by_case: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        by_case[r["case"]].append(r)
    print("coverage of ±2 calibrated bounds per parameter [%] (library calibration; in brackets the plain "
          "CR and the previous max(2.9 s, 0.12))")
    print(f"{'case':<9} {'n':>3} {'s range':>13}  " + " ".join(f"{n:>11}" for n in EXCITED))
    for case in [c for c in ORDER if c in by_case]:
        rs = by_case[case]
        s = np.array([r["s"] for r in rs])
        k = np.array([calibration_multiples(EXCITED, r["s"]) for r in rs])
        old = np.maximum(2.9 * s, 0.12)
        cells = []
        for j, n in enumerate(EXCITED):
            z = np.array([z_values(r)[n] for r in rs])
            cells.append(f"{100 * np.mean(z <= 2 * k[:, j]):3.0f}({100 * np.mean(z <= 2):3.0f},"
                         f"{100 * np.mean(z <= 2 * old):3.0f})")
        print(f"{case:<9} {len(rs):>3} {s.min():6.3f}-{s.max():6.3f}  " + " ".join(f"{c:>11}" for c in cells))
    print(f"\nc_i = the {100 * COVERAGE:g} % quantile of |err|/(s·CR) over every fit, / 2 (the method of "
          "docs/conventions.md), and the coverage of each set with c_i measured on the OTHER sets (leave one out):")
    for n in EXCITED:
        zs = {case: np.array([z_values(r)[n] / r["s"] for r in by_case[case]]) for case in by_case}
        c_all = np.quantile(np.concatenate(list(zs.values())), COVERAGE) / 2
        held = []
        for case in [c for c in ORDER if c in zs]:
            others = np.concatenate([v for k, v in zs.items() if k != case])
            c_out = np.quantile(others, COVERAGE) / 2
            s_case = np.array([r["s"] for r in by_case[case]])
            held.append(f"{case} {100 * np.mean(zs[case] * s_case <= 2 * np.maximum(c_out * s_case, CRAMER_RAO_FLOOR)):.0f} %")
        print(f"  {n:<6} c_i = {c_all:.2f}; held out: " + ", ".join(held))
    print("\ndelay or lag (per case): lag kept, τ_act [ms] (truth), τ_f within 10 %, worst |err|/CRcal, verdicts")
    for case in [c for c in ORDER if c in by_case]:
        rs = by_case[case]
        kept = [r for r in rs if r["lag"] and r["lag"]["adopted"]]
        taus = [1000 * r["lag"]["tau_act"] for r in kept]
        tau_f = [abs(r["params"]["tau_f"]["estimate"] / r["params"]["tau_f"]["truth"] - 1) <= 0.10 for r in rs]
        worst = []
        wrong = 0
        ok = 0
        for r in rs:
            k = calibration_multiples(EXCITED, r["s"])
            w = max(np.array([z_values(r)[n] for n in EXCITED]) / k)
            worst.append(w)
            servo = r["servo_truth"]
            lag_ok = (not servo) or (r["lag"] and r["lag"]["adopted"]
                                     and abs(r["lag"]["tau_act"] / servo - 1) <= 0.25)
            right = lag_ok and w <= 3 and abs(r["params"]["tau_f"]["estimate"] / r["params"]["tau_f"]["truth"] - 1) <= 0.10
            ok += bool(right or not r["trustworthy"])
            wrong += bool(r["trustworthy"] and not right)
        fs = [r["lag"]["f_statistic"] for r in rs if r["lag"]]
        print(f"{case:<9} kept {len(kept):>2}/{len(rs):<2} τ_act {np.round(taus, 1).tolist()} "
              f"(truth {1000 * rs[0]['servo_truth']:g}); τ_f ±10 % {sum(tau_f)}/{len(rs)}; worst CRcal "
              f"{max(worst):.2f}; F {min(fs):.3g}..{max(fs):.3g}; right or NOT TRUSTWORTHY {ok}/{len(rs)}, "
              f"trustworthy and wrong {wrong}; J_ave {min(r['j_ave'] for r in rs):.3g}-"
              f"{max(r['j_ave'] for r in rs):.3g}; CPU {np.mean([r['cpu_s'] for r in rs]):.1f} s per identify")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
