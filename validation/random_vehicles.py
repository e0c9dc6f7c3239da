"""Random vehicles around the presets, flown and identified by the default pipeline from the R-50 preset
(issue 13 acceptance).

Each vehicle is one of the presets (``r50-hover``, ``xcell-hover``, alternately) with every angular
parameter of the seed's Table 1 (L_b, M_a, τ_f, τ_s, A_b, B_a, A_c, B_d, A_lat, A_lon, B_lat, B_lon,
C_lon, D_lat) multiplied by its own log-uniform factor in [½, 2], a transport delay of 10–40 ms on
every input (the model's τ_lat…τ_col, between the recorded actuator position and the rotor) and the
simulator's pilot (0.2 s reaction, 20 ms actuator), 3 sweeps per axis, 30 dB output noise.  A draw
the simulated pilot cannot hold is redrawn; the low-frequency (|λ| < 1 rad/s) mode stays unstable in
most draws, as in both presets.  Every vehicle is identified from the ``r50-hover`` preset with the
four input delays free (0–0.2 s), never from its truth, by :func:`minirotor.ident.pipeline.identify`
with its defaults (trusted-frequency rule, selection, reduction) and :func:`robust_fit` as DERIVID.

Run ``PYTHONPATH=src python validation/random_vehicles.py [--n 20] [--plain] [--workers N | --scheduler ADDRESS]``
to print the table (``--workers``: the vehicles on N processes through minirotor.fleets' engine, the same
rows as one after the other):
per vehicle, J_ave, the worst angular error [%] and [calibrated CR], the guideline failures, and the
verdict: ``ok`` (all ten excited angular parameters within 10 % and 3 calibrated CR), ``flagged``
(not ok, and the pipeline does not trust the result, or a guideline fails on J or on one of those ten
parameters itself: a failure on another parameter does not count), ``LOOSE`` (unflagged, an error
above 10 % but within 3 calibrated CR: the bounds were honest, the 10 % target is tighter than they
promise) or ``WRONG`` (unflagged and beyond
3 calibrated CR: confident and wrong, the failure this validation exists to rule out).  Both of the
last two fail the issue's criterion.  ``tests/ident/test_random_vehicles.py`` runs three of them.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from minirotor.flight.simulate import closed_loop_radius, pilot_gains, simulate_flight_test
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.model import LinearModel, ParameterSet, load_preset

ANGULAR = ("Lb", "Ma", "tau_f", "tau_s", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat")
"""The seed's Table 1 angular parameters: each is scaled by its own factor."""
EXCITED = ("Lb", "Ma", "tau_f", "tau_s", "Ac", "Bd", "Alon", "Blat", "Clon", "Dlat")
"""The ten angular parameters the flight test excites (issue 13): the acceptance is on these."""
DELAYS = ("tau_lat", "tau_lon", "tau_ped", "tau_col")
DELAY_MAX = 0.2
"""Upper bound of the free input delays [s] (as the default pipeline)."""
INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
BASES = ("r50-hover", "xcell-hover")
FACTOR_RANGE = (0.5, 2.0)
TRANSPORT_DELAYS = (0.01, 0.02, 0.03, 0.04)
"""Transport delays [s] (whole samples at 100 Hz, as the simulator requires)."""
RELATIVE_TOLERANCE = 0.10
CR_MULTIPLE = 3.0
BAND_MIN = 0.6
"""Lowest fitted frequency [rad/s] used here (the demo's: below it the longest windows are biased)."""


@dataclass(frozen=True)
class Vehicle:
    """One drawn vehicle: its truth, the factors drawn, the transport delay and its slow mode."""

    index: int
    base: str
    truth: ParameterSet
    structure: Any
    factors: dict[str, float]
    delay: float
    slow_mode: complex

    @property
    def model(self) -> LinearModel:
        return LinearModel.from_parameters(self.structure, self.truth, name=f"vehicle {self.index}")

    @property
    def unstable(self) -> bool:
        return self.slow_mode.real > 0


def _slow_mode(model: LinearModel) -> complex:
    lam = np.linalg.eigvals(model.A)
    slow = lam[np.abs(lam) < 1.0]
    return complex(slow[np.argmax(slow.real)]) if slow.size else complex(np.nan)


