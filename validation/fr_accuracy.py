"""Validation (issue 14): composite frequency responses against the exact response of the plant flown.

The plant is the R-50 hover preset with a stiffer, slower rotor and stabiliser bar
(``Lb = 250``, ``Ma = 124.4``, ``tau_f = 0.11 s``, ``tau_s = 0.5 s``; :func:`light_model`), which gives a
lightly damped roll mode near 15.9 rad/s (ζ ≈ 0.09), a pitch mode near 10.8 rad/s (ζ ≈ 0.12) and keeps
the preset's open-loop unstable slow mode (near 0.19 rad/s).  minirotor's simulator
(:func:`minirotor.flight.simulate.simulate_flight_test`) flies three sweeps per axis with the simulated
pilot holding trim (so the inputs are correlated), 30 dB output SNR.

For every pair it prints, per band, the number of points with γ² ≥ 0.6, the median and 90th percentile
of the magnitude [dB] and phase [deg] errors against ``LinearModel.frequency_response``, and below
1 rad/s how many points are more than 1 dB or 5° off and how many of those the bias indicator
(``FrequencyResponse.biased``) caught.  The acceptance lines of issue 14 close the output.

Run: ``PYTHONPATH=src python validation/fr_accuracy.py [--seeds 3 4] [--pairs all]``
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from minirotor.errors import WindowWarning
from minirotor.flight.simulate import simulate_flight_test
from minirotor.ident.composite import ADMISSION_RATIO
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.ident.response import FrequencyResponse
from minirotor.ident.windows import lowest_frequency
from minirotor.model import load_preset
from minirotor.model.linear import LinearModel

INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
ON_AXIS = (("p", "lat"), ("q", "lon"), ("r", "ped"), ("az", "col"))
GOOD = 0.6
"""γ² of the points assessed (the fit's guideline, docs/method.md §5.2)."""
LOW = 1.0
"""Upper end of the low-frequency band [rad/s] (issue 14: below 1 rad/s, > 1 dB / 5° fixed or flagged)."""


def light_model() -> LinearModel:
    """R-50 hover with a lightly damped roll mode near 16 rad/s (ζ ≈ 0.09) and pitch mode near 11 rad/s."""
    preset = load_preset("r50-hover")
    params = preset.parameters.with_values(tau_s=0.5, tau_f=0.11, Lb=250.0, Ma=124.4)
    return preset.with_parameters(params, name="r50-light").model()


def light_mode(model: LinearModel, low: float = 10.0, high: float = 20.0) -> tuple[float, float]:
    """Frequency [rad/s] and damping of the least damped oscillatory mode between ``low`` and ``high``."""
    modes = [m for m in model.modes() if m.is_oscillatory and low <= m.frequency <= high]
    best = min(modes, key=lambda m: m.damping)
    return best.frequency, best.damping


def errors(fr: FrequencyResponse, exact: FrequencyResponse) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude [dB] and phase [deg] errors of every point (n_out, n_in, n_ω)."""
    ratio = fr.H / exact.H
    return 20 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


def join_steps(fr: FrequencyResponse, dmag: np.ndarray, coherent: float = 0.9,
               pairs: tuple[tuple[str, str], ...] | None = None, max_error: float = 0.01) -> tuple[float, str]:
    """Largest step of the magnitude error [dB] where a window joins: its second difference.

    Over each window's admission ramp (its lowest usable frequency to 1.5 times it, and the step into
    it) where another window is already admitted (below that the window is alone: no join), for every
    pair with γ² ≥ ``coherent`` and random error ≤ ``max_error`` (0.087 dB) at the three points and none
    flagged as biased.  Meant for a noise-free flight (``snr_db=inf``); even there the leakage of the
    other inputs leaves a random error (w/δlon, a −48 dB cross-coupling at 4.2 rad/s: γ² 0.91, ε 0.046 =
    0.4 dB, point-to-point scatter 0.12 dB), which a join step must not be confused with.  The error against the exact
    response removes the response's own shape, and its second difference ``e[k+1] - 2e[k] + e[k-1]``
    removes the error's own slope (the longest windows' residual bias near 2-3 cycles changes by up to
    0.16 dB per point but smoothly), so what is left is the step a join makes (a step s shows as |s|).
    """
    w = fr.omega
    worst, where = 0.0, ""
    lows = [lowest_frequency(t) for t in fr.provenance["windows"]]
    chosen = np.ones(fr.H.shape[:2], dtype=bool)
    if pairs is not None:
        chosen[:] = False
        for o, i in pairs:
            chosen[fr.outputs.index(o), fr.inputs.index(i)] = True
    for n, own in enumerate(lows):
        others = min((x for m, x in enumerate(lows) if m != n), default=np.inf)
        low = max(own, others)
        first = int(np.searchsorted(w, low))  # first point where window n joins another
        last = int(np.searchsorted(w, ADMISSION_RATIO * own))  # window n fully admitted from here
        start = max(first - 1, 0) if own >= others else first  # the step into the ramp is a join step
        if last <= start:
            continue
        seg = slice(max(start - 1, 0), min(last + 2, w.size))
        d = np.abs(np.diff(dmag[..., seg], n=2, axis=-1))
        g = (fr.coherence[..., seg] >= coherent) & (fr.random_error[..., seg] <= max_error)
        b = fr.biased[..., seg]
        good = g & ~b
        ok = good[..., 2:] & good[..., 1:-1] & good[..., :-2] & chosen[..., None]
        if np.any(ok) and d[ok].max() > worst:
            j, i, k = np.argwhere(ok & (d == d[ok].max()))[0]
            worst, where = float(d[j, i, k]), f"{fr.outputs[j]}/{fr.inputs[i]} at {w[seg.start + k + 1]:.3f} rad/s"
    return worst, where


def fly(model: LinearModel, seed: int, snr_db: float = 30.0) -> FrequencyResponse:
    records = simulate_flight_test(model, seed=seed, snr_db=snr_db)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowWarning)  # below 2 cycles of 48 s: flagged, and counted here
        return estimate_frequency_responses(records, INPUTS, OUTPUTS)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs="+", type=int, default=[3, 4])
    parser.add_argument("--pairs", choices=("on-axis", "all"), default="all")
    args = parser.parse_args()
    model = light_model()
    w_mode, zeta = light_mode(model)
    print(f"plant {model.name}: lightly damped mode {w_mode:.2f} rad/s, zeta {zeta:.3f}; "
          f"slow modes {', '.join(f'{m.eigenvalue:.3f}' for m in model.modes() if m.frequency < 1)}")
    bands = {"<1": (0.0, LOW), "1-8": (LOW, 8.0), "mode±20%": (0.8 * w_mode, 1.2 * w_mode),
             "8-40": (8.0, 40.0)}
    pairs = ON_AXIS if args.pairs == "on-axis" else tuple((o, i) for o in OUTPUTS for i in INPUTS)
    worst_mode = []
    worst_step = (0.0, "")
    low_total = {"off": 0, "flagged": 0, "unflagged": 0, "flagged_good": 0, "points": 0}
    for seed in args.seeds:
        t0 = time.perf_counter()
        fr = fly(model, seed)
        exact = FrequencyResponse.from_model(model, fr.omega, outputs=OUTPUTS, inputs=INPUTS)
        dmag, dph = errors(fr, exact)
        w = fr.omega
        print(f"\nseed {seed}: windows {', '.join(f'{t:.3g}' for t in fr.provenance['windows'])} s, leakage orders "
              f"{fr.provenance['leakage_orders']}, {time.perf_counter() - t0:.1f} s")
        print(f"{'pair':>10} {'band':>9} {'n':>4} {'med dB':>7} {'p90 dB':>7} {'med deg':>8} {'p90 deg':>8}"
              f" {'>1dB/5°':>8} {'flagged':>8} {'biased':>7}")
        for o, i in pairs:
            j, k = OUTPUTS.index(o), INPUTS.index(i)
            g2 = fr.coherence[j, k]
            flag = fr.biased[j, k]
            for name, (lo, hi) in bands.items():
                sel = (w >= lo) & (w < hi) & (g2 >= GOOD)
                if not sel.any():
                    continue
                am, ap = np.abs(dmag[j, k][sel]), np.abs(dph[j, k][sel])
                off = (am > 1.0) | (ap > 5.0)
                line = (f"{o + '/' + i:>10} {name:>9} {sel.sum():4d} {np.median(am):7.3f} {np.percentile(am, 90):7.3f}"
                        f" {np.median(ap):8.2f} {np.percentile(ap, 90):8.2f}")
                if name == "<1":
                    caught = off & flag[sel]
                    line += f" {off.sum():8d} {caught.sum():8d} {flag[sel].sum():7d}"
                    low_total["points"] += int(sel.sum())
                    low_total["off"] += int(off.sum())
                    low_total["flagged"] += int(caught.sum())
                    low_total["unflagged"] += int((off & ~flag[sel]).sum())
                    low_total["flagged_good"] += int((flag[sel] & ~off).sum())
                if name == "mode±20%" and (o, i) in ON_AXIS:
                    worst_mode.append((float(am.max()), float(ap.max()), o, i, seed))
                if (o, i) in ON_AXIS or name == "<1":
                    print(line)
    clean = fly(model, args.seeds[0], snr_db=np.inf)
    exact = FrequencyResponse.from_model(model, clean.omega, outputs=OUTPUTS, inputs=INPUTS)
    worst_step = join_steps(clean, errors(clean, exact)[0])
    on_axis_step = join_steps(clean, errors(clean, exact)[0], pairs=ON_AXIS)
    print("\nacceptance (issue 14)")
    print(f"  on-axis pairs within ±20 % of {w_mode:.2f} rad/s, γ² ≥ {GOOD}: worst |ΔdB| "
          f"{max(m[0] for m in worst_mode):.3f} dB, worst |Δphase| {max(m[1] for m in worst_mode):.2f}° "
          "(limit 0.5 dB / 3°)")
    for m in worst_mode:
        print(f"    {m[2]}/{m[3]} seed {m[4]}: {m[0]:.3f} dB, {m[1]:.2f}°")
    print(f"  below {LOW:g} rad/s, γ² ≥ {GOOD}, {len(pairs)} pairs x {len(args.seeds)} flights: "
          f"{low_total['points']} points, {low_total['off']} more than 1 dB / 5° off, "
          f"{low_total['flagged']} of them flagged, {low_total['unflagged']} unflagged; "
          f"{low_total['flagged_good']} points flagged that are within 1 dB / 5°")
    print(f"  largest step of the error where a window joins, noise-free flight (seed {args.seeds[0]}), "
          "γ² ≥ 0.9, ε ≤ 0.01, unflagged: "
          f"{worst_step[0]:.3f} dB ({worst_step[1]}); on-axis pairs {on_axis_step[0]:.3f} dB ({on_axis_step[1]}) "
          "(limit 0.1 dB)")


if __name__ == "__main__":
    main()
