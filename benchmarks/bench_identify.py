"""``minirotor identify`` end to end, as a user runs it, against the finite-difference baseline.

The flight test: the R-50 preset with a 20 ms equivalent delay on every input, one 120 s sweep per
axis (0.3 rad/s up, dwell then exponential sweep) flown by the simulated pilot, 30 dB SNR, written as
four canonical CSV files.  Timed:

* **minirotor, the command line**: ``minirotor identify sweep_*.csv --start r50-hover -o model.toml
  --json`` in a fresh interpreter (``subprocess``), in the environment as it is (no BLAS thread
  variables set: the fit limits its own BLAS threads with threadpoolctl), with the default pipeline:
  selection, free delays, DERIVID with the exact Jacobian, structure reduction.  Wall time including
  the interpreter start and imports;
* **minirotor, in process**: :func:`minirotor.ident.pipeline.identify` on the same records;
* **baseline**: the same pipeline in process with ``least_squares`` given no Jacobian (2-point finite
  differences of the same residuals) for the fit and every reduction step.

Prints the wall times, J_ave of each and the ratio.  Run: ``python benchmarks/bench_identify.py``.
Target (issue 13): the command ≤ 5 s wall on the 2-core machine.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import scipy.optimize

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))

import minirotor.ident.fit as fit_module  # noqa: E402
from minirotor.flight.io import write_csv  # noqa: E402
from minirotor.flight.simulate import SWEEP_PLANS, SweepPlan, simulate_manoeuvre  # noqa: E402
from minirotor.ident.pipeline import identify  # noqa: E402
from minirotor.model import LinearModel, load_preset  # noqa: E402

AXES = ("lat", "lon", "ped", "col")


def flight_test(folder: Path) -> tuple[list[Path], list]:
    preset = load_preset("r50-hover")
    truth = preset.parameters.with_values(tau_lat=0.02, tau_lon=0.02, tau_ped=0.02, tau_col=0.02)
    model = LinearModel.from_parameters(preset.structure, truth)
    records, paths = [], []
    for k, axis in enumerate(AXES):
        plan = SWEEP_PLANS[axis]
        rec = simulate_manoeuvre(model, axis, "sweep", seed=10 + k,
                                 plan=SweepPlan(0.3, plan.omega_max, plan.amplitude, (120.0,)))
        records.append(rec)
        paths.append(write_csv(rec, folder / f"sweep_{axis}.csv"))
    return paths, records


def run_cli(paths: list[Path], folder: Path) -> tuple[float, dict]:
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["PYTHONPATH"] = str(SRC)
    cmd = [sys.executable, "-c", "from minirotor.cli import entry_point; entry_point()", "identify",
           *map(str, paths), "--start", "r50-hover", "-o", str(folder / "model.toml"), "--force", "--json", "--quiet"]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return time.perf_counter() - t0, json.loads(out.stdout)


def run_in_process(records: list, *, finite_differences: bool = False) -> tuple[float, float, int]:
    preset = load_preset("r50-hover")
    original = scipy.optimize.least_squares

    def fd_least_squares(fun, x0, jac=None, **kw):  # the same residuals, no analytic Jacobian
        return original(fun, x0, jac="2-point", **kw)

    if finite_differences:
        fit_module.scipy.optimize.least_squares = fd_least_squares
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            result = identify(records, preset.structure, preset.parameters)
            elapsed = time.perf_counter() - t0
    finally:
        fit_module.scipy.optimize.least_squares = original
    return elapsed, result.fit.average_cost, result.fit.n_evaluations


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths, records = flight_test(folder)
        print(f"R-50, 4 axes x 120 s sweeps ({len(records)} CSV files, 100 Hz), 20 ms delay on every input")
        times = []
        for _ in range(3):
            t, data = run_cli(paths, folder)
            times.append(t)
        cli = min(times)
        print(f"minirotor identify (command line, subprocess): {cli:7.2f} s wall (best of 3)  J_ave = "
              f"{data['j_ave']:.4g}  trustworthy = {data['trustworthy']}  pairs = {len(data['pairs'])}  "
              f"reduction steps = {len(data['reduction'])}")
        ours = min(run_in_process(records) for _ in range(2))
        print(f"minirotor identify (in process, exact Jacobian): {ours[0]:7.2f} s   J_ave = {ours[1]:.4g}")
        base = run_in_process(records, finite_differences=True)
        print(f"baseline (in process, finite-difference Jacobian): {base[0]:7.2f} s   J_ave = {base[1]:.4g}")
        print(f"ratio (baseline / minirotor, in process):        {base[0] / ours[0]:7.1f} x")
        print(f"target: the command <= 5 s wall -> {'met' if cli <= 5.0 else 'NOT met'}")


if __name__ == "__main__":
    main()