def draw_vehicle(index: int, seed: int = 0) -> Vehicle:
    """Vehicle ``index`` of the test set with generator seed ``seed`` (redrawn until the pilot holds it)."""
    base = BASES[index % len(BASES)]
    preset = load_preset(base)
    rng = np.random.default_rng([seed, index, 13])
    lo, hi = (math.log(x) for x in FACTOR_RANGE)
    for _ in range(50):
        factors = {n: float(math.exp(rng.uniform(lo, hi))) for n in ANGULAR}
        delay = float(rng.choice(TRANSPORT_DELAYS))
        values = {n: preset.parameters.value(n) * f for n, f in factors.items()}
        values.update({d: delay for d in DELAYS})
        truth = preset.parameters.with_values(source="random vehicle (validation)", **values)
        model = LinearModel.from_parameters(preset.structure, truth)
        try:
            radius = closed_loop_radius(model, pilot_gains(model), 0.01, 20 + 2 + round(delay / 0.01))
        except (ValueError, np.linalg.LinAlgError):
            continue
        if radius < 0.9995:
            return Vehicle(index, base, truth, preset.structure, factors, delay, _slow_mode(model))
    raise RuntimeError(f"no holdable draw for vehicle {index}")


def identification_start() -> tuple[Any, ParameterSet]:
    """The structure and start every vehicle is identified from: the R-50 preset, delays free 0–0.2 s."""
    preset = load_preset("r50-hover")
    start = preset.parameters
    for d in DELAYS:
        start = start.free(d).bound(d, lower=0.0, upper=DELAY_MAX)
    return preset.structure, start


def fly(vehicle: Vehicle, seed: int = 1, snr_db: float = 30.0, turbulence: Any = None) -> Any:
    """The vehicle's flight test (3 sweeps per axis) -> composite conditioned frequency responses."""
    records = simulate_flight_test(vehicle.model, seed=seed, snr_db=snr_db, turbulence=turbulence)
    return estimate_frequency_responses(records, INPUTS, OUTPUTS, band=(0.3, 40.0))


def fit_data(structure: Any, fr: Any) -> tuple[Any, Any]:
    """Pairs and bands by the library's selection, and the cost data the fit sees."""
    from minirotor.ident.cost import cost_data
    from minirotor.ident.fit import FitOptions
    from minirotor.ident.selection import select_pairs

    sel = select_pairs(fr, outputs=structure.outputs, inputs=structure.inputs, omega_min=BAND_MIN)
    options = FitOptions(pairs=sel.pairs, bands=sel.bands)
    data = cost_data([fr], outputs=structure.outputs, inputs=structure.inputs, pairs=options.pairs,
                     n_points=options.n_points, coherence_min=options.coherence_min, bands=options.bands)
    return options, data


@dataclass(frozen=True)
class Assessment:
    """How one identification compares with the truth."""

    errors_percent: dict[str, float]
    errors_cr: dict[str, float]
    j_ave: float
    failures: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return all(abs(e) <= 100 * RELATIVE_TOLERANCE for e in self.errors_percent.values()) and all(
            e <= CR_MULTIPLE for e in self.errors_cr.values())

    @property
    def flagged(self) -> bool:
        """A guideline of the fit fails on J (J_ave, J_l) or on one of the assessed parameters themselves
        (their CR or I %): a failure on, say, N_v alone does not flag wrong rotor parameters."""
        return bool(self.relevant_failures)

    @property
    def relevant_failures(self) -> tuple[str, ...]:
        """The guideline failures on J or on the assessed parameters, and the pipeline's own reasons."""
        return tuple(f for f in self.failures if f.startswith("J") or f.split(":")[0] in self.errors_percent
                     or f.startswith("untrustworthy"))

    @property
    def within_bounds(self) -> bool:
        return all(e <= CR_MULTIPLE for e in self.errors_cr.values())

    @property
    def verdict(self) -> str:
        if self.ok:
            return "ok"
        if self.flagged:
            return "flagged"
        return "LOOSE" if self.within_bounds else "WRONG"

    @property
    def worst_percent(self) -> tuple[str, float]:
        n = max(self.errors_percent, key=lambda k: abs(self.errors_percent[k]))
        return n, self.errors_percent[n]

    @property
    def worst_cr(self) -> tuple[str, float]:
        n = max(self.errors_cr, key=self.errors_cr.get)
        return n, self.errors_cr[n]


def assess(fit: Any, truth: ParameterSet, names: tuple[str, ...] = EXCITED,
           reasons: tuple[str, ...] = ()) -> Assessment:
    """Errors of ``names`` in % and in calibrated Cramér–Rao bounds, the fit's guideline failures and
    the pipeline's reasons not to trust it (``IdentificationResult.reasons``, each as 'untrustworthy: ...')."""
    acc = fit.accuracy
    pct, ncr = {}, {}
    for n in names:
        est, true = fit.parameters.value(n), truth.value(n)
        pct[n] = 100.0 * (est - true) / abs(true)
        cr = float(acc.calibrated_cramer_rao[acc.index(n)]) if n in acc.names else math.inf
        ncr[n] = abs(est - true) / cr if cr > 0 else math.inf
    return Assessment(pct, ncr, fit.average_cost,
                      tuple(fit.guideline_failures()) + tuple(f"untrustworthy: {r}" for r in reasons))


