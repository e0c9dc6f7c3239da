"""DERIVID fit: minirotor's exact-Jacobian fit against least_squares over python-control responses.

The 13-state R-50 hover structure with 35 free parameters (seed Table 1 angular parameters, the other
derivatives, two input delays), 12 response pairs × 40 points (the default), noisy synthetic data (2 % magnitude,
1° phase, γ² = 0.9), the same start (every free parameter perturbed ±30 %, seeded).

* minirotor: ``fit_parameters`` (exact Jacobian, batched solves over the fitted points);
* baseline: ``scipy.optimize.least_squares`` on the same CIFER residuals, with a 2-point
  finite-difference Jacobian, the model response evaluated by ``control.frequency_response`` of
  ``control.ss(A, B, C, D)`` at the fitted points (delays applied as e^(−jωτ)).

Prints both wall times (best of 3), both final J_ave and the ratio.  Run: ``python benchmarks/bench_fit.py``.
"""

from __future__ import annotations

import os

# small dense matrices (13 × 13, 480 × 35): BLAS threads only contend on a shared 2-core machine;
# both contenders run single-threaded
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402
import scipy.optimize  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "ident"))

from ident_synthetic import R50_BANDS, R50_PAIRS, noisy, perturbed, r50_truth, responses_of  # noqa: E402

import minirotor.ident.fit as fit_module  # noqa: E402
from minirotor.ident.cost import cost_data  # noqa: E402
from minirotor.ident.fit import FitOptions, fit_parameters  # noqa: E402
from minirotor.model import LinearModel  # noqa: E402


def baseline(structure, start, data):
    """least_squares, finite-difference Jacobian, python-control frequency responses."""
    names = start.free_names
    omega_all = np.unique(np.concatenate([p.omega for p in data.pairs]))
    where = [np.searchsorted(omega_all, p.omega) for p in data.pairs]

    def fun(theta):
        params = start.with_vector(theta)
        model = LinearModel.from_parameters(structure, params)
        sys_ = control.ss(model.A, model.B, model.C, model.D)
        h = np.asarray(control.frequency_response(sys_, omega_all).complex)
        parts = []
        for p, k in zip(data.pairs, where, strict=True):
            i, j = model.outputs.index(p.output), model.inputs.index(p.input)
            parts.append(h[i, j, k] * np.exp(-1j * p.omega * model.delays[j]))
        return data.residuals(np.concatenate(parts))

    theta0 = start.vector()
    lower, upper = start.bounds()
    t0 = time.perf_counter()
    sol = scipy.optimize.least_squares(
        fun, theta0, jac="2-point", bounds=(lower, upper), method="trf",
        x_scale=np.where(np.abs(theta0) > 0, np.abs(theta0), 1.0), ftol=1e-10, xtol=1e-10, gtol=1e-10,
        max_nfev=500 * len(names),
    )
    return time.perf_counter() - t0, 2 * sol.cost / data.n_pairs, sol.nfev, sol.njev


def main() -> None:
    structure, truth = r50_truth()
    rng = np.random.default_rng(2024)
    fr = noisy(responses_of(structure, truth), rng)
    start = perturbed(truth, rng)
    options = FitOptions(pairs=R50_PAIRS, bands=R50_BANDS)
    data = cost_data([fr], pairs=R50_PAIRS, bands=R50_BANDS)
    print(f"13-state R-50: {len(start.free_names)} free parameters, {data.n_pairs} pairs x {options.n_points} points")
    fit_parameters(structure, fr, start, options=options, warn=False)  # warm-up (imports, caches)
    times = []
    for _ in range(3):
        fit_module._SPARSE_CACHE.clear()  # cold: the structure's sensitivities are extracted in the timing
        t0 = time.perf_counter()
        fit = fit_parameters(structure, fr, start, options=options, warn=False)
        times.append(time.perf_counter() - t0)
    ours = min(times)
    print(f"minirotor (exact Jacobian):      {ours:8.3f} s   J_ave = {fit.average_cost:.6g}   "
          f"({fit.n_evaluations} evaluations)")
    runs = [baseline(structure, start, data) for _ in range(3)]
    t_base, j_base, nfev, njev = min(runs, key=lambda r: r[0])
    print(f"least_squares + FD + control:    {t_base:8.3f} s   J_ave = {j_base:.6g}   "
          f"({nfev} evaluations, {njev} FD Jacobians)")
    print(f"ratio (baseline / minirotor):    {t_base / ours:8.1f} x")


if __name__ == "__main__":
    main()