def identify(records: Any, start: ParameterSet | None = None, *, plain: bool = False, executor: Any = None,
             reduce: bool = True) -> Any:
    """The default ``identify`` of the library on ``records`` from the R-50 preset (or ``start``)."""
    from minirotor.ident.pipeline import PipelineOptions
    from minirotor.ident.pipeline import identify as run

    preset = load_preset("r50-hover")
    return run(records, preset.structure, preset.parameters if start is None else start,
               options=PipelineOptions(reduce=reduce, far_start=not plain), executor=executor)


def run_vehicle(index: int, *, plain: bool = False, seed: int = 0, executor: Any = None) -> tuple[Vehicle, Any, float]:
    """Draw, fly and identify vehicle ``index`` with the default pipeline; (vehicle, result, seconds of
    the identification: estimation, selection, fit, reduction)."""
    vehicle = draw_vehicle(index, seed)
    records = simulate_flight_test(vehicle.model, seed=1 + index)
    t0 = time.perf_counter()
    result = identify(records, plain=plain, executor=executor)
    return vehicle, result, time.perf_counter() - t0


def vehicle_line(job: tuple[int, bool, int]) -> tuple[str, str, float, bool]:
    """Draw, fly, identify and assess one vehicle (``(index, plain, seed)``): its verdict, its table line,
    the identification's seconds and whether the servo lag was adopted.  Small results, so that a Dask
    worker sends back only these."""
    import warnings

    from threadpoolctl import threadpool_limits

    k, plain, seed = job
    warnings.simplefilter("ignore")
    with threadpool_limits(1):
        vehicle, result, dt = run_vehicle(k, plain=plain, seed=seed)
    a = assess(result.fit, vehicle.truth, reasons=result.reasons)
    wp, wc = a.worst_percent, a.worst_cr
    fails = "; ".join(a.relevant_failures[:3]) + (" ..." if len(a.relevant_failures) > 3 else "")
    line = (f"{k:>2} {vehicle.base:<11} {1000 * vehicle.delay:>3.0f}ms {vehicle.slow_mode.real:+7.3f}"
            f"{vehicle.slow_mode.imag:+7.3f}j {a.j_ave:>8.3g} {wp[0]:>6} {wp[1]:>+8.1f} {wc[0]:>6} {wc[1]:>7.2f} "
            f"{dt:>5.2f}  {a.verdict}" + (f" ({fails})" if a.relevant_failures else ""))
    lag = bool(result.lag is not None and result.lag.adopted)
    return a.verdict, line + (" [servo lag adopted]" if lag else ""), dt, lag


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20, help="number of vehicles (default 20)")
    parser.add_argument("--first", type=int, default=0, help="index of the first vehicle")
    parser.add_argument("--plain", action="store_true", help="one plain fit from the start instead of robust_fit")
    parser.add_argument("--workers", type=int, default=None,
                        help="vehicles on N worker processes (minirotor.fleets: a Dask LocalCluster, or a process "
                             "pool without Dask); default one after the other")
    parser.add_argument("--scheduler", default=None, help="vehicles on a running Dask scheduler (docs/fleet.md)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    from minirotor.fleets import map_unordered, open_executor

    counts = {"ok": 0, "flagged": 0, "LOOSE": 0, "WRONG": 0}
    times, lags = [], 0
    print(f"{'#':>2} {'base':<11} {'delay':>5} {'slow mode':>15} {'J_ave':>8} {'worst %':>16} {'worst CR':>15} "
          f"{'t [s]':>5}  verdict (guideline failures)")
    jobs = [(k, args.plain, args.seed) for k in range(args.first, args.first + args.n)]
    say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    with open_executor(args.workers, args.scheduler, say) as executor:
        done: dict[int, tuple[str, str, float, bool]] = {}
        for j, out in map_unordered(vehicle_line, jobs, executor=executor):
            done[j] = out
            while len(done) and min(done) == len(times):  # print in vehicle order as soon as possible
                verdict, line, dt, lag = done.pop(len(times))
                lags += lag
                counts[verdict] += 1
                times.append(dt)
                print(line, flush=True)
    print(f"\n{'plain fit' if args.plain else 'robust_fit'}: {counts['ok']} ok, {counts['flagged']} flagged, "
          f"{counts['LOOSE']} unflagged beyond 10 % but within 3 calibrated CR, {counts['WRONG']} unflagged beyond "
          f"3 calibrated CR, of {args.n}; identification {np.mean(times):.2f} s mean, "
          f"{np.max(times):.2f} s max (BLAS 1 thread, {args.workers or 1} worker process(es)); servo lag adopted on "
          f"{lags} (the simulator has none between the recorded input and the rotor)")
    return 0 if counts["WRONG"] + counts["LOOSE"] == 0 else 1


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    sys.exit(main())
